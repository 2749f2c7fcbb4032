//! What the paper leaves unsaid about its barrier: a wall is "an infinite radius and infinite
//! mass disk", so the aperture's edges may be the ends of a line (the `flat` builder), the faces
//! of a barrier of finite thickness with square or round edges, or a row of fixed disks. These
//! builders make the last two, for the ablation of what sets the Beverloo constant k.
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

use super::builders::{frame_walls, origin, outlet, Built, UP};
use super::config::{ApertureBetween, Barrier, Edge};
use super::{Circle, Outlet, Polygon, Wall};
use crate::physics::Vec2;

fn aperture_outlet(half_width: f64, y: f64) -> Outlet {
    outlet(
        "aperture",
        Vec2::new(-half_width, y),
        Vec2::new(half_width, y),
        UP,
    )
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::builders::Origin;
    use crate::geometry::config::BarrierKind;

    fn barrier(json: &str) -> Barrier {
        serde_json::from_str(json).unwrap()
    }

    /// The narrowest clear width of the opening: twice the smallest distance from a point on
    /// the opening's centre line (x = 0, y in `y_range`) to any wall, i.e. the diameter of the
    /// largest disk that passes straight through.
    fn clear_width(open: &[(Wall, Origin)], y_range: (f64, f64)) -> f64 {
        (0..=3000)
            .map(|k| y_range.0 + (y_range.1 - y_range.0) * k as f64 / 3000.0)
            .flat_map(|y| open.iter().map(move |(w, _)| w.distance(Vec2::new(0.0, y))))
            .fold(f64::INFINITY, f64::min)
            * 2.0
    }

    #[test]
    fn every_variant_leaves_the_clear_opening_it_promises() {
        for (json, clear) in [
            (r#"{"aperture": 8, "thickness": 1}"#, 8.0),
            (r#"{"aperture": 8, "thickness": 1, "edge": "round"}"#, 8.0),
            (r#"{"aperture": 8, "kind": "disks"}"#, 8.0),
            (
                r#"{"aperture": 8, "kind": "disks", "aperture_between": "centres"}"#,
                7.0,
            ),
        ] {
            let b = barrier(json);
            let (open, _, outlets) = match b.kind {
                BarrierKind::Disks => disks(&b, 25.0, 40.0),
                _ => thick(&b, 25.0, 40.0),
            };
            let w = clear_width(&open, (-2.0, 1.0));
            assert!((w - clear).abs() < 1e-4, "{json}: clear width {w} d");
            let round = b.edge == Edge::Round;
            let span = if round { clear + b.thickness } else { clear };
            assert!((outlets[0].span.length() - span).abs() < 1e-9, "{json}");
        }
    }

    #[test]
    fn no_gap_a_disk_could_pass_beside_a_disk_built_barrier() {
        // Every width in which the last disk can end relative to the side wall.
        for width in [24.0, 24.3, 24.5, 24.9, 25.0] {
            let b = barrier(r#"{"aperture": 8, "kind": "disks"}"#);
            let (open, _, _) = disks(&b, width, 40.0);
            let l = 0.5 * width;
            // A probe disk of diameter 1 anywhere in the barrier's band beside the aperture
            // overlaps a wall.
            for i in 0..=400 {
                let x = 5.0 + (l - 5.0) * i as f64 / 400.0;
                for y in [-0.5, -0.25, 0.0] {
                    let p = Vec2::new(x, y);
                    let blocked = open
                        .iter()
                        .any(|(w, _)| w.contains(p) || w.distance(p) < 0.5);
                    assert!(blocked, "L = {width}: a disk fits at ({x}, {y})");
                }
            }
        }
    }
}
