//! The avalanche protocol (`run.mode = "avalanches"`): on the continuous feed, a clog (no disk
//! crossed for `clogging.clog_time`) is recorded with its arch, then undone by a perturbation a
//! real system has, and the next avalanche runs until the next clog.
//!
//! - **jet**: an impulse `clogging.jet_impulse` against the belt's direction on every disk within
//!   `clogging.jet_radius` of the outlet's centre, as the air jet of silo experiments (Zuriguel
//!   et al. 2005) blows the arch back into the pile;
//! - **reversal**: the belt runs backwards at -v for `clogging.reversal_time`, which pulls the
//!   pile back from the barrier, then forward again.
//!
//! The avalanche starts with its perturbation (its crossings are counted from there) and the
//! clog clock from the perturbation's end plus the time its disks need to slide back to the
//! outlet (`Clogging::return_time`: the flow cannot resume before); a perturbation that lets no disk through is
//! repeated (counted in the next avalanche's `retries`), so every avalanche recorded has a size
//! of at least one disk. The run stops once `clogging.avalanches` avalanches after a
//! perturbation are recorded (the opening's flow is recorded too, as a transient), at
//! `run.max_time` (the avalanche under way is then not recorded), or, with
//! `clogging.max_retries`, when that many perturbations in a row let nothing through: a clog the
//! perturbation cannot open, which would otherwise be perturbed until `run.max_time`.

use super::clogging::Perturbation;
use super::StopReason;
use crate::compute::arch::{self, Arch, ArchDisk};
use crate::compute::avalanches::{Avalanche, Cause};
use crate::compute::sensor::Crossing;
use crate::engine::Engine;
use crate::geometry::Geometry;
use crate::physics::Vec2;
use crate::scenario::Scenario;

/// Where the protocol stands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// The outlet flows (or should): a clog is a quiet spell of the clog time since `since`.
    Flowing { since: f64 },
    /// The belt runs backwards until `until`.
    Reversed { until: f64 },
}

/// The avalanche protocol's state: what a checkpoint keeps of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Unclogger {
    pub stage: Stage,
    /// The avalanche under way: its cause, start [sqrt(d/g)], first crossing's index, and the
    /// perturbations before it that let nothing through.
    pub cause: Cause,
    pub start: f64,
    pub first: usize,
    pub retries: u32,
    pub records: Vec<Avalanche>,
}

impl Default for Unclogger {
    fn default() -> Self {
        Unclogger {
            stage: Stage::Flowing { since: 0.0 },
            cause: Cause::Opening,
            start: 0.0,
            first: 0,
            retries: 0,
            records: Vec::new(),
        }
    }
}

impl Unclogger {
    /// Avalanches recorded after a perturbation.
    pub fn after_perturbation(&self) -> usize {
        self.records
            .iter()
            .filter(|a| a.cause != Cause::Opening)
            .count()
    }

    /// After the step to time `t` with the crossings so far: ends a reversal, or records a
    /// clog and perturbs. The run stops once the K-th avalanche is recorded, or when
    /// `clogging.max_retries` perturbations in a row have let nothing through.
    pub fn after_step(
        &mut self,
        s: &Scenario,
        g: &Geometry,
        t: f64,
        crossings: &[Crossing],
        engine: &mut dyn Engine,
    ) -> Option<StopReason> {
        let v = s.belt.velocity;
        let since = match self.stage {
            Stage::Reversed { until } if t >= until => {
                engine.set_belt_velocity(g.belt_direction * v);
                let back = s.clogging.return_time(v, s.belt.friction);
                self.stage = Stage::Flowing { since: t + back };
                return None;
            }
            Stage::Reversed { .. } => return None,
            Stage::Flowing { since } => since,
        };
        let last = crossings[self.first.min(crossings.len())..]
            .last()
            .map(|c| c.t);
        let quiet_from = last.map_or(since, |l| l.max(since));
        if t - quiet_from < s.clogging.clog_time_at(v) {
            return None;
        }
        let size = (crossings.len() - self.first) as u64;
        match last {
            Some(t_clog) => {
                self.records.push(Avalanche {
                    cause: self.cause,
                    size,
                    t_start: self.start,
                    t_clog,
                    retries: self.retries,
                    arch: arch::find(engine.bodies(), g, &g.outlets[0]),
                });
                self.retries = 0;
                if self.after_perturbation() >= s.clogging.avalanches as usize {
                    return Some(StopReason::Avalanches);
                }
            }
            None => {
                self.retries += 1;
                if s.clogging.max_retries.is_some_and(|m| self.retries >= m) {
                    return Some(StopReason::Arrested);
                }
            }
        }
        self.perturb(s, g, t, crossings.len(), engine);
        None
    }

    /// Starts the next avalanche with the perturbation at time `t`.
    fn perturb(
        &mut self,
        s: &Scenario,
        g: &Geometry,
        t: f64,
        crossings: usize,
        engine: &mut dyn Engine,
    ) {
        let c = &s.clogging;
        (self.start, self.first) = (t, crossings);
        match c.perturbation {
            Perturbation::Jet => {
                self.cause = Cause::Jet;
                let o = &g.outlets[0];
                let centre = 0.5 * (o.span.a + o.span.b);
                let reach = c.jet_radius_for(s.barrier.aperture);
                let b = engine.bodies();
                let impulse = -g.belt_direction * c.jet_impulse;
                let hit: Vec<(u32, Vec2)> = (0..b.len())
                    .filter(|&i| (b.pos[i] - centre).norm() <= reach && o.side(b.pos[i]) > 0.0)
                    .map(|i| (b.id[i], impulse))
                    .collect();
                engine.apply_impulses(&hit);
                let back = c.return_time(s.belt.velocity, s.belt.friction);
                self.stage = Stage::Flowing { since: t + back };
            }
            Perturbation::Reversal => {
                self.cause = Cause::Reversal;
                engine.set_belt_velocity(-g.belt_direction * s.belt.velocity);
                self.stage = Stage::Reversed {
                    until: t + c.reversal_time,
                };
            }
        }
    }

    /// Puts a resumed engine's belt where the protocol had it.
    pub fn restore_belt(&self, s: &Scenario, g: &Geometry, engine: &mut dyn Engine) {
        if let Stage::Reversed { .. } = self.stage {
            engine.set_belt_velocity(-g.belt_direction * s.belt.velocity);
        }
    }

    /// The state as a list of numbers, for the checkpoint (counts and ids are exact in an f64
    /// below 2^53; times keep their bits).
    pub fn words(&self) -> Vec<f64> {
        let (stage, time) = match self.stage {
            Stage::Flowing { since } => (0.0, since),
            Stage::Reversed { until } => (1.0, until),
        };
        let mut w = vec![
            stage,
            time,
            self.cause.code() as f64,
            self.start,
            self.first as f64,
            self.retries as f64,
            self.records.len() as f64,
        ];
        for a in &self.records {
            w.extend([
                a.cause.code() as f64,
                a.size as f64,
                a.t_start,
                a.t_clog,
                a.retries as f64,
            ]);
            match &a.arch {
                None => w.push(-1.0),
                Some(arch) => {
                    w.extend([arch.disks.len() as f64, arch.span, arch.height]);
                    for d in &arch.disks {
                        w.extend([d.id as f64, d.x, d.y, d.r]);
                    }
                }
            }
        }
        w
    }

    /// The state [`Unclogger::words`] wrote; an error says what does not fit.
    pub fn from_words(w: &[f64]) -> Result<Self, String> {
        let mut at = 0;
        let mut next = || -> Result<f64, String> {
            let v = *w.get(at).ok_or("the avalanche state ends inside a field")?;
            at += 1;
            Ok(v)
        };
        let cause = |c: f64| Cause::from_code(c as u8).ok_or(format!("avalanche cause {c}"));
        let stage = match (next()?, next()?) {
            (s, t) if s == 0.0 => Stage::Flowing { since: t },
            (_, t) => Stage::Reversed { until: t },
        };
        let mut u = Unclogger {
            stage,
            cause: cause(next()?)?,
            start: next()?,
            first: next()? as usize,
            retries: next()? as u32,
            records: Vec::new(),
        };
        let n = next()? as usize;
        for _ in 0..n {
            let (c, size, t_start, t_clog, retries) = (next()?, next()?, next()?, next()?, next()?);
            let arch_len = next()?;
            let arch = if arch_len < 0.0 {
                None
            } else {
                let (span, height) = (next()?, next()?);
                let disks = (0..arch_len as usize)
                    .map(|_| {
                        Ok(ArchDisk {
                            id: next()? as u32,
                            x: next()?,
                            y: next()?,
                            r: next()?,
                        })
                    })
                    .collect::<Result<Vec<_>, String>>()?;
                Some(Arch {
                    disks,
                    span,
                    height,
                })
            };
            u.records.push(Avalanche {
                cause: cause(c)?,
                size: size as u64,
                t_start,
                t_clog,
                retries: retries as u32,
                arch,
            });
        }
        if at != w.len() {
            return Err(format!(
                "{} numbers after the avalanche state",
                w.len() - at
            ));
        }
        Ok(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_state_round_trips_through_its_words() {
        let arch = Arch {
            disks: vec![ArchDisk {
                id: 7,
                x: 0.1,
                y: -0.3,
                r: 0.5,
            }],
            span: 2.9,
            height: 1.3,
        };
        let u = Unclogger {
            stage: Stage::Reversed { until: 12.5 },
            cause: Cause::Reversal,
            start: 10.5,
            first: 42,
            retries: 1,
            records: vec![
                Avalanche {
                    cause: Cause::Opening,
                    size: 40,
                    t_start: 0.0,
                    t_clog: 9.0 + 1e-13,
                    retries: 0,
                    arch: Some(arch),
                },
                Avalanche {
                    cause: Cause::Jet,
                    size: 2,
                    t_start: 9.5,
                    t_clog: 10.0,
                    retries: 3,
                    arch: None,
                },
            ],
        };
        assert_eq!(Unclogger::from_words(&u.words()).unwrap(), u);
        let w = u.words();
        assert!(Unclogger::from_words(&w[..w.len() - 1]).is_err());
    }
}
