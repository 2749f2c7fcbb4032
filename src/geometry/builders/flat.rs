//! What the paper leaves unsaid about its barrier: a wall is "an infinite radius and infinite
//! mass disk", so the aperture's edges may be the ends of a line (the `flat` builder), the faces
//! of a barrier of finite thickness with square or round edges, or a row of fixed disks. The
//! `flat` builder makes the first two (a `barrier.thickness` above 0 gives the second), for the
//! ablation of what sets the Beverloo constant k; `disks` makes the third.
//!
//! Conventions, the same for every variant so that A keeps one meaning:
//! - A is the narrowest clear width of the opening (between surfaces), except for a disk-built
//!   barrier with `aperture_between = centres`, where it is the distance between the two edge
//!   disks' centres (the clear opening is then A - the barrier disks' diameter).
//! - The barrier's upstream face is y = 0, as for the line barrier.
//! - The outlet (the sensor's counting line) lies where the disks have left the barrier: its
//!   downstream face y = -thickness for a thick barrier, the line of the disks' centres
//!   y = -d_b/2 (the narrowest place) for a disk-built one. As for every builder, a wall along
//!   the outlet closes it while the pack settles (so a thick barrier's slot fills).

use super::parts::{aperture_outlet, frame_walls, origin, Builder, Built, Origin};
use crate::geometry::config::{Barrier, Edge};
use crate::geometry::error::{range, GeometryError};
use crate::geometry::{Polygon, Wall};
use crate::physics::Vec2;

/// A barrier thicker than this is a channel, not a barrier [d].
const MAX_THICKNESS: f64 = 20.0;

pub struct Flat;

impl Builder for Flat {
    fn check(&self, b: &Barrier, width: f64) -> Result<(), GeometryError> {
        if b.thickness == 0.0 {
            return Ok(());
        }
        range(
            "barrier.thickness",
            b.thickness,
            0.0,
            MAX_THICKNESS.min(width - b.aperture),
            "0 (a line) or (0, min(20, frame.width - barrier.aperture)) d",
        )
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, removal_distance: f64) -> Built {
        if b.thickness > 0.0 {
            thick(b, width, height)
        } else {
            plain(b, width, height, removal_distance)
        }
    }

    fn outlet_key(&self) -> String {
        "barrier.aperture".into()
    }
}

/// The paper's line barrier, [`crate::geometry::flat::build`] unchanged (and the base of
/// `obstacle`).
pub fn plain(b: &Barrier, width: f64, height: f64, removal_distance: f64) -> Built {
    let g = crate::geometry::flat::build(width, b.aperture, height, removal_distance);
    let names = [
        origin("frame.width", "left side wall"),
        origin("frame.width", "right side wall"),
        origin("frame.height", "back wall"),
        origin("barrier.aperture", "barrier left of the aperture"),
        origin("barrier.aperture", "barrier right of the aperture"),
    ];
    let open: Vec<(Wall, Origin)> = g.open.into_iter().zip(names).collect();
    (open, Some(g.closed), g.outlets)
}

/// Facets of a round edge's half-disk: the inscribed polygon's largest distance inside the true
/// circle is r (1 - cos(pi / 2n)), 6e-4 d for a 1 d thick barrier.
const ROUND_EDGE_FACETS: usize = 32;

/// The right-hand block of a thick barrier (x from the aperture to `l`, y in [-t, 0]) as one
/// solid convex polygon, counter-clockwise. One solid shape, not faces meeting at corners: a
/// disk touching a convex corner of separate faces would feel each face's contact there, twice
/// the force of one wall.
fn block(edge: Edge, a: f64, l: f64, t: f64) -> Vec<Vec2> {
    match edge {
        Edge::Square => vec![
            Vec2::new(a, -t),
            Vec2::new(l, -t),
            Vec2::new(l, 0.0),
            Vec2::new(a, 0.0),
        ],
        Edge::Round => {
            let r = 0.5 * t;
            let c = Vec2::new(a + r, -r);
            let mut p = vec![Vec2::new(l, -t), Vec2::new(l, 0.0)];
            p.extend((0..=ROUND_EDGE_FACETS).map(|k| {
                let phi = std::f64::consts::FRAC_PI_2
                    + std::f64::consts::PI * k as f64 / ROUND_EDGE_FACETS as f64;
                c + Vec2::new(phi.cos(), phi.sin()) * r
            }));
            p
        }
    }
}

/// `flat` with `thickness > 0`: on each side a solid block from the aperture's edge to the side
/// wall, y in [-t, 0]; its face at the aperture is flat (`square`: a slot of width A and length
/// t) or a half-disk of diameter t (`round`).
pub fn thick(b: &Barrier, width: f64, height: f64) -> Built {
    let (l, a, t) = (0.5 * width, 0.5 * b.aperture, b.thickness);
    let mut open = frame_walls(l, height, 0.0, 0.0);
    let right = block(b.edge, a, l, t);
    // Mirrored in x, the order turns clockwise: reversed, counter-clockwise again.
    let left: Vec<Vec2> = right.iter().rev().map(|p| Vec2::new(-p.x, p.y)).collect();
    let edge = match b.edge {
        Edge::Square => "square",
        Edge::Round => "round",
    };
    for (points, side) in [(left, "left"), (right, "right")] {
        open.push((
            Wall::Polygon(Polygon { points }),
            origin(
                "barrier.thickness",
                format!("barrier {side} of the aperture ({t} d thick, {edge} edge)"),
            ),
        ));
    }
    // The outlet spans the opening at the downstream face: for a round edge, out to where the
    // block's bottom face begins, so that the wall closing it while the pack settles leaves no
    // gap under the half-disks.
    let half_span = match b.edge {
        Edge::Square => a,
        Edge::Round => a + 0.5 * t,
    };
    (open, None, vec![aperture_outlet(half_span, -t)])
}
