//! The figures of a `--fields` directory: maps of phi and of |v - v_belt| / v with the walls
//! and outlets over them, the outlet profiles of v_y / v and phi with Janda's fits, and the
//! detachment curves; for several directories, the profiles and curves of all of them together.

use crate::compute::fields::output::{DETACHMENT_CSV, FIELDS_CSV, FIELDS_JSON, PROFILES_CSV};
use crate::figures::chart;
use crate::files::write_atomic;
use crate::scenario::Scenario;
use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One `--fields` directory, read back.
pub struct Loaded {
    pub dir: PathBuf,
    pub summary: serde_json::Value,
    pub scenario: Scenario,
    /// Columns of fields.csv by name, and its rows.
    pub fields: Table,
    pub profiles: Table,
    pub detachment: Table,
}

/// A CSV file: header and rows of numbers (None for an empty cell).
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<Option<f64>>>,
}

impl Table {
    fn read(path: &Path) -> anyhow::Result<Table> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|c| c.parse().ok()).collect())
            .collect();
        Ok(Table { header, rows })
    }

    pub fn col(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow::anyhow!("column {name} missing"))
    }
}

impl Loaded {
    pub fn read(dir: &Path) -> anyhow::Result<Loaded> {
        let json = dir.join(FIELDS_JSON);
        let text = std::fs::read_to_string(&json).with_context(|| {
            format!("{}: no finished fields here (run --fields)", json.display())
        })?;
        let summary: serde_json::Value = serde_json::from_str(&text)?;
        let scenario =
            Scenario::from_json_str(&summary["scenario"].to_string(), "fields.json", &[])?;
        Ok(Loaded {
            dir: dir.to_path_buf(),
            summary,
            scenario,
            fields: Table::read(&dir.join(FIELDS_CSV))?,
            profiles: Table::read(&dir.join(PROFILES_CSV))?,
            detachment: Table::read(&dir.join(DETACHMENT_CSV))?,
        })
    }

    fn v(&self) -> f64 {
        self.scenario.belt.velocity
    }
}

type DrawResult = anyhow::Result<()>;

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("drawing: {e}")
}

/// Draws `$draw(&root)` into DIR/NAME.png and DIR/NAME.svg, each atomically; the closure is
/// expanded once per backend.
macro_rules! png_and_svg {
    ($dir:expr, $name:expr, $size:expr, $draw:expr) => {{
        let (dir, name): (&Path, &str) = ($dir, $name);
        let png = dir.join(format!("{name}.png"));
        let tmp = dir.join(format!(".{name}.tmp.{}.png", std::process::id()));
        {
            let root = BitMapBackend::new(&tmp, $size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            $draw(&root)?;
            root.present().map_err(err)?;
        }
        std::fs::rename(&tmp, &png).with_context(|| format!("cannot write {}", png.display()))?;
        let svg = dir.join(format!("{name}.svg"));
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, $size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            $draw(&root)?;
            root.present().map_err(err)?;
        }
        write_atomic(&svg, text.as_bytes())
            .with_context(|| format!("cannot write {}", svg.display()))?;
        vec![png, svg]
    }};
}

/// Viridis, by five anchors.
fn color_of(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    let (a, b) = (A[k], A[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A map: a value per node in [lo, hi], with the walls and outlets drawn over it.
struct MapSpec<'a> {
    title: String,
    label: &'a str,
    lo: f64,
    hi: f64,
    value: &'a dyn Fn(&[Option<f64>]) -> Option<f64>,
}

fn draw_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Loaded,
    m: &MapSpec,
) -> DrawResult {
    let (xs, ys) = (l.fields.col("x")?, l.fields.col("y")?);
    let h = l.summary["grid"]["spacing"].as_f64().unwrap_or(0.25);
    let pts: Vec<(f64, f64, Option<f64>)> = l
        .fields
        .rows
        .iter()
        .filter_map(|r| Some((r[xs]?, r[ys]?, (m.value)(r))))
        .collect();
    let (x0, x1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (y0, y1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 110);
    // Equal scales on both axes (a circle stays round): widen the narrower range.
    let (pw, ph) = main.dim_in_pixel();
    let (pw, ph) = ((pw as f64 - 75.0).max(1.0), (ph as f64 - 85.0).max(1.0));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let half_x = (0.5 * (x1 - x0) + h).max((0.5 * (y1 - y0) + h) * pw / ph);
    let half_y = (0.5 * (y1 - y0) + h).max((0.5 * (x1 - x0) + h) * ph / pw);
    let mut c = ChartBuilder::on(&main)
        .caption(m.title.as_str(), ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(cx - half_x..cx + half_x, cy - half_y..cy + half_y)
        .map_err(err)?;
    c.configure_mesh()
        .disable_mesh()
        .x_desc("x [d]")
        .y_desc("y [d]")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    c.draw_series(pts.iter().filter_map(|&(x, y, v)| {
        let t = (v? - m.lo) / (m.hi - m.lo);
        let r = 0.5 * h;
        Some(Rectangle::new(
            [(x - r, y - r), (x + r, y + r)],
            color_of(t).filled(),
        ))
    }))
    .map_err(err)?;
    let g = l.scenario.geometry();
    for w in &g.open {
        let line: Vec<(f64, f64)> = w.outline(0.05).iter().map(|p| (p.x, p.y)).collect();
        c.draw_series(std::iter::once(PathElement::new(
            line,
            WHITE.stroke_width(3),
        )))
        .map_err(err)?;
    }
    for e in &g.outlets {
        let line = vec![(e.span.a.x, e.span.a.y), (e.span.b.x, e.span.b.y)];
        c.draw_series(std::iter::once(PathElement::new(line, RED.stroke_width(3))))
            .map_err(err)?;
    }
    draw_bar(&bar, m)
}

fn draw_bar<DB: DrawingBackend>(bar: &DrawingArea<DB, Shift>, m: &MapSpec) -> DrawResult {
    let mut c = ChartBuilder::on(bar)
        .margin_top(40)
        .margin_bottom(55)
        .margin_right(50)
        .y_label_area_size(0)
        .right_y_label_area_size(45)
        .build_cartesian_2d(0.0..1.0, m.lo..m.hi)
        .map_err(err)?;
    let n = 100;
    c.draw_series((0..n).map(|k| {
        let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        let y = |t: f64| m.lo + t * (m.hi - m.lo);
        Rectangle::new([(0.0, y(a)), (1.0, y(b))], color_of(a).filled())
    }))
    .map_err(err)?;
    c.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(m.label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// The two maps of one directory, written there.
pub fn maps(l: &Loaded) -> anyhow::Result<Vec<PathBuf>> {
    let (phi, vrx, vry) = (
        l.fields.col("phi")?,
        l.fields.col("vrx")?,
        l.fields.col("vry")?,
    );
    let v = l.v();
    let what = format!(
        "v = {v} √(d g), A = {} d, mu = {}",
        l.scenario.barrier.aperture, l.scenario.belt.friction
    );
    let phi_of =
        move |r: &[Option<f64>]| r[phi].filter(|&p| p > crate::compute::fields::table::MIN_PHI);
    let rel_of = move |r: &[Option<f64>]| Some(r[vrx]?.hypot(r[vry]?) / v);
    let specs = [
        (
            "map_phi",
            MapSpec {
                title: format!("area fraction phi, {what}"),
                label: "phi [1]",
                lo: 0.0,
                hi: 0.9,
                value: &phi_of,
            },
        ),
        (
            "map_rel_speed",
            MapSpec {
                title: format!("|v - v_belt| / v, {what}"),
                label: "|v - v_belt| / v [1]",
                lo: 0.0,
                hi: 1.2,
                value: &rel_of,
            },
        ),
    ];
    let (h, w) = (l.scenario.frame_height(), l.scenario.frame.width);
    let height = 700u32;
    let width = ((height as f64 - 90.0) * (w + 2.0) / (h + 6.0)) as u32 + 180;
    let mut out = Vec::new();
    for (name, spec) in &specs {
        out.extend(png_and_svg!(
            &l.dir,
            name,
            (width.max(560), height),
            |root| draw_map(root, l, spec)
        ));
    }
    Ok(out)
}

/// Janda's form y0 (1 - (2x/A)^2)^a over |2x/A| < 1, in units of 2x/A.
fn janda_curve(fit: &serde_json::Value, scale: f64) -> Vec<(f64, f64)> {
    let (Some(y0), Some(a)) = (fit["y0"]["value"].as_f64(), fit["a"]["value"].as_f64()) else {
        return Vec::new();
    };
    (-99..=99)
        .map(|k| {
            let u = k as f64 / 100.0;
            (u, y0 * (1.0 - u * u).powf(a) / scale)
        })
        .collect()
}

/// A run's legend entry: its belt speed, or, when every run has the same one (variants of one
/// point), its directory's name.
fn label(l: &Loaded, runs: &[Loaded]) -> String {
    if runs.len() > 1 && runs.iter().all(|r| r.v() == l.v()) {
        let name = l.dir.file_name().map(|n| n.to_string_lossy().into_owned());
        return name.unwrap_or_else(|| l.dir.display().to_string());
    }
    format!("v = {} √(d g)", l.v())
}

/// Outlet 0's rows of a table as (x, y, error), x scaled by `sx`, y and error by `sy`.
fn rows(t: &Table, cols: [&str; 3], sx: f64, sy: f64) -> anyhow::Result<Vec<chart::Pt>> {
    let (o, x, y) = (t.col("outlet")?, t.col(cols[0])?, t.col(cols[1])?);
    let e = t.col(cols[2]).ok();
    Ok(t.rows
        .iter()
        .filter(|r| r[o] == Some(0.0))
        .filter_map(|r| {
            let (x, y) = (r[x]? * sx, r[y]? / sy);
            let err = e.and_then(|e| r[e]).unwrap_or(0.0) / sy;
            Some(chart::Pt {
                x,
                y,
                lo: y - err,
                hi: y + err,
            })
        })
        .collect())
}

/// The figure of one quantity across outlet 0 of each run against 2x / A, with the fits.
fn profile_fig(
    runs: &[Loaded],
    name: &'static str,
    col: &str,
    fit: &str,
    by_v: bool,
) -> anyhow::Result<chart::Fig> {
    let (mut series, mut lines) = (Vec::new(), Vec::new());
    for (k, l) in runs.iter().enumerate() {
        let a = l.summary["outlets"][0]["aperture"]
            .as_f64()
            .unwrap_or(l.scenario.barrier.aperture);
        let scale = if by_v { l.v() } else { 1.0 };
        let color = chart::COLORS[k % chart::COLORS.len()];
        let err = format!("{col}_err");
        series.push(chart::Ser {
            label: label(l, runs),
            color,
            shape: k,
            pts: rows(&l.profiles, ["s", col, &err], 2.0 / a, scale)?,
            connect: false,
        });
        lines.push(chart::Line {
            label: None,
            color,
            dashed: true,
            width: 2,
            pts: janda_curve(&l.summary["outlets"][0][fit], scale),
        });
    }
    let (quantity, y_label) = if by_v {
        ("velocity along the belt", "v_y / v [1]")
    } else {
        ("area fraction", "phi [1]")
    };
    Ok(figure(
        name,
        format!("{quantity} across the outlet (fits dashed)"),
        "2x / A [1]",
        y_label,
        series,
        lines,
    ))
}

fn figure(
    name: &'static str,
    title: String,
    x: &str,
    y: &str,
    series: Vec<chart::Ser>,
    lines: Vec<chart::Line>,
) -> chart::Fig {
    let pts = series.iter().flat_map(|s| s.pts.iter());
    let (mut x0, mut x1, mut y1) = (f64::MAX, f64::MIN, 1e-9f64);
    for p in pts {
        (x0, x1, y1) = (x0.min(p.x), x1.max(p.x), y1.max(p.hi));
    }
    if x0 >= x1 {
        (x0, x1) = (-1.0, 1.0);
    }
    chart::Fig {
        name: name.into(),
        title,
        x_label: x.into(),
        y_label: y.into(),
        x_log: false,
        y_log: false,
        x_range: (x0, x1),
        y_range: (0.0, 1.1 * y1),
        series,
        lines,
        arrows: Vec::new(),
        legend: SeriesLabelPosition::UpperRight,
    }
}

fn detachment_fig(runs: &[Loaded]) -> anyhow::Result<chart::Fig> {
    let series = runs
        .iter()
        .enumerate()
        .map(|(k, l)| {
            Ok(chart::Ser {
                label: label(l, runs),
                color: chart::COLORS[k % chart::COLORS.len()],
                shape: k,
                pts: rows(&l.detachment, ["s", "h", "none"], 1.0, 1.0)?,
                connect: true,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(figure(
        "detachment",
        "detachment line above the outlet".into(),
        "x along the outlet [d]",
        "h [d]",
        series,
        Vec::new(),
    ))
}

/// The profiles (v_y / v and phi with their fits) and the detachment curves of the runs,
/// written into `dir`.
pub fn profiles(runs: &[Loaded], dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let figs = [
        profile_fig(runs, "profile_v", "v_along", "v_fit", true)?,
        profile_fig(runs, "profile_phi", "phi", "phi_fit", false)?,
        detachment_fig(runs)?,
    ];
    let mut out = Vec::new();
    for f in &figs {
        out.extend(chart::write_figure(dir, f)?);
    }
    Ok(out)
}
