//! The detachment line above each outlet: going inward from the counting line, the height h(x)
//! where the disks' speed relative to the belt first exceeds a fraction of the belt speed. Below
//! it the disks are carried at (nearly) belt speed; above it they are held back by the pile:
//! the belt's analogue of the silo's free-fall arch.

use super::probes::Grid;
use crate::geometry::Outlet;
use serde::Serialize;

/// One point of a detachment curve [d].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Height {
    /// Coordinate along the span from its centre [d].
    pub s: f64,
    /// Height above the counting line; None where the threshold is never reached.
    pub h: Option<f64>,
}

/// The detachment curve over the span, at the grid spacing, from the node field `rel`
/// (|v - v_belt| / v, None where there is no mass), searched up to `reach` inward.
pub fn curve(
    grid: &Grid,
    rel: &[Option<f64>],
    exit: &Outlet,
    threshold: f64,
    reach: f64,
) -> Vec<Height> {
    let h = grid.spacing;
    let half = 0.5 * exit.span.length();
    let along = (exit.span.b - exit.span.a).normalize();
    let centre = 0.5 * (exit.span.a + exit.span.b);
    let k = (half / h).floor() as i64;
    (-k..=k)
        .map(|i| {
            let s = i as f64 * h;
            let base = centre + along * s;
            let mut prev: Option<(f64, f64)> = None;
            let mut found = None;
            let steps = (reach / h).ceil() as usize;
            for j in 0..=steps {
                let y = j as f64 * h;
                let Some(r) = grid.interpolate(rel, base + exit.inward * y) else {
                    continue;
                };
                if r > threshold {
                    found = Some(match prev {
                        Some((y0, r0)) => y0 + (threshold - r0) / (r - r0) * (y - y0),
                        None => y,
                    });
                    break;
                }
                prev = Some((y, r));
            }
            Height { s, h: found }
        })
        .collect()
}
