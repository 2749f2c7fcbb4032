//! Seeded random placement of disks without overlaps (random sequential addition on a grid).

use crate::engine::NewDisk;
use crate::geometry::{Rect, Wall};
use crate::physics::{units, Vec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Gap kept between placed disks and from the walls, so that nothing starts in contact [d].
const GAP: f64 = 1e-3;

#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "cannot place disks.count = {asked} disks without overlap in the frame {width:.2} d x {height:.2} d: \
     placed {placed} after {attempts} attempts (random placement fills at most about {capacity} disks there); \
     lower disks.count or frame.placement_fraction, or raise frame.height or frame.width"
)]
pub struct PlacementError {
    pub asked: usize,
    pub placed: usize,
    pub attempts: u64,
    pub width: f64,
    pub height: f64,
    /// The most disks random sequential addition can place in the area (its jamming limit).
    pub capacity: u64,
}

/// The coverage at which random sequential addition of disks jams (Feder 1980; Hinrichsen,
/// Feder and Jossang 1986: 0.547): past it no free spot is left, however long one tries.
const RSA_JAMMING: f64 = 0.547;

/// The most disks a random placement can put into `area` (an upper bound: walls inside the
/// area and its edges take more room).
pub fn capacity(area: Rect) -> u64 {
    let size = area.max - area.min;
    let disk = std::f64::consts::FRAC_PI_4 * (units::DIAMETER + GAP).powi(2);
    let c = RSA_JAMMING * size.x.max(0.0) * size.y.max(0.0) / disk;
    if c.is_finite() {
        c as u64
    } else {
        u64::MAX
    }
}

/// A uniform grid of cells one diameter wide, holding the disks placed so far.
struct Occupancy {
    origin: Vec2,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<Vec2>>,
}

impl Occupancy {
    fn new(area: Rect) -> Self {
        let size = area.max - area.min;
        let nx = (size.x / units::DIAMETER).ceil().max(1.0) as usize;
        let ny = (size.y / units::DIAMETER).ceil().max(1.0) as usize;
        Occupancy {
            origin: area.min,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        }
    }

    fn cell(&self, p: Vec2) -> (usize, usize) {
        let c = (p - self.origin) / units::DIAMETER;
        (
            (c.x.max(0.0) as usize).min(self.nx - 1),
            (c.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    fn is_free(&self, p: Vec2) -> bool {
        let (cx, cy) = self.cell(p);
        let min2 = (units::DIAMETER + GAP) * (units::DIAMETER + GAP);
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            for x in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                if self.cells[y * self.nx + x]
                    .iter()
                    .any(|q| (q - p).norm_squared() < min2)
                {
                    return false;
                }
            }
        }
        true
    }

    fn insert(&mut self, p: Vec2) {
        let (cx, cy) = self.cell(p);
        self.cells[cy * self.nx + cx].push(p);
    }
}

/// Places `count` disks at rest, uniformly at random in `area` without overlaps, clear of every
/// wall. The same seed gives the same placement.
pub fn place(
    count: usize,
    area: Rect,
    walls: &[Wall],
    seed: u64,
) -> Result<Vec<NewDisk>, PlacementError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let inset = units::RADIUS + GAP;
    let (lo, hi) = (area.min.add_scalar(inset), area.max.add_scalar(-inset));
    let size = area.max - area.min;
    let fail = |placed, attempts| PlacementError {
        asked: count,
        placed,
        attempts,
        width: size.x,
        height: size.y,
        capacity: capacity(area),
    };
    // Refused up front: past the jamming limit the attempts below would run out, after minutes.
    if lo.x >= hi.x || lo.y >= hi.y || count as u64 > capacity(area) {
        return Err(fail(0, 0));
    }
    let mut grid = Occupancy::new(area);
    let mut disks = Vec::with_capacity(count);
    let max_attempts = 2000 * count as u64 + 10_000;
    let mut attempts = 0u64;
    while disks.len() < count {
        if attempts >= max_attempts {
            return Err(fail(disks.len(), attempts));
        }
        attempts += 1;
        let p = Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if grid.is_free(p)
            && walls
                .iter()
                .all(|w| w.distance(p) >= inset && !w.contains(p))
        {
            grid.insert(p);
            disks.push(NewDisk {
                id: disks.len() as u32,
                pos: p,
                vel: Vec2::zeros(),
                omega: 0.0,
            });
        }
    }
    Ok(disks)
}

/// Finds a free spot for one more disk in `area` (for the continuous feed), trying a few times.
pub fn free_spot(
    area: Rect,
    walls: &[Wall],
    occupied: &[Vec2],
    rng: &mut ChaCha8Rng,
) -> Option<Vec2> {
    let inset = units::RADIUS + GAP;
    let (lo, hi) = (area.min.add_scalar(inset), area.max.add_scalar(-inset));
    let min2 = (units::DIAMETER + GAP) * (units::DIAMETER + GAP);
    (0..64).find_map(|_| {
        let p = Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        let free = occupied.iter().all(|q| (q - p).norm_squared() >= min2)
            && walls
                .iter()
                .all(|w| w.distance(p) >= inset && !w.contains(p));
        free.then_some(p)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::flat;

    #[test]
    fn placement_has_no_overlaps_and_respects_walls() {
        let g = flat::build(25.0, 8.0, 40.0, 5.0);
        let disks = place(300, g.placement, &g.closed, 3).unwrap();
        for (k, a) in disks.iter().enumerate() {
            assert!(g.closed.iter().all(|w| w.distance(a.pos) > 0.5));
            for b in &disks[k + 1..] {
                assert!((a.pos - b.pos).norm() > 1.0);
            }
        }
    }

    #[test]
    fn overfull_frame_is_refused() {
        let g = flat::build(10.0, 4.0, 5.0, 5.0);
        let err = place(200, g.placement, &g.closed, 1).unwrap_err();
        assert!(err.placed < 200 && err.to_string().contains("disks.count = 200"));
    }
}
