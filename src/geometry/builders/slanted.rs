//! `slanted`: the flat barrier turned by `barrier.angle` about the aperture's centre.

use super::parts::{frame_walls, origin, outlet, seg, Builder, Built};
use crate::geometry::config::Barrier;
use crate::geometry::error::range;
use crate::geometry::error::GeometryError;
use crate::physics::Vec2;

pub struct Slanted;

impl Builder for Slanted {
    fn check(&self, b: &Barrier, _width: f64) -> Result<(), GeometryError> {
        range(
            "barrier.angle",
            b.angle,
            -60.0,
            60.0,
            "(-60, 60) degrees from the x axis",
        )
    }

    fn floor(&self, b: &Barrier, width: f64) -> f64 {
        0.5 * width * b.angle.to_radians().tan().abs()
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, _removal_distance: f64) -> Built {
        build_slanted(b, 0.5 * width, height)
    }

    fn outlet_key(&self) -> String {
        "barrier.kind = slanted".into()
    }
}

/// `slanted`: the flat barrier turned by `angle` about the aperture's centre.
fn build_slanted(b: &Barrier, l: f64, h: f64) -> Built {
    let a = 0.5 * b.aperture;
    let t = b.angle.to_radians();
    let dir = Vec2::new(t.cos(), t.sin());
    let (yl, yr) = (-l * t.tan(), l * t.tan());
    let mut open = frame_walls(l, h, yl, yr);
    open.push((
        seg(Vec2::new(-l, yl), -dir * a),
        origin("barrier.angle", "slanted barrier left of the aperture"),
    ));
    open.push((
        seg(dir * a, Vec2::new(l, yr)),
        origin("barrier.angle", "slanted barrier right of the aperture"),
    ));
    let e = outlet("aperture", -dir * a, dir * a, Vec2::new(-t.sin(), t.cos()));
    (open, None, vec![e])
}
