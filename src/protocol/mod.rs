//! One run of the paper's protocol, for any engine: place, settle against the closed barrier,
//! open the aperture, step and record until a stop condition, measure.

pub mod memory;
pub mod placement;

use crate::checkpoint::{scenario_json, Checkpoint, Control, Phase, StopError};
use crate::compute::sensor::{self, Crossing, FlowMeasurement, Sensor, WindowError};
use crate::engine::{self, Engine, EngineKind, EngineParams, NewDisk, SimError, Simulator};
use crate::geometry::Geometry;
use crate::physics::Vec2;
use crate::scenario::{FeedMode, Scenario};
use placement::PlacementError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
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
    pub measurement: FlowMeasurement,
    pub crossings: Vec<Crossing>,
    pub stop: StopReason,
    pub settle_time: f64,
    pub discharge_time: f64,
    /// Steps, disk-steps and wall time this record covers: the discharge, plus the settling when
    /// it came from [`run`].
    pub steps: u64,
    pub particle_steps: u64,
    pub wall_seconds: f64,
    /// The hexatic order psi_6 of the settled pack the discharge started from
    /// ([`crate::compute::psi6::psi_6`]), when it is known.
    pub psi_6: Option<f64>,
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

/// A settled pack: the disks at rest against the closed barrier, ready to be opened.
///
/// Every discharge starts from a pack through [`discharge`], whether the pack was just settled or
/// read from a cache, so a cached and an uncached run are the same run: the discharge engine is
/// built afresh from positions, velocities and spins, with fresh shear histories.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Pack {
    pub disks: Vec<PackedDisk>,
    /// Settling time [sqrt(d/g)].
    pub settle_time: f64,
    pub settle_steps: u64,
    /// Disk-steps spent settling.
    pub particle_steps: u64,
}

/// One disk of a pack (f64 values round-trip exactly through JSON).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct PackedDisk {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    /// [d]; left out when it is d, so that a pack of equal disks reads and writes as before.
    #[serde(default = "unit_diameter", skip_serializing_if = "is_unit_diameter")]
    pub diameter: f64,
}

fn unit_diameter() -> f64 {
    crate::physics::units::DIAMETER
}

fn is_unit_diameter(d: &f64) -> bool {
    *d == crate::physics::units::DIAMETER
}

impl Pack {
    /// The pack's crystalline order, the mean |psi_6| ([`crate::compute::psi6::psi_6`]).
    pub fn psi_6(&self) -> f64 {
        let pos: Vec<Vec2> = self.disks.iter().map(|d| Vec2::new(d.x, d.y)).collect();
        let radius: Vec<f64> = self.disks.iter().map(|d| 0.5 * d.diameter).collect();
        crate::compute::psi6::psi_6(&pos, &radius).0
    }

    pub fn new_disks(&self) -> Vec<NewDisk> {
        self.disks
            .iter()
            .map(|d| NewDisk {
                id: d.id,
                pos: Vec2::new(d.x, d.y),
                vel: Vec2::new(d.vx, d.vy),
                omega: d.omega,
                radius: 0.5 * d.diameter,
            })
            .collect()
    }
}

/// What a pack depends on: the scenario without the keys that only matter once the aperture
/// opens (belt velocity, aperture, run and measurement settings), and the engine that settles it
/// (`settle.engine`, whatever engine then discharges it: a rapier run settled on the reference
/// engine shares the reference run's pack). The key is the one that engine's packs had before
/// `settle.engine` existed, so the packs kept by earlier sweeps are still found.
pub fn pack_key(s: &Scenario) -> String {
    let kind = s.settle.engine;
    let mut v = crate::scenario::json_for_digests(s);
    v["belt"]["velocity"] = serde_json::Value::Null;
    if s.barrier.is_plain_flat() {
        // The closed flat barrier does not depend on A; other barriers settle differently.
        v["barrier"] = serde_json::json!({ "aperture": null });
    }
    v["run"] = serde_json::Value::Null;
    v["measure"] = serde_json::Value::Null;
    v["engine"] = serde_json::Value::String(kind.name().into());
    let h = crate::files::digest(&v.to_string());
    format!("{}-n{}-s{}-{h}", kind.name(), s.disks.count, s.seed)
}

/// Settles the pack on `settle.engine`: the belt runs at `settle.velocity` against the closed
/// barrier for at least the time a free disk needs to cross the frame (v_s/(mu g) to reach belt
/// speed, then H/v_s), then until the kinetic energy per disk is below `settle.kinetic_energy`.
pub fn settle(s: &Scenario, progress: &mut dyn FnMut(Progress)) -> Result<Pack, RunError> {
    settle_with(s, s.settle.engine, progress, &Control::default(), None)
}

/// A checkpoint of the settling of a run on `run_engine`: the settling engine's state (the
/// scenario's `settle.engine`) and the disk-steps so far.
fn settling_checkpoint(
    s: &Scenario,
    run_engine: EngineKind,
    engine: &dyn Engine,
    ctl: &Control,
    ps: u64,
) -> Checkpoint {
    Checkpoint {
        scenario_json: scenario_json(s),
        engine: run_engine,
        phase: Phase::Settling,
        canonical_pairs: ctl.checkpoints(),
        settle_time: 0.0,
        settle_steps: 0,
        settle_particle_steps: 0,
        settle_psi_6: 0.0,
        particle_steps: ps,
        engine_state: engine.export_state(),
        crossed: Vec::new(),
        crossings: Vec::new(),
        feed_word_pos: 0,
        next_id: s.disks.count,
        waiting: Vec::new(),
    }
}

/// [`settle`] of a run on `run_engine` under `ctl` (checkpoints, signals), from the start or
/// from a settling checkpoint. The settling itself runs on `settle.engine`.
pub fn settle_with(
    s: &Scenario,
    run_engine: EngineKind,
    progress: &mut dyn FnMut(Progress),
    ctl: &Control,
    from: Option<&Checkpoint>,
) -> Result<Pack, RunError> {
    let g = s.geometry();
    let params = engine_params(s, s.settle.velocity);
    let kind = s.settle.engine;
    let (mut engine, mut particle_steps) = match from {
        Some(c) => (
            engine::restore(kind, params, &g.closed, &c.engine_state)?,
            c.particle_steps,
        ),
        None => {
            // The run's engine must fit as well as the settling one: it takes the pack next.
            crate::protocol::memory::check_memory(s, run_engine)?;
            if kind != run_engine {
                crate::protocol::memory::check_memory(s, kind)?;
            }
            let disks = placement::place(&s.diameters(), g.placement, &g.closed, s.seed)?;
            (engine::build(kind, params, &g.closed, &disks), 0)
        }
    };
    engine.set_canonical_pair_order(ctl.checkpoints());
    let dt = s.time.dt;
    let crossing_time = min_settle_time(s);
    let every = check_every(dt);
    let start = Instant::now();
    let first_particle_steps = particle_steps;
    let mut next_save = ctl.next_after(engine.steps() as f64 * dt);
    loop {
        for _ in 0..every {
            engine.step().map_err(RunError::SettleBlowUp)?;
        }
        particle_steps += every * engine.bodies().len() as u64;
        let t = engine.steps() as f64 * dt;
        let ke = engine.bodies().kinetic_energy_per_disk();
        progress(Progress {
            settling: true,
            time: t,
            crossings: 0,
            pile: engine.bodies().len() as u32,
            steps: engine.steps(),
            particle_steps_per_second: (particle_steps - first_particle_steps) as f64
                / start.elapsed().as_secs_f64().max(1e-9),
        });
        if t >= crossing_time && ke < s.settle.kinetic_energy {
            let b = engine.bodies();
            let disks = (0..b.len())
                .map(|i| PackedDisk {
                    id: b.id[i],
                    x: b.pos[i].x,
                    y: b.pos[i].y,
                    vx: b.vel[i].x,
                    vy: b.vel[i].y,
                    omega: b.omega[i],
                    diameter: 2.0 * b.radius[i],
                })
                .collect();
            return Ok(Pack {
                disks,
                settle_time: t,
                settle_steps: engine.steps(),
                particle_steps,
            });
        }
        if t >= s.settle.max_time {
            return Err(RunError::NotSettled {
                max_time: s.settle.max_time,
                ke,
                threshold: s.settle.kinetic_energy,
            });
        }
        ctl.boundary(t, &mut next_save, || {
            settling_checkpoint(s, run_engine, engine.as_ref(), ctl, particle_steps)
        })?;
    }
}

/// Settles and discharges: one whole run of the scenario on the given engine.
pub fn run(
    s: &Scenario,
    kind: EngineKind,
    progress: &mut dyn FnMut(Progress),
) -> Result<RunRecord, RunError> {
    run_observed(s, kind, progress, &mut |_, _| Ok(()))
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

/// [`run`], with `observe` called after every step of the discharge.
pub fn run_observed(
    s: &Scenario,
    kind: EngineKind,
    progress: &mut dyn FnMut(Progress),
    observe: &mut Observer,
) -> Result<RunRecord, RunError> {
    run_with(s, kind, progress, observe, &Control::default(), None)
}

/// [`run_observed`] under `ctl` (checkpoints, signals), from the start or from a checkpoint of
/// this scenario and engine. A resumed run returns the record the uninterrupted run would have
/// (wall time aside).
pub fn run_with(
    s: &Scenario,
    kind: EngineKind,
    progress: &mut dyn FnMut(Progress),
    observe: &mut Observer,
    ctl: &Control,
    from: Option<&Checkpoint>,
) -> Result<RunRecord, RunError> {
    let start = Instant::now();
    let (mut r, settle_steps, settle_particle_steps) = match from {
        Some(c) if c.phase == Phase::Discharging => {
            let r = discharge_from(s, kind, Start::Resume(c), progress, observe, ctl)?;
            (r, c.settle_steps, c.settle_particle_steps)
        }
        _ => {
            let pack = settle_with(s, kind, progress, ctl, from)?;
            let r = discharge_from(s, kind, Start::Pack(&pack), progress, observe, ctl)?;
            (r, pack.settle_steps, pack.particle_steps)
        }
    };
    r.wall_seconds = start.elapsed().as_secs_f64();
    r.steps += settle_steps;
    r.particle_steps += settle_particle_steps;
    Ok(r)
}

/// Opens the aperture of a settled pack and runs the discharge on the given engine. The steps,
/// particle-steps and wall time it reports are the discharge's alone ([`run`] adds the settling).
pub fn discharge(
    s: &Scenario,
    kind: EngineKind,
    pack: &Pack,
    progress: &mut dyn FnMut(Progress),
) -> Result<RunRecord, RunError> {
    discharge_observed(s, kind, pack, progress, &mut |_, _| Ok(()))
}

/// [`discharge`], with `observe` called after every step.
pub fn discharge_observed(
    s: &Scenario,
    kind: EngineKind,
    pack: &Pack,
    progress: &mut dyn FnMut(Progress),
    observe: &mut Observer,
) -> Result<RunRecord, RunError> {
    discharge_from(
        s,
        kind,
        Start::Pack(pack),
        progress,
        observe,
        &Control::default(),
    )
}

/// Where a discharge starts: a settled pack (the aperture just opened), or a checkpoint of a
/// discharge.
#[derive(Clone, Copy)]
pub enum Start<'a> {
    Pack(&'a Pack),
    Resume(&'a Checkpoint),
}

/// The continuous feed's bookkeeping: the radii of the disks removed and not yet put back (a
/// disk comes back with its size, as a new disk), and where new ones come from.
struct Feed {
    rng: ChaCha8Rng,
    next_id: u32,
    waiting: std::collections::VecDeque<f64>,
    gone: Vec<u32>,
}

impl Feed {
    fn new(s: &Scenario) -> Self {
        Feed {
            rng: ChaCha8Rng::seed_from_u64(s.seed ^ 0x9e37_79b9_7f4a_7c15),
            next_id: s.disks.count,
            waiting: Default::default(),
            gone: Vec::new(),
        }
    }

    /// Removes the disks past the removal line; in continuous mode puts as many back at the back
    /// of the frame as fit there now, in the order they left, moving with the belt (the rest
    /// wait for the next check).
    fn remove_and_refill(&mut self, s: &Scenario, g: &Geometry, engine: &mut dyn Engine) {
        self.gone.clear();
        let b = engine.bodies();
        for i in (0..b.len()).filter(|&i| g.is_removed(b.pos[i])) {
            self.gone.push(b.id[i]);
            if s.run.mode == FeedMode::Continuous {
                self.waiting.push_back(b.radius[i]);
            }
        }
        if !self.gone.is_empty() {
            engine.remove(&self.gone);
        }
        if self.waiting.is_empty() {
            return;
        }
        let back = crate::geometry::Rect {
            min: Vec2::new(g.placement.min.x, g.placement.max.y - 2.0),
            max: g.placement.max,
        };
        while let Some(&radius) = self.waiting.front() {
            let Some(pos) =
                placement::free_spot(back, &g.open, engine.bodies(), radius, &mut self.rng)
            else {
                break;
            };
            // Fed in moving with the belt, as a conveyor feeds: a disk put back at rest took
            // seconds to clear the strip, which then held the refill below Q at high belt
            // speeds (the pile fell from 978 to 677 disks at v = 6, validation/fields).
            engine.insert(NewDisk {
                radius,
                vel: g.belt_direction * s.belt.velocity,
                ..NewDisk::at_rest(self.next_id, pos)
            });
            self.next_id += 1;
            self.waiting.pop_front();
        }
    }
}

/// Whether the discharge stops after this step, and why.
fn stop_reason(
    s: &Scenario,
    crossings: usize,
    last_crossing: f64,
    pile: u32,
    t: f64,
) -> Option<StopReason> {
    if s.run.max_crossings.is_some_and(|m| crossings >= m as usize) {
        Some(StopReason::MaxExits)
    } else if s.run.mode == FeedMode::Discharge && pile < s.measure.min_pile {
        Some(StopReason::PileExhausted)
    } else if t >= s.run.max_time {
        Some(StopReason::MaxTime)
    } else if s.run.clog_time.is_some_and(|c| t - last_crossing >= c) {
        Some(StopReason::Clogged)
    } else {
        None
    }
}

/// The state of a discharge between two steps.
struct Discharge {
    engine: Box<dyn Engine>,
    sensor: Sensor,
    feed: Feed,
    particle_steps: u64,
    /// The settling this discharge started from: time [sqrt(d/g)], steps, disk-steps.
    settle: (f64, u64, u64),
    /// The settled pack's psi_6.
    psi_6: f64,
}

impl Discharge {
    fn new(s: &Scenario, kind: EngineKind, start: Start, ctl: &Control) -> Result<Self, RunError> {
        let g = s.geometry();
        let params = engine_params(s, s.belt.velocity);
        let mut feed = Feed::new(s);
        let (belt, eps) = (s.belt.velocity, s.measure.belt_velocity_tolerance);
        let d = match start {
            Start::Pack(pack) => Discharge {
                engine: engine::build(kind, params, &g.open, &pack.new_disks()),
                sensor: Sensor::new(belt, eps),
                feed,
                particle_steps: 0,
                settle: (pack.settle_time, pack.settle_steps, pack.particle_steps),
                psi_6: pack.psi_6(),
            },
            Start::Resume(c) => {
                feed.rng.set_word_pos(c.feed_word_pos);
                feed.next_id = c.next_id;
                feed.waiting = c.waiting.iter().copied().collect();
                Discharge {
                    engine: engine::restore(kind, params, &g.open, &c.engine_state)?,
                    sensor: Sensor::resumed(belt, eps, &c.crossed, c.crossings.clone()),
                    feed,
                    particle_steps: c.particle_steps,
                    settle: (c.settle_time, c.settle_steps, c.settle_particle_steps),
                    psi_6: c.settle_psi_6,
                }
            }
        };
        let mut d = d;
        d.engine.set_canonical_pair_order(ctl.checkpoints());
        Ok(d)
    }

    fn checkpoint(&self, s: &Scenario, ctl: &Control) -> Checkpoint {
        Checkpoint {
            scenario_json: scenario_json(s),
            engine: self.engine.kind(),
            phase: Phase::Discharging,
            canonical_pairs: ctl.checkpoints(),
            settle_time: self.settle.0,
            settle_steps: self.settle.1,
            settle_particle_steps: self.settle.2,
            settle_psi_6: self.psi_6,
            particle_steps: self.particle_steps,
            engine_state: self.engine.export_state(),
            crossed: self.sensor.crossed_ids(),
            crossings: self.sensor.crossings.clone(),
            feed_word_pos: self.feed.rng.get_word_pos(),
            next_id: self.feed.next_id,
            waiting: self.feed.waiting.iter().copied().collect(),
        }
    }
}

/// The discharge from `start` under `ctl`, with `observe` called after every step. At the
/// start from a pack it writes the end-of-settling checkpoint.
pub fn discharge_from(
    s: &Scenario,
    kind: EngineKind,
    start: Start,
    progress: &mut dyn FnMut(Progress),
    observe: &mut Observer,
    ctl: &Control,
) -> Result<RunRecord, RunError> {
    let clock = Instant::now();
    let g = s.geometry();
    let dt = s.time.dt;
    let mut d = Discharge::new(s, kind, start, ctl)?;
    if let Start::Pack(_) = start {
        ctl.save_now(|| d.checkpoint(s, ctl))?;
    }
    let first_particle_steps = d.particle_steps;
    let every = check_every(dt);
    let mut last_report = Instant::now();
    let mut next_save = ctl.next_after(d.engine.steps() as f64 * dt);
    let stop = loop {
        d.engine.step().map_err(RunError::BlowUp)?;
        d.particle_steps += d.engine.bodies().len() as u64;
        let step_in_run = d.engine.steps();
        let t = step_in_run as f64 * dt;
        let pile = d.sensor.observe(t, d.engine.bodies(), &g);
        let moment = Moment {
            t,
            crossings: &d.sensor.crossings,
            pile,
        };
        observe(&moment, d.engine.as_mut()).map_err(RunError::Observer)?;
        if step_in_run % every == 0 || pile < s.measure.min_pile {
            d.feed.remove_and_refill(s, &g, d.engine.as_mut());
            if last_report.elapsed().as_secs_f64() > 0.2 {
                last_report = Instant::now();
                progress(Progress {
                    settling: false,
                    time: t,
                    crossings: d.sensor.crossings.len(),
                    pile,
                    steps: step_in_run,
                    particle_steps_per_second: (d.particle_steps - first_particle_steps) as f64
                        / clock.elapsed().as_secs_f64().max(1e-9),
                });
            }
        }
        let last_crossing = d.sensor.crossings.last().map_or(0.0, |c| c.t);
        if let Some(stop) = stop_reason(s, d.sensor.crossings.len(), last_crossing, pile, t) {
            break stop;
        }
        ctl.boundary(t, &mut next_save, || d.checkpoint(s, ctl))?;
    };
    let discharge_time = d.engine.steps() as f64 * dt;
    let measurement = match sensor::measure_with(&d.sensor.crossings, &s.measure) {
        Err(window) if stop == StopReason::Clogged => {
            return Err(RunError::Clogged {
                crossings: d.sensor.crossings.len(),
                since: d.sensor.crossings.last().map_or(0.0, |c| c.t),
                clog_time: s.run.clog_time.unwrap_or(f64::NAN),
                window,
            })
        }
        m => m?,
    };
    Ok(RunRecord {
        engine: kind.into(),
        measurement,
        crossings: d.sensor.crossings,
        stop,
        settle_time: d.settle.0,
        discharge_time,
        steps: d.engine.steps(),
        particle_steps: d.particle_steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
        psi_6: Some(d.psi_6),
    })
}
