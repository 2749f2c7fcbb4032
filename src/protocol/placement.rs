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
    "cannot place disks.count = {asked} disks{sizes} without overlap in the frame {width:.2} d x {height:.2} d: \
     placed {placed} after {attempts} attempts (random placement fills at most about {capacity} such disks there); \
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
    /// The diameters, in words (empty for disks of diameter d).
    pub sizes: String,
}

/// The coverage at which random sequential addition of disks jams (Feder 1980; Hinrichsen,
/// Feder and Jossang 1986: 0.547): past it no free spot is left, however long one tries.
/// (Disks of several sizes jam a little later, so for them it is a safe bound.)
const RSA_JAMMING: f64 = 0.547;

/// The area a disk of this diameter takes in the placement, its gap included [d^2].
fn footprint(diameter: f64) -> f64 {
    std::f64::consts::FRAC_PI_4 * (diameter + GAP).powi(2)
}

/// The most disks of diameter d a random placement can put into `area` (an upper bound: walls
/// inside the area and its edges take more room).
pub fn capacity(area: Rect) -> u64 {
    capacity_of(area, footprint(units::DIAMETER))
}

/// The most disks of mean footprint `disk` [d^2] random sequential addition places in `area`.
fn capacity_of(area: Rect, disk: f64) -> u64 {
    let size = area.max - area.min;
    let c = RSA_JAMMING * size.x.max(0.0) * size.y.max(0.0) / disk;
    if c.is_finite() {
        c as u64
    } else {
        u64::MAX
    }
}

/// A uniform grid of cells as wide as the largest disk, holding the disks placed so far.
struct Occupancy {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<(Vec2, f64)>>,
}

impl Occupancy {
    fn new(area: Rect, largest: f64) -> Self {
        let size = area.max - area.min;
        let nx = (size.x / largest).ceil().max(1.0) as usize;
        let ny = (size.y / largest).ceil().max(1.0) as usize;
        Occupancy {
            origin: area.min,
            cell: largest,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        }
    }

    fn cell(&self, p: Vec2) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        (
            (c.x.max(0.0) as usize).min(self.nx - 1),
            (c.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    /// No placed disk within `r + r_other + GAP` of `p` (any overlap is within one cell).
    fn is_free(&self, p: Vec2, r: f64) -> bool {
        let (cx, cy) = self.cell(p);
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            for x in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                if self.cells[y * self.nx + x]
                    .iter()
                    .any(|(q, rq)| !apart(p, r, *q, *rq))
                {
                    return false;
                }
            }
        }
        true
    }

    fn insert(&mut self, p: Vec2, r: f64) {
        let (cx, cy) = self.cell(p);
        self.cells[cy * self.nx + cx].push((p, r));
    }
}

/// Two disks at least `GAP` apart.
#[inline]
fn apart(p: Vec2, r: f64, q: Vec2, rq: f64) -> bool {
    let min = r + rq + GAP;
    (q - p).norm_squared() >= min * min
}

/// A point uniformly at random where a disk of radius `r` clears the edges of `area` by the gap.
fn random_point(area: Rect, r: f64, rng: &mut ChaCha8Rng) -> Vec2 {
    let inset = r + GAP;
    let (lo, hi) = (area.min.add_scalar(inset), area.max.add_scalar(-inset));
    Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y))
}

/// A disk of radius `r` at `p` clears every wall by the gap.
fn clear_of_walls(p: Vec2, r: f64, walls: &[Wall]) -> bool {
    walls
        .iter()
        .all(|w| w.distance(p) >= r + GAP && !w.contains(p))
}

/// Places disks of these diameters [d] at rest, uniformly at random in `area` without overlaps,
/// clear of every wall, the larger first (random sequential addition jams far later that way:
/// a large disk finds no hole among many small ones). Ids follow the order of placement. The
/// same seed gives the same placement.
pub fn place(
    diameters: &[f64],
    area: Rect,
    walls: &[Wall],
    seed: u64,
) -> Result<Vec<NewDisk>, PlacementError> {
    let placed = place_watched(diameters, area, walls, seed, None)?;
    Ok(placed.expect("nothing asks an unwatched placement to stop"))
}

/// Disks placed between two looks at the stop request: a look costs an atomic load, a
/// thousand disks well under a millisecond.
const PLACED_PER_LOOK: usize = 1024;

/// [`place`], stopping early (None) once `stop` holds a signal: placing millions of disks takes
/// seconds, and a SIGINT must not wait for it.
pub fn place_watched(
    diameters: &[f64],
    area: Rect,
    walls: &[Wall],
    seed: u64,
    stop: Option<&std::sync::atomic::AtomicUsize>,
) -> Result<Option<Vec<NewDisk>>, PlacementError> {
    let stopped = || stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed) != 0);
    let count = diameters.len();
    let mut sorted = diameters.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let largest = sorted.first().copied().unwrap_or(units::DIAMETER);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let size = area.max - area.min;
    let mean_footprint = sorted.iter().map(|&d| footprint(d)).sum::<f64>() / count.max(1) as f64;
    let capacity = if sorted.iter().all(|&d| d == units::DIAMETER) {
        capacity(area)
    } else {
        capacity_of(area, mean_footprint)
    };
    let sizes = if sorted.iter().all(|&d| d == units::DIAMETER) {
        String::new()
    } else {
        format!(
            " (diameters {} to {} d)",
            crate::files::number(*sorted.last().unwrap()),
            crate::files::number(largest)
        )
    };
    let fail = |placed, attempts| PlacementError {
        asked: count,
        placed,
        attempts,
        width: size.x,
        height: size.y,
        capacity,
        sizes: sizes.clone(),
    };
    let inset = 0.5 * largest + GAP;
    // Refused up front: past the jamming limit the attempts below would run out, after minutes.
    if 2.0 * inset >= size.x || 2.0 * inset >= size.y || count as u64 > capacity {
        return Err(fail(0, 0));
    }
    let mut grid = Occupancy::new(area, largest);
    let mut disks = Vec::with_capacity(count);
    let max_attempts = 2000 * count as u64 + 10_000;
    let mut attempts = 0u64;
    for &d in &sorted {
        if disks.len() % PLACED_PER_LOOK == 0 && stopped() {
            return Ok(None);
        }
        let r = 0.5 * d;
        loop {
            if attempts >= max_attempts {
                return Err(fail(disks.len(), attempts));
            }
            attempts += 1;
            let p = random_point(area, r, &mut rng);
            if grid.is_free(p, r) && clear_of_walls(p, r, walls) {
                grid.insert(p, r);
                disks.push(NewDisk {
                    radius: r,
                    ..NewDisk::at_rest(disks.len() as u32, p)
                });
                break;
            }
        }
    }
    Ok(Some(disks))
}

/// Finds a free spot for one more disk of radius `r` in `area` among `occupied` (for the
/// continuous feed), trying a few times.
pub fn free_spot(
    area: Rect,
    walls: &[Wall],
    occupied: &crate::engine::Bodies,
    r: f64,
    rng: &mut ChaCha8Rng,
) -> Option<Vec2> {
    let room = area.max - area.min;
    if room.x <= 2.0 * (r + GAP) || room.y <= 2.0 * (r + GAP) {
        return None;
    }
    (0..64).find_map(|_| {
        let p = random_point(area, r, rng);
        let free = (0..occupied.len()).all(|k| apart(p, r, occupied.pos[k], occupied.radius[k]))
            && clear_of_walls(p, r, walls);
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
        let disks = place(&[1.0; 300], g.placement, &g.closed, 3).unwrap();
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
        let err = place(&[1.0; 200], g.placement, &g.closed, 1).unwrap_err();
        assert!(err.placed < 200 && err.to_string().contains("disks.count = 200"));
    }
}
