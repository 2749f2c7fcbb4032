//! The profiles across each outlet's counting line, with errors from batches of consecutive
//! samples: n, phi, the velocity along the belt, the speed relative to the belt, and the flux
//! density through the line; the flux integrated across the line (to compare with the sensor's
//! Q) and Janda's self-similar fits of v_y and phi.

use super::janda::{self, JandaFit};
use super::sampler::OutletLine;
use super::sums::{self, BeltFrame, Sums};
use crate::geometry::Outlet;
use crate::physics::Vec2;
use serde::Serialize;

/// A value with its standard error [units of the value].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Est {
    pub value: f64,
    pub err: f64,
}

/// The profile quantities at one line point, from mean sums.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Point {
    n: f64,
    phi: f64,
    /// Velocity along the belt [sqrt(d g)] (NaN where there is no mass).
    v_along: f64,
    /// |V - v_belt| [sqrt(d g)].
    rel: f64,
    /// Flux density through the line, outward [disks / (d sqrt(d/g))].
    flux: f64,
}

fn point(m: &[f64; sums::COUNT], belt: &BeltFrame, outward: Vec2) -> Point {
    let (n, rho) = (m[sums::N], m[sums::RHO]);
    let v = Vec2::new(m[sums::PX], m[sums::PY]) / rho;
    let j = Vec2::new(m[sums::JX], m[sums::JY]);
    Point {
        n,
        phi: rho * super::AREA_PER_MASS,
        v_along: v.dot(&belt.direction),
        rel: (v - belt.direction * belt.speed).norm(),
        flux: j.dot(&outward),
    }
}

/// One outlet's profiles and fits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutletProfile {
    pub exit: usize,
    pub name: String,
    /// Outlet width A [d].
    pub aperture: f64,
    /// Coordinates of the points along the span from its centre [d].
    pub s: Vec<f64>,
    pub n: Vec<Est>,
    pub phi: Vec<Est>,
    pub v_along: Vec<Est>,
    pub rel: Vec<Est>,
    pub flux: Vec<Est>,
    /// The flux integrated across the line [disks / sqrt(d/g)].
    pub flow_rate: Est,
    pub v_fit: Option<FitEst>,
    pub phi_fit: Option<FitEst>,
    pub samples: usize,
}

/// A Janda fit with errors from the batch fits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FitEst {
    pub y0: Est,
    pub a: Est,
}

/// Mean and standard error of the mean of batch values.
fn batch_est(mean: f64, batches: &[f64]) -> Est {
    let k = batches.len() as f64;
    let mu = batches.iter().sum::<f64>() / k;
    let var = batches.iter().map(|b| (b - mu).powi(2)).sum::<f64>() / (k - 1.0);
    Est {
        value: mean,
        err: (var / k).sqrt(),
    }
}

fn merged(samples: &[Sums]) -> Sums {
    let mut s = Sums::new(samples[0].at.len());
    samples.iter().for_each(|x| s.merge(x));
    s
}

type Quantity = fn(&Point) -> f64;
const QUANTITIES: [Quantity; 5] = [|p| p.n, |p| p.phi, |p| p.v_along, |p| p.rel, |p| p.flux];

/// The profiles of one outlet line over its samples, in `batches` consecutive batches.
pub fn profile(
    l: &OutletLine,
    exit: &Outlet,
    belt: &BeltFrame,
    batches: usize,
) -> Option<OutletProfile> {
    let batches = batches.min(l.samples.len());
    if batches < 2 {
        return None;
    }
    let outward = -exit.inward;
    let points = |s: &Sums| -> Vec<Point> {
        (0..s.at.len())
            .map(|q| point(&s.mean(q), belt, outward))
            .collect()
    };
    let all = points(&merged(&l.samples));
    let size = l.samples.len() / batches;
    let parts: Vec<Vec<Point>> = (0..batches)
        .map(|b| points(&merged(&l.samples[b * size..(b + 1) * size])))
        .collect();
    let h = l.line.spacing;
    let est = |f: Quantity| -> Vec<Est> {
        (0..all.len())
            .map(|q| {
                batch_est(
                    f(&all[q]),
                    &parts.iter().map(|p| f(&p[q])).collect::<Vec<_>>(),
                )
            })
            .collect()
    };
    let integral = |p: &[Point]| p.iter().map(|x| x.flux * h).sum::<f64>();
    let flow_rate = batch_est(
        integral(&all),
        &parts.iter().map(|p| integral(p)).collect::<Vec<_>>(),
    );
    let [n, phi, v_along, rel, flux] = QUANTITIES.map(est);
    let aperture = exit.span.length();
    let fit_of = |f: Quantity| fit_with_errors(&l.line.s, &all, &parts, f, aperture);
    Some(OutletProfile {
        exit: l.exit,
        name: exit.name.clone(),
        aperture,
        s: l.line.s.clone(),
        v_fit: fit_of(|p| p.v_along),
        phi_fit: fit_of(|p| p.phi),
        n,
        phi,
        v_along,
        rel,
        flux,
        flow_rate,
        samples: l.samples.len(),
    })
}

/// The (unweighted) fit of the whole record, with the standard error of the batch fits.
fn fit_with_errors(
    s: &[f64],
    all: &[Point],
    parts: &[Vec<Point>],
    f: Quantity,
    aperture: f64,
) -> Option<FitEst> {
    let fit = |p: &[Point]| -> Option<JandaFit> {
        let pts: Vec<_> = (0..p.len()).map(|q| (s[q], f(&p[q]), 0.0)).collect();
        janda::fit(&pts, aperture)
    };
    let whole = fit(all)?;
    let each: Vec<JandaFit> = parts.iter().filter_map(|p| fit(p)).collect();
    if each.len() < 2 {
        return None;
    }
    Some(FitEst {
        y0: batch_est(whole.y0, &each.iter().map(|x| x.y0).collect::<Vec<_>>()),
        a: batch_est(whole.a, &each.iter().map(|x| x.a).collect::<Vec<_>>()),
    })
}
