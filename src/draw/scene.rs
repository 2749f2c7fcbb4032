//! A picture of a geometry: the frame, the barrier, the obstacles, the outlets (with their
//! names and the line where disks are removed), disks in any colours and a scale bar in d.
//! `render` draws the initial placement with it; run snapshots colour the disks by speed.

use super::font::{largest_fitting_size, register_fonts};
use super::{backend_words, cannot_write};
use crate::files::write_atomic;
use crate::geometry::builders::Plan;
use crate::geometry::Wall;
use crate::physics::Vec2;
use crate::scenario::Scenario;
use anyhow::Context;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What one picture shows.
pub struct Scene<'a> {
    pub plan: &'a Plan,
    /// Disk centres, radii [d] and fill colours.
    pub disks: Vec<(Vec2, f64, RGBColor)>,
    pub title: String,
    /// Up to two lines of text under the title (e.g. the time and the colour scale).
    pub note: Option<String>,
}

const WALL: RGBColor = RGBColor(30, 30, 30);
const SOLID: RGBColor = RGBColor(150, 150, 150);
const EXIT: RGBColor = RGBColor(200, 30, 30);
pub const DISK: RGBColor = RGBColor(120, 160, 220);
/// Room above the frame for the title and two lines of note [px].
const TOP: u32 = 72;
const MARGIN: u32 = 12;

/// The data rectangle a scene shows [d]: every wall and outlet, the removal lines, a margin.
pub fn extent(plan: &Plan) -> (Vec2, Vec2) {
    let g = &plan.geometry;
    let (mut lo, mut hi) = (g.placement.min, g.placement.max);
    for w in &g.open {
        for p in w.outline(1e-2) {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    for e in &g.outlets {
        for p in [e.span.a, e.span.b] {
            let q = p - e.inward * g.removal_distance;
            lo = lo.inf(&q);
            hi = hi.sup(&p);
        }
    }
    (lo.add_scalar(-1.5), hi + Vec2::new(3.0, 1.0))
}

/// Pixels per d and the image size for a scene.
pub fn layout(plan: &Plan) -> (f64, (u32, u32)) {
    let (lo, hi) = extent(plan);
    let size = hi - lo;
    let scale = (700.0 / size.x).min(950.0 / size.y).clamp(4.0, 40.0);
    let w = (size.x * scale).round() as u32 + 2 * MARGIN;
    let h = (size.y * scale).round() as u32 + TOP + MARGIN;
    (scale, (w.max(420), h))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn pt(p: Vec2) -> (f64, f64) {
    (p.x, p.y)
}

/// Draws a scene on a drawing area of the size [`layout`] gives.
pub fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, scene: &Scene) -> DrawResult<DB> {
    let plan = scene.plan;
    let (lo, hi) = extent(plan);
    let (scale, _) = layout(plan);
    root.fill(&WHITE)?;
    draw_heading(&root, scene)?;
    // Equal scales: the plotting area is exactly the data rectangle at `scale` px per d.
    let left = view(plan).left as u32;
    let area = root.margin(TOP, MARGIN, left, left);
    let mut chart = ChartBuilder::on(&area).build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)?;
    // Disks first, so the walls stay visible on top.
    draw_disks(&mut chart, scene, scale)?;
    draw_outlets(&mut chart, plan)?;
    draw_walls(&mut chart, plan)?;
    draw_scale_and_belt(&mut chart, plan, lo, hi)?;
    root.present()?;
    Ok(())
}

/// The title's font size [px]; a title too wide for the picture is drawn smaller.
const TITLE_SIZE: u32 = 17;
/// The smallest size of one title line; below it the title is wrapped.
const TITLE_MIN_SIZE: u32 = 11;
/// The smallest size of a wrapped title.
const WRAPPED_MIN_SIZE: u32 = 7;
/// The band the title may fill, from the top of the picture to the note's first line [px].
const TITLE_BAND: (i32, i32) = (4, 31);
const NOTE_SIZE: u32 = 13;
const NOTE_MIN_SIZE: u32 = 8;

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

/// The pieces a title may be wrapped between: at its `   ` separators and after the commas of
/// a list, each with the separator it follows.
fn title_pieces(title: &str) -> Vec<(&'static str, String)> {
    let mut pieces = Vec::new();
    for (i, part) in title.split("   ").enumerate() {
        for (j, item) in part.split_inclusive(", ").enumerate() {
            let sep = match (i, j) {
                (0, 0) => "",
                (_, 0) => "   ",
                _ => "",
            };
            pieces.push((sep, item.to_string()));
        }
    }
    pieces
}

/// `text` cut to `width` px at `size`, ending in "…" when it had to be cut.
fn cut_to<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    size: u32,
    width: u32,
) -> Result<String, DrawingAreaErrorKind<DB::ErrorType>> {
    let fits = |s: &str| {
        root.estimate_text_size(s, &font(size))
            .map(|(w, _)| w <= width)
    };
    if fits(text)? {
        return Ok(text.to_string());
    }
    let mut chars: Vec<char> = text.chars().collect();
    while !chars.is_empty() {
        chars.pop();
        let s: String = chars.iter().collect::<String>() + "…";
        if fits(&s)? {
            return Ok(s);
        }
    }
    Ok(String::new())
}

/// The title's lines and their font size, all of it within `width` px: one line at the largest
/// size down to [`TITLE_MIN_SIZE`] that fits, else wrapped at its separators onto as many lines
/// as the band above the note holds, at the largest size that lets the whole title fit (cut
/// short, at the smallest size, only if even that does not).
fn title_lines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    width: u32,
) -> Result<(Vec<String>, u32), DrawingAreaErrorKind<DB::ErrorType>> {
    let fits = |s: &str, size: u32| {
        root.estimate_text_size(s, &font(size))
            .map(|(w, _)| w <= width)
    };
    if let Some(size) = largest_fitting_size(root, title, TITLE_MIN_SIZE..=TITLE_SIZE, width)? {
        return Ok((vec![title.to_string()], size));
    }
    let pieces = title_pieces(title);
    for size in (WRAPPED_MIN_SIZE..TITLE_MIN_SIZE).rev() {
        let room = ((TITLE_BAND.1 - TITLE_BAND.0) / (size as i32 + 1)) as usize;
        let mut lines: Vec<String> = Vec::new();
        for (sep, piece) in &pieces {
            let longer = lines.last().map(|l| format!("{l}{sep}{piece}"));
            match longer {
                Some(l) if fits(l.trim_end(), size)? => *lines.last_mut().unwrap() = l,
                _ => lines.push(piece.clone()),
            }
        }
        let lines: Vec<String> = lines.iter().map(|l| l.trim_end().to_string()).collect();
        let mut all_fit = lines.len() <= room;
        for l in &lines {
            all_fit = all_fit && fits(l, size)?;
        }
        if all_fit || size == WRAPPED_MIN_SIZE {
            let mut kept = Vec::new();
            for (k, l) in lines.iter().take(room).enumerate() {
                let last_cut = k + 1 == room && lines.len() > room;
                let l = if last_cut {
                    format!("{l} …")
                } else {
                    l.clone()
                };
                kept.push(cut_to(root, &l, size, width)?);
            }
            return Ok((kept, size));
        }
    }
    unreachable!("the smallest size always returns")
}

/// The title and up to two lines of note above the frame, each within the picture's width.
fn draw_heading<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
) -> DrawResult<DB> {
    let width = root.dim_in_pixel().0.saturating_sub(2 * MARGIN);
    let (lines, size) = title_lines(root, &scene.title, width)?;
    let top = if lines.len() == 1 { 8 } else { TITLE_BAND.0 };
    for (k, line) in lines.into_iter().enumerate() {
        root.draw(&Text::new(
            line,
            (MARGIN as i32, top + (size as i32 + 1) * k as i32),
            font(size),
        ))?;
    }
    if let Some(note) = &scene.note {
        for (k, line) in note.lines().take(2).enumerate() {
            let mut size = NOTE_SIZE;
            while size > NOTE_MIN_SIZE && root.estimate_text_size(line, &font(size))?.0 > width {
                size -= 1;
            }
            root.draw(&Text::new(
                cut_to(root, line, size, width)?,
                (MARGIN as i32, 32 + 16 * k as i32),
                font(size),
            ))?;
        }
    }
    Ok(())
}

/// The disks, filled, each with its own radius, with a thin outline while they are few and
/// large enough to show it.
fn draw_disks<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    scene: &Scene,
    scale: f64,
) -> DrawResult<DB> {
    let px = |r: f64| (r * scale).max(1.0) as i32;
    chart.draw_series(
        scene
            .disks
            .iter()
            .map(|(p, r, c)| Circle::new(pt(*p), px(*r), ShapeStyle::from(c).filled())),
    )?;
    let smallest = scene
        .disks
        .iter()
        .map(|d| d.1)
        .fold(f64::INFINITY, f64::min);
    if scene.disks.len() < 5000 && px(smallest) >= 3 {
        chart.draw_series(scene.disks.iter().map(|(p, r, _)| {
            Circle::new(
                pt(*p),
                px(*r),
                ShapeStyle::from(&RGBColor(60, 60, 60)).stroke_width(1),
            )
        }))?;
    }
    Ok(())
}

/// Outlets: the counting line in red with the outlet's name, the removal line in light grey.
fn draw_outlets<DB: DrawingBackend>(chart: &mut Chart<DB>, plan: &Plan) -> DrawResult<DB> {
    let g = &plan.geometry;
    for e in &g.outlets {
        let off = e.inward * g.removal_distance;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![pt(e.span.a - off), pt(e.span.b - off)],
            ShapeStyle::from(&RGBColor(190, 190, 190)).stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![pt(e.span.a), pt(e.span.b)],
            ShapeStyle::from(&EXIT).stroke_width(3),
        )))?;
        let mid = (e.span.a + e.span.b) * 0.5 - e.inward * 1.2;
        chart.draw_series(std::iter::once(Text::new(
            format!("outlet \"{}\"", e.name),
            pt(mid - Vec2::new(0.25 * e.name.len() as f64 + 1.5, 0.0)),
            ("sans-serif", 13).into_font().color(&EXIT),
        )))?;
    }
    Ok(())
}

/// The walls of the open geometry (solids filled grey); named primitives and obstacles carry
/// their name.
fn draw_walls<DB: DrawingBackend>(chart: &mut Chart<DB>, plan: &Plan) -> DrawResult<DB> {
    for (k, w) in plan.geometry.open.iter().enumerate() {
        let outline: Vec<(f64, f64)> = w.outline(0.02).into_iter().map(pt).collect();
        match w {
            Wall::Circle(_) | Wall::Polygon(_) => {
                chart.draw_series(std::iter::once(Polygon::new(
                    outline.clone(),
                    ShapeStyle::from(&SOLID).filled(),
                )))?;
            }
            Wall::Segment(_) | Wall::Arc(_) => {}
        }
        chart.draw_series(std::iter::once(PathElement::new(
            outline,
            ShapeStyle::from(&WALL).stroke_width(3),
        )))?;
        let o = &plan.origins[k];
        let named = o.label.contains('"') && !o.label.contains("(segment ")
            || o.label.contains("(segment 0)");
        if named || o.key == "barrier.obstacle_diameter" {
            let pts = w.outline(0.05);
            let c = pts.iter().fold(Vec2::zeros(), |a, p| a + p) / pts.len() as f64;
            let right = pts.iter().map(|p| p.x).fold(f64::MIN, f64::max);
            let c = Vec2::new(right, c.y);
            let text = match o.label.split_once('"') {
                Some((_, rest)) => rest.split('"').next().unwrap_or("").to_string(),
                None => "obstacle".to_string(),
            };
            chart.draw_series(std::iter::once(Text::new(
                text,
                pt(c + Vec2::new(0.3, 0.4)),
                ("sans-serif", 13).into_font().color(&RGBColor(20, 90, 20)),
            )))?;
        }
    }
    Ok(())
}

/// A scale bar (5 d, or 2 d in a narrow picture) bottom left, and the belt's direction.
fn draw_scale_and_belt<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    plan: &Plan,
    lo: Vec2,
    hi: Vec2,
) -> DrawResult<DB> {
    let bar = if hi.x - lo.x > 12.0 { 5.0 } else { 2.0 };
    let y = lo.y + 0.6;
    let x0 = lo.x + 0.5;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x0, y), (x0 + bar, y)],
        ShapeStyle::from(&BLACK).stroke_width(4),
    )))?;
    chart.draw_series(std::iter::once(Text::new(
        format!("{bar} d"),
        (x0 + bar + 0.4, y + 0.45),
        ("sans-serif", 14).into_font().color(&BLACK),
    )))?;
    let xa = hi.x - 1.2;
    let ya = plan.geometry.placement.max.y.min(hi.y) - 1.0;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(xa, ya), (xa, ya - 4.0)],
        ShapeStyle::from(&BLUE).stroke_width(2),
    )))?;
    chart.draw_series(std::iter::once(Polygon::new(
        vec![(xa - 0.4, ya - 3.4), (xa + 0.4, ya - 3.4), (xa, ya - 4.3)],
        ShapeStyle::from(&BLUE).filled(),
    )))?;
    chart.draw_series(std::iter::once(Text::new(
        "belt",
        (xa - 1.0, ya + 1.0),
        ("sans-serif", 13).into_font().color(&BLUE),
    )))?;
    Ok(())
}

/// Writes a scene to `path`, PNG or SVG by its extension (atomically).
pub fn write_scene(path: &Path, scene: &Scene) -> anyhow::Result<()> {
    register_fonts()?;
    let (_, size) = layout(scene.plan);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => {
            let text = scene_svg(scene).with_context(|| format!("drawing {}", path.display()))?;
            write_atomic(path, text.as_bytes()).map_err(|e| cannot_write(path, &e))?;
        }
        Some("png") => {
            let dir = path
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("image");
            // The bitmap backend picks the format from the extension: the temporary name ends in .png.
            let tmp = dir.join(format!(".{name}.tmp.{}.png", std::process::id()));
            let drawn = create_for_backend(path, &tmp).and_then(|_| {
                let root = BitMapBackend::new(&tmp, size).into_drawing_area();
                draw(root, scene).map_err(|e| backend_error(path, &e))
            });
            let written =
                drawn.and_then(|_| std::fs::rename(&tmp, path).map_err(|e| cannot_write(path, &e)));
            if written.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            written?;
        }
        _ => anyhow::bail!(
            "--out {}: the image must end in .png or .svg",
            path.display()
        ),
    }
    Ok(())
}

/// Creates the file the bitmap backend will write, so that a place that cannot be written is
/// said so in words: the backend's own error is its Debug form and names no file.
fn create_for_backend(path: &Path, tmp: &Path) -> anyhow::Result<()> {
    std::fs::File::create(tmp).map_err(|e| cannot_write(path, &e))?;
    Ok(())
}

/// A drawing's error: the file it could not write, or what failed while drawing.
fn backend_error(path: &Path, e: &dyn std::fmt::Display) -> anyhow::Error {
    let text = e.to_string();
    if text.contains("message: \"") {
        anyhow::anyhow!("cannot write {}: {}", path.display(), backend_words(&text))
    } else {
        anyhow::anyhow!("drawing {}: {text}", path.display())
    }
}

/// Writes scenes as the frames of one GIF animation, `delay_ms` per frame (atomically).
pub fn write_animation(path: &Path, scenes: &[Scene], delay_ms: u32) -> anyhow::Result<()> {
    register_fonts()?;
    anyhow::ensure!(
        !scenes.is_empty(),
        "{}: no snapshots to animate (the run was shorter than one snapshot interval)",
        path.display()
    );
    let (_, size) = layout(scenes[0].plan);
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("animation");
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let drawn = create_for_backend(path, &tmp).and_then(|_| {
        let root = BitMapBackend::gif(&tmp, size, delay_ms)
            .map_err(|e| backend_error(path, &e))?
            .into_drawing_area();
        for scene in scenes {
            // Each present() of the GIF backend appends one frame.
            draw(root.clone(), scene).map_err(|e| backend_error(path, &e))?;
        }
        Ok(())
    });
    let written =
        drawn.and_then(|_| std::fs::rename(&tmp, path).map_err(|e| cannot_write(path, &e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// The title line of a scenario's picture.
pub fn title(s: &Scenario) -> String {
    let outlets = if s.barrier.kind == crate::geometry::config::BarrierKind::Custom {
        s.geometry()
            .outlets
            .iter()
            .map(|e| format!("{} {:.3} d", e.name, e.span.length()))
            .collect::<Vec<_>>()
            .join(", ")
    } else {
        format!("A = {} d", s.barrier.aperture)
    };
    format!(
        "barrier.kind = {}   {outlets}   L = {} d   N = {}",
        s.barrier.kind.name(),
        s.frame.width,
        s.disks.count
    )
}

/// The scene `render` draws: the scenario's initial placement for its seed.
pub fn initial_placement<'a>(scenario: &Scenario, plan: &'a Plan) -> anyhow::Result<Scene<'a>> {
    let g = &plan.geometry;
    let disks = crate::protocol::placement::place(
        &scenario.diameters(),
        g.placement,
        &g.closed,
        scenario.seed,
    )?;
    Ok(Scene {
        plan,
        disks: disks.iter().map(|d| (d.pos, d.radius, DISK)).collect(),
        title: title(scenario),
        note: Some("initial placement; red: outlets (counting line), grey: removal line".into()),
    })
}

/// Writes the scene `render` draws to `out`, PNG or SVG by its extension.
pub fn write_initial_placement(scenario: &Scenario, out: &Path) -> anyhow::Result<()> {
    let plan = scenario.geometry_plan();
    write_scene(out, &initial_placement(scenario, &plan)?)
}

/// A scene as SVG text.
pub fn scene_svg(scene: &Scene) -> anyhow::Result<String> {
    register_fonts()?;
    let (_, size) = layout(scene.plan);
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        draw(root, scene).map_err(|e| anyhow::anyhow!("drawing the scene: {e}"))?;
    }
    Ok(text)
}

/// The picture `render` draws of a scenario, as SVG text.
pub fn initial_placement_svg(scenario: &Scenario) -> anyhow::Result<String> {
    let plan = scenario.geometry_plan();
    scene_svg(&initial_placement(scenario, &plan)?)
}

/// Where a picture puts the data rectangle: `[lo, hi]` in d onto the pixel box that starts at
/// (`left`, `top`) and is `width` by `height`, in an image of `image` pixels (y up in d, down in
/// px). The playground maps clicks on the drawing back to d with it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct View {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
    pub image: [u32; 2],
}

/// The [`View`] of a plan's picture (as [`draw`] lays it out).
pub fn view(plan: &Plan) -> View {
    let (lo, hi) = extent(plan);
    let (scale, (w_px, h_px)) = layout(plan);
    let data_w = ((hi.x - lo.x) * scale).round() as u32;
    let left = (w_px - data_w) / 2;
    View {
        lo: [lo.x, lo.y],
        hi: [hi.x, hi.y],
        left: left as f64,
        top: TOP as f64,
        width: (w_px - 2 * left) as f64,
        height: (h_px - TOP - MARGIN) as f64,
        image: [w_px, h_px],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lines of `title` in a picture `width` px wide, with the width each takes.
    fn laid_out(title: &str, width: u32) -> (Vec<(String, u32)>, u32) {
        register_fonts().unwrap();
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (width, 100)).into_drawing_area();
        let room = width - 2 * MARGIN;
        let (lines, size) = title_lines(&root, title, room).unwrap();
        let measured = lines
            .into_iter()
            .map(|l| {
                let w = root.estimate_text_size(&l, &font(size)).unwrap().0;
                (l, w)
            })
            .collect();
        (measured, size)
    }

    #[test]
    fn a_title_that_fits_keeps_its_size_and_a_long_one_fits_whole() {
        let (lines, size) = laid_out("barrier.kind = flat   A = 8 d   L = 25 d   N = 1000", 420);
        assert_eq!((lines.len(), size), (1, TITLE_SIZE));
        let custom = "barrier.kind = custom   slot 8.000 d   L = 25 d   N = 1000";
        let (lines, size) = laid_out(custom, 420);
        assert_eq!(lines.len(), 1);
        assert!(
            size < TITLE_SIZE && lines[0].1 <= 420 - 2 * MARGIN,
            "{lines:?}"
        );
        assert_eq!(lines[0].0, custom);
        let many = format!(
            "barrier.kind = custom   {}   L = 25 d   N = 1000",
            (0..6)
                .map(|k| format!("outlet-number-{k} 1.000 d"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let (lines, size) = laid_out(&many, 420);
        assert!(lines.len() > 1 && size < TITLE_MIN_SIZE, "{lines:?}");
        for (line, w) in &lines {
            assert!(*w <= 420 - 2 * MARGIN, "{line:?} is {w} px wide");
        }
        let joined: String = lines
            .iter()
            .map(|(l, _)| l.as_str())
            .collect::<Vec<_>>()
            .join(" ");
        let squeeze = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
        assert_eq!(squeeze(&joined), squeeze(&many));
    }
}
