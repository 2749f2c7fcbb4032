//! How long a run may take, estimated before it starts: a run that would take days (a tiny
//! `time.dt`, a huge `disks.count` or `run.max_time`) is refused with the estimate unless the
//! user forces it, as the memory estimate refuses what cannot fit.

use super::min_settle_time;
use crate::engine::EngineKind;
use crate::files::number;
use crate::scenario::Scenario;

/// One thread's particle-steps per second, the slower of the bench's rows at N = 2000 on the
/// 2-core AMD EPYC (Zen 3) machine, 2026-12-18 (`validation/bench/zen3/scaling.md`): the
/// estimate errs long on a faster machine.
fn rate(kind: EngineKind) -> f64 {
    match kind {
        EngineKind::Reference => 1.8e7,
        EngineKind::Rapier => 5.7e6,
    }
}

/// The longest run accepted without `--force` [s]: a week of one machine's time.
pub const MAX_SECONDS: f64 = 7.0 * 86400.0;

#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "the run may take up to {days:.1} days ({steps:.2e} steps of time.dt = {dt} sqrt(d/g) over the \
     settling (at least {settle:.1} sqrt(d/g)) and run.max_time = {max_time} sqrt(d/g), with \
     disks.count = {disks} disks, at about {rate:.1e} particle-steps/s on the {engine} engine); \
     the bound is {bound_days} days: lower run.max_time or disks.count, raise time.dt, or pass \
     --force to run it anyway"
)]
pub struct DurationError {
    pub days: f64,
    pub steps: f64,
    pub dt: String,
    pub settle: f64,
    pub max_time: String,
    pub disks: u32,
    pub rate: f64,
    pub engine: &'static str,
    pub bound_days: f64,
}

/// The longest the run of `s` on `kind` may take [s]: its shortest settling on
/// `settle.engine`, then a discharge to `run.max_time` on `kind`, every step of all N disks.
pub fn estimate_seconds(s: &Scenario, kind: EngineKind) -> f64 {
    let n = s.disks.count as f64;
    let settle_steps = min_settle_time(s) / s.time.dt;
    let discharge_steps = s.run.max_time / s.time.dt;
    n * (settle_steps / rate(s.settle.engine) + discharge_steps / rate(kind))
}

/// Refuses a run whose estimate exceeds [`MAX_SECONDS`].
pub fn check_duration(s: &Scenario, kind: EngineKind) -> Result<(), DurationError> {
    let seconds = estimate_seconds(s, kind);
    if seconds <= MAX_SECONDS {
        return Ok(());
    }
    Err(DurationError {
        days: seconds / 86400.0,
        steps: (min_settle_time(s) + s.run.max_time) / s.time.dt,
        dt: number(s.time.dt),
        settle: min_settle_time(s),
        max_time: number(s.run.max_time),
        disks: s.disks.count,
        rate: rate(kind),
        engine: kind.name(),
        bound_days: MAX_SECONDS / 86400.0,
    })
}
