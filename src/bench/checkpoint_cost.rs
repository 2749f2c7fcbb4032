//! The size and write time of a checkpoint of N disks (`bench --checkpoint-cost N,...`).
//!
//! N <= 2000 is checkpointed from a settled pack opened for the discharge; larger N from the
//! bench frame's random placement after 2000 steps of the discharge (settling them would take
//! many minutes; a settled pack has more candidate pairs, each 16 bytes, see the output).

use crate::checkpoint::{scenario_json, Checkpoint, Phase, Store};
use crate::engine::{self, EngineKind};
use crate::protocol::{engine_params, placement};
use std::path::Path;
use std::time::Instant;

/// Writes before the median is taken.
const WRITES: usize = 5;

/// What one checkpoint of `disks` disks cost.
#[derive(Clone, Debug)]
pub struct CheckpointCost {
    pub disks: u32,
    pub bytes: u64,
    pub candidate_pairs: usize,
    /// Encode, fsync and the two renames [s], over [`WRITES`] writes.
    pub write_median: f64,
    pub write_min: f64,
    pub write_max: f64,
    /// Read and check [s].
    pub read: f64,
}

impl CheckpointCost {
    pub fn text(&self) -> String {
        format!(
            "N = {}: {} bytes ({:.1} bytes/disk, {} candidate pairs), write (encode + fsync + 2 renames) median {:.2} ms (min {:.2}, max {:.2}), read + check {:.2} ms",
            self.disks,
            self.bytes,
            self.bytes as f64 / self.disks as f64,
            self.candidate_pairs,
            1e3 * self.write_median,
            1e3 * self.write_min,
            1e3 * self.write_max,
            1e3 * self.read
        )
    }
}

/// Writes the checkpoint of `disks` disks [`WRITES`] times into `dir` and reads it back.
pub fn measure(disks: u32, dir: &Path) -> anyhow::Result<CheckpointCost> {
    let s = super::scenario(disks);
    let g = s.geometry();
    let pack = if disks <= super::TILE_DISKS {
        super::settled_pack(&s)?
    } else {
        placement::place(&s.diameters(), g.placement, &g.closed, s.seed)?
    };
    let mut e = engine::build(
        EngineKind::Reference,
        engine_params(&s, 1.0),
        &g.open,
        &pack,
    );
    for _ in 0..2000 {
        e.step()?;
    }
    let state = e.export_state();
    let candidate_pairs = state.disk_pairs.len() + state.wall_pairs.len();
    let c = Checkpoint {
        scenario_json: scenario_json(&s),
        engine: EngineKind::Reference,
        phase: Phase::Discharging,
        canonical_pairs: true,
        settle_time: 0.0,
        settle_steps: 0,
        settle_particle_steps: 0,
        settle_psi_6: 0.0,
        particle_steps: 0,
        engine_state: state,
        crossed: Vec::new(),
        crossings: Vec::new(),
        feed_word_pos: 0,
        next_id: disks,
        waiting: Vec::new(),
        checkpoint_every: None,
        avalanches: Vec::new(),
    };
    let store = Store::new(dir);
    let mut times = Vec::new();
    let mut bytes = 0;
    for _ in 0..WRITES {
        let t = Instant::now();
        bytes = store.save(&c)?;
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let t = Instant::now();
    let back = store.load()?.0;
    let read = t.elapsed().as_secs_f64();
    anyhow::ensure!(
        back == c,
        "the checkpoint of {disks} disks reads back otherwise than written"
    );
    Ok(CheckpointCost {
        disks,
        bytes: bytes as u64,
        candidate_pairs,
        write_median: times[WRITES / 2],
        write_min: times[0],
        write_max: times[WRITES - 1],
        read,
    })
}
