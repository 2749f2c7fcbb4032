//! Coarse-grained fields of the flow (a "compute", in LAMMPS's terms; MercuryCG's method): the
//! kernel coarse-graining of Goldhirsch (2010) and Weinhart et al. (2012), time-averaged over
//! samples of the run's steady window, on a regular grid and along every outlet's counting line.
//!
//! [`sampler::FieldSampler`] watches a discharge; [`Fields::from_sampler`] turns its sums into
//! the node fields ([`table`]), the outlet profiles with Janda's fits ([`profiles`]) and the
//! detachment curves ([`detachment`]); [`output`] writes them.

pub mod detachment;
pub mod janda;
pub mod kernel;
pub mod output;
pub mod probes;
pub mod profiles;
pub mod sampler;
pub mod settings;
pub mod sums;
pub mod table;

pub use sampler::FieldSampler;
pub use settings::{FieldSettings, SettingsError};

use crate::geometry::Geometry;
use serde::Serialize;

/// The area per unit mass, pi d^2 / (4 m) [d^2/m] (one material density for every size): the
/// area fraction phi is the mass density times it.
pub const AREA_PER_MASS: f64 = std::f64::consts::FRAC_PI_4 / crate::physics::units::MASS;

/// Everything one coarse-graining measured.
pub struct Fields {
    pub settings: FieldSettings,
    pub grid: probes::Grid,
    pub nodes: Vec<table::Node>,
    pub profiles: Vec<profiles::OutletProfile>,
    pub detachment: Vec<Vec<detachment::Height>>,
    pub window: Window,
}

/// The samples the averages are over.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Window {
    pub samples: usize,
    /// Discharge times of the first and last sample [sqrt(d/g)].
    pub first: f64,
    pub last: f64,
}

/// No sample fell inside the window.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "fields: no sample fell inside {window} (the discharge ran to t = {end:.3} sqrt(d/g)); {hint}"
)]
pub struct EmptyWindow {
    pub window: String,
    pub end: f64,
    pub hint: String,
}

impl Fields {
    /// The fields of a finished run; `batches` sets the profiles' error batches, `end` is the
    /// run's discharge time (for the error when nothing was sampled).
    pub fn from_sampler(
        s: FieldSampler,
        g: &Geometry,
        batches: usize,
        end: f64,
    ) -> Result<Self, EmptyWindow> {
        let Some(first) = s.first else {
            let (window, hint) = match s.settings.window {
                Some([a, b]) => (
                    format!("--fields-window = {a}:{b}"),
                    "choose a window inside the run".to_string(),
                ),
                None => (
                    "the steady window".to_string(),
                    "run longer or lower --fields-every".to_string(),
                ),
            };
            return Err(EmptyWindow { window, end, hint });
        };
        let nodes = table::nodes(&s.grid, &s.sums);
        let profiles = s
            .lines
            .iter()
            .filter_map(|l| profiles::profile(l, &g.outlets[l.exit], &s.belt, batches))
            .collect();
        let rel: Vec<Option<f64>> = nodes.iter().map(|n| n.relative_speed(&s.belt)).collect();
        let reach = g.placement.max.y - g.placement.min.y;
        let detachment = g
            .outlets
            .iter()
            .map(|e| detachment::curve(&s.grid, &rel, e, s.settings.detachment, reach))
            .collect();
        Ok(Fields {
            window: Window {
                samples: s.sums.samples,
                first,
                last: s.last,
            },
            settings: s.settings,
            grid: s.grid,
            nodes,
            profiles,
            detachment,
        })
    }
}
