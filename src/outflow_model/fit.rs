//! Fitting the model's constants: a weighted Levenberg-Marquardt fit (crate::analysis::fits) of
//! Q(v) to sweep results (weights 1/flow_rate_err^2) and, when `run --fields` directories are
//! given, of the packing at the outlet's centre phi(v) = phi0 / (1 + beta r d/W) (or the linear
//! law's phi0 (1 - beta r d/W)) to their Janda fits
//! (weights 1/err^2; phi0 is a nuisance parameter). The packings pin beta down: Q of one (A, mu)
//! alone determines n0 and lambda well but beta only weakly (validation/outflow_model/REPORT.md).

use super::stored::{model_name, FitQuality, FittedOn, ModelFile, Units};
use super::{lane_width, Constants, PackingLaw};
use crate::analysis::fits::{levenberg_marquardt, Model};
use crate::analysis::series::same;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// One measured Q: A in d, mu, v in sqrt(d g), Q and its error in disks per sqrt(d/g).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowPoint {
    pub aperture: f64,
    pub friction: f64,
    pub velocity: f64,
    pub flow_rate: f64,
    pub flow_rate_err: f64,
}

/// One measured packing fraction at the outlet's centre (Janda fit of `run --fields`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PackingPoint {
    pub aperture: f64,
    pub friction: f64,
    pub velocity: f64,
    pub packing: f64,
    pub packing_err: f64,
}

/// Rows of the fit: x = [kind, A, mu, v], kind 0 for Q, 1 for the packing; the law's form.
struct Joint(PackingLaw);

fn constants(p: &[f64], packing: PackingLaw) -> Constants {
    Constants {
        density: p[0],
        arch_height_ratio: p[1],
        dilatancy: p[2],
        packing,
    }
}

impl Model for Joint {
    fn eval(&self, p: &[f64], x: &[f64]) -> f64 {
        let c = constants(p, self.0);
        if x[0] == 0.0 {
            c.flow_rate(x[1], x[2], x[3])
        } else {
            p[3] * c.packing_factor(x[1], x[2], x[3])
        }
    }
    fn admissible(&self, p: &[f64], xs: &[Vec<f64>]) -> bool {
        let w_min = xs
            .iter()
            .map(|x| lane_width(x[1]))
            .fold(f64::INFINITY, f64::min);
        // The linear law's factor 1 - beta d/W must stay positive; the other is positive always.
        let beta_ok = p[2] >= 0.0 && (!self.0.is_linear() || p[2] < w_min);
        p[0] > 0.0 && p[1] > 0.0 && beta_ok && p.get(3).is_none_or(|&f| f > 0.0)
    }
}

/// A start the fit converges from: n0 from the slowest point, lambda from the largest Q with
/// beta = 1, phi0 from the densest packing.
fn start(flows: &[FlowPoint], packings: &[PackingPoint]) -> Vec<f64> {
    let slow = flows
        .iter()
        .min_by(|a, b| a.velocity.total_cmp(&b.velocity))
        .expect("flows is not empty");
    let n0 = slow.flow_rate / (slow.velocity * lane_width(slow.aperture));
    let top = flows
        .iter()
        .max_by(|a, b| a.flow_rate.total_cmp(&b.flow_rate))
        .expect("flows is not empty");
    let w = lane_width(top.aperture);
    let u0 = top.flow_rate / (std::f64::consts::FRAC_PI_4 * n0 * (1.0 - 1.0 / w) * w);
    let mut p = vec![n0, u0 * u0 / (top.friction * w), 1.0];
    if !packings.is_empty() {
        p.push(packings.iter().map(|q| q.packing).fold(0.0, f64::max));
    }
    p
}

/// The fitted model file, with the packing law `packing`. `inputs` only names the sources in it.
pub fn fit(
    flows: &[FlowPoint],
    packings: &[PackingPoint],
    packing: PackingLaw,
    inputs: Vec<String>,
) -> anyhow::Result<ModelFile> {
    if flows.is_empty() {
        anyhow::bail!("no flow points to fit (give sweep results)");
    }
    if let Some(f) = flows
        .iter()
        .find(|f| f.aperture < super::stored::MIN_APERTURE)
    {
        anyhow::bail!(
            "aperture = {} d in the results: below the model's range (A >= {} d)",
            f.aperture,
            super::stored::MIN_APERTURE
        );
    }
    let mut xs: Vec<Vec<f64>> = Vec::new();
    let (mut y, mut sigma) = (Vec::new(), Vec::new());
    for f in flows {
        xs.push(vec![0.0, f.aperture, f.friction, f.velocity]);
        y.push(f.flow_rate);
        sigma.push(f.flow_rate_err);
    }
    for q in packings {
        xs.push(vec![1.0, q.aperture, q.friction, q.velocity]);
        y.push(q.packing);
        sigma.push(q.packing_err);
    }
    let p0 = start(flows, packings);
    let f = levenberg_marquardt(&Joint(packing), &xs, &y, &sigma, &p0).with_context(|| {
        format!(
            "the data do not determine the {} constants ({} flow points, {} packings)",
            p0.len(),
            flows.len(),
            packings.len()
        )
    })?;
    let mut groups: Vec<[f64; 2]> = Vec::new();
    for q in flows {
        if !groups
            .iter()
            .any(|g| same(g[0], q.aperture) && same(g[1], q.friction))
        {
            groups.push([q.aperture, q.friction]);
        }
    }
    let vs = flows.iter().map(|q| q.velocity);
    Ok(ModelFile {
        model: model_name(packing),
        units: Units::of(packing),
        constants: constants(&f.params, packing),
        fit: FitQuality {
            density: f.estimate(0),
            arch_height_ratio: f.estimate(1),
            dilatancy: f.estimate(2),
            reference_packing: (!packings.is_empty()).then(|| f.estimate(3)),
            chi2: f.chi2,
            dof: f.dof,
        },
        fitted_on: FittedOn {
            groups,
            flow_points: flows.len(),
            packing_points: packings.len(),
            velocities: [
                vs.clone().fold(f64::INFINITY, f64::min),
                vs.fold(f64::NEG_INFINITY, f64::max),
            ],
            inputs,
        },
    })
}

/// The flow points of sweep results files.
pub fn read_flows(files: &[PathBuf]) -> anyhow::Result<Vec<FlowPoint>> {
    let records = crate::analysis::results::read_results(files)?;
    Ok(records
        .iter()
        .map(|r| FlowPoint {
            aperture: r.result.system.aperture,
            friction: r.result.system.belt_friction,
            velocity: r.result.system.belt_velocity,
            flow_rate: r.result.flow.flow_rate,
            flow_rate_err: r.result.flow.flow_rate_err,
        })
        .collect())
}

/// The packing at the outlet's centre of a `run --fields` directory (its `fields.json`).
pub fn read_packing(dir: &Path) -> anyhow::Result<PackingPoint> {
    let path = dir.join("fields.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("--fields {}: cannot read {}", dir.display(), path.display()))?;
    let j: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let num = |ptr: &str| -> anyhow::Result<f64> {
        j.pointer(ptr)
            .and_then(|x| x.as_f64())
            .filter(|x| x.is_finite())
            .with_context(|| format!("{}: key `{ptr}` missing or not a number", path.display()))
    };
    let outlets = j
        .pointer("/outlets")
        .and_then(|o| o.as_array())
        .map_or(0, |o| o.len());
    if outlets != 1 {
        anyhow::bail!(
            "{}: key `outlets` has {outlets} entries; the model has one aperture",
            path.display()
        );
    }
    Ok(PackingPoint {
        aperture: num("/outlets/0/aperture")?,
        friction: num("/scenario/belt/friction")?,
        velocity: num("/belt_velocity")?,
        packing: num("/outlets/0/phi_fit/y0/value")?,
        packing_err: num("/outlets/0/phi_fit/y0/err")?,
    })
}
