//! The integration tests, one module per concern, built as one test binary: each binary
//! links the library and all its dependencies (with LTO), so one binary instead of one per
//! file saves most of the tests' build time. Run one concern with
//! `cargo test --release --test integration NAME::`.

mod analyze_plot;
mod avalanches;
mod bad_input;
mod bench_pack;
mod checkpoint;
mod clogging;
mod closest_variant;
mod common;
mod digests;
mod discharge_scaling;
mod docs;
mod dump;
mod engines;
mod fields;
mod geometry;
mod hardening;
mod isa;
mod lammps;
mod layout;
mod mono_fixture;
mod optimize;
mod outflow_model;
mod pair_loop;
mod paper_pipeline;
mod remeasure;
mod render;
mod robustness;
mod run_outputs;
mod serve_api;
mod serve_browser;
mod sizes;
mod sweep_resume;
mod threads_and_packs;
mod validate_quick;
