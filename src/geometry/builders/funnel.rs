//! `funnel`: two straight walls from the aperture's edges up to the side walls, at
//! `barrier.half_angle` from the belt direction (90: flat).

use super::parts::{frame_walls, origin, outlet, seg, Builder, Built, UP};
use crate::geometry::config::Barrier;
use crate::geometry::error::range;
use crate::geometry::error::GeometryError;
use crate::physics::Vec2;

/// Height of the funnel walls' upper ends above the aperture [d].
fn funnel_height(width: f64, aperture: f64, half_angle_deg: f64) -> f64 {
    let t = half_angle_deg.to_radians();
    if half_angle_deg >= 90.0 {
        0.0
    } else {
        0.5 * (width - aperture) / t.tan()
    }
}

pub struct Funnel;

impl Builder for Funnel {
    fn check(&self, b: &Barrier, _width: f64) -> Result<(), GeometryError> {
        range(
            "barrier.half_angle",
            b.half_angle,
            0.0,
            90.0 + 1e-9,
            "(0, 90] degrees from the belt direction (90: flat)",
        )
    }

    fn floor(&self, b: &Barrier, width: f64) -> f64 {
        funnel_height(width, b.aperture, b.half_angle)
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, _removal_distance: f64) -> Built {
        build_funnel(b, 0.5 * width, height, self.floor(b, width))
    }

    fn outlet_key(&self) -> String {
        "barrier.kind = funnel".into()
    }
}

/// `funnel`: two walls from the aperture's edges up to the side walls at height `hf`.
fn build_funnel(b: &Barrier, l: f64, h: f64, hf: f64) -> Built {
    let a = 0.5 * b.aperture;
    let mut open = frame_walls(l, h, hf, hf);
    open.push((
        seg(Vec2::new(-l, hf), Vec2::new(-a, 0.0)),
        origin("barrier.half_angle", "left funnel wall"),
    ));
    open.push((
        seg(Vec2::new(a, 0.0), Vec2::new(l, hf)),
        origin("barrier.half_angle", "right funnel wall"),
    ));
    let e = outlet("aperture", Vec2::new(-a, 0.0), Vec2::new(a, 0.0), UP);
    (open, None, vec![e])
}
