//! The paper's geometry: a rectangular frame of inner width L with side walls along the belt
//! motion, a flat barrier along y = 0 with one centred aperture x in [-A/2, A/2], and a back wall
//! far enough that the random placement fits. The belt moves along -y.

use super::{Geometry, Outlet, Rect, Segment, Wall};
use crate::physics::Vec2;

/// Builds the flat barrier geometry. `height` is the distance from the barrier to the back wall.
pub fn build(width: f64, aperture: f64, height: f64, removal_distance: f64) -> Geometry {
    let (l, a, h) = (0.5 * width, 0.5 * aperture, height);
    let frame = [
        Wall::Segment(Segment::new((-l, 0.0), (-l, h))),
        Wall::Segment(Segment::new((l, 0.0), (l, h))),
        Wall::Segment(Segment::new((-l, h), (l, h))),
    ];
    let mut closed = frame.to_vec();
    closed.push(Wall::Segment(Segment::new((-l, 0.0), (l, 0.0))));
    let mut open = frame.to_vec();
    open.push(Wall::Segment(Segment::new((-l, 0.0), (-a, 0.0))));
    open.push(Wall::Segment(Segment::new((a, 0.0), (l, 0.0))));
    Geometry {
        closed,
        open,
        placement: Rect {
            min: Vec2::new(-l, 0.0),
            max: Vec2::new(l, h),
        },
        outlets: vec![Outlet {
            name: "aperture".into(),
            span: Segment::new((-a, 0.0), (a, 0.0)),
            inward: Vec2::new(0.0, 1.0),
        }],
        removal_distance,
        belt_direction: Vec2::new(0.0, -1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aperture_is_a_gap_of_width_a_in_the_barrier() {
        let g = build(25.0, 8.0, 50.0, 5.0);
        let barrier_len: f64 = g.open[3..]
            .iter()
            .map(|w| match w {
                Wall::Segment(s) => s.length(),
                _ => unreachable!("the flat builder makes segments only"),
            })
            .sum();
        assert!((barrier_len - 17.0).abs() < 1e-12);
        // A disk at the aperture centre touches no wall; one beside it touches the barrier.
        let centre = Vec2::new(0.0, 0.4);
        assert!(g.open.iter().all(|w| w.distance(centre) > 0.5));
        assert!(g.open.iter().any(|w| w.distance(Vec2::new(5.0, 0.4)) < 0.5));
    }
}
