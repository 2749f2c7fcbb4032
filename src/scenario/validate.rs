//! Range checks of a scenario, section by section: every error names the key, the value and
//! what is allowed.

use super::{ConfigError, Scenario};
use crate::files::number;
use crate::physics::units;

fn out_of_range(key: &str, value: impl ToString, allowed: &str) -> ConfigError {
    ConfigError::OutOfRange {
        key: key.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// Checks `lo < value < hi` (or <= where `inclusive`), finite.
fn check(key: &str, value: f64, lo: f64, hi: f64, inclusive: bool) -> Result<(), ConfigError> {
    let ok = value.is_finite()
        && if inclusive {
            value >= lo && value <= hi
        } else {
            value > lo && value < hi
        };
    if ok {
        Ok(())
    } else {
        let (l, r) = if inclusive { ('[', ']') } else { ('(', ')') };
        let (lo, hi) = (number(lo), number(hi));
        Err(out_of_range(
            key,
            number(value),
            &format!("{l}{lo}, {hi}{r}"),
        ))
    }
}

impl Scenario {
    /// Range-checks every value; each error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.units
            .scale()
            .map_err(|(key, reason)| ConfigError::Invalid {
                key: key.into(),
                reason,
            })?;
        self.validate_disks_and_frame()?;
        self.validate_contact()?;
        self.validate_time_step()?;
        self.validate_settle_and_run()?;
        self.validate_measure()?;
        self.validate_clogging()?;
        self.validate_geometry()
    }

    /// `clogging`, and what the avalanche protocol needs of the rest.
    fn validate_clogging(&self) -> Result<(), ConfigError> {
        let c = &self.clogging;
        if c.avalanches == 0 {
            return Err(out_of_range("clogging.avalanches", 0, "[1, 4294967295]"));
        }
        if let Some(t) = c.clog_time {
            check("clogging.clog_time", t, 0.0, 1e9, false)?;
        }
        check("clogging.jet_impulse", c.jet_impulse, 0.0, 1e3, false)?;
        if let Some(r) = c.jet_radius {
            check("clogging.jet_radius", r, 0.0, 1e6, false)?;
        }
        check("clogging.reversal_time", c.reversal_time, 0.0, 1e9, false)?;
        if c.max_retries == Some(0) {
            return Err(out_of_range(
                "clogging.max_retries",
                0,
                "[1, 4294967295] or null",
            ));
        }
        if self.run.mode != super::FeedMode::Avalanches {
            return Ok(());
        }
        if let Some(t) = self.run.clog_time {
            return Err(out_of_range(
                "run.clog_time",
                number(t),
                "null with run.mode = \"avalanches\" (a clog there is undone, not the end of the run: set clogging.clog_time)",
            ));
        }
        Ok(())
    }

    /// `disks`, `belt`, `barrier.aperture` and `frame`.
    fn validate_disks_and_frame(&self) -> Result<(), ConfigError> {
        if self.disks.count == 0 {
            return Err(out_of_range("disks.count", 0, "[1, 4294967295]"));
        }
        self.disks
            .size
            .validate()
            .map_err(|e| out_of_range(&e.key, number(e.value), &e.allowed))?;
        let (d_min, d_max) = self.disks.size.bounds();
        check("belt.velocity", self.belt.velocity, 0.0, 1e3, false)?;
        check("belt.friction", self.belt.friction, 0.0, 100.0, false)?;
        check("frame.width", self.frame.width, d_max, 1e6, false)?;
        let w = self.frame.width;
        if !(self.barrier.aperture.is_finite()
            && self.barrier.aperture >= d_min
            && self.barrier.aperture < w)
        {
            return Err(out_of_range(
                "barrier.aperture",
                number(self.barrier.aperture),
                &format!(
                    "[{} (the smallest disk's diameter), frame.width = {}) d",
                    number(d_min),
                    number(w)
                ),
            ));
        }
        if let Some(h) = self.frame.height {
            check("frame.height", h, d_max, 1e7, false)?;
        }
        check(
            "frame.placement_fraction",
            self.frame.placement_fraction,
            0.0,
            0.5,
            false,
        )
    }

    /// The contact law's constants.
    fn validate_contact(&self) -> Result<(), ConfigError> {
        check("contact.kn", self.contact.kn, 0.0, 1e12, false)?;
        check("contact.gamma_n", self.contact.gamma_n, 0.0, 1e9, true)?;
        check("contact.kt", self.contact.kt, 0.0, 1e12, false)?;
        check("contact.gamma_t", self.contact.gamma_t, 0.0, 1e9, true)?;
        check("contact.friction", self.contact.friction, 0.0, 100.0, true)
    }

    /// `time.dt`: it must resolve the shortest contact (unless `time.force_dt`).
    fn validate_time_step(&self) -> Result<(), ConfigError> {
        let d_min = self.disks.size.bounds().0;
        check("time.dt", self.time.dt, 0.0, 1.0, false)?;
        // The shortest contact is between the two smallest disks.
        let m_min = units::mass_of(d_min);
        let shortest = self
            .contact_law()
            .contact_time_scale(crate::physics::contact::effective_mass(m_min, m_min));
        let steps_per_contact = shortest / self.time.dt;
        if steps_per_contact < 20.0 && !self.time.force_dt {
            let pair = if self.disks.size.is_mono() {
                "disk–disk".to_string()
            } else {
                format!(
                    "disk–disk contact of the smallest disks ({} d)",
                    number(d_min)
                )
            };
            return Err(out_of_range(
                "time.dt",
                number(self.time.dt),
                &format!(
                    "at most {:.3e} sqrt(d/g): a {pair} contact lasts {shortest:.3e} and must span >= 20 steps \
                     (this dt gives {steps_per_contact:.1}); set time.force_dt=true to run anyway",
                    shortest / 20.0,
                ),
            ));
        }
        Ok(())
    }

    /// `settle` and `run`.
    fn validate_settle_and_run(&self) -> Result<(), ConfigError> {
        let d_min = self.disks.size.bounds().0;
        check("settle.velocity", self.settle.velocity, 0.0, 1e3, false)?;
        check(
            "settle.kinetic_energy",
            self.settle.kinetic_energy,
            0.0,
            1e3,
            false,
        )?;
        check("settle.max_time", self.settle.max_time, 0.0, 1e9, false)?;
        check("run.max_time", self.run.max_time, 0.0, 1e9, false)?;
        if let Some(c) = self.run.clog_time {
            check("run.clog_time", c, 0.0, 1e9, false)?;
        }
        if self.run.max_crossings == Some(0) {
            return Err(out_of_range(
                "run.max_crossings",
                0,
                "[1, 4294967295] or null (no limit)",
            ));
        }
        check(
            "run.removal_distance",
            self.run.removal_distance,
            units::RADIUS,
            1e6,
            true,
        )?;
        check(
            "run.max_overlap",
            self.run.max_overlap,
            0.0,
            0.5 * d_min,
            false,
        )
    }

    /// `measure` and `neighbor`.
    fn validate_measure(&self) -> Result<(), ConfigError> {
        if self.measure.batches < 2 {
            return Err(out_of_range(
                "measure.batches",
                self.measure.batches,
                "[2, 4294967295]",
            ));
        }
        check(
            "measure.belt_velocity_tolerance",
            self.measure.belt_velocity_tolerance,
            0.0,
            1.0,
            false,
        )?;
        check("neighbor.skin", self.neighbor.skin, 0.0, 10.0, false)
    }
    /// Whether the steady window can open at all, for a run that measures Q. A crossing is
    /// recorded with the disks still in the frame, at most N minus the crossings so far (the
    /// continuous feed puts a disk back only after it crossed), and the window needs
    /// 2 × `measure.batches` crossings after the first `measure.transient_crossings` while at
    /// least `measure.min_pile` disks remain. So it opens only if
    /// - in discharge mode: N >= min_pile + transient_crossings + 2 batches + 1;
    /// - in continuous mode: N >= min_pile + 1.
    ///
    /// Not part of [`Scenario::validate`]: a scenario that is only settled, stepped (`bench`) or
    /// exported needs no window, so the commands that measure ask for this before they place.
    pub fn check_window_can_open(&self) -> Result<(), ConfigError> {
        use super::FeedMode;
        let m = &self.measure;
        let (pile, transient, batches) = (
            m.min_pile as u64,
            m.transient_crossings as u64,
            m.batches as u64,
        );
        let (need, why) = match self.run.mode {
            FeedMode::Discharge => (
                pile + transient + 2 * batches + 1,
                format!(
                    "in discharge mode: measure.min_pile + measure.transient_crossings + 2 measure.batches + 1 = {pile} + {transient} + {} + 1 (each crossing leaves one disk fewer, and the steady window needs {} crossings after the first {transient} while at least {pile} disks remain)",
                    2 * batches,
                    2 * batches
                ),
            ),
            FeedMode::Continuous | FeedMode::Avalanches => (
                pile + 1,
                format!(
                    "in continuous mode: measure.min_pile + 1 (a crossing is counted with at most N - 1 disks in the frame, and the steady window needs at least measure.min_pile = {pile})"
                ),
            ),
        };
        if (self.disks.count as u64) < need {
            return Err(out_of_range(
                "disks.count",
                self.disks.count,
                &format!("at least {need} {why}; lower measure.min_pile or raise disks.count"),
            ));
        }
        Ok(())
    }

    /// Checks the barrier section and the geometry it builds.
    fn validate_geometry(&self) -> Result<(), ConfigError> {
        use crate::geometry::check;
        let to_config = |e: check::GeometryError| ConfigError::Invalid {
            key: e.key,
            reason: e.reason,
        };
        check::check_barrier(&self.barrier, self.frame.width).map_err(to_config)?;
        let floor = crate::geometry::builders::floor(&self.barrier, self.frame.width);
        let h = self.frame_height();
        let (d_min, d_max) = self.disks.size.bounds();
        if h < floor + d_max {
            return Err(out_of_range(
                "frame.height",
                number(h),
                &format!(
                    "above {:.3} d: the barrier reaches {floor:.3} d, and the disks need room above it",
                    floor + d_max
                ),
            ));
        }
        check::check_plan(&self.geometry_plan(), d_min).map_err(to_config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(sets: &[String]) -> Scenario {
        Scenario::from_json_str("{}", "test", sets).unwrap()
    }

    #[test]
    fn the_window_opens_from_the_exact_disk_count() {
        // 20 + 5 + 2 x 4 + 1 = 34 disks in discharge mode, 21 in continuous mode.
        let measure = |n: u32, mode: &str| {
            scenario(&[
                format!("disks.count={n}"),
                format!("run.mode={mode}"),
                "measure.min_pile=20".into(),
                "measure.transient_crossings=5".into(),
                "measure.batches=4".into(),
            ])
            .check_window_can_open()
        };
        assert!(measure(34, "discharge").is_ok());
        let e = measure(33, "discharge").unwrap_err().to_string();
        assert!(
            e.starts_with("config key `disks.count` = 33: out of range, allowed at least 34 in discharge mode"),
            "{e}"
        );
        assert!(measure(21, "continuous").is_ok());
        let e = measure(20, "continuous").unwrap_err().to_string();
        assert!(
            e.starts_with("config key `disks.count` = 20: out of range, allowed at least 21 in continuous mode"),
            "{e}"
        );
        assert!(Scenario::default().check_window_can_open().is_ok());
    }
}
