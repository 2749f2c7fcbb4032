//! `beltsim-rapier plot RESULTS.jsonl...`: the paper's Figs. 2-5 from sweep results, as PNG and
//! SVG, with plotters. Text uses DejaVu Sans embedded in the binary (assets/fonts; its license is
//! beside it), so no system font is looked up.
//!
//! Which groups a figure shows: the "a" figures the groups at the reference friction (the mu with
//! the most apertures, preferring the paper's 0.5), the "b" figures those at the reference
//! aperture (the A with the most frictions, preferring 8); see [`crate::analysis::global`].

use super::analyze::{load, out_dir};
use crate::analysis::global::{PAPER_C, PAPER_CC, PAPER_K, PAPER_P_LOW};
use crate::analysis::regimes::GroupAnalysis;
use crate::analysis::series::same;
use crate::analysis::Analysis;
use crate::output::write_atomic;
use anyhow::Context;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// Results files (JSON lines from `sweep`; shards or several sweeps together).
    #[arg(required = true, value_name = "RESULTS.jsonl")]
    pub results: Vec<PathBuf>,
    /// Directory for the figures; default: the directory of the first results file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub(crate) fn register_fonts() -> anyhow::Result<()> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "the embedded font DejaVuSans.ttf could not be loaded");
    Ok(())
}

const WIDTH: u32 = 900;
const HEIGHT: u32 = 650;

const COLORS: [RGBColor; 8] = [
    RGBColor(214, 39, 40),
    RGBColor(200, 0, 200),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
    RGBColor(230, 150, 0),
    RGBColor(0, 0, 0),
    RGBColor(128, 60, 170),
    RGBColor(23, 190, 207),
];
const GREY: RGBColor = RGBColor(110, 110, 110);

/// One data point with its vertical error interval.
#[derive(Clone, Copy, Debug)]
struct Pt {
    x: f64,
    y: f64,
    lo: f64,
    hi: f64,
}

struct Ser {
    label: String,
    color: RGBColor,
    shape: usize,
    pts: Vec<Pt>,
    connect: bool,
}

struct Line {
    label: Option<String>,
    color: RGBColor,
    dashed: bool,
    width: u32,
    pts: Vec<(f64, f64)>,
}

/// A downward arrow whose tip is at (x, y).
struct Arrow {
    x: f64,
    y: f64,
    color: RGBColor,
}

struct Fig {
    name: &'static str,
    title: String,
    x_label: String,
    y_label: String,
    x_log: bool,
    y_log: bool,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: Vec<Ser>,
    lines: Vec<Line>,
    arrows: Vec<Arrow>,
    legend: SeriesLabelPosition,
}

fn marker(shape: usize) -> Vec<(i32, i32)> {
    let r = 5;
    match shape % 5 {
        0 => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
        1 => (0..16)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 16.0;
                (
                    (6.0 * a.cos()).round() as i32,
                    (6.0 * a.sin()).round() as i32,
                )
            })
            .collect(),
        2 => vec![(0, -r - 2), (r + 2, r), (-r - 2, r)],
        3 => vec![(0, r + 2), (r + 2, -r), (-r - 2, -r)],
        _ => vec![(0, -r - 2), (r + 1, 0), (0, r + 2), (-r - 1, 0)],
    }
}

fn tick(v: &f64) -> String {
    let s = if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn body<'a, DB: DrawingBackend + 'a, X, Y>(
    c: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    f: &Fig,
) -> DrawResult<DB>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    c.configure_mesh()
        .x_desc(f.x_label.as_str())
        .y_desc(f.y_label.as_str())
        .axis_desc_style(("sans-serif", 20))
        .label_style(("sans-serif", 15))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_labels(12)
        .y_labels(10)
        .draw()?;
    for l in &f.lines {
        let style = l.color.stroke_width(l.width);
        let anno = if l.dashed {
            c.draw_series(DashedLineSeries::new(l.pts.iter().copied(), 10, 6, style))?
        } else {
            c.draw_series(LineSeries::new(l.pts.iter().copied(), style))?
        };
        if let Some(label) = &l.label {
            let dashed = l.dashed;
            anno.label(label.as_str()).legend(move |(x, y)| {
                let (first, second) = if dashed {
                    (vec![(0, 0), (8, 0)], vec![(13, 0), (21, 0)])
                } else {
                    (vec![(0, 0), (21, 0)], vec![])
                };
                EmptyElement::at((x, y))
                    + PathElement::new(first, style)
                    + PathElement::new(second, style)
            });
        }
    }
    for s in &f.series {
        if s.connect && s.pts.len() > 1 {
            c.draw_series(LineSeries::new(
                s.pts.iter().map(|p| (p.x, p.y)),
                s.color.mix(0.6).stroke_width(1),
            ))?;
        }
        c.draw_series(
            s.pts
                .iter()
                .filter(|p| p.hi > p.lo)
                .map(|p| ErrorBar::new_vertical(p.x, p.lo, p.y, p.hi, s.color.stroke_width(1), 8)),
        )?;
        let color = s.color;
        let shape = s.shape;
        c.draw_series(
            s.pts.iter().map(|p| {
                EmptyElement::at((p.x, p.y)) + Polygon::new(marker(shape), color.filled())
            }),
        )?
        .label(s.label.as_str())
        .legend(move |(x, y)| {
            EmptyElement::at((x + 10, y)) + Polygon::new(marker(shape), color.filled())
        });
    }
    for a in &f.arrows {
        let st = a.color.stroke_width(2);
        c.draw_series(std::iter::once(
            EmptyElement::at((a.x, a.y))
                + PathElement::new(vec![(0, -8), (0, -42)], st)
                + Polygon::new(vec![(0, -4), (-5, -14), (5, -14)], a.color.filled()),
        ))?;
    }
    c.configure_series_labels()
        .position(f.legend.clone())
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    Ok(())
}

fn render<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Fig) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let mut b = ChartBuilder::on(&root);
    b.caption(f.title.as_str(), ("sans-serif", 24))
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(80);
    let (x0, x1) = f.x_range;
    let (y0, y1) = f.y_range;
    match (f.x_log, f.y_log) {
        (true, true) => body(
            &mut b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?,
            f,
        )?,
        (true, false) => body(&mut b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?, f)?,
        (false, true) => body(&mut b.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?, f)?,
        (false, false) => {
            let mut c = b.build_cartesian_2d::<RangedCoordf64, RangedCoordf64>(
                (x0..x1).into(),
                (y0..y1).into(),
            )?;
            body(&mut c, f)?
        }
    }
    root.present()?;
    Ok(())
}

/// Writes DIR/NAME.png and DIR/NAME.svg (each atomically). Returns the two paths.
fn write_figure(dir: &Path, f: &Fig) -> anyhow::Result<[PathBuf; 2]> {
    let png = dir.join(format!("{}.png", f.name));
    let svg = dir.join(format!("{}.svg", f.name));
    // The bitmap backend picks the format from the extension: the temporary name ends in .png.
    let tmp = dir.join(format!(".{}.tmp.{}.png", f.name, std::process::id()));
    {
        let root = BitMapBackend::new(&tmp, (WIDTH, HEIGHT)).into_drawing_area();
        render(root, f).map_err(|e| anyhow::anyhow!("drawing {}: {e}", png.display()))?;
    }
    std::fs::rename(&tmp, &png).with_context(|| format!("cannot write {}", png.display()))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        render(root, f).map_err(|e| anyhow::anyhow!("drawing {}: {e}", svg.display()))?;
    }
    write_atomic(&svg, text.as_bytes())
        .with_context(|| format!("cannot write {}", svg.display()))?;
    Ok([png, svg])
}

// ---- the figures -------------------------------------------------------------------------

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
        name: if by_friction { "fig2a" } else { "fig2b" },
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
        let pts = g
            .points
            .iter()
            .filter(|p| p.q > 0.0)
            .map(|p| Pt {
                x: p.v,
                y: p.q,
                lo: (p.q - p.q_err).max(p.q * 0.2),
                hi: p.q + p.q_err,
            })
            .collect();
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
        name: if by_friction { "fig4a" } else { "fig4b" },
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
            pts: g
                .points
                .iter()
                .map(|p| Pt {
                    x: p.v,
                    y: p.p,
                    lo: (p.p - p.p_err).max(0.0),
                    hi: (p.p + p.p_err).min(1.0),
                })
                .collect(),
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

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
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
    let mut lines = Vec::new();
    let mut ytop = ymax;
    if let Some(b) = a.fits.beverloo.ok() {
        let pts = curve(b.c.ours.value, b.k.ours.value);
        ytop = ytop.max(pts.last().map(|p| p.1).unwrap_or(0.0));
        lines.push(Line {
            label: Some(format!(
                "fit: C = {}, k = {} d",
                b.c.ours.fmt(3),
                b.k.ours.fmt(2)
            )),
            color: COLORS[3],
            dashed: false,
            width: 2,
            pts,
        });
    }
    let paper = curve(PAPER_C, PAPER_K);
    ytop = ytop.max(paper.last().map(|p| p.1).unwrap_or(0.0));
    lines.push(Line {
        label: Some(format!("paper: C = {PAPER_C}, k = {PAPER_K} d")),
        color: GREY,
        dashed: true,
        width: 2,
        pts: paper,
    });
    let (name, title, x_label) = if by_friction {
        (
            "fig3a",
            format!(
                "Plateau flow rate Q_sat vs aperture A at {}",
                fixed_of(k, true)
            ),
            "aperture A [d]".to_string(),
        )
    } else {
        (
            "fig3b",
            format!(
                "Plateau flow rate Q_sat vs friction μ at {}",
                fixed_of(k, false)
            ),
            "belt friction μ".to_string(),
        )
    };
    Ok(Fig {
        name,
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
    let (name, title, x_label) = if by_friction {
        (
            "fig5a",
            format!(
                "Critical velocity v_c vs aperture A at {}",
                fixed_of(k, true)
            ),
            "aperture A [d]".to_string(),
        )
    } else {
        (
            "fig5b",
            format!(
                "Critical velocity v_c vs friction μ at {}",
                fixed_of(k, false)
            ),
            "belt friction μ".to_string(),
        )
    };
    Ok(Fig {
        name,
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
fn figures(a: &Analysis) -> Vec<(&'static str, Result<Fig, String>)> {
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

pub fn execute(args: PlotArgs) -> anyhow::Result<()> {
    register_fonts()?;
    let a = load(&args.results)?;
    for w in &a.warnings {
        eprintln!("warning: {w}");
    }
    let dir = out_dir(&args.out, &args.results);
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create --out directory {}", dir.display()))?;
    let mut written = 0;
    for (name, fig) in figures(&a) {
        match fig {
            Ok(f) => {
                let [png, svg] = write_figure(&dir, &f)?;
                println!("wrote {} and {}", png.display(), svg.display());
                written += 1;
            }
            Err(why) => println!("skipped {name}: {why}"),
        }
    }
    println!("{written} of 8 figures written");
    Ok(())
}
