//! The time-averaged fields at the grid nodes, from the added sums. The mean velocity is the
//! ratio of the averaged momentum and mass densities; the kinetic stress is the averaged
//! sum m v v phi less the mean flow's rho V V, so it holds every fluctuation about the
//! time-averaged flow; the granular temperature is its trace over 2 rho (per unit mass).

use super::probes::{Grid, Probes};
use super::sums::{self, BeltFrame, Sums};
use crate::physics::Vec2;

/// Below this area fraction a node holds too little mass for a velocity [1].
pub const MIN_PHI: f64 = 1e-3;

/// The fields at one node. Velocities and temperature are None where there is no mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub x: f64,
    pub y: f64,
    /// Number density [disks / d^2].
    pub n: f64,
    /// Area fraction [1].
    pub phi: f64,
    /// Mean velocity, momentum over mass density [sqrt(d g)].
    pub v: Option<Vec2>,
    /// Granular temperature [d g].
    pub temperature: Option<f64>,
    /// Kinetic stress xx, xy, yy [m g / d].
    pub kinetic: [f64; 3],
    /// Contact stress xx, xy, yx, yy [m g / d].
    pub contact: [f64; 4],
    /// Fraction of the disks at belt speed (by number, as the sensor's P) [1].
    pub p_at: Option<f64>,
}

impl Node {
    /// Total stress xx, xy, yx, yy (kinetic plus contact) [m g / d].
    pub fn stress(&self) -> [f64; 4] {
        let (k, c) = (self.kinetic, self.contact);
        [k[0] + c[0], k[1] + c[1], k[1] + c[2], k[2] + c[3]]
    }

    /// Speed relative to the belt, in units of the belt speed.
    pub fn relative_speed(&self, belt: &BeltFrame) -> Option<f64> {
        self.v
            .map(|v| (v - belt.direction * belt.speed).norm() / belt.speed)
    }
}

/// The fields at every node of the grid, row by row.
pub fn nodes(grid: &Grid, s: &Sums) -> Vec<Node> {
    (0..grid.len())
        .map(|q| {
            let m = s.mean(q);
            let p = grid.point(q);
            let (n, rho) = (m[sums::N], m[sums::RHO]);
            let phi = rho * super::AREA_PER_MASS;
            let has_mass = phi > MIN_PHI;
            let v = Vec2::new(m[sums::PX], m[sums::PY]) / rho;
            let kinetic = if has_mass {
                [
                    m[sums::KXX] - rho * v.x * v.x,
                    m[sums::KXY] - rho * v.x * v.y,
                    m[sums::KYY] - rho * v.y * v.y,
                ]
            } else {
                [0.0; 3]
            };
            Node {
                x: p.x,
                y: p.y,
                n,
                phi,
                v: has_mass.then_some(v),
                temperature: has_mass.then(|| 0.5 * (kinetic[0] + kinetic[2]) / rho),
                kinetic,
                contact: [m[sums::CXX], m[sums::CXY], m[sums::CYX], m[sums::CYY]],
                p_at: has_mass.then(|| m[sums::AT] / n),
            }
        })
        .collect()
}
