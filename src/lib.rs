//! beltsim-rapier: disks dragged by a conveyor belt through an aperture in a barrier.
//!
//! Reduced units throughout: disk diameter d, disk mass m, gravity g (see [`physics::units`]).

pub mod analysis;
pub mod arch_model;
pub mod benchmark;
pub mod checkpoint;
pub mod cli;
pub mod draw;
pub mod engine;
pub mod fields;
pub mod figures;
pub mod geometry;
pub mod lammps;
pub mod order;
pub mod output;
pub mod physics;
pub mod placement;
pub mod protocol;
pub mod resources;
pub mod scaling;
pub mod scenario;
pub mod sensor;
pub mod serve;
pub mod signals;
pub mod sizes;
pub mod stats;
pub mod sweep;
pub mod validation;
