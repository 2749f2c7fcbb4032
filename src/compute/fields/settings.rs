//! How the fields are sampled: kernel, grid, sampling interval and window, each checked
//! against the run with an error that names the option.

use super::kernel::KernelKind;
use serde::Serialize;

/// The settings of one coarse-graining.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldSettings {
    /// Grid spacing [d].
    pub spacing: f64,
    /// Kernel width (standard deviation per axis) [d].
    pub width: f64,
    pub kernel: KernelKind,
    /// Steps between two samples.
    pub every: u64,
    /// The discharge-time window sampled [sqrt(d/g)]; None: the run's steady window.
    pub window: Option<[f64; 2]>,
    /// The detachment line: where |v - v_belt| / v first exceeds this, above an outlet.
    pub detachment: f64,
}

impl Default for FieldSettings {
    fn default() -> Self {
        FieldSettings {
            spacing: 0.25,
            width: 0.5,
            kernel: KernelKind::Gaussian,
            every: 500,
            window: None,
            detachment: 0.5,
        }
    }
}

/// A setting the run cannot use: names the option, its value and what is allowed.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("fields option `{key}` = {value}: {allowed}")]
pub struct SettingsError {
    pub key: String,
    pub value: String,
    pub allowed: String,
}

fn refuse(key: &str, value: impl std::fmt::Display, allowed: String) -> SettingsError {
    SettingsError {
        key: key.into(),
        value: value.to_string(),
        allowed,
    }
}

impl FieldSettings {
    /// Checks the settings against a frame of this size [d] and a run of at most `max_time`.
    pub fn check(&self, frame: (f64, f64), max_time: f64) -> Result<(), SettingsError> {
        let small = frame.0.min(frame.1);
        let positive_below = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 && v < small {
                Ok(())
            } else {
                Err(refuse(
                    key,
                    v,
                    format!("must be positive and smaller than the frame ({small:.3} d)"),
                ))
            }
        };
        positive_below("--fields-spacing", self.spacing)?;
        positive_below("--fields-width", self.width)?;
        if self.every == 0 {
            return Err(refuse("--fields-every", 0, "at least 1 step".into()));
        }
        if !(self.detachment.is_finite() && self.detachment > 0.0) {
            return Err(refuse(
                "--fields-detachment",
                self.detachment,
                "a positive fraction of the belt speed".into(),
            ));
        }
        if let Some([t0, t1]) = self.window {
            if !(t0.is_finite() && t1.is_finite() && 0.0 <= t0 && t0 < t1 && t0 < max_time) {
                return Err(refuse(
                    "--fields-window",
                    format!("{t0}:{t1}"),
                    format!(
                        "T0:T1 with 0 <= T0 < T1 and T0 below run.max_time = {max_time} sqrt(d/g)"
                    ),
                ));
            }
        }
        Ok(())
    }
}
