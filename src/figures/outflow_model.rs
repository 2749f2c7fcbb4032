//! The outflow model against the simulations, one (A, mu) per figure: Q(v) (log-log) with
//! the paper's piecewise law min(A_eff v, Beverloo) beside it, and P(v).

use super::chart::{write_figure, Arrow, Fig, Line, Pt, Ser, COLORS, GREY};
use crate::analysis::regimes::GroupAnalysis;
use crate::analysis::Analysis;
use crate::outflow_model::compare::Piecewise;
use crate::outflow_model::Constants;
use plotters::prelude::SeriesLabelPosition;
use std::path::{Path, PathBuf};

const V_UNIT: &str = "√(d g)";
const Q_UNIT: &str = "disks per √(d/g)";

/// n points from a to b, evenly spaced in log.
fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn stem(g: &GroupAnalysis) -> String {
    format!("A{}_mu{}", g.aperture, g.friction)
}

fn v_range(g: &GroupAnalysis) -> (f64, f64) {
    let v0 = g.points.iter().map(|p| p.v).fold(f64::INFINITY, f64::min);
    let v1 = g.points.iter().map(|p| p.v).fold(0.0, f64::max);
    (v0 / 1.3, v1 * 1.3)
}

fn curve(vs: &[f64], f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    vs.iter().map(|&v| (v, f(v))).collect()
}

fn line(
    label: String,
    color: plotters::style::RGBColor,
    dashed: bool,
    pts: Vec<(f64, f64)>,
) -> Line {
    Line {
        label: Some(label),
        color,
        dashed,
        width: if dashed { 1 } else { 2 },
        pts,
    }
}

/// The simulated points of a figure.
fn simulation(pts: Vec<Pt>) -> Ser {
    Ser {
        label: "simulation (reference engine, N = 1000)".into(),
        color: COLORS[5],
        shape: 0,
        pts,
        connect: false,
    }
}

/// Q(v) of one group: the simulation, the model, the paper's law and the fitted piecewise law.
pub fn fig_q(g: &GroupAnalysis, c: &Constants, fitted: Option<Piecewise>) -> Fig {
    let (am, mu) = (g.aperture, g.friction);
    let (x0, x1) = v_range(g);
    let vs = logspace(x0, x1, 200);
    let qs = g.points.iter().filter(|p| p.q > 0.0).map(|p| p.q);
    let (q0, q1) = qs.fold((f64::INFINITY, 0.0f64), |(a, b), q| (a.min(q), b.max(q)));
    let mut lines = vec![
        line(
            "arch-and-belt model".into(),
            COLORS[3],
            false,
            curve(&vs, |v| c.flow_rate(am, mu, v)),
        ),
        line(
            "paper's law min(A_eff v, Beverloo), paper's constants".into(),
            GREY,
            true,
            curve(&vs, |v| Piecewise::PAPER.flow_rate(am, mu, v)),
        ),
    ];
    if let Some(f) = fitted {
        lines.push(line(
            "the same law, constants fitted on every group".into(),
            COLORS[4],
            true,
            curve(&vs, |v| f.flow_rate(am, mu, v)),
        ));
    }
    let vc = c.critical_velocity(am, mu);
    Fig {
        name: format!("q_{}", stem(g)),
        title: format!("Q vs v at A = {am} d, mu = {mu} (arrow: model v_c = {vc:.2})"),
        x_label: format!("belt velocity v [{V_UNIT}]"),
        y_label: format!("flow rate Q [{Q_UNIT}]"),
        x_log: true,
        y_log: true,
        x_range: (x0, x1),
        y_range: (q0 / 2.0, q1 * 3.0),
        series: vec![simulation(super::paper::q_points(g, 0.5))],
        lines,
        arrows: vec![Arrow {
            x: vc,
            y: c.flow_rate(am, mu, vc),
            color: COLORS[3],
        }],
        legend: SeriesLabelPosition::UpperLeft,
    }
}

/// P(v) of one group: the simulation and the model.
pub fn fig_p(g: &GroupAnalysis, c: &Constants) -> Fig {
    let (am, mu) = (g.aperture, g.friction);
    let (x0, x1) = v_range(g);
    let vs = logspace(x0, x1, 300);
    Fig {
        name: format!("p_{}", stem(g)),
        title: format!("P vs v at A = {am} d, mu = {mu}"),
        x_label: format!("belt velocity v [{V_UNIT}]"),
        y_label: "P (fraction of crossings at the belt velocity)".into(),
        x_log: true,
        y_log: false,
        x_range: (x0, x1),
        y_range: (0.0, 1.1),
        series: vec![simulation(super::paper::p_points(g))],
        lines: vec![line(
            "arch-and-belt model".into(),
            COLORS[3],
            false,
            curve(&vs, |v| c.p_belt_velocity(am, mu, v)),
        )],
        arrows: Vec::new(),
        legend: SeriesLabelPosition::LowerLeft,
    }
}

/// Writes q_A.._mu.. and p_A.._mu.. (PNG and SVG) for every group into `dir`.
pub fn write_model_figures(
    a: &Analysis,
    c: &Constants,
    dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let fitted = Piecewise::fitted(&a.fits);
    let mut out = Vec::new();
    for g in &a.groups {
        out.extend(write_figure(dir, &fig_q(g, c, fitted))?);
        out.extend(write_figure(dir, &fig_p(g, c))?);
    }
    Ok(out)
}
