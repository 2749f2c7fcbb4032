//! The `clogging` section of the config: the avalanche protocol's settings (the protocol is
//! `protocol::unclog`). A file of its own so that the schema (`crate::scenario`) names it without
//! importing the protocol.

use crate::physics::units;
use serde::{Deserialize, Serialize};

/// How a clog is undone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Perturbation {
    #[default]
    Jet,
    Reversal,
}

/// The `clogging` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Clogging {
    /// Avalanches K to record after a perturbation.
    pub avalanches: u32,
    /// No crossing for this long is a clog [sqrt(d/g)]; null: [`Clogging::DEFAULT_CLOG_DISTANCE`]
    /// over the belt speed.
    pub clog_time: Option<f64>,
    pub perturbation: Perturbation,
    /// The jet's impulse on each disk [m sqrt(g d)].
    pub jet_impulse: f64,
    /// The jet reaches the disks within this distance of the outlet's centre [d]; null: half
    /// the aperture plus 2 d.
    pub jet_radius: Option<f64>,
    /// How long the belt runs backwards [sqrt(d/g)].
    pub reversal_time: f64,
    /// After this many perturbations in a row that let no disk through, the clog is taken as
    /// permanent and the run stops (`stop = "arrested"`); null: perturb until `run.max_time`.
    /// Left out of the written config when null, so configs written before it read the same.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_retries: Option<u32>,
}

impl Default for Clogging {
    fn default() -> Self {
        Clogging {
            avalanches: 100,
            clog_time: None,
            perturbation: Perturbation::Jet,
            jet_impulse: 1.0,
            jet_radius: None,
            reversal_time: 2.0,
            max_retries: None,
        }
    }
}

impl Clogging {
    /// The default clog time is the time the belt takes to carry a disk this far [d]. While the
    /// outlet flows a disk crosses every 1/Q, and Q grows as v (Q ≈ 2 disks per sqrt(d/g) at
    /// A = 4 d, v = 1: `predict`), so a pause of 20 d / v is some 40 mean intervals: a clog, not
    /// a fluctuation of the flow.
    pub const DEFAULT_CLOG_DISTANCE: f64 = 20.0 * units::DIAMETER;

    pub fn is_default(&self) -> bool {
        *self == Clogging::default()
    }

    /// The clog time at belt speed `v` [sqrt(d/g)].
    pub fn clog_time_at(&self, v: f64) -> f64 {
        self.clog_time
            .unwrap_or(Clogging::DEFAULT_CLOG_DISTANCE / v)
    }

    /// The jet's radius for an aperture `a` [d].
    pub fn jet_radius_for(&self, a: f64) -> f64 {
        self.jet_radius.unwrap_or(0.5 * a + 2.0 * units::DIAMETER)
    }
}
