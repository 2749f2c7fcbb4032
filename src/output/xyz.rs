//! Trajectories as extended XYZ (read by OVITO and by ParaView through its XYZ readers): one frame
//! per dump, `N`, a comment line with `Lattice`, `Origin`, `Properties` and `Time`, then one line
//! per disk: id, x y z, vx vy vz, radius. Numbers are written in their shortest exact form, so a
//! file reads back into exactly the positions that were written.

use crate::engine::Bodies;
use crate::geometry::Rect;
use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes one frame at time `t` [sqrt(d/g)]; `box_` is the region shown as the cell [d].
pub fn write_frame(w: &mut impl Write, t: f64, bodies: &Bodies, box_: Rect) -> std::io::Result<()> {
    let size = box_.max - box_.min;
    writeln!(w, "{}", bodies.len())?;
    writeln!(
        w,
        "Lattice=\"{} 0 0 0 {} 0 0 0 1\" Origin=\"{} {} -0.5\" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1 Time={} pbc=\"F F F\"",
        size.x, size.y, box_.min.x, box_.min.y, t
    )?;
    for i in 0..bodies.len() {
        let (p, v) = (bodies.pos[i], bodies.vel[i]);
        writeln!(
            w,
            "{} {} {} 0 {} {} 0 {}",
            bodies.id[i], p.x, p.y, v.x, v.y, bodies.radius[i]
        )?;
    }
    Ok(())
}

/// A trajectory file being written: extended XYZ frames every `every` steps of the discharge
/// (`run --dump`).
pub struct Dump {
    file: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    every: u64,
    steps: u64,
    box_: Rect,
}

impl Dump {
    pub fn create(
        path: &Path,
        every: u64,
        plan: &crate::geometry::builders::Plan,
    ) -> anyhow::Result<Self> {
        anyhow::ensure!(every >= 1, "--dump-every = 0: must be at least 1 step");
        let file = std::fs::File::create(path)
            .with_context(|| format!("cannot create --dump file {}", path.display()))?;
        let g = &plan.geometry;
        let mut box_ = g.placement;
        for w in &g.open {
            for p in w.outline(1e-2) {
                box_.min = box_.min.inf(&p);
                box_.max = box_.max.sup(&p);
            }
        }
        box_.min.y = box_.min.y.min(-g.removal_distance);
        Ok(Dump {
            file: std::io::BufWriter::new(file),
            path: path.to_path_buf(),
            every,
            steps: 0,
            box_,
        })
    }

    pub fn observe(&mut self, t: f64, b: &Bodies) -> Result<(), String> {
        let due = self.steps.is_multiple_of(self.every);
        self.steps += 1;
        if due {
            write_frame(&mut self.file, t, b, self.box_)
                .map_err(|e| format!("writing --dump {}: {e}", self.path.display()))?;
        }
        Ok(())
    }

    pub fn finish(mut self) -> anyhow::Result<()> {
        self.file
            .flush()
            .with_context(|| format!("writing --dump {}", self.path.display()))
    }
}

/// One frame read back: time and (id, x, y, vx, vy) per disk.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub time: f64,
    pub disks: Vec<(u32, f64, f64, f64, f64)>,
}

/// Reads the frames of an extended XYZ file written by [`write_frame`].
pub fn read_frames(text: &str) -> Result<Vec<Frame>, String> {
    let mut lines = text.lines().enumerate();
    let mut frames = Vec::new();
    while let Some((k, first)) = lines.next() {
        if first.trim().is_empty() {
            continue;
        }
        let n: usize = first
            .trim()
            .parse()
            .map_err(|e| format!("line {}: expected the disk count: {e}", k + 1))?;
        let (k, comment) = lines
            .next()
            .ok_or_else(|| format!("line {}: missing comment line", k + 2))?;
        let time = comment
            .split_whitespace()
            .find_map(|f| f.strip_prefix("Time="))
            .ok_or_else(|| format!("line {}: no Time=", k + 1))?
            .parse()
            .map_err(|e| format!("line {}: Time: {e}", k + 1))?;
        let mut disks = Vec::with_capacity(n);
        for _ in 0..n {
            let (k, line) = lines
                .next()
                .ok_or_else(|| "file ends inside a frame".to_string())?;
            let f: Vec<&str> = line.split_whitespace().collect();
            if f.len() != 8 {
                return Err(format!(
                    "line {}: expected 8 columns, found {}",
                    k + 1,
                    f.len()
                ));
            }
            let num = |i: usize| -> Result<f64, String> {
                f[i].parse()
                    .map_err(|e| format!("line {}: column {}: {e}", k + 1, i + 1))
            };
            let id = f[0]
                .parse()
                .map_err(|e| format!("line {}: id: {e}", k + 1))?;
            disks.push((id, num(1)?, num(2)?, num(4)?, num(5)?));
        }
        frames.push(Frame { time, disks });
    }
    Ok(frames)
}
