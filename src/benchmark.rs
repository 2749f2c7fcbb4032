//! The benchmark behind `beltsim-rapier bench`: a settled, packed paper system (A = 8, mu = 0.5)
//! with the aperture open and the belt at v = 1, stepped S times on one engine.

use crate::engine::{self, EngineKind, NewDisk, StageSeconds};
use crate::protocol::{self, engine_params, RunError};
use crate::scenario::Scenario;
use serde::Serialize;
use std::time::Instant;

/// The benchmark scenario for `disks` disks. Above 2000 disks the frame widens in proportion
/// (L = 25 d per 2000 disks), so the pack keeps the paper's depth and settles in the same time.
pub fn scenario(disks: u32) -> Scenario {
    let width = 25.0 * (disks as f64 / 2000.0).max(1.0);
    let sets = [
        format!("disks.count={disks}"),
        format!("frame.width={width}"),
        "frame.placement_fraction=0.45".into(),
        "settle.velocity=5".into(),
    ];
    Scenario::from_json_str("{}", "bench", &sets).expect("the bench scenario is valid")
}

/// A settled pack (settled on the reference engine, the faster one), as disks at rest.
pub fn settled_pack(s: &Scenario) -> Result<Vec<NewDisk>, RunError> {
    Ok(protocol::settle(s, EngineKind::Reference, &mut |_| {})?.new_disks())
}

#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub engine: &'static str,
    pub disks: usize,
    pub steps: u64,
    pub seconds: f64,
    pub particle_steps_per_second: f64,
    /// Contacts with positive overlap at the end.
    pub contacts: usize,
    /// Seconds per stage, where the engine measures them.
    pub stages: Option<StageSeconds>,
}

/// Times `steps` steps of `kind` from the settled `pack`, discharging through the open aperture.
pub fn time_engine(
    kind: EngineKind,
    s: &Scenario,
    pack: &[NewDisk],
    steps: u64,
    stages: bool,
) -> Result<BenchResult, crate::engine::SimError> {
    let g = s.geometry();
    let mut e = engine::build(kind, engine_params(s, s.belt.velocity), &g.open, pack);
    if stages {
        e.enable_timing();
    }
    let mut particle_steps = 0u64;
    let start = Instant::now();
    for _ in 0..steps {
        e.step()?;
        particle_steps += e.bodies().len() as u64;
    }
    let seconds = start.elapsed().as_secs_f64();
    Ok(BenchResult {
        engine: kind.name(),
        disks: pack.len(),
        steps,
        seconds,
        particle_steps_per_second: particle_steps as f64 / seconds,
        contacts: e.contact_count(),
        stages: e.stage_seconds(),
    })
}
