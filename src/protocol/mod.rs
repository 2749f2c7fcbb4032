//! One run of the paper's protocol, for any engine: place, settle against the closed barrier,
//! open the aperture, step and record until a stop condition, measure.
//!
//! [`run`] is the one entry: its [`RunOptions`] say where the pack comes from ([`PackSource`]:
//! settled here, a checkpoint, a cache, or a pack settled elsewhere), what watches each step
//! (an [`Observer`], as LAMMPS's computes), and the stop control (checkpoints, signals).
//! [`settle::settle`] makes a pack alone. The files: [`placement`] (the random start),
//! [`memory`] and [`duration`] (the estimates that refuse what cannot fit or would take days),
//! [`preflight`] (everything refused before the first disk is placed), [`settle`], [`discharge`], [`feed`]
//! (the continuous feed), [`pack`] (the pack and its key), [`pack_cache`] (the caches of `run`,
//! `sweep` and `serve`).

pub mod clogging;
pub mod discharge;
pub mod duration;
pub mod feed;
pub mod memory;
pub mod pack;
pub mod pack_cache;
pub mod placement;
pub mod preflight;
pub mod settle;
pub mod unclog;

pub use pack::{pack_key, Pack, PackedDisk};
pub use pack_cache::PackCache;
pub use settle::settle;

use crate::checkpoint::{Checkpoint, Control, Phase, StopError};
use crate::compute::sensor::{Crossing, FlowMeasurement, WindowError};
use crate::engine::{self, EngineKind, EngineParams, SimError, Simulator};
use crate::scenario::Scenario;
use discharge::Start;
use placement::PlacementError;
use serde::Serialize;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Placement(#[from] PlacementError),
    #[error("while settling: {0}")]
    SettleBlowUp(SimError),
    #[error("during the discharge: {0}")]
    BlowUp(SimError),
    #[error(
        "the pack did not settle within settle.max_time = {max_time} sqrt(d/g): kinetic energy per disk is {ke:.3e} m g d, \
         above settle.kinetic_energy = {threshold:.3e}; raise settle.max_time or settle.kinetic_energy"
    )]
    NotSettled {
        max_time: f64,
        ke: f64,
        threshold: f64,
    },
    #[error(transparent)]
    Window(#[from] WindowError),
    #[error(
        "the outlet clogged: no disk crossed from t = {since:.1} sqrt(d/g) for run.clog_time = {clog_time} sqrt(d/g), after {crossings} crossings ({window})"
    )]
    Clogged {
        crossings: usize,
        since: f64,
        clog_time: f64,
        window: WindowError,
    },
    #[error("{0}")]
    Observer(String),
    /// The settling of a cached pack failed earlier in this process, or the pack could not be
    /// kept.
    #[error("{0}")]
    Cached(String),
    #[error(transparent)]
    Stopped(#[from] StopError),
    #[error(transparent)]
    Memory(#[from] crate::protocol::memory::MemoryError),
    #[error("the checkpoint does not fit this scenario: {0}")]
    State(#[from] crate::engine::StateError),
}

/// Why the discharge stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `run.max_crossings` crossings were recorded.
    MaxExits,
    /// `run.max_time` was reached.
    MaxTime,
    /// Fewer than `measure.min_pile` disks remain: the steady window is closed.
    PileExhausted,
    /// No disk crossed for `run.clog_time`: the outlet clogged.
    Clogged,
    /// `clogging.avalanches` avalanches were recorded (`run.mode = "avalanches"`).
    Avalanches,
    /// `clogging.max_retries` perturbations in a row let no disk through: a permanent clog.
    Arrested,
}

impl StopReason {
    /// The documented name, the one the summary's JSON holds (`max_exits` keeps the key's first
    /// name, as committed results files carry it).
    pub fn name(self) -> &'static str {
        match self {
            StopReason::MaxExits => "max_exits",
            StopReason::MaxTime => "max_time",
            StopReason::PileExhausted => "pile_exhausted",
            StopReason::Clogged => "clogged",
            StopReason::Avalanches => "avalanches",
            StopReason::Arrested => "arrested",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a run reports while it goes.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub settling: bool,
    /// Settling time, or discharge time once open [sqrt(d/g)].
    pub time: f64,
    pub crossings: usize,
    /// Disks inside the frame.
    pub pile: u32,
    pub steps: u64,
    pub particle_steps_per_second: f64,
}

impl Progress {
    /// One line of progress, with units.
    pub fn message(&self) -> String {
        if self.settling {
            format!(
                "settling t = {:.1} sqrt(d/g), {:.2e} particle-steps/s",
                self.time, self.particle_steps_per_second
            )
        } else {
            format!(
                "t = {:.1} sqrt(d/g), {} disks left, {:.2e} particle-steps/s",
                self.time, self.pile, self.particle_steps_per_second
            )
        }
    }
}

/// The whole record of one run.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// The engine that ran it (LAMMPS for an imported run).
    pub engine: Simulator,
    /// Q over the steady window; None only for an avalanche run that ended before its window
    /// filled (arrested, or at `run.max_time`).
    pub measurement: Option<FlowMeasurement>,
    pub crossings: Vec<Crossing>,
    pub stop: StopReason,
    pub settle_time: f64,
    pub discharge_time: f64,
    /// Steps, disk-steps and wall time this record covers: the discharge, plus the settling when
    /// it came from [`run`].
    pub steps: u64,
    pub particle_steps: u64,
    pub wall_seconds: f64,
    /// The disk-steps stepped in `wall_seconds`: those of this process (a resumed run's
    /// earlier part, or a pack read from a cache, took no wall time here).
    pub timed_particle_steps: u64,
    /// The hexatic order psi_6 of the settled pack the discharge started from
    /// ([`crate::compute::psi6::psi_6`]), when it is known.
    pub psi_6: Option<f64>,
    /// The avalanches, in `run.mode = "avalanches"` (`crate::protocol::unclog`).
    pub avalanches: Option<Vec<crate::compute::avalanches::Avalanche>>,
}

/// The parameters of the engine for this scenario, with the belt at `belt_speed`.
pub fn engine_params(s: &Scenario, belt_speed: f64) -> EngineParams {
    EngineParams {
        contact: s.contact_law(),
        belt: s.belt_law(),
        belt_velocity: s.geometry().belt_direction * belt_speed,
        dt: s.time.dt,
        skin: s.neighbor.skin,
        max_overlap: s.run.max_overlap,
    }
}

/// How often the protocol looks at the whole system (settling check, removal past the line,
/// progress) [sqrt(d/g)]. The LAMMPS deck checks on the same interval.
pub const CHECK_INTERVAL: f64 = 0.1;

/// [`CHECK_INTERVAL`] in steps of `dt` (at least one).
pub fn check_every(dt: f64) -> u64 {
    ((CHECK_INTERVAL / dt).round() as u64).max(1)
}

/// The time a free disk needs to cross the frame on a belt at `v_s` [sqrt(d/g)]: v_s/(mu g) to
/// reach the belt speed, then H/v_s to ride it across the frame's height H.
pub fn free_crossing_time(s: &Scenario, v_s: f64) -> f64 {
    v_s / (s.belt.friction * crate::physics::units::GRAVITY) + s.frame_height() / v_s
}

/// The shortest settling [sqrt(d/g)]: [`free_crossing_time`] at `settle.velocity`.
pub fn min_settle_time(s: &Scenario) -> f64 {
    free_crossing_time(s, s.settle.velocity)
}

/// Where the discharge stands after a step, as an observer sees it.
pub struct Moment<'a> {
    /// Discharge time [sqrt(d/g)].
    pub t: f64,
    /// The crossings recorded so far.
    pub crossings: &'a [Crossing],
    /// Disks inside the frame.
    pub pile: u32,
}

/// Sees the engine after every step of the discharge (snapshots, dumps, fields: a measurement
/// may ask the engine to record the contacts of its next step); an error stops the run.
pub type Observer<'a> = dyn FnMut(&Moment, &mut dyn engine::Engine) -> Result<(), String> + 'a;

/// Where a run's pack comes from, and so what its record counts.
#[derive(Clone, Copy, Default)]
pub enum PackSource<'a> {
    /// Placed and settled here, then discharged; the record counts the settling.
    #[default]
    Settle,
    /// A checkpoint of this scenario and engine, settling or discharging, continued; the record
    /// counts the settling, as the uninterrupted run's would (wall time aside).
    Checkpoint(&'a Checkpoint),
    /// From a cache (settled and kept there on first use); the record counts the pack's
    /// settling, so it is the same record whether the pack was settled now or read back.
    Cache(&'a PackCache),
    /// A pack settled elsewhere, and the checkpoint of its discharge when one is to be
    /// continued; the record is the discharge's alone (a sweep counts its packs apart).
    Pack(&'a Pack, Option<&'a Checkpoint>),
}

impl<'a> PackSource<'a> {
    /// A run's pack: its checkpoint's when it resumes one, else the cache's when it has one,
    /// else settled here.
    pub fn of_run(resume: Option<&'a Checkpoint>, cache: Option<&'a PackCache>) -> Self {
        match (resume, cache) {
            (Some(c), _) => PackSource::Checkpoint(c),
            (None, Some(cache)) => PackSource::Cache(cache),
            (None, None) => PackSource::Settle,
        }
    }
}

/// How to run: every field has a default (no progress, no observer, no checkpoints or stop
/// request, the pack settled here).
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Told how the run goes, a few times a second.
    pub progress: Option<&'a mut dyn FnMut(Progress)>,
    /// Sees the engine after every step of the discharge.
    pub observer: Option<&'a mut Observer<'a>>,
    /// Checkpoints and the stop request (signals, the server's DELETE).
    pub control: Option<&'a Control<'a>>,
    pub pack: PackSource<'a>,
}

/// One run of scenario `s` on engine `kind`, as `opts` say.
pub fn run(s: &Scenario, kind: EngineKind, opts: RunOptions) -> Result<RunRecord, RunError> {
    let start = Instant::now();
    let (mut none_p, mut none_o) = (
        |_: Progress| {},
        |_: &Moment, _: &mut dyn engine::Engine| Ok(()),
    );
    let progress: &mut dyn FnMut(Progress) = match opts.progress {
        Some(p) => p,
        None => &mut none_p,
    };
    let observe: &mut Observer = match opts.observer {
        Some(o) => o,
        None => &mut none_o,
    };
    let default_control = Control::default();
    let ctl = opts.control.unwrap_or(&default_control);
    // (the record, the settling's steps and disk-steps, the settling disk-steps stepped here)
    let (mut r, settle_steps, settle_particle_steps, settled_here) = match opts.pack {
        PackSource::Checkpoint(c) if c.phase == Phase::Discharging => {
            let r = discharge::discharge(s, kind, Start::Resume(c), progress, observe, ctl)?;
            (r, c.settle_steps, c.settle_particle_steps, 0)
        }
        PackSource::Settle | PackSource::Checkpoint(_) => {
            let from = match opts.pack {
                PackSource::Checkpoint(c) => Some(c),
                _ => None,
            };
            let pack = settle(s, kind, progress, ctl, from)?;
            let here = pack.particle_steps - from.map_or(0, |c| c.particle_steps);
            let r = discharge::discharge(s, kind, Start::Pack(&pack), progress, observe, ctl)?;
            (r, pack.settle_steps, pack.particle_steps, here)
        }
        PackSource::Cache(cache) => {
            let (pack, source) = cache.get(s, kind, progress, ctl.interrupt)?;
            let here = match source {
                pack_cache::Source::Settled => pack.particle_steps,
                pack_cache::Source::Reused => 0,
            };
            let r = discharge::discharge(s, kind, Start::Pack(&pack), progress, observe, ctl)?;
            (r, pack.settle_steps, pack.particle_steps, here)
        }
        PackSource::Pack(pack, resume) => {
            let from = resume.map_or(Start::Pack(pack), Start::Resume);
            return discharge::discharge(s, kind, from, progress, observe, ctl);
        }
    };
    r.wall_seconds = start.elapsed().as_secs_f64();
    r.steps += settle_steps;
    r.particle_steps += settle_particle_steps;
    r.timed_particle_steps += settled_here;
    Ok(r)
}
