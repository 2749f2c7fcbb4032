//! The points where the fields are evaluated: a regular grid over the frame, or the points of
//! an outlet's counting line. A kernel reaches only the probes within its range, so a sample
//! costs disks x (range / spacing)^2 on the grid.

use crate::geometry::{Geometry, Rect};
use crate::physics::Vec2;

/// A set of points the coarse-grained sums are kept at.
pub trait Probes {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn point(&self, k: usize) -> Vec2;
    /// Calls `f(k, r2)` for every probe k within `range` of `p`, with its squared distance.
    fn near(&self, p: Vec2, range: f64, f: impl FnMut(usize, f64));
}

/// A regular grid of nodes at `origin + (i, j) spacing`.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub origin: Vec2,
    pub spacing: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Grid {
    /// The grid with nodes on multiples of `spacing` covering `r`.
    pub fn covering(r: Rect, spacing: f64) -> Self {
        let i0 = (r.min.x / spacing).floor();
        let j0 = (r.min.y / spacing).floor();
        let nx = ((r.max.x / spacing).ceil() - i0) as usize + 1;
        let ny = ((r.max.y / spacing).ceil() - j0) as usize + 1;
        Grid {
            origin: Vec2::new(i0 * spacing, j0 * spacing),
            spacing,
            nx,
            ny,
        }
    }

    /// The frame of a geometry: every wall, and the region past each outlet where disks still
    /// are before they are removed.
    pub fn extent(g: &Geometry) -> Rect {
        let mut pts: Vec<Vec2> = g.open.iter().flat_map(|w| w.outline(0.05)).collect();
        for e in &g.outlets {
            for p in [e.span.a, e.span.b] {
                pts.push(p - e.inward * g.removal_distance);
            }
        }
        pts.extend([g.placement.min, g.placement.max]);
        let mut r = Rect {
            min: pts[0],
            max: pts[0],
        };
        for p in &pts {
            r.min = r.min.inf(p);
            r.max = r.max.sup(p);
        }
        r
    }

    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// Bilinear interpolation of a node field; None outside the grid or where a corner is None.
    pub fn interpolate(&self, values: &[Option<f64>], p: Vec2) -> Option<f64> {
        let u = (p - self.origin) / self.spacing;
        let (i, j) = (u.x.floor(), u.y.floor());
        if i < 0.0 || j < 0.0 || i as usize + 1 >= self.nx || j as usize + 1 >= self.ny {
            return None;
        }
        let (fx, fy) = (u.x - i, u.y - j);
        let (i, j) = (i as usize, j as usize);
        let v = |a, b| values[self.index(a, b)];
        let (a, b, c, d) = (v(i, j)?, v(i + 1, j)?, v(i, j + 1)?, v(i + 1, j + 1)?);
        Some((a * (1.0 - fx) + b * fx) * (1.0 - fy) + (c * (1.0 - fx) + d * fx) * fy)
    }
}

impl Probes for Grid {
    fn len(&self) -> usize {
        self.nx * self.ny
    }

    fn point(&self, k: usize) -> Vec2 {
        let (i, j) = (k % self.nx, k / self.nx);
        self.origin + Vec2::new(i as f64, j as f64) * self.spacing
    }

    #[inline]
    fn near(&self, p: Vec2, range: f64, mut f: impl FnMut(usize, f64)) {
        let h = self.spacing;
        let lo = |c: f64, o: f64| (((c - range - o) / h).ceil().max(0.0)) as usize;
        let hi = |c: f64, o: f64, n: usize| {
            let v = ((c + range - o) / h).floor();
            if v < 0.0 {
                None
            } else {
                Some((v as usize).min(n - 1))
            }
        };
        let (Some(i1), Some(j1)) = (
            hi(p.x, self.origin.x, self.nx),
            hi(p.y, self.origin.y, self.ny),
        ) else {
            return;
        };
        let (i0, j0) = (lo(p.x, self.origin.x), lo(p.y, self.origin.y));
        let r2max = range * range;
        for j in j0..=j1 {
            let dy = self.origin.y + j as f64 * h - p.y;
            let row = j * self.nx;
            for i in i0..=i1 {
                let dx = self.origin.x + i as f64 * h - p.x;
                let r2 = dx * dx + dy * dy;
                if r2 < r2max {
                    f(row + i, r2);
                }
            }
        }
    }
}

/// Points along an outlet's counting line, `spacing` apart, symmetric about the span's centre
/// and reaching one kernel range past each end (the kernel spreads the disks that pass the
/// edge of the span beyond it).
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub centre: Vec2,
    /// Unit vector along the span.
    pub along: Vec2,
    pub spacing: f64,
    /// Coordinates of the points along the span, from its centre [d].
    pub s: Vec<f64>,
}

impl Line {
    pub fn across(a: Vec2, b: Vec2, spacing: f64, reach: f64) -> Self {
        let half = 0.5 * (b - a).norm();
        let k = ((half + reach) / spacing).ceil() as i64;
        Line {
            centre: 0.5 * (a + b),
            along: (b - a).normalize(),
            spacing,
            s: (-k..=k).map(|i| i as f64 * spacing).collect(),
        }
    }
}

impl Probes for Line {
    fn len(&self) -> usize {
        self.s.len()
    }

    fn point(&self, k: usize) -> Vec2 {
        self.centre + self.along * self.s[k]
    }

    #[inline]
    fn near(&self, p: Vec2, range: f64, mut f: impl FnMut(usize, f64)) {
        let d = p - self.centre;
        let (u, n) = (d.dot(&self.along), crate::geometry::cross(self.along, d));
        if n.abs() >= range {
            return;
        }
        let r2max = range * range;
        for (k, s) in self.s.iter().enumerate() {
            let r2 = (u - s) * (u - s) + n * n;
            if r2 < r2max {
                f(k, r2);
            }
        }
    }
}
