//! The walls the disks touch and the planes the sensor watches, built from primitives.
//!
//! Engines only ever see a list of [`Wall`]s; nothing downstream knows what shape a barrier has.

pub mod builders;
pub mod check;
pub mod config;
pub mod error;
pub mod flat;

use crate::physics::Vec2;

/// A straight wall segment from `a` to `b`; its ends act as rounded corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: Vec2,
    pub b: Vec2,
}

impl Segment {
    pub fn new(a: (f64, f64), b: (f64, f64)) -> Self {
        Segment {
            a: Vec2::new(a.0, a.1),
            b: Vec2::new(b.0, b.1),
        }
    }

    /// The point of the segment closest to `p`.
    #[inline(always)]
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let ab = self.b - self.a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 {
            ((p - self.a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.a + ab * t
    }

    pub fn length(&self) -> f64 {
        (self.b - self.a).norm()
    }
}

/// A circular arc: the points c + R (cos t, sin t) for t from `start` to `start + sweep`
/// (radians, counter-clockwise, 0 < sweep <= 2 pi); its ends act as rounded corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub center: Vec2,
    pub radius: f64,
    pub start: f64,
    pub sweep: f64,
}

impl Arc {
    pub fn point_at(&self, t: f64) -> Vec2 {
        self.center + Vec2::new(t.cos(), t.sin()) * self.radius
    }

    /// The two ends of the arc.
    pub fn ends(&self) -> (Vec2, Vec2) {
        (
            self.point_at(self.start),
            self.point_at(self.start + self.sweep),
        )
    }

    /// The point of the arc closest to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let d = p - self.center;
        let r = d.norm();
        if r > 0.0 {
            let rel = (d.y.atan2(d.x) - self.start).rem_euclid(std::f64::consts::TAU);
            if rel <= self.sweep {
                return self.center + d * (self.radius / r);
            }
        }
        let (a, b) = self.ends();
        if (p - a).norm_squared() <= (p - b).norm_squared() {
            a
        } else {
            b
        }
    }

    /// The polyline through `n + 1` points of the arc whose chords stray at most `sagitta` from it.
    pub fn polyline(&self, sagitta: f64) -> Vec<Vec2> {
        let n = chords_for(self.radius, self.sweep, sagitta);
        (0..=n)
            .map(|k| self.point_at(self.start + self.sweep * k as f64 / n as f64))
            .collect()
    }
}

/// Chords needed so that a circle arc of radius `r` and angle `sweep` is within `sagitta` of them.
pub fn chords_for(r: f64, sweep: f64, sagitta: f64) -> usize {
    // The sagitta of one chord of angle t is r (1 - cos(t/2)).
    let half = (1.0 - (sagitta / r).min(1.0)).acos();
    let n = if half > 0.0 {
        (sweep / (2.0 * half)).ceil()
    } else {
        4096.0
    };
    (n as usize).clamp(2, 4096)
}

/// A fixed circular obstacle (solid): disks touch its rim.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    pub center: Vec2,
    pub radius: f64,
}

impl Circle {
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let d = p - self.center;
        let r = d.norm();
        if r > 0.0 {
            self.center + d * (self.radius / r)
        } else {
            self.center + Vec2::new(self.radius, 0.0)
        }
    }
}

/// A fixed convex polygon (solid), vertices counter-clockwise.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    pub points: Vec<Vec2>,
}

impl Polygon {
    /// The edges, closing back to the first vertex.
    pub fn edges(&self) -> impl Iterator<Item = Segment> + '_ {
        let n = self.points.len();
        (0..n).map(move |k| Segment {
            a: self.points[k],
            b: self.points[(k + 1) % n],
        })
    }

    /// The point of the polygon's boundary closest to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let mut best = self.points[0];
        let mut best2 = f64::INFINITY;
        for e in self.edges() {
            let q = e.closest_point(p);
            let d2 = (p - q).norm_squared();
            if d2 < best2 {
                best2 = d2;
                best = q;
            }
        }
        best
    }

    /// Strictly inside (counter-clockwise convex polygon).
    pub fn contains(&self, p: Vec2) -> bool {
        self.edges().all(|e| cross(e.b - e.a, p - e.a) > 0.0)
    }
}

/// The z component of the cross product of two plane vectors.
#[inline(always)]
pub fn cross(u: Vec2, v: Vec2) -> f64 {
    u.x * v.y - u.y * v.x
}

/// A fixed wall of the geometry: an infinite-mass body at rest that disks contact with the
/// shared contact law. Polylines are lists of segments; circles and polygons are solid.
#[derive(Clone, Debug, PartialEq)]
pub enum Wall {
    Segment(Segment),
    Arc(Arc),
    Circle(Circle),
    Polygon(Polygon),
}

impl Wall {
    /// The point of the wall closest to `p`: all the contact law needs.
    #[inline(always)]
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        match self {
            Wall::Segment(s) => s.closest_point(p),
            Wall::Arc(a) => a.closest_point(p),
            Wall::Circle(c) => c.closest_point(p),
            Wall::Polygon(g) => g.closest_point(p),
        }
    }

    /// The distance from `p` to the wall.
    pub fn distance(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm()
    }

    /// True if `p` is strictly inside a solid wall (circle, polygon).
    pub fn contains(&self, p: Vec2) -> bool {
        match self {
            Wall::Circle(c) => (p - c.center).norm() < c.radius,
            Wall::Polygon(g) => g.contains(p),
            Wall::Segment(_) | Wall::Arc(_) => false,
        }
    }

    /// The wall as polylines (one for a segment or arc, a closed one for a circle or polygon),
    /// each within `sagitta` of the wall: for drawing, intersection tests and rapier's shapes.
    pub fn outline(&self, sagitta: f64) -> Vec<Vec2> {
        match self {
            Wall::Segment(s) => vec![s.a, s.b],
            Wall::Arc(a) => a.polyline(sagitta),
            Wall::Circle(c) => Arc {
                center: c.center,
                radius: c.radius,
                start: 0.0,
                sweep: std::f64::consts::TAU,
            }
            .polyline(sagitta),
            Wall::Polygon(g) => {
                let mut v = g.points.clone();
                v.push(g.points[0]);
                v
            }
        }
    }
}

/// An outlet: disks leave the frame through it, and the sensor records each disk centre that
/// crosses its line from the inside (`inward` side) to the outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Outlet {
    pub name: String,
    /// The outlet's extent across the opening.
    pub span: Segment,
    /// Unit normal pointing into the frame.
    pub inward: Vec2,
}

impl Outlet {
    /// Signed distance of `p` from the outlet's line: positive inside the frame [d].
    #[inline(always)]
    pub fn side(&self, p: Vec2) -> f64 {
        (p - self.span.a).dot(&self.inward)
    }

    /// Distance from `p` to the outlet's span [d].
    pub fn span_distance(&self, p: Vec2) -> f64 {
        (p - self.span.closest_point(p)).norm()
    }
}

/// An axis-aligned rectangle [d].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub min: Vec2,
    pub max: Vec2,
}

/// Everything the protocol needs to know of the shape of the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    /// The walls while the pack settles, aperture closed.
    pub closed: Vec<Wall>,
    /// The walls during the discharge, aperture open.
    pub open: Vec<Wall>,
    /// Where disks are placed at the start (disk centres stay inside).
    pub placement: Rect,
    /// The outlets the sensor counts on.
    pub outlets: Vec<Outlet>,
    /// A disk is removed once its centre is this far beyond every exit plane [d].
    pub removal_distance: f64,
    /// The direction the belt moves (unit vector).
    pub belt_direction: Vec2,
}

impl Geometry {
    /// True once a disk at `p` has left the system for good.
    #[inline(always)]
    pub fn is_removed(&self, p: Vec2) -> bool {
        self.outlets
            .iter()
            .any(|e| e.side(p) < -self.removal_distance)
    }

    /// The outlet a disk at `p` has crossed: of the exit lines it is beyond, the one whose span
    /// is nearest (two outlets on one line are told apart by their spans).
    #[inline]
    pub fn crossed_outlet(&self, p: Vec2) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (k, e) in self.outlets.iter().enumerate() {
            if e.side(p) <= 0.0 {
                let d = e.span_distance(p);
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((k, d));
                }
            }
        }
        best.map(|(k, _)| k)
    }
}
