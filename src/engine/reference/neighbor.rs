//! Verlet lists built over a uniform cell grid: every pair closer than the largest pair's reach
//! (twice the largest radius) plus the skin is a candidate, and the lists stay valid until some
//! disk has moved more than skin/2. Building costs O(N) (times the number of disks a cell of that
//! size holds, which grows as (largest / smallest diameter)^2).

use crate::engine::forces::{DiskPair, WallPair};
use crate::engine::state::{self, EngineState, PairHistory, WallHistory};
use crate::engine::Bodies;
use crate::geometry::Wall;
use crate::physics::Vec2;
use std::collections::HashMap;

/// The candidate lists and what is needed to tell when they go stale.
#[derive(Debug, Default)]
pub struct NeighborList {
    pub skin: f64,
    pub disk_pairs: Vec<DiskPair>,
    pub wall_pairs: Vec<WallPair>,
    /// Positions and ids at the last build: staleness, and the ids behind the pair indices.
    anchor: Vec<Vec2>,
    anchor_ids: Vec<u32>,
    /// Scratch of the cell grid, kept to avoid reallocating.
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    cell_of: Vec<u32>,
    cells: CellGrid,
    pub builds: u64,
}

impl NeighborList {
    pub fn new(skin: f64) -> Self {
        NeighborList {
            skin,
            ..Default::default()
        }
    }

    /// True when some disk has moved more than skin/2 since the last build.
    pub fn is_stale(&self, pos: &[Vec2]) -> bool {
        if pos.len() != self.anchor.len() {
            return true;
        }
        let limit2 = 0.25 * self.skin * self.skin;
        pos.iter()
            .zip(&self.anchor)
            .any(|(p, a)| (p - a).norm_squared() > limit2)
    }

    /// Positions at the last build.
    pub fn anchor(&self) -> &[Vec2] {
        &self.anchor
    }

    /// The candidate lists by disk ids, in their order.
    pub fn histories(&self, b: &Bodies) -> (Vec<PairHistory>, Vec<WallHistory>) {
        state::by_id(b, &self.disk_pairs, &self.wall_pairs)
    }

    /// Takes the lists of an exported state as they were (`index`: the index of each id in the
    /// state's bodies), so the next step finds the same candidates in the same order.
    pub fn restore(&mut self, state: &EngineState, index: &HashMap<u32, u32>) {
        (self.disk_pairs, self.wall_pairs) = state::by_index(state, index);
        self.anchor = state.list_anchor.clone();
        self.anchor_ids = state.bodies.id.clone();
    }

    /// Sorts the disks by cell (see [`NeighborList::sort_into_cells`]), then rebuilds the lists,
    /// carrying each pair's shear history across by disk ids (so it survives the reordering).
    /// `keep_wall_history` is false when the walls changed.
    pub fn build(&mut self, b: &mut Bodies, walls: &[Wall], keep_wall_history: bool) {
        self.builds += 1;
        let ids = &self.anchor_ids;
        let old_disk: HashMap<(u32, u32), f64> = self
            .disk_pairs
            .iter()
            .filter(|p| p.zeta != 0.0)
            .map(|p| (ordered(ids[p.i as usize], ids[p.j as usize]), p.zeta))
            .collect();
        let old_wall: HashMap<(u32, u32), f64> = if keep_wall_history {
            self.wall_pairs
                .iter()
                .filter(|p| p.zeta != 0.0)
                .map(|p| ((ids[p.i as usize], p.wall), p.zeta))
                .collect()
        } else {
            HashMap::new()
        };

        self.sort_into_cells(b);
        self.build_disk_pairs(b);
        for p in &mut self.disk_pairs {
            p.zeta = old_disk
                .get(&ordered(b.id[p.i as usize], b.id[p.j as usize]))
                .copied()
                .unwrap_or(0.0);
        }

        self.wall_pairs.clear();
        for (i, &x) in b.pos.iter().enumerate() {
            let reach = b.radius[i] + self.skin;
            for (w, wall) in walls.iter().enumerate() {
                if wall.distance(x) < reach {
                    let zeta = old_wall.get(&(b.id[i], w as u32)).copied().unwrap_or(0.0);
                    self.wall_pairs.push(WallPair {
                        i: i as u32,
                        wall: w as u32,
                        zeta,
                    });
                }
            }
        }

        self.anchor.clear();
        self.anchor.extend_from_slice(&b.pos);
        self.anchor_ids.clear();
        self.anchor_ids.extend_from_slice(&b.id);
    }

    /// Puts the disks into the order of a grid of cells as wide as the largest pair's reach plus
    /// the skin, cell by cell
    /// along the grid's shorter side first, keeping their order inside a cell. Disks that touch
    /// then sit close in memory, so the force pass reads the pairs' states from cache rather
    /// than from anywhere in N disks (which is what made a large N slower per disk).
    fn sort_into_cells(&mut self, b: &mut Bodies) {
        let n = b.len();
        self.cells = CellGrid::around(&b.pos, 2.0 * b.max_radius() + self.skin);
        let cells = self.cells.count();
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        self.cell_of.clear();
        for p in &b.pos {
            let c = self.cells.index(p);
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        let mut fill = self.cell_start.clone();
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            self.cell_items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        b.permute(&self.cell_items);
    }

    /// All pairs i < j closer than the largest pair's reach plus the skin, from the disks sorted
    /// into cells: each disk meets
    /// the later disks of its own cell and those of the four neighbouring cells that come later
    /// in the order, so every pair is found once, with i < j.
    fn build_disk_pairs(&mut self, b: &Bodies) {
        self.disk_pairs.clear();
        let cutoff = 2.0 * b.max_radius() + self.skin;
        let cut2 = cutoff * cutoff;
        let g = self.cells;
        let range = |c: usize| self.cell_start[c] as usize..self.cell_start[c + 1] as usize;
        for c in 0..g.count() {
            let (u, w) = (c / g.fast, c % g.fast);
            let mut later = [usize::MAX; 4];
            if w + 1 < g.fast {
                later[0] = c + 1;
            }
            if u + 1 < g.slow {
                let next = c + g.fast;
                later[1] = if w > 0 { next - 1 } else { usize::MAX };
                later[2] = next;
                later[3] = if w + 1 < g.fast { next + 1 } else { usize::MAX };
            }
            for i in range(c) {
                let xi = b.pos[i];
                let mut add = |j: usize| {
                    if (xi - b.pos[j]).norm_squared() < cut2 {
                        self.disk_pairs.push(DiskPair {
                            i: i as u32,
                            j: j as u32,
                            zeta: 0.0,
                        });
                    }
                };
                (i + 1..range(c).end).for_each(&mut add);
                for &cc in later.iter().filter(|&&cc| cc != usize::MAX) {
                    range(cc).for_each(&mut add);
                }
            }
        }
    }
}

/// A uniform grid of square cells over the disks' bounding box, numbered along its shorter
/// side first (`fast` cells per line, `slow` lines).
#[derive(Clone, Copy, Debug, Default)]
struct CellGrid {
    lo: Vec2,
    width: f64,
    /// Cells along x and y.
    nx: usize,
    ny: usize,
    /// Whether the lines run along y (the grid is wider than tall).
    lines_along_y: bool,
    fast: usize,
    slow: usize,
}

impl CellGrid {
    fn around(pos: &[Vec2], width: f64) -> Self {
        let (mut lo, mut hi) = (Vec2::zeros(), Vec2::zeros());
        if let Some(first) = pos.first() {
            (lo, hi) = (*first, *first);
        }
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let nx = (((hi.x - lo.x) / width).floor() as usize + 1).max(1);
        let ny = (((hi.y - lo.y) / width).floor() as usize + 1).max(1);
        let lines_along_y = nx > ny;
        let (fast, slow) = if lines_along_y { (ny, nx) } else { (nx, ny) };
        CellGrid {
            lo,
            width,
            nx,
            ny,
            lines_along_y,
            fast,
            slow,
        }
    }

    fn count(&self) -> usize {
        self.nx * self.ny
    }

    #[inline]
    fn index(&self, p: &Vec2) -> usize {
        let cx = (((p.x - self.lo.x) / self.width) as usize).min(self.nx - 1);
        let cy = (((p.y - self.lo.y) / self.width) as usize).min(self.ny - 1);
        if self.lines_along_y {
            cx * self.ny + cy
        } else {
            cy * self.nx + cx
        }
    }
}

#[inline]
fn ordered(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::NewDisk;
    use rand::{Rng, SeedableRng};

    #[test]
    fn grid_finds_exactly_the_pairs_a_brute_force_search_finds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let disks: Vec<NewDisk> = (0..400)
            .map(|id| {
                NewDisk::at_rest(
                    id,
                    Vec2::new(rng.random_range(-10.0..10.0), rng.random_range(-3.0..30.0)),
                )
            })
            .collect();
        let mut b = Bodies::new(&disks);
        let mut list = NeighborList::new(0.3);
        list.build(&mut b, &[], true);
        let mut brute = 0;
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                if (b.pos[i] - b.pos[j]).norm() < 1.3 {
                    brute += 1;
                }
            }
        }
        assert_eq!(list.disk_pairs.len(), brute);
    }
}
