//! `double`: a flat barrier with two apertures of width `barrier.aperture`, `barrier.gap`
//! apart.

use super::parts::{frame_walls, origin, outlet, seg, Builder, Built, UP};
use crate::files::number;
use crate::geometry::config::Barrier;
use crate::geometry::error::GeometryError;
use crate::geometry::error::{err, range};
use crate::physics::Vec2;

pub struct Double;

impl Builder for Double {
    fn check(&self, b: &Barrier, width: f64) -> Result<(), GeometryError> {
        range("barrier.gap", b.gap, 0.0, width, "(0, frame.width) d")?;
        if 2.0 * b.aperture + b.gap >= width {
            return err("barrier.gap", format!("= {}: two apertures of barrier.aperture = {} d and the gap need 2 A + gap < frame.width = {} d", number(b.gap), number(b.aperture), number(width)));
        }
        Ok(())
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, _removal_distance: f64) -> Built {
        build_double(b, 0.5 * width, height)
    }

    fn outlet_key(&self) -> String {
        "barrier.gap".into()
    }
}

/// `double`: two apertures of width `aperture` with `gap` of barrier between them.
fn build_double(b: &Barrier, l: f64, h: f64) -> Built {
    let g = 0.5 * b.gap;
    let mut open = frame_walls(l, h, 0.0, 0.0);
    let p = |x: f64| Vec2::new(x, 0.0);
    open.push((
        seg(p(-l), p(-g - b.aperture)),
        origin("barrier.gap", "barrier left of the left aperture"),
    ));
    open.push((
        seg(p(-g), p(g)),
        origin("barrier.gap", "barrier between the apertures"),
    ));
    open.push((
        seg(p(g + b.aperture), p(l)),
        origin("barrier.gap", "barrier right of the right aperture"),
    ));
    let outlets = vec![
        outlet("left", p(-g - b.aperture), p(-g), UP),
        outlet("right", p(g), p(g + b.aperture), UP),
    ];
    (open, None, outlets)
}
