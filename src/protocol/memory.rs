//! What a run will need, estimated before it starts: a run that cannot fit in memory is refused
//! with the estimate rather than left to swap or be killed minutes later.

use crate::engine::EngineKind;
use crate::scenario::Scenario;

/// Memory per disk [bytes]: the peak resident size of `run` measured at N = 20 000 and 60 000
/// (reference 0.19 kB, rapier 2.0 kB per disk), doubled for the denser contacts of a settled
/// pack and the discharge's lists.
fn bytes_per_disk(kind: EngineKind) -> f64 {
    match kind {
        EngineKind::Reference => 400.0,
        EngineKind::Rapier => 4000.0,
    }
}

/// The placement's occupancy grid: one list (24 bytes) per cell of d x d, plus the positions.
fn placement_bytes(s: &Scenario) -> f64 {
    let r = s.geometry().placement;
    let cells = ((r.max.x - r.min.x).max(1.0)).ceil() * ((r.max.y - r.min.y).max(1.0)).ceil();
    24.0 * cells + 16.0 * s.disks.count as f64
}

/// The memory the system has available now [bytes] (Linux's MemAvailable; None elsewhere).
pub fn available_bytes() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "disks.count = {disks} needs about {need:.3e} bytes of memory on the {engine} engine \
     ({per_disk} bytes per disk and {grid:.3e} for the placement grid); {available:.3e} bytes are available: \
     lower disks.count"
)]
pub struct MemoryError {
    pub disks: u32,
    pub engine: &'static str,
    pub need: f64,
    pub per_disk: f64,
    pub grid: f64,
    pub available: f64,
}

/// Refuses a run whose estimated memory exceeds what is available.
pub fn check_memory(s: &Scenario, kind: EngineKind) -> Result<(), MemoryError> {
    let Some(available) = available_bytes() else {
        return Ok(());
    };
    let per_disk = bytes_per_disk(kind);
    let grid = placement_bytes(s);
    let need = per_disk * s.disks.count as f64 + grid;
    if need > available {
        return Err(MemoryError {
            disks: s.disks.count,
            engine: kind.name(),
            need,
            per_disk,
            grid,
            available,
        });
    }
    Ok(())
}
