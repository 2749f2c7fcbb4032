//! The reference engine's per-disk passes, and its force pass on several threads with the
//! serial pass's result bit for bit.
//!
//! A disk's force is a sum, and a floating-point sum depends on its order. The serial pass
//! (`forces::force_pass`) adds each pair's force to both disks in the order of the pair list.
//! Here the threads first compute every pair's force into an array of their own (each pair is
//! written by one thread only), then each disk gathers the forces of its pairs in the order of
//! the pair list (its incidence, kept from one list rebuild to the next), then its wall contacts,
//! then the belt: the same additions in the same order as the serial pass, whatever the number
//! of threads and however the work is split. A pair apart contributes +0.0, which changes no sum
//! (an accumulator starting at +0.0 never becomes -0.0 under round-to-nearest).
//!
//! docs/threads.md gives the design for 16 and 64 cores.

use super::neighbor::NeighborList;
use crate::engine::forces::{self, OverlapWatch, PairForce};
use crate::engine::{Bodies, EngineParams};
use crate::geometry::Wall;
use crate::physics::Vec2;
use rayon::prelude::*;

/// The per-disk arrays of a contiguous run of disks, `first` the index of its first disk: what
/// the kicks, the drift and the gather read and write, so that one code serves the whole array
/// (one thread) and its chunks (several).
pub struct DiskRun<'a> {
    first: usize,
    pos: &'a mut [Vec2],
    vel: &'a mut [Vec2],
    omega: &'a mut [f64],
    force: &'a mut [Vec2],
    torque: &'a mut [f64],
    belt_zeta: &'a mut [Vec2],
    mass: &'a [f64],
    inertia: &'a [f64],
}

impl<'a> DiskRun<'a> {
    pub fn whole(b: &'a mut Bodies) -> Self {
        DiskRun {
            first: 0,
            pos: &mut b.pos,
            vel: &mut b.vel,
            omega: &mut b.omega,
            force: &mut b.force,
            torque: &mut b.torque,
            belt_zeta: &mut b.belt_zeta,
            mass: &b.mass,
            inertia: &b.inertia,
        }
    }

    fn len(&self) -> usize {
        self.pos.len()
    }

    fn split_at(self, k: usize) -> (Self, Self) {
        let (pos, pos2) = self.pos.split_at_mut(k);
        let (vel, vel2) = self.vel.split_at_mut(k);
        let (omega, omega2) = self.omega.split_at_mut(k);
        let (force, force2) = self.force.split_at_mut(k);
        let (torque, torque2) = self.torque.split_at_mut(k);
        let (belt_zeta, belt_zeta2) = self.belt_zeta.split_at_mut(k);
        let (mass, mass2) = self.mass.split_at(k);
        let (inertia, inertia2) = self.inertia.split_at(k);
        let head = DiskRun {
            first: self.first,
            pos,
            vel,
            omega,
            force,
            torque,
            belt_zeta,
            mass,
            inertia,
        };
        let tail = DiskRun {
            first: self.first + k,
            pos: pos2,
            vel: vel2,
            omega: omega2,
            force: force2,
            torque: torque2,
            belt_zeta: belt_zeta2,
            mass: mass2,
            inertia: inertia2,
        };
        (head, tail)
    }

    /// Runs of at most `size` disks, in order.
    pub fn chunks(self, size: usize) -> Vec<Self> {
        let mut runs = Vec::new();
        let mut rest = self;
        while rest.len() > size {
            let (head, tail) = rest.split_at(size);
            runs.push(head);
            rest = tail;
        }
        runs.push(rest);
        runs
    }

    /// Half kick of disk k with its force and torque.
    #[inline(always)]
    fn kick(&mut self, k: usize, half_dt: f64) {
        self.vel[k] += self.force[k] * (half_dt / self.mass[k]);
        self.omega[k] += self.torque[k] * (half_dt / self.inertia[k]);
    }

    /// The first half kick and the drift; true when a disk moved more than skin/2 from its
    /// place in `anchor` (the positions of all disks at the last list build; None: the list is
    /// of other disks).
    pub fn kick_drift(mut self, half_dt: f64, dt: f64, anchor: Option<&[Vec2]>, skin: f64) -> bool {
        let limit2 = 0.25 * skin * skin;
        let anchor = anchor.map(|a| &a[self.first..self.first + self.len()]);
        let mut stale = anchor.is_none();
        for k in 0..self.len() {
            self.kick(k, half_dt);
            self.pos[k] += self.vel[k] * dt;
            stale |= anchor.is_some_and(|a| (self.pos[k] - a[k]).norm_squared() > limit2);
        }
        stale
    }

    /// The second half kick; false if a disk's state is not finite.
    pub fn kick_and_check(mut self, half_dt: f64) -> bool {
        (0..self.len()).fold(true, |finite, k| {
            self.kick(k, half_dt);
            finite & self.is_finite(k)
        })
    }

    fn is_finite(&self, k: usize) -> bool {
        let (x, v) = (self.pos[k], self.vel[k]);
        x.x.is_finite()
            && x.y.is_finite()
            && v.x.is_finite()
            && v.y.is_finite()
            && self.omega[k].is_finite()
    }
}

/// Each disk's pairs and wall pairs in list order, as compressed rows: the disk pairs of disk k
/// are `pairs[pair_start[k]..pair_start[k + 1]]`, each 2 p (disk k is pair p's i) or 2 p + 1
/// (its j).
#[derive(Debug, Default)]
struct Incidence {
    pair_start: Vec<u32>,
    pairs: Vec<u32>,
    wall_start: Vec<u32>,
    walls: Vec<u32>,
    /// The list build these rows are of.
    of_build: Option<u64>,
}

/// Rows of `n` disks from (disk, entry) items, each row in the items' order.
fn rows<I: Iterator<Item = (u32, u32)>>(
    n: usize,
    items: impl Fn() -> I,
    start: &mut Vec<u32>,
    entries: &mut Vec<u32>,
) {
    start.clear();
    start.resize(n + 1, 0);
    for (d, _) in items() {
        start[d as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    entries.clear();
    entries.resize(start[n] as usize, 0);
    let mut fill = start.clone();
    for (d, e) in items() {
        entries[fill[d as usize] as usize] = e;
        fill[d as usize] += 1;
    }
}

impl Incidence {
    fn update(&mut self, n: usize, list: &NeighborList) {
        if self.of_build == Some(list.builds) && self.pair_start.len() == n + 1 {
            return;
        }
        let pairs = &list.disk_pairs;
        let items = || {
            (0..pairs.len() as u32).flat_map(move |p| {
                [
                    (pairs[p as usize].i, 2 * p),
                    (pairs[p as usize].j, 2 * p + 1),
                ]
            })
        };
        rows(n, items, &mut self.pair_start, &mut self.pairs);
        let walls = &list.wall_pairs;
        let items = || (0..walls.len() as u32).map(move |p| (walls[p as usize].i, p));
        rows(n, items, &mut self.wall_start, &mut self.walls);
        self.of_build = Some(list.builds);
    }
}

/// The scratch of the threaded force pass, kept from step to step.
#[derive(Debug, Default)]
pub struct ThreadedPass {
    incidence: Incidence,
    pair_forces: Vec<PairForce>,
    wall_forces: Vec<PairForce>,
}

impl ThreadedPass {
    /// The pair lists changed without a rebuild (a restored state): the rows are stale.
    pub fn forget_lists(&mut self) {
        self.incidence.of_build = None;
    }

    /// The force pass and the second half kick on `threads` threads (of the current pool);
    /// returns the pass's overlap watch and whether every disk's state is finite.
    #[allow(clippy::too_many_arguments)]
    pub fn forces_and_kick(
        &mut self,
        p: &EngineParams,
        dt: f64,
        half_dt: f64,
        b: &mut Bodies,
        walls: &[Wall],
        list: &mut NeighborList,
        threads: usize,
    ) -> (OverlapWatch, bool) {
        let n = b.len();
        self.incidence.update(n, list);
        let law = &p.contact;
        let bodies: &Bodies = b;
        let np = list.disk_pairs.len();
        self.pair_forces.resize(np, PairForce::default());
        let watch = list
            .disk_pairs
            .par_iter_mut()
            .zip(self.pair_forces.par_iter_mut())
            .with_min_len((np / (4 * threads)).max(1))
            .fold(OverlapWatch::default, |mut w, (pair, out)| {
                *out = match forces::disk_pair(law, dt, bodies, pair) {
                    Some((f, overlap)) => {
                        w.see(overlap, pair.i, pair.j, false);
                        f
                    }
                    None => PairForce::default(),
                };
                w
            })
            .reduce(OverlapWatch::default, OverlapWatch::then);
        // Walls touch few disks: one thread.
        let mut wall_watch = OverlapWatch::default();
        self.wall_forces.clear();
        for pair in list.wall_pairs.iter_mut() {
            let f = match forces::wall_pair(law, dt, bodies, walls, pair) {
                Some((f, overlap, _)) => {
                    wall_watch.see(overlap, pair.i, pair.wall, true);
                    f
                }
                None => PairForce::default(),
            };
            self.wall_forces.push(f);
        }
        let finite = DiskRun::whole(b)
            .chunks((n / (4 * threads)).max(1))
            .into_par_iter()
            .map(|run| self.gather(run, p, dt).kick_and_check(half_dt))
            .reduce(|| true, |a, b| a & b);
        (watch.then(wall_watch), finite)
    }

    /// Sets each disk's force and torque of `run`: its pairs' in list order, its walls', the
    /// belt's (the serial pass's order).
    fn gather<'a>(&self, run: DiskRun<'a>, p: &EngineParams, dt: f64) -> DiskRun<'a> {
        let inc = &self.incidence;
        for k in 0..run.len() {
            let d = run.first + k;
            let (mut f, mut t) = (Vec2::zeros(), 0.0);
            for &e in &inc.pairs[inc.pair_start[d] as usize..inc.pair_start[d + 1] as usize] {
                let pf = &self.pair_forces[(e >> 1) as usize];
                if e & 1 == 0 {
                    f += pf.on_i;
                    t += pf.torque_i;
                } else {
                    f -= pf.on_i;
                    t += pf.torque_j;
                }
            }
            for &e in &inc.walls[inc.wall_start[d] as usize..inc.wall_start[d + 1] as usize] {
                let wf = &self.wall_forces[e as usize];
                f += wf.on_i;
                t += wf.torque_i;
            }
            let u = run.vel[k] - p.belt_velocity;
            f += p.belt.force(u, &mut run.belt_zeta[k], dt, run.mass[k]);
            run.force[k] = f;
            run.torque[k] = t;
        }
        run
    }
}
