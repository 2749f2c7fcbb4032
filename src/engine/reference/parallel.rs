//! The reference engine's per-disk passes, and its force pass on several threads with the
//! serial pass's result bit for bit.
//!
//! A disk's force is a sum, and a floating-point sum depends on its order. The serial pass
//! (`forces::force_pass`) adds each pair's force to both disks in the order of the pair list,
//! then each disk's wall contacts in the order of the wall list, then the belt. The pair list
//! holds every pair with i < j, in increasing i (the neighbour list's build order).
//!
//! Here the disks are cut into one contiguous range per thread, and a thread takes the pairs
//! whose i is in its range (a contiguous slice of the list). It adds each pair's force straight
//! into the sums of its own disks, in list order: for a disk that only its own range's pairs
//! touch, that is the serial sum, addition for addition. A disk that a pair of an earlier range
//! also touches (j in a later range than i: only near the cuts) is *deferred*: every thread
//! files its contributions to such disks in list order, and after the join they are added range
//! by range, which is list order again. Then each disk, in parallel, adds its wall contacts
//! (their forces computed on one thread: walls touch few disks) and the belt, and is kicked. The
//! same additions in the same order as the serial pass, whatever the number of threads; the
//! threads write disjoint ranges.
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
    radius: &'a [f64],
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
            radius: &b.radius,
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
        let (radius, radius2) = self.radius.split_at(k);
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
            radius,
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
            radius: radius2,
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

/// Each disk's wall pairs in list order, as compressed rows: the wall pairs of disk k are
/// `walls[wall_start[k]..wall_start[k + 1]]`.
#[derive(Debug, Default)]
struct WallIncidence {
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

impl WallIncidence {
    fn update(&mut self, n: usize, list: &NeighborList) {
        if self.of_build == Some(list.builds) && self.wall_start.len() == n + 1 {
            return;
        }
        let walls = &list.wall_pairs;
        let items = || (0..walls.len() as u32).map(move |p| (walls[p as usize].i, p));
        rows(n, items, &mut self.wall_start, &mut self.walls);
        self.of_build = Some(list.builds);
    }
}

/// A pair's force and torque on a deferred disk: (disk, force, torque).
type Filed = (u32, Vec2, f64);

/// The cut of the disks into one range per thread, and the disks near the cuts whose sums are
/// completed after the join.
#[derive(Debug, Default)]
struct Cuts {
    /// Disk ranges: thread k has disks `disks[k]..disks[k + 1]` ...
    disks: Vec<usize>,
    /// ... and the pairs `pairs[k]..pairs[k + 1]` of the list (those with i in its range).
    pairs: Vec<usize>,
    /// Disks a pair of an earlier range touches (a flag per disk, and their list).
    deferred: Vec<bool>,
    deferred_list: Vec<u32>,
    /// (list build, threads, disks) these are of.
    of: Option<(u64, usize, usize)>,
}

impl Cuts {
    fn update(&mut self, n: usize, threads: usize, list: &NeighborList) {
        if self.of == Some((list.builds, threads, n)) {
            return;
        }
        let pairs = &list.disk_pairs;
        debug_assert!(pairs
            .windows(2)
            .all(|w| w[0].i <= w[1].i && w[0].i < w[0].j));
        // Cut where the pairs are shared evenly (the pair forces are most of the pass; the
        // per-disk parts are chunked by disks on their own).
        let np = pairs.len();
        self.disks = (0..=threads)
            .map(|k| match k {
                0 => 0,
                k if k == threads => n,
                k => pairs.get(k * np / threads).map_or(n, |p| p.i as usize),
            })
            .collect();
        self.pairs = self
            .disks
            .iter()
            .map(|&h| pairs.partition_point(|p| (p.i as usize) < h))
            .collect();
        self.deferred.clear();
        self.deferred.resize(n, false);
        self.deferred_list.clear();
        for k in 0..threads {
            for p in &pairs[self.pairs[k]..self.pairs[k + 1]] {
                let j = p.j as usize;
                if j >= self.disks[k + 1] && !self.deferred[j] {
                    self.deferred[j] = true;
                    self.deferred_list.push(p.j);
                }
            }
        }
        self.of = Some((list.builds, threads, n));
    }
}

/// The scratch of the threaded force pass, kept from step to step.
#[derive(Debug, Default)]
pub struct ThreadedPass {
    walls: WallIncidence,
    cuts: Cuts,
    /// Each disk's sum of its pair forces and torques.
    pair_force: Vec<Vec2>,
    pair_torque: Vec<f64>,
    /// Per thread: its contributions to deferred disks, in list order.
    filed: Vec<Vec<Filed>>,
    wall_forces: Vec<PairForce>,
}

impl ThreadedPass {
    /// The pair lists changed without a rebuild (a restored state): the rows are stale.
    pub fn forget_lists(&mut self) {
        self.walls.of_build = None;
        self.cuts.of = None;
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
        self.walls.update(n, list);
        self.cuts.update(n, threads, list);
        let law = &p.contact;
        let bodies: &Bodies = b;
        self.pair_force.resize(n, Vec2::zeros());
        self.pair_torque.resize(n, 0.0);
        self.filed.resize_with(threads, Vec::new);
        // One work item per thread: its disks' sums, its pairs, its filed contributions.
        let cuts = &self.cuts;
        let mut items = Vec::with_capacity(threads);
        let (mut force, mut torque) = (&mut self.pair_force[..], &mut self.pair_torque[..]);
        let mut pairs = &mut list.disk_pairs[..];
        for (k, filed) in self.filed.iter_mut().enumerate() {
            let len = cuts.disks[k + 1] - cuts.disks[k];
            let (f, rest_f) = std::mem::take(&mut force).split_at_mut(len);
            let (t, rest_t) = std::mem::take(&mut torque).split_at_mut(len);
            let (pk, rest_p) =
                std::mem::take(&mut pairs).split_at_mut(cuts.pairs[k + 1] - cuts.pairs[k]);
            (force, torque, pairs) = (rest_f, rest_t, rest_p);
            items.push((cuts.disks[k], f, t, pk, filed));
        }
        let watches: Vec<OverlapWatch> = items
            .into_par_iter()
            .map(|(first, force, torque, pairs, filed)| {
                force.fill(Vec2::zeros());
                torque.fill(0.0);
                filed.clear();
                let end = first + force.len();
                let mut w = OverlapWatch::default();
                let mut add = |x: usize, f: Vec2, t: f64| {
                    if x < end && !cuts.deferred[x] {
                        force[x - first] += f;
                        torque[x - first] += t;
                    } else {
                        filed.push((x as u32, f, t));
                    }
                };
                for pair in pairs.iter_mut() {
                    if let Some((f, overlap)) = forces::disk_pair(law, dt, bodies, pair) {
                        w.see(overlap, pair.i, pair.j, false);
                        add(pair.i as usize, f.on_i, f.torque_i);
                        add(pair.j as usize, -f.on_i, f.torque_j);
                    }
                }
                w
            })
            .collect();
        let watch = watches
            .into_iter()
            .fold(OverlapWatch::default(), OverlapWatch::then);
        // The deferred disks start from zero and take every filed contribution in list order.
        for &d in &self.cuts.deferred_list {
            self.pair_force[d as usize] = Vec2::zeros();
            self.pair_torque[d as usize] = 0.0;
        }
        for filed in &self.filed {
            for &(x, f, t) in filed {
                self.pair_force[x as usize] += f;
                self.pair_torque[x as usize] += t;
            }
        }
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

    /// Sets each disk's force and torque of `run`: its pairs' sum, then its walls', then the
    /// belt's (the serial pass's order).
    fn gather<'a>(&self, run: DiskRun<'a>, p: &EngineParams, dt: f64) -> DiskRun<'a> {
        let inc = &self.walls;
        for k in 0..run.len() {
            let d = run.first + k;
            let (mut f, mut t) = (self.pair_force[d], self.pair_torque[d]);
            for &e in &inc.walls[inc.wall_start[d] as usize..inc.wall_start[d + 1] as usize] {
                let wf = &self.wall_forces[e as usize];
                f += wf.on_i;
                t += wf.torque_i;
            }
            let u = run.vel[k] - p.belt_velocity;
            f += p.belt.force(u, &mut run.belt_zeta[k], dt, run.mass[k]);
            if !p.belt.spin.is_default() {
                t += p.belt.torque(run.omega[k], run.radius[k], run.mass[k]);
            }
            run.force[k] = f;
            run.torque[k] = t;
        }
        run
    }
}
