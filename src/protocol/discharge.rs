//! The discharge: the aperture open, the engine stepped, the sensor watching, until a stop
//! condition; then the measurement of the steady window.

use super::feed::Feed;
use super::pack::Pack;
use super::unclog::Unclogger;
use super::{
    check_every, engine_params, Moment, Observer, Progress, RunError, RunRecord, StopReason,
};
use crate::checkpoint::{scenario_json, Checkpoint, Control, Phase};
use crate::compute::sensor::{self, Sensor};
use crate::engine::{self, Engine, EngineKind};
use crate::scenario::{FeedMode, Scenario};
use std::time::Instant;

/// Where a discharge starts: a settled pack (the aperture just opened), or a checkpoint of a
/// discharge.
#[derive(Clone, Copy)]
pub(super) enum Start<'a> {
    Pack(&'a Pack),
    Resume(&'a Checkpoint),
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
    /// The avalanche protocol, in `run.mode = "avalanches"`.
    unclog: Option<Unclogger>,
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
                unclog: (s.run.mode == FeedMode::Avalanches).then(Unclogger::default),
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
                    unclog: match s.run.mode {
                        FeedMode::Avalanches => {
                            Some(Unclogger::from_words(&c.avalanches).map_err(|e| {
                                RunError::State(crate::engine::StateError::Lengths(e))
                            })?)
                        }
                        _ => None,
                    },
                }
            }
        };
        let mut d = d;
        if let Some(u) = &d.unclog {
            u.restore_belt(s, &g, d.engine.as_mut());
        }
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
            checkpoint_every: ctl.every,
            avalanches: self.unclog.as_ref().map_or(Vec::new(), Unclogger::words),
        }
    }
}

/// The discharge from `start` under `ctl`, with `observe` called after every step. At the
/// start from a pack it writes the end-of-settling checkpoint. The steps, particle-steps and
/// wall time it reports are the discharge's alone.
pub(super) fn discharge(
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
        if let Some(u) = d.unclog.as_mut() {
            if let Some(stop) = u.after_step(s, &g, t, &d.sensor.crossings, d.engine.as_mut()) {
                break stop;
            }
        }
        let last_crossing = d.sensor.crossings.last().map_or(0.0, |c| c.t);
        if let Some(stop) = stop_reason(s, d.sensor.crossings.len(), last_crossing, pile, t) {
            break stop;
        }
        ctl.boundary(t, &mut next_save, || d.checkpoint(s, ctl))?;
    };
    let discharge_time = d.engine.steps() as f64 * dt;
    // An avalanche run's observable is its avalanches: a run that ends arrested, or at
    // run.max_time, before its steady window filled still keeps them, with no Q.
    let measurement = match sensor::measure_with(&d.sensor.crossings, &s.measure) {
        Err(window) if stop == StopReason::Clogged => {
            return Err(RunError::Clogged {
                crossings: d.sensor.crossings.len(),
                since: d.sensor.crossings.last().map_or(0.0, |c| c.t),
                clog_time: s.run.clog_time.unwrap_or(f64::NAN),
                window,
            })
        }
        Err(_) if d.unclog.is_some() => None,
        m => Some(m?),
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
        timed_particle_steps: d.particle_steps - first_particle_steps,
        psi_6: Some(d.psi_6),
        avalanches: d.unclog.map(|u| u.records),
    })
}
