//! A small figure model on plotters: point series with error bars, lines (solid or dashed),
//! arrows, log or linear axes; drawn to PNG and SVG of one size. Knows nothing of the paper.

use crate::draw::font::{largest_fitting_size, register_fonts};
use crate::files::write_atomic;
use anyhow::Context;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub const WIDTH: u32 = 900;
pub const HEIGHT: u32 = 650;

pub const COLORS: [RGBColor; 8] = [
    RGBColor(214, 39, 40),
    RGBColor(200, 0, 200),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
    RGBColor(230, 150, 0),
    RGBColor(0, 0, 0),
    RGBColor(128, 60, 170),
    RGBColor(23, 190, 207),
];
pub const GREY: RGBColor = RGBColor(110, 110, 110);

/// One data point with its vertical error interval.
#[derive(Clone, Copy, Debug)]
pub struct Pt {
    pub x: f64,
    pub y: f64,
    pub lo: f64,
    pub hi: f64,
}

pub struct Ser {
    pub label: String,
    pub color: RGBColor,
    pub shape: usize,
    pub pts: Vec<Pt>,
    pub connect: bool,
}

pub struct Line {
    pub label: Option<String>,
    pub color: RGBColor,
    pub dashed: bool,
    pub width: u32,
    pub pts: Vec<(f64, f64)>,
}

/// A downward arrow whose tip is at (x, y).
pub struct Arrow {
    pub x: f64,
    pub y: f64,
    pub color: RGBColor,
}

pub struct Fig {
    pub name: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_log: bool,
    pub y_log: bool,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub series: Vec<Ser>,
    pub lines: Vec<Line>,
    pub arrows: Vec<Arrow>,
    pub legend: SeriesLabelPosition,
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

/// The labelled values of a log axis over [lo, hi]: 1, 2 and 5 times each power of ten. (Left
/// to itself, plotters labels the top decade only, and a rate axis from 10^6 to 10^8 then has
/// no label under 10^7.)
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (first..=last)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .filter(|v| (lo..=hi).contains(v))
        .collect()
}

pub fn tick(v: &f64) -> String {
    if v.abs() >= 1e4 {
        // Rates of 10^6 to 10^8: "4e7" reads where "40000000" has to be counted.
        return format!("{v:.1e}").replace(".0e", "e");
    }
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

/// The caption's font size [px]: the largest up to this that fits the picture's width ...
const CAPTION_SIZE: u32 = 24;
/// ... down to this (a longer title is drawn at it, cut by the picture's edges).
const CAPTION_MIN_SIZE: u32 = 12;
/// Room around the chart [px].
const MARGIN: u32 = 18;

/// The largest caption size at which `title` fits within the margins.
fn caption_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    let room = root.dim_in_pixel().0.saturating_sub(2 * MARGIN);
    let sizes = CAPTION_MIN_SIZE..=CAPTION_SIZE;
    Ok(largest_fitting_size(root, title, sizes, room)?.unwrap_or(CAPTION_MIN_SIZE))
}

fn render<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Fig) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let size = caption_size(&root, &f.title)?;
    let mut b = ChartBuilder::on(&root);
    b.caption(f.title.as_str(), ("sans-serif", size))
        .margin(MARGIN)
        .x_label_area_size(60)
        .y_label_area_size(80);
    let (x0, x1) = f.x_range;
    let (y0, y1) = f.y_range;
    match (f.x_log, f.y_log) {
        (true, true) => body(
            &mut b.build_cartesian_2d(
                (x0..x1).log_scale(),
                (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
            )?,
            f,
        )?,
        (true, false) => body(&mut b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?, f)?,
        (false, true) => body(
            &mut b.build_cartesian_2d(
                x0..x1,
                (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
            )?,
            f,
        )?,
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
pub fn write_figure(dir: &Path, f: &Fig) -> anyhow::Result<[PathBuf; 2]> {
    register_fonts()?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A title longer than the picture at the full size is drawn smaller, and then fits; a
    /// short one keeps the full size.
    #[test]
    fn a_long_caption_is_drawn_small_enough_to_fit() {
        register_fonts().unwrap();
        let mut text = String::new();
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        let long = "surrogate along barrier.obstacle_distance, the other parameters at the best \
                    design's values (points: all designs)";
        let width = |size: u32| {
            root.estimate_text_size(long, &("sans-serif", size).into_font().into())
                .unwrap()
                .0
        };
        let room = WIDTH - 2 * MARGIN;
        assert!(
            width(CAPTION_SIZE) > room,
            "the test's title fits at full size"
        );
        let size = caption_size(&root, long).unwrap();
        assert!(
            size < CAPTION_SIZE && width(size) <= room,
            "{size} px: {} > {room}",
            width(size)
        );
        assert_eq!(caption_size(&root, "flow rate").unwrap(), CAPTION_SIZE);
    }
}
