//! `custom`: only the side walls and the back wall; the barrier is `barrier.extra`, the
//! outlets `barrier.outlets`.

use super::parts::{frame_walls, primitive_walls, Builder, Built};
use crate::geometry::config::{Barrier, Primitive};
use crate::geometry::error::{err, GeometryError};

pub struct Custom;

impl Builder for Custom {
    fn check(&self, b: &Barrier, _width: f64) -> Result<(), GeometryError> {
        if b.outlets.as_ref().is_none_or(|e| e.is_empty()) {
            return err("barrier.outlets", "no way out: barrier.kind = custom needs at least one outlet in barrier.outlets ([{\"name\", \"from\", \"to\"}])");
        }
        Ok(())
    }

    fn floor(&self, b: &Barrier, _width: f64) -> f64 {
        b.extra
            .iter()
            .filter(|p| {
                matches!(
                    p,
                    Primitive::Segment { .. } | Primitive::Polyline { .. } | Primitive::Arc { .. }
                )
            })
            .flat_map(primitive_walls)
            .flat_map(|w| w.outline(1e-3))
            .map(|p| p.y)
            .fold(0.0, f64::max)
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, _removal_distance: f64) -> Built {
        build_custom(b, 0.5 * width, height)
    }

    fn outlet_key(&self) -> String {
        "barrier.kind = custom".into()
    }
}

/// `custom`: the frame only, its side walls down to the lowest point of the `extra` walls.
fn build_custom(b: &Barrier, l: f64, h: f64) -> Built {
    let bottom = b
        .extra
        .iter()
        .flat_map(primitive_walls)
        .flat_map(|w| w.outline(1e-3))
        .map(|p| p.y)
        .fold(0.0, f64::min);
    (frame_walls(l, h, bottom, bottom), None, Vec::new())
}
