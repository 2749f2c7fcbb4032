//! The model file (`assets/outflow_model.json`, written by `fit-model`): the three constants
//! with their errors, what they were fitted on, and the range the model covers. The committed
//! file is compiled in, so `predict` works from any directory; `--model FILE` reads another.

use super::{Constants, PackingLaw};
use crate::analysis::fits::Estimate;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The committed model, as compiled in.
pub const COMMITTED: &str = include_str!("../../assets/outflow_model.json");
pub const COMMITTED_PATH: &str = "assets/outflow_model.json";

/// Below this aperture the model is refused: the arches jam the outlet (2-D silos clog within
/// a few diameters) and the lane and packing terms lose their meaning (1 - beta d/W -> 0).
pub const MIN_APERTURE: f64 = 4.0;
/// Below this aperture the model is flagged: the smallest validated one is 5 d (A = 5 d within
/// 6.2 %, A = 5.5 d, run blind, within 9.4 %; validation/outflow_model/REPORT.md). 2-D outlets this
/// small also clog with a finite probability, which a model of the flowing state leaves out.
pub const MIN_VALIDATED_APERTURE: f64 = 5.0;
/// A friction more than this factor outside the fitted range is flagged as an extrapolation.
pub const FRICTION_FACTOR: f64 = 2.0;

/// What the constants were fitted on.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FittedOn {
    /// The (A, mu) groups, A in d.
    pub groups: Vec<[f64; 2]>,
    /// Sweep points (Q) and outlet packings (`run --fields`) used.
    pub flow_points: usize,
    pub packing_points: usize,
    /// Belt velocities of the flow points, sqrt(d g): [min, max].
    pub velocities: [f64; 2],
    pub inputs: Vec<String>,
}

/// The fit's errors and quality.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FitQuality {
    pub density: Estimate,
    pub arch_height_ratio: Estimate,
    pub dilatancy: Estimate,
    /// The packing fraction phi0 the outlet packings extrapolate to at v = 0 (a nuisance
    /// parameter of the fit; not used by the model), if packings were fitted.
    pub reference_packing: Option<Estimate>,
    pub chi2: f64,
    pub dof: usize,
}

/// The model file.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub model: String,
    pub units: Units,
    pub constants: Constants,
    pub fit: FitQuality,
    pub fitted_on: FittedOn,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Units {
    pub density: String,
    pub arch_height_ratio: String,
    pub dilatancy: String,
    pub aperture: String,
    pub velocity: String,
    pub flow_rate: String,
}

impl Units {
    /// The units, the dilatancy's written for the packing law.
    pub fn of(packing: PackingLaw) -> Self {
        Units {
            density: "disks per d^2".into(),
            arch_height_ratio: "1 (H0 = lambda (A - d) / 2)".into(),
            dilatancy: match packing {
                PackingLaw::Linear => "d (n = n0 (1 - beta r / (A - d)))",
                PackingLaw::SpecificVolume => "d (n = n0 / (1 + beta r / (A - d)))",
            }
            .into(),
            aperture: "d".into(),
            velocity: "sqrt(d g)".into(),
            flow_rate: "disks per sqrt(d/g)".into(),
        }
    }
}

/// The model's formula as written into the file, for its packing law.
pub fn model_name(packing: PackingLaw) -> String {
    let n = match packing {
        PackingLaw::Linear => "n0 (1 - beta r d/W)",
        PackingLaw::SpecificVolume => "n0 / (1 + beta r d/W)",
    };
    format!("arch-and-belt: Q = {n} (W/2) [v sqrt(1 - r^2) + U0 asin r], W = A - d, U0 = sqrt(mu g lambda W), r = min(v/U0, 1)")
}

impl ModelFile {
    /// The frictions the model covers without a flag: the fitted range widened by the factor.
    pub fn friction_range(&self) -> [f64; 2] {
        let mus = self.fitted_on.groups.iter().map(|g| g[1]);
        let lo = mus.clone().fold(f64::INFINITY, f64::min);
        let hi = mus.fold(f64::NEG_INFINITY, f64::max);
        [lo / FRICTION_FACTOR, hi * FRICTION_FACTOR]
    }

    /// Parses and checks a model file's text; errors name the key.
    pub fn parse(text: &str, name: &str) -> anyhow::Result<ModelFile> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let m: ModelFile = serde_path_to_error::deserialize(de)
            .map_err(|e| anyhow::anyhow!("{name}: key `{}`: {}", e.path(), e.inner()))?;
        let c = &m.constants;
        for (key, x) in [
            ("constants.density", c.density),
            ("constants.arch_height_ratio", c.arch_height_ratio),
        ] {
            if !(x.is_finite() && x > 0.0) {
                anyhow::bail!("{name}: {key} = {x}: must be a positive number");
            }
        }
        let w_min = super::lane_width(MIN_APERTURE);
        let bounded = !c.packing.is_linear() || c.dilatancy < w_min;
        if !(c.dilatancy.is_finite() && c.dilatancy >= 0.0 && bounded) {
            if c.packing.is_linear() {
                anyhow::bail!(
                    "{name}: constants.dilatancy = {}: must be in [0, {w_min}) d (the packing factor 1 - beta/(A - d) must stay positive down to A = {MIN_APERTURE} d)",
                    c.dilatancy
                );
            }
            anyhow::bail!(
                "{name}: constants.dilatancy = {}: must be a number >= 0 d",
                c.dilatancy
            );
        }
        if m.fitted_on.groups.is_empty() {
            anyhow::bail!("{name}: fitted_on.groups is empty (the friction range comes from it)");
        }
        Ok(m)
    }

    /// The model file at `path`, or the committed one.
    pub fn load(path: Option<&Path>) -> anyhow::Result<ModelFile> {
        match path {
            None => ModelFile::parse(COMMITTED, COMMITTED_PATH),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("--model {}: cannot read it", p.display()))?;
                ModelFile::parse(&text, &p.display().to_string())
            }
        }
    }

    /// Writes the file atomically, pretty-printed.
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        let mut text = serde_json::to_string_pretty(self)?;
        text.push('\n');
        crate::files::write_atomic(path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))
    }
}
