//! The walls the disks touch and the planes the sensor watches, built from primitives.
//!
//! Engines only ever see a list of [`Wall`]s; nothing downstream knows what shape a barrier has.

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

/// A fixed wall of the geometry: an infinite-mass body at rest that disks contact with the
/// shared contact law.
#[derive(Clone, Debug, PartialEq)]
pub enum Wall {
    Segment(Segment),
}

impl Wall {
    /// The point of the wall closest to `p`: all the contact law needs.
    #[inline(always)]
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        match self {
            Wall::Segment(s) => s.closest_point(p),
        }
    }

    /// The distance from `p` to the wall.
    pub fn distance(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm()
    }
}

/// An outlet: disks leave the frame through it, and the sensor records each disk centre that
/// crosses its line from the inside (`inward` side) to the outside.
#[derive(Clone, Debug, PartialEq)]
pub struct ExitPlane {
    pub name: String,
    /// The outlet's extent across the opening.
    pub span: Segment,
    /// Unit normal pointing into the frame.
    pub inward: Vec2,
}

impl ExitPlane {
    /// Signed distance of `p` from the outlet's line: positive inside the frame [d].
    #[inline(always)]
    pub fn side(&self, p: Vec2) -> f64 {
        (p - self.span.a).dot(&self.inward)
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
    pub exits: Vec<ExitPlane>,
    /// A disk is removed once its centre is this far beyond every exit plane [d].
    pub removal_distance: f64,
    /// The direction the belt moves (unit vector).
    pub belt_direction: Vec2,
}

impl Geometry {
    /// True once a disk at `p` has left the system for good.
    #[inline(always)]
    pub fn is_removed(&self, p: Vec2) -> bool {
        self.exits
            .iter()
            .any(|e| e.side(p) < -self.removal_distance)
    }
}
