//! `obstacle`: the flat barrier and a circle of `barrier.obstacle_diameter` centred
//! `barrier.obstacle_distance` above the aperture's centre.

use super::parts::{origin, Builder, Built};
use crate::geometry::config::Barrier;
use crate::geometry::error::{range, GeometryError};
use crate::geometry::{Circle, Wall};
use crate::physics::Vec2;

pub struct Obstacle;

impl Builder for Obstacle {
    fn check(&self, b: &Barrier, width: f64) -> Result<(), GeometryError> {
        range(
            "barrier.obstacle_diameter",
            b.obstacle_diameter,
            0.0,
            width,
            "(0, frame.width) d",
        )?;
        range(
            "barrier.obstacle_distance",
            b.obstacle_distance,
            0.0,
            1e6,
            "(0, 1e6) d",
        )
    }

    fn build(&self, b: &Barrier, width: f64, height: f64, removal_distance: f64) -> Built {
        let (mut open, closed, outlets) = super::flat::plain(b, width, height, removal_distance);
        let mut closed = closed.expect("the flat barrier gives its closed walls");
        let c = Wall::Circle(Circle {
            center: Vec2::new(0.0, b.obstacle_distance),
            radius: 0.5 * b.obstacle_diameter,
        });
        closed.push(c.clone());
        let label = format!(
            "obstacle (circle of diameter {} d, centre {} d above the aperture)",
            b.obstacle_diameter, b.obstacle_distance
        );
        open.push((c, origin("barrier.obstacle_diameter", label)));
        (open, Some(closed), outlets)
    }

    fn outlet_key(&self) -> String {
        "barrier.aperture".into()
    }
}
