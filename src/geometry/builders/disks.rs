//! `disks`: the flat barrier built of fixed disks of `barrier.disk_diameter`, touching, their
//! tops on y = 0, with the aperture measured as `barrier.aperture_between` says (the conventions
//! are those of [`super::flat`]'s thick barrier).

use super::parts::{aperture_outlet, frame_walls, origin, Builder, Built};
use crate::files::number;
use crate::geometry::config::{ApertureBetween, Barrier};
use crate::geometry::error::{err, range, GeometryError};
use crate::geometry::{Circle, Wall};
use crate::physics::Vec2;

pub struct Disks;

impl Builder for Disks {
    fn check(&self, b: &Barrier, width: f64) -> Result<(), GeometryError> {
        range(
            "barrier.disk_diameter",
            b.disk_diameter,
            0.0,
            0.5 * (width - b.aperture),
            "(0, (frame.width - barrier.aperture)/2) d",
        )?;
        if b.aperture_between == ApertureBetween::Centres && b.aperture <= b.disk_diameter {
            return err("barrier.aperture", format!("= {}: measured between the edge disks' centres it leaves no opening (barrier.disk_diameter = {} d)", number(b.aperture), number(b.disk_diameter)));
        }
        Ok(())
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, _removal_distance: f64) -> Built {
        disks(b, width, height)
    }

    fn outlet_key(&self) -> String {
        "barrier.aperture".into()
    }
}

/// `disks`: fixed disks of diameter d_b, touching, centres on y = -d_b/2, from each edge of the
/// aperture out to (and past) the side walls, which reach down to the centres so that nothing
/// slips between the last disk and the wall.
pub fn disks(b: &Barrier, width: f64, height: f64) -> Built {
    let (l, r) = (0.5 * width, 0.5 * b.disk_diameter);
    let edge_centre = match b.aperture_between {
        ApertureBetween::Surfaces => 0.5 * b.aperture + r,
        ApertureBetween::Centres => 0.5 * b.aperture,
    };
    let mut open = frame_walls(l, height, -r, -r);
    for side in [-1.0, 1.0] {
        let name = if side < 0.0 { "left" } else { "right" };
        let mut x = edge_centre;
        let mut k = 0;
        while x - r < l {
            let key = if k == 0 {
                "barrier.aperture_between"
            } else {
                "barrier.disk_diameter"
            };
            open.push((
                Wall::Circle(Circle {
                    center: Vec2::new(side * x, -r),
                    radius: r,
                }),
                origin(key, format!("barrier disk {k} {name} of the aperture")),
            ));
            x += 2.0 * r;
            k += 1;
        }
    }
    (open, None, vec![aperture_outlet(edge_centre - r, -r)])
}
