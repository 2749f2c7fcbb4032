//! The pieces every barrier builder builds with: the frame's walls, outlets, the origin of each
//! wall (for messages and drawings), the free-form primitives, and the [`Builder`] trait itself.

use crate::geometry::config::{Barrier, Primitive};
use crate::geometry::error::GeometryError;
use crate::geometry::{Arc, Circle, Outlet, Polygon, Segment, Wall};
use crate::physics::Vec2;

/// Where a wall came from: the config key that made it and a readable name.
#[derive(Clone, Debug, PartialEq)]
pub struct Origin {
    pub key: String,
    pub label: String,
}

/// What a builder makes: the open walls with their origins, the closed walls when they are not
/// "open + a segment across each outlet", and the outlets.
pub type Built = (Vec<(Wall, Origin)>, Option<Vec<Wall>>, Vec<Outlet>);

/// One barrier builder (`barrier.kind`): its parameters' checks, where disks may be placed above
/// it, and the walls and outlets it makes. A new builder is one file implementing this and one
/// line in [`super::builder`] (with its `BarrierKind` variant).
pub trait Builder: Sync {
    /// Checks this builder's own parameters (the `barrier` keys it reads).
    fn check(&self, b: &Barrier, width: f64) -> Result<(), GeometryError>;
    /// The lowest y at which disks may be placed: above every barrier wall [d].
    fn floor(&self, _b: &Barrier, _width: f64) -> f64 {
        0.0
    }
    /// The walls (with their origins), the closed walls when they are not "open + a segment
    /// across each outlet", and the outlets, in a frame of inner width `width` whose back wall is
    /// `height` above the barrier plane.
    fn build(&self, b: &Barrier, width: f64, height: f64, removal_distance: f64) -> Built;
    /// The config key the builder's outlets are attributed to.
    fn outlet_key(&self) -> String;
}

pub fn v(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

pub fn seg(a: Vec2, b: Vec2) -> Wall {
    Wall::Segment(Segment { a, b })
}

pub fn origin(key: &str, label: impl Into<String>) -> Origin {
    Origin {
        key: key.into(),
        label: label.into(),
    }
}

/// The side walls (from their bottoms `left_bottom`, `right_bottom` up to `h`) and the back wall.
pub fn frame_walls(l: f64, h: f64, left_bottom: f64, right_bottom: f64) -> Vec<(Wall, Origin)> {
    vec![
        (
            seg(Vec2::new(-l, left_bottom), Vec2::new(-l, h)),
            origin("frame.width", "left side wall"),
        ),
        (
            seg(Vec2::new(l, right_bottom), Vec2::new(l, h)),
            origin("frame.width", "right side wall"),
        ),
        (
            seg(Vec2::new(-l, h), Vec2::new(l, h)),
            origin("frame.height", "back wall"),
        ),
    ]
}

pub fn outlet(name: &str, from: Vec2, to: Vec2, inward: Vec2) -> Outlet {
    Outlet {
        name: name.into(),
        span: Segment { a: from, b: to },
        inward,
    }
}

pub const UP: Vec2 = Vec2::new(0.0, 1.0);

/// The outlet across an aperture of half-width `half_width` at height `y`.
pub fn aperture_outlet(half_width: f64, y: f64) -> Outlet {
    outlet(
        "aperture",
        Vec2::new(-half_width, y),
        Vec2::new(half_width, y),
        UP,
    )
}

/// The walls a free-form primitive makes.
pub fn primitive_walls(p: &Primitive) -> Vec<Wall> {
    match p {
        Primitive::Segment { from, to, .. } => vec![seg(v(*from), v(*to))],
        Primitive::Polyline { points, .. } => {
            points.windows(2).map(|w| seg(v(w[0]), v(w[1]))).collect()
        }
        Primitive::Arc {
            center,
            radius,
            start,
            end,
            ..
        } => vec![Wall::Arc(Arc {
            center: v(*center),
            radius: *radius,
            start: start.to_radians(),
            sweep: arc_sweep(*start, *end).to_radians(),
        })],
        Primitive::Circle { center, radius, .. } => vec![Wall::Circle(Circle {
            center: v(*center),
            radius: *radius,
        })],
        Primitive::Polygon { points, .. } => {
            let mut pts: Vec<Vec2> = points.iter().map(|p| v(*p)).collect();
            if signed_area(&pts) < 0.0 {
                pts.reverse();
            }
            vec![Wall::Polygon(Polygon { points: pts })]
        }
    }
}

/// Counter-clockwise sweep from `start` to `end` [degrees], in [0, 360] (0 only if equal).
pub fn arc_sweep(start: f64, end: f64) -> f64 {
    let d = end - start;
    if d > 0.0 && d <= 360.0 {
        d
    } else {
        d.rem_euclid(360.0)
    }
}

/// The signed area of a polygon (positive counter-clockwise).
pub fn signed_area(p: &[Vec2]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|k| crate::geometry::cross(p[k], p[(k + 1) % n]))
        .sum::<f64>()
        * 0.5
}
