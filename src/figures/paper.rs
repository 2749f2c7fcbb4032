//! The paper's Figs. 2-5 from an [`Analysis`]: Q(v), Q_sat against A and mu, P(v), v_c against
//! A and mu, each beside the paper's constants.
//!
//! Which groups a figure shows: the "a" figures the groups at the reference friction (the mu with
//! the most apertures, preferring the paper's 0.5), the "b" figures those at the reference
//! aperture (the A with the most frictions, preferring 8); see [`crate::analysis::global`].

use super::chart::{tick, write_figure, Arrow, Fig, Line, Pt, Ser, COLORS, GREY};
use crate::analysis::paper::{PAPER_C, PAPER_CC, PAPER_K, PAPER_P_LOW};
use crate::analysis::regimes::GroupAnalysis;
use crate::analysis::series::same;
use crate::analysis::Analysis;
use plotters::prelude::SeriesLabelPosition;
use std::path::{Path, PathBuf};

const V_UNIT: &str = "√(d g)";
const Q_UNIT: &str = "disks per √(d/g)";

fn family(a: &Analysis, by_friction: bool) -> (Option<f64>, Vec<&GroupAnalysis>) {
    let f = &a.fits;
    let key = if by_friction {
        f.reference_friction
    } else {
        f.reference_aperture
    };
    let Some(k) = key else {
        return (None, Vec::new());
    };
    let mut g: Vec<&GroupAnalysis> = a
        .groups
        .iter()
        .filter(|g| {
            if by_friction {
                same(g.friction, k)
            } else {
                same(g.aperture, k)
            }
        })
        .collect();
    g.sort_by(|x, y| {
        if by_friction {
            x.aperture.total_cmp(&y.aperture)
        } else {
            x.friction.total_cmp(&y.friction)
        }
    });
    (Some(k), g)
}

fn label_of(g: &GroupAnalysis, by_friction: bool) -> String {
    if by_friction {
        format!("A = {} d", tick(&g.aperture))
    } else {
        format!("μ = {}", tick(&g.friction))
    }
}

fn fixed_of(k: f64, by_friction: bool) -> String {
    if by_friction {
        format!("μ = {}", tick(&k))
    } else {
        format!("A = {} d", tick(&k))
    }
}

fn v_range(groups: &[&GroupAnalysis]) -> (f64, f64) {
    let vs = groups.iter().flat_map(|g| g.points.iter().map(|p| p.v));
    let (lo, hi) = vs.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    (lo / 1.4, hi * 1.4)
}

/// Q at v by log-log interpolation between the series' points.
fn q_at(g: &GroupAnalysis, v: f64) -> Option<f64> {
    let p = &g.points;
    let i = p.windows(2).position(|w| w[0].v <= v && v <= w[1].v)?;
    let (a, b) = (&p[i], &p[i + 1]);
    if a.q <= 0.0 || b.q <= 0.0 {
        return Some(a.q.max(b.q));
    }
    let t = (v.ln() - a.v.ln()) / (b.v.ln() - a.v.ln());
    Some((a.q.ln() + t * (b.q.ln() - a.q.ln())).exp())
}

/// Fig. 2: Q(v), log-log, with the low-v line, the plateau and a v_c arrow per series.
fn fig_q_of_v(a: &Analysis, by_friction: bool) -> Result<Fig, String> {
    let (k, groups) = family(a, by_friction);
    let groups: Vec<&GroupAnalysis> = groups
        .into_iter()
        .filter(|g| g.points.iter().any(|p| p.q > 0.0))
        .collect();
    let Some(k) = k.filter(|_| !groups.is_empty()) else {
        return Err("no series with Q > 0".into());
    };
    let (x0, x1) = v_range(&groups);
    let qs = groups
        .iter()
        .flat_map(|g| g.points.iter().filter(|p| p.q > 0.0).map(|p| p.q));
    let (q0, q1) = qs.fold((f64::INFINITY, 0.0f64), |(a, b), q| (a.min(q), b.max(q)));
    let mut fig = Fig {
        name: if by_friction { "fig2a" } else { "fig2b" }.into(),
        title: format!(
            "Flow rate Q vs belt velocity v at {}",
            fixed_of(k, by_friction)
        ),
        x_label: format!("belt velocity v [{V_UNIT}]"),
        y_label: format!("flow rate Q [{Q_UNIT}]"),
        x_log: true,
        y_log: true,
        x_range: (x0, x1),
        y_range: (q0 / 1.6, q1 * 4.0),
        series: Vec::new(),
        lines: Vec::new(),
        arrows: Vec::new(),
        legend: SeriesLabelPosition::UpperLeft,
    };
    for (i, g) in groups.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let pts = q_points(g, 0.2);
        fig.series.push(Ser {
            label: label_of(g, by_friction),
            color,
            shape: i,
            pts,
            connect: false,
        });
        let slope = g.slope.ok().map(|s| s.value.value).filter(|s| *s > 0.0);
        let qsat = g.q_sat.ok().map(|q| q.fit.value.value).filter(|q| *q > 0.0);
        if let Some(s) = slope {
            let end = qsat.map(|q| 1.6 * q / s).unwrap_or(x1).min(x1);
            fig.lines.push(Line {
                label: None,
                color,
                dashed: false,
                width: 1,
                pts: vec![(x0, s * x0), (end, s * end)],
            });
        }
        if let Some(q) = qsat {
            let start = slope.map(|s| q / (1.6 * s)).unwrap_or(x0).max(x0);
            fig.lines.push(Line {
                label: None,
                color,
                dashed: false,
                width: 1,
                pts: vec![(start, q), (x1, q)],
            });
        }
        if let Some(vc) = g.v_c.value() {
            if let Some(q) = q_at(g, vc) {
                fig.arrows.push(Arrow { x: vc, y: q, color });
            }
        }
    }
    fig.lines.push(Line {
        label: Some("lines: Q = slope·v (v ≤ 0.1 v_c) and Q_sat".into()),
        color: GREY,
        dashed: false,
        width: 1,
        pts: Vec::new(),
    });
    Ok(fig)
}

/// Fig. 4: P(v), log v.
fn fig_p_of_v(a: &Analysis, by_friction: bool) -> Result<Fig, String> {
    let (k, groups) = family(a, by_friction);
    let Some(k) = k.filter(|_| !groups.is_empty()) else {
        return Err("no series".into());
    };
    let (x0, x1) = v_range(&groups);
    let mut fig = Fig {
        name: if by_friction { "fig4a" } else { "fig4b" }.into(),
        title: format!(
            "Fraction P at the belt velocity vs v at {}",
            fixed_of(k, by_friction)
        ),
        x_label: format!("belt velocity v [{V_UNIT}]"),
        y_label: "P (fraction of crossings at the belt velocity)".into(),
        x_log: true,
        y_log: false,
        x_range: (x0, x1),
        y_range: (0.0, 1.05),
        series: Vec::new(),
        lines: vec![Line {
            label: Some(format!("paper: P ≈ {PAPER_P_LOW} at low v")),
            color: GREY,
            dashed: true,
            width: 1,
            pts: vec![(x0, PAPER_P_LOW), (x1, PAPER_P_LOW)],
        }],
        arrows: Vec::new(),
        legend: SeriesLabelPosition::UpperRight,
    };
    for (i, g) in groups.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        fig.series.push(Ser {
            label: label_of(g, by_friction),
            color,
            shape: i,
            pts: p_points(g),
            connect: true,
        });
        if let Some(vc) = g.v_c.value() {
            fig.arrows.push(Arrow {
                x: vc,
                y: 0.0,
                color,
            });
        }
    }
    Ok(fig)
}

/// Q(v) of a series (Q > 0 only: log axes), the error bars' lower end kept above floor x Q.
pub fn q_points(g: &GroupAnalysis, floor: f64) -> Vec<Pt> {
    g.points
        .iter()
        .filter(|p| p.q > 0.0)
        .map(|p| Pt {
            x: p.v,
            y: p.q,
            lo: (p.q - p.q_err).max(p.q * floor),
            hi: p.q + p.q_err,
        })
        .collect()
}

/// P(v) of a series with its binomial error bars, clipped to [0, 1].
pub fn p_points(g: &GroupAnalysis) -> Vec<Pt> {
    g.points
        .iter()
        .map(|p| Pt {
            x: p.v,
            y: p.p,
            lo: (p.p - p.p_err).max(0.0),
            hi: (p.p + p.p_err).min(1.0),
        })
        .collect()
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Our Beverloo fit (if there is one) and the paper's, as curves drawn by `curve(C, k)`.
fn beverloo_lines(a: &Analysis, curve: &dyn Fn(f64, f64) -> Vec<(f64, f64)>) -> Vec<Line> {
    let mut lines = Vec::new();
    if let Some(b) = a.fits.beverloo.ok() {
        lines.push(Line {
            label: Some(format!(
                "fit: C = {}, k = {} d",
                b.c.ours.fmt(3),
                b.k.ours.fmt(2)
            )),
            color: COLORS[3],
            dashed: false,
            width: 2,
            pts: curve(b.c.ours.value, b.k.ours.value),
        });
    }
    lines.push(Line {
        label: Some(format!("paper: C = {PAPER_C}, k = {PAPER_K} d")),
        color: GREY,
        dashed: true,
        width: 2,
        pts: curve(PAPER_C, PAPER_K),
    });
    lines
}

/// Name, title and x label of a figure of `quantity` against A (the "a" figure, at friction k)
/// or against mu (the "b" figure, at aperture k).
fn against(
    by_friction: bool,
    names: [&'static str; 2],
    quantity: &str,
    k: f64,
) -> (&'static str, String, String) {
    if by_friction {
        (
            names[0],
            format!("{quantity} vs aperture A at {}", fixed_of(k, true)),
            "aperture A [d]".to_string(),
        )
    } else {
        (
            names[1],
            format!("{quantity} vs friction μ at {}", fixed_of(k, false)),
            "belt friction μ".to_string(),
        )
    }
}

/// Fig. 3: Q_sat vs A (at the reference mu) or vs mu (at the reference A) with the Beverloo
/// curves.
fn fig_qsat(a: &Analysis, by_friction: bool) -> Result<Fig, String> {
    let (k, groups) = family(a, by_friction);
    let with: Vec<(&GroupAnalysis, f64, f64)> = groups
        .iter()
        .filter_map(|g| {
            g.q_sat
                .ok()
                .map(|q| (*g, q.fit.value.value, q.fit.value.err.unwrap_or(0.0)))
        })
        .collect();
    let Some(k) = k.filter(|_| with.len() >= 2) else {
        return Err(format!(
            "Q_sat at {} group(s) of the family (needs 2)",
            with.len()
        ));
    };
    let xof = |g: &GroupAnalysis| if by_friction { g.aperture } else { g.friction };
    let xs: Vec<f64> = with.iter().map(|(g, _, _)| xof(g)).collect();
    let xmax = xs.iter().cloned().fold(0.0, f64::max);
    let xmin = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let ymax = with.iter().map(|(_, q, e)| q + e).fold(0.0, f64::max);
    let x_range = if by_friction {
        ((xmin - 1.5).max(0.0), xmax + 1.5)
    } else {
        (0.0, xmax * 1.15)
    };
    let curve = |c: f64, kk: f64| -> Vec<(f64, f64)> {
        let (lo, hi) = x_range;
        let lo = if by_friction { lo.max(kk) } else { lo };
        linspace(lo, hi, 200)
            .into_iter()
            .map(|x| {
                let (aa, mu) = if by_friction { (x, k) } else { (k, x) };
                (x, c * mu.sqrt() * (aa - kk).max(0.0).powf(1.5))
            })
            .collect()
    };
    let lines = beverloo_lines(a, &curve);
    let ytop = lines
        .iter()
        .filter_map(|l| l.pts.last().map(|p| p.1))
        .fold(ymax, f64::max);
    let (name, title, x_label) = against(
        by_friction,
        ["fig3a", "fig3b"],
        "Plateau flow rate Q_sat",
        k,
    );
    Ok(Fig {
        name: name.into(),
        title,
        x_label,
        y_label: format!("Q_sat [{Q_UNIT}]"),
        x_log: false,
        y_log: false,
        x_range,
        y_range: (0.0, ytop * 1.1),
        series: vec![Ser {
            label: "simulation: Q_sat = Q at v ≥ max(2 v_c, 4)".into(),
            color: COLORS[0],
            shape: 0,
            pts: with
                .iter()
                .map(|(g, q, e)| Pt {
                    x: xof(g),
                    y: *q,
                    lo: q - e,
                    hi: q + e,
                })
                .collect(),
            connect: false,
        }],
        lines,
        arrows: Vec::new(),
        legend: SeriesLabelPosition::UpperLeft,
    })
}

/// Fig. 5: v_c vs A or mu with the sqrt fit.
fn fig_vc(a: &Analysis, by_friction: bool) -> Result<Fig, String> {
    let (k, groups) = family(a, by_friction);
    let with: Vec<(&GroupAnalysis, f64, [f64; 2])> = groups
        .iter()
        .filter_map(|g| Some((*g, g.v_c.value()?, g.v_c.bracket()?)))
        .collect();
    let Some(k) = k.filter(|_| with.len() >= 2) else {
        return Err(format!(
            "a measured v_c at {} group(s) of the family (needs 2)",
            with.len()
        ));
    };
    let xof = |g: &GroupAnalysis| if by_friction { g.aperture } else { g.friction };
    let xmax = with.iter().map(|(g, _, _)| xof(g)).fold(0.0, f64::max);
    let ymax = with.iter().map(|(_, _, b)| b[1]).fold(0.0, f64::max);
    let x_range = (0.0, xmax * 1.15);
    let curve = |cc: f64| -> Vec<(f64, f64)> {
        linspace(x_range.0, x_range.1, 200)
            .into_iter()
            .map(|x| (x, cc * (x * k).sqrt()))
            .collect()
    };
    let mut lines = Vec::new();
    let mut ytop = ymax.max(PAPER_CC * (x_range.1 * k).sqrt());
    if let Some(f) = a.fits.critical_velocity.ok() {
        ytop = ytop.max(f.c_c.ours.value * (x_range.1 * k).sqrt());
        lines.push(Line {
            label: Some(format!(
                "fit: v_c = C_c √(g μ A), C_c = {}",
                f.c_c.ours.fmt(3)
            )),
            color: COLORS[3],
            dashed: false,
            width: 2,
            pts: curve(f.c_c.ours.value),
        });
    }
    lines.push(Line {
        label: Some(format!("paper: C_c = {PAPER_CC}")),
        color: GREY,
        dashed: true,
        width: 2,
        pts: curve(PAPER_CC),
    });
    let (name, title, x_label) =
        against(by_friction, ["fig5a", "fig5b"], "Critical velocity v_c", k);
    Ok(Fig {
        name: name.into(),
        title,
        x_label,
        y_label: format!("v_c [{V_UNIT}]"),
        x_log: false,
        y_log: false,
        x_range,
        y_range: (0.0, ytop * 1.1),
        series: vec![Ser {
            label: "simulation: first zero of P(v) (bar: bracketing v's)".into(),
            color: COLORS[0],
            shape: 0,
            pts: with
                .iter()
                .map(|(g, v, b)| Pt {
                    x: xof(g),
                    y: *v,
                    lo: b[0],
                    hi: b[1],
                })
                .collect(),
            connect: false,
        }],
        lines,
        arrows: Vec::new(),
        legend: SeriesLabelPosition::UpperLeft,
    })
}

/// Builds every figure whose data are present; the others come back as (name, why skipped).
pub fn figures(a: &Analysis) -> Vec<(&'static str, Result<Fig, String>)> {
    vec![
        ("fig2a", fig_q_of_v(a, true)),
        ("fig2b", fig_q_of_v(a, false)),
        ("fig3a", fig_qsat(a, true)),
        ("fig3b", fig_qsat(a, false)),
        ("fig4a", fig_p_of_v(a, true)),
        ("fig4b", fig_p_of_v(a, false)),
        ("fig5a", fig_vc(a, true)),
        ("fig5b", fig_vc(a, false)),
    ]
}

/// What became of one figure: written (its PNG and SVG) or skipped, with the reason.
pub enum Written {
    Files([PathBuf; 2]),
    Skipped(&'static str, String),
}

/// Draws every figure whose data are present into `dir`.
pub fn write_paper_figures(a: &Analysis, dir: &Path) -> anyhow::Result<Vec<Written>> {
    let mut out = Vec::new();
    for (name, fig) in figures(a) {
        out.push(match fig {
            Ok(f) => Written::Files(write_figure(dir, &f)?),
            Err(why) => Written::Skipped(name, why),
        });
    }
    Ok(out)
}
