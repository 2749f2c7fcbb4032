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

    /// Rebuilds the lists, carrying each pair's shear history across by disk ids (so it survives
    /// the reordering that removal causes). `keep_wall_history` is false when the walls changed.
    pub fn build(&mut self, b: &Bodies, walls: &[Wall], keep_wall_history: bool) {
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

    /// All pairs i < j closer than the largest pair's reach plus the skin, found through a grid of
    /// cells at least that wide.
    fn build_disk_pairs(&mut self, b: &Bodies) {
        self.disk_pairs.clear();
        let n = b.len();
        if n < 2 {
            return;
        }
        let cutoff = 2.0 * b.max_radius() + self.skin;
        let (mut lo, mut hi) = (b.pos[0], b.pos[0]);
        for p in &b.pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let nx = (((hi.x - lo.x) / cutoff).floor() as usize + 1).max(1);
        let ny = (((hi.y - lo.y) / cutoff).floor() as usize + 1).max(1);
        let cell = |p: &Vec2| -> usize {
            let cx = (((p.x - lo.x) / cutoff) as usize).min(nx - 1);
            let cy = (((p.y - lo.y) / cutoff) as usize).min(ny - 1);
            cy * nx + cx
        };
        // Counting sort of the disks into cells.
        self.cell_start.clear();
        self.cell_start.resize(nx * ny + 1, 0);
        self.cell_of.clear();
        for p in &b.pos {
            let c = cell(p);
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..nx * ny {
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
        let cut2 = cutoff * cutoff;
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            let (cx, cy) = ((c % nx) as isize, (c / nx) as isize);
            for dy in -1..=1isize {
                let y = cy + dy;
                if y < 0 || y >= ny as isize {
                    continue;
                }
                for dx in -1..=1isize {
                    let x = cx + dx;
                    if x < 0 || x >= nx as isize {
                        continue;
                    }
                    let cc = y as usize * nx + x as usize;
                    for &j in &self.cell_items
                        [self.cell_start[cc] as usize..self.cell_start[cc + 1] as usize]
                    {
                        if (j as usize) > i && (b.pos[i] - b.pos[j as usize]).norm_squared() < cut2
                        {
                            self.disk_pairs.push(DiskPair {
                                i: i as u32,
                                j,
                                zeta: 0.0,
                            });
                        }
                    }
                }
            }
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
        let b = Bodies::new(&disks);
        let mut list = NeighborList::new(0.3);
        list.build(&b, &[], true);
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
