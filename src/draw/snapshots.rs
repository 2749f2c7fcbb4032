//! Snapshots of a run: at most 2 N states kept while it goes, N of them drawn afterwards as PNG
//! frames (disks coloured by their speed relative to the belt) and, if asked, one GIF.

use super::scene::{self, Scene};
use crate::engine::Bodies;
use crate::geometry::builders::Plan;
use crate::physics::Vec2;
use crate::scenario::Scenario;
use anyhow::Context;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Snapshots kept while the run goes: at most 2 N, thinned by half (and the interval doubled)
/// when full, so N evenly spread ones remain whatever the run's length.
pub struct Snapshots {
    n: usize,
    interval: f64,
    next: f64,
    /// (time, every disk's position, velocity and radius).
    kept: Vec<(f64, Vec<(Vec2, Vec2, f64)>)>,
}

impl Snapshots {
    pub fn new(n: usize) -> Self {
        Snapshots {
            n: n.max(1),
            interval: 0.5,
            next: 0.0,
            kept: Vec::new(),
        }
    }

    pub fn observe(&mut self, t: f64, b: &Bodies) {
        if t < self.next {
            return;
        }
        self.kept.push((
            t,
            (0..b.len())
                .map(|i| (b.pos[i], b.vel[i], b.radius[i]))
                .collect(),
        ));
        self.next = t + self.interval;
        if self.kept.len() >= 2 * self.n {
            let mut k = 0;
            self.kept.retain(|_| {
                k += 1;
                k % 2 == 1
            });
            self.interval *= 2.0;
            self.next = self.kept.last().map_or(0.0, |s| s.0) + self.interval;
        }
    }

    /// N snapshots (fewer if the run was short), evenly spread over the kept ones.
    pub fn chosen(&self) -> Vec<&(f64, Vec<(Vec2, Vec2, f64)>)> {
        let m = self.kept.len();
        if m <= self.n {
            return self.kept.iter().collect();
        }
        if self.n == 1 {
            return vec![&self.kept[m - 1]];
        }
        (0..self.n)
            .map(|k| &self.kept[(k * (m - 1) + (self.n - 1) / 2) / (self.n - 1)])
            .collect()
    }
}

/// Colour of a disk by u = |v - v_belt| / v: blue riding with the belt (0), yellow at half, red
/// at rest or slower still (1 and above).
pub fn speed_colour(vel: Vec2, belt: Vec2) -> RGBColor {
    let u = ((vel - belt).norm() / belt.norm().max(1e-12)).clamp(0.0, 1.0);
    let stops = [
        (40.0, 90.0, 210.0),
        (240.0, 200.0, 40.0),
        (200.0, 30.0, 30.0),
    ];
    let (a, b, f) = if u < 0.5 {
        (stops[0], stops[1], u / 0.5)
    } else {
        (stops[1], stops[2], (u - 0.5) / 0.5)
    };
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The chosen snapshots as scenes, in time order.
fn scenes<'a>(s: &Scenario, plan: &'a Plan, snaps: &Snapshots) -> Vec<Scene<'a>> {
    let belt = plan.geometry.belt_direction * s.belt.velocity;
    snaps
        .chosen()
        .into_iter()
        .map(|(t, disks)| Scene {
            plan,
            disks: disks
                .iter()
                .map(|(p, v, r)| (*p, *r, speed_colour(*v, belt)))
                .collect(),
            title: scene::title(s),
            note: Some(format!(
                "v = {} sqrt(d g)   t = {t:.1} sqrt(d/g)   {} disks\n\
                 colour: |v - v_belt| / v — blue 0 (with the belt), yellow 0.5, red 1 (at rest)",
                s.belt.velocity,
                disks.len()
            )),
        })
        .collect()
}

/// Draws the snapshots to DIR/frame_0001.png ... and, with `gif`, all of them as one animation
/// DIR/animation.gif; returns the paths written.
pub fn write_frames(
    dir: &Path,
    s: &Scenario,
    plan: &Plan,
    snaps: &Snapshots,
    gif: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create frames directory {}", dir.display()))?;
    let scenes = scenes(s, plan, snaps);
    let mut out = Vec::new();
    for (k, scene) in scenes.iter().enumerate() {
        let path = dir.join(format!("frame_{:04}.png", k + 1));
        scene::write_scene(&path, scene)?;
        out.push(path);
    }
    if gif {
        let path = dir.join("animation.gif");
        scene::write_animation(&path, &scenes, GIF_FRAME_DELAY_MS)?;
        out.push(path);
    }
    Ok(out)
}

/// [`write_frames`] into OUT/frames (OUT: `out`, else the current directory); returns the line
/// that tells the user what was written where.
pub fn write_frames_under(
    out: Option<&Path>,
    s: &Scenario,
    plan: &Plan,
    snaps: &Snapshots,
    gif: bool,
) -> anyhow::Result<String> {
    let dir = out.unwrap_or(Path::new(".")).join("frames");
    let written = write_frames(&dir, s, plan, snaps, gif)?;
    let what = if gif {
        "snapshots, animation.gif"
    } else {
        "snapshots"
    };
    Ok(format!(
        "{} files ({what}) in {}",
        written.len(),
        dir.display()
    ))
}

/// Time each frame of the animation stays on screen [ms]: 10 frames per second reads as motion
/// without hiding a jam.
const GIF_FRAME_DELAY_MS: u32 = 100;
