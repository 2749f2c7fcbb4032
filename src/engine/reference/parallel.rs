//! The reference engine's per-disk passes, and its step on several threads with the serial
//! step's result bit for bit.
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
//! files its contributions to such disks in list order, and once all pairs are done the thread
//! that owns a deferred disk adds them range by range, which is list order again. The wall list
//! is in disk order too, so each thread also computes the wall forces of its own disks. Then
//! each disk adds its wall contacts (in the wall list's order) and the belt, and is kicked. The
//! same additions in the same order as the serial pass, whatever the number of threads; the
//! threads write disjoint ranges.
//!
//! The whole step is one parallel region (`rayon::broadcast`: thread k keeps range k from the
//! first half kick to the second), its phases separated by a barrier that spins before it
//! sleeps: kick and drift | pairs and walls | deferred sums, gather and kick. Three regions per
//! step with rayon's sleeping workers cost 15 to 20 % of a step at 20 000 disks on this VM
//! (docs/threads.md). The threads share raw pointers into the arrays, each phase writing
//! disjoint parts ([`StepShared`]).
//!
//! docs/threads.md gives the design for 16 and 64 cores.

use super::neighbor::NeighborList;
use crate::engine::forces::{self, OverlapWatch, PairForce};
use crate::engine::{Bodies, EngineParams};
use crate::geometry::Wall;
use crate::physics::Vec2;

/// The per-disk arrays of a contiguous run of disks, `first` the index of its first disk: what
/// the kicks, the drift and the gather read and write, so that one code serves the whole array
/// (one thread) and each thread's range (several).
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

    #[inline(always)]
    fn len(&self) -> usize {
        self.pos.len()
    }

    /// The run of disks `start..end` from the arrays' base pointers.
    ///
    /// # Safety
    /// The pointers are of live arrays of at least `end` disks, and no other reference to
    /// these disks' entries is used while the run lives.
    unsafe fn from_raw(base: &RawArrays, start: usize, end: usize) -> DiskRun<'a> {
        let len = end - start;
        use std::slice::{from_raw_parts, from_raw_parts_mut};
        DiskRun {
            first: start,
            pos: from_raw_parts_mut(base.pos.add(start), len),
            vel: from_raw_parts_mut(base.vel.add(start), len),
            omega: from_raw_parts_mut(base.omega.add(start), len),
            force: from_raw_parts_mut(base.force.add(start), len),
            torque: from_raw_parts_mut(base.torque.add(start), len),
            belt_zeta: from_raw_parts_mut(base.belt_zeta.add(start), len),
            mass: from_raw_parts(base.mass.add(start), len),
            inertia: from_raw_parts(base.inertia.add(start), len),
            radius: from_raw_parts(base.radius.add(start), len),
        }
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
    pub fn kick_drift(self, half_dt: f64, dt: f64, anchor: Option<&[Vec2]>, skin: f64) -> bool {
        kick_drift(self, half_dt, dt, anchor, skin)
    }

    /// The second half kick; false if a disk's state is not finite.
    pub fn kick_and_check(self, half_dt: f64) -> bool {
        kick_and_check(self, half_dt)
    }

    /// The run with every array cut to the length of its positions (they are of one length
    /// already): the loops' index checks then reduce to the one on the positions, which the
    /// loop bound proves.
    #[inline(always)]
    fn equal_lengths(self) -> Self {
        let n = self.len();
        DiskRun {
            first: self.first,
            pos: &mut self.pos[..n],
            vel: &mut self.vel[..n],
            omega: &mut self.omega[..n],
            force: &mut self.force[..n],
            torque: &mut self.torque[..n],
            belt_zeta: &mut self.belt_zeta[..n],
            mass: &self.mass[..n],
            inertia: &self.inertia[..n],
            radius: &self.radius[..n],
        }
    }

    #[inline(always)]
    fn is_finite(&self, k: usize) -> bool {
        let (x, v) = (self.pos[k], self.vel[k]);
        x.x.is_finite()
            && x.y.is_finite()
            && v.x.is_finite()
            && v.y.is_finite()
            && self.omega[k].is_finite()
    }
}

crate::dispatched! {
    /// [`DiskRun::kick_drift`], compiled for each instruction set.
    fn kick_drift(
        run: DiskRun<'_>,
        half_dt: f64,
        dt: f64,
        anchor: Option<&[Vec2]>,
        skin: f64,
    ) -> bool {
        let mut run = run.equal_lengths();
        let limit2 = 0.25 * skin * skin;
        let anchor = anchor.map(|a| &a[run.first..run.first + run.len()]);
        let mut stale = anchor.is_none();
        for k in 0..run.len() {
            run.kick(k, half_dt);
            run.pos[k] += run.vel[k] * dt;
            stale |= anchor.is_some_and(|a| (run.pos[k] - a[k]).norm_squared() > limit2);
        }
        stale
    }
}

crate::dispatched! {
    /// [`DiskRun::kick_and_check`], compiled for each instruction set.
    fn kick_and_check(run: DiskRun<'_>, half_dt: f64) -> bool {
        let mut run = run.equal_lengths();
        // A plain loop, not `fold`: a closure's `fold` was compiled once, outside both copies
        // (perf showed it apart from `kick_and_check::avx2`), so the kick ran baseline code.
        let mut finite = true;
        for k in 0..run.len() {
            run.kick(k, half_dt);
            finite &= run.is_finite(k);
        }
        finite
    }
}

/// The per-disk arrays' base pointers, taken once on the calling thread, so that the threads of
/// one step can each make a run of their own disks (see `ThreadedPass::step`).
struct RawArrays {
    pos: *mut Vec2,
    vel: *mut Vec2,
    omega: *mut f64,
    force: *mut Vec2,
    torque: *mut f64,
    belt_zeta: *mut Vec2,
    mass: *const f64,
    inertia: *const f64,
    radius: *const f64,
}

impl RawArrays {
    fn of(b: &mut Bodies) -> Self {
        RawArrays {
            pos: b.pos.as_mut_ptr(),
            vel: b.vel.as_mut_ptr(),
            omega: b.omega.as_mut_ptr(),
            force: b.force.as_mut_ptr(),
            torque: b.torque.as_mut_ptr(),
            belt_zeta: b.belt_zeta.as_mut_ptr(),
            mass: b.mass.as_ptr(),
            inertia: b.inertia.as_ptr(),
            radius: b.radius.as_ptr(),
        }
    }
}

/// A barrier for the threads of one step that spins before it sleeps: a sleeping thread on
/// this VM takes tens of microseconds to wake, a large part of a step, while the phases it
/// separates end within tens of microseconds of each other when every thread has a core (at
/// 20 000 disks on two threads the pair phases differ by about 3 %, some 15 us of a step's
/// 500). When the cores are shared with other work (a partner thread descheduled), it yields the
/// core between rounds of the spin, so a partner waiting for this core runs at once (three
/// threads on two cores, 150 disks: 20.9 s -> 1.35 s for the same run; with a core per thread
/// B/A 1.003 at 2000 disks and 0.994 at 20 000, best of 10 and 6), and sleeps on a condition
/// variable after the spin instead of burning the core its partner needs.
struct StepBarrier {
    arrived: std::sync::atomic::AtomicUsize,
    generation: std::sync::atomic::AtomicUsize,
    threads: usize,
    lock: std::sync::Mutex<()>,
    woken: std::sync::Condvar,
}

/// How long a thread spins at the barrier before it sleeps. A 1000-hint spin (about 20 us)
/// slept at most barriers of a 20 000-disk step on two threads and lost 14 % of the rate
/// against a spin long enough never to sleep (docs/threads.md).
const BARRIER_SPIN: std::time::Duration = std::time::Duration::from_micros(200);

impl StepBarrier {
    fn new(threads: usize) -> Self {
        StepBarrier {
            arrived: 0.into(),
            generation: 0.into(),
            threads,
            lock: std::sync::Mutex::new(()),
            woken: std::sync::Condvar::new(),
        }
    }

    fn wait(&self) {
        use std::sync::atomic::Ordering::{AcqRel, Acquire, Relaxed, Release};
        let generation = self.generation.load(Acquire);
        if self.arrived.fetch_add(1, AcqRel) + 1 == self.threads {
            self.arrived.store(0, Relaxed);
            let _guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.generation.fetch_add(1, Release);
            self.woken.notify_all();
            return;
        }
        let start = std::time::Instant::now();
        loop {
            for _ in 0..64 {
                if self.generation.load(Acquire) != generation {
                    return;
                }
                std::hint::spin_loop();
            }
            std::thread::yield_now();
            if start.elapsed() > BARRIER_SPIN {
                break;
            }
        }
        let mut guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        while self.generation.load(Acquire) == generation {
            guard = self.woken.wait(guard).unwrap_or_else(|e| e.into_inner());
        }
    }
}

/// Everything the threads of one step share, as raw pointers: each phase writes disjoint parts,
/// and the phases are separated by the barrier.
struct StepShared<'s> {
    bodies: *const Bodies,
    arrays: RawArrays,
    pairs: *mut crate::engine::forces::DiskPair,
    filed: *mut Vec<Filed>,
    wall_pairs: *mut crate::engine::forces::WallPair,
    wall_pair_count: usize,
    wall_forces: *mut PairForce,
    cuts: &'s Cuts,
    walls: &'s [Wall],
    p: &'s EngineParams,
    barrier: StepBarrier,
    /// When the step's first half kick and drift run in the same region: the list's anchor,
    /// its skin, and whether a disk found it stale.
    drift: Option<(&'s [Vec2], f64)>,
    stale: std::sync::atomic::AtomicBool,
}

// SAFETY: the pointers are used by phase, each thread on its own part (see the step's body).
unsafe impl Sync for StepShared<'_> {}

/// A pair's force and torque on a deferred disk: (disk, force, torque).
type Filed = (u32, Vec2, f64);

/// The cut of the disks into one range per thread, and the disks near the cuts whose sums are
/// completed after the join.
#[derive(Debug, Default)]
struct Cuts {
    /// Disk ranges: thread k has disks `disks[k]..disks[k + 1]` ...
    disks: Vec<usize>,
    /// ... and the pairs `pairs[k]..pairs[k + 1]` of the list (those with i in its range), and
    /// the wall pairs `walls[k]..walls[k + 1]` of the wall list (in disk order too).
    pairs: Vec<usize>,
    walls: Vec<usize>,
    /// Disks a pair of an earlier range touches (a flag per disk).
    deferred: Vec<bool>,
    /// Per range, the pairs (relative to its first) `clean[k].0..clean[k].1` that touch only
    /// disks of the range that are not deferred.
    clean: Vec<(usize, usize)>,
    /// (list build, threads, disks) these are of.
    of: Option<(u64, usize, usize)>,
}

impl Cuts {
    fn update(&mut self, n: usize, threads: usize, list: &NeighborList) {
        if self.of == Some((list.builds, threads, n)) {
            return;
        }
        let pairs = &list.disk_pairs;
        // The ranges below are slices of the lists: both must be in disk order (the build's).
        assert!(
            pairs
                .windows(2)
                .all(|w| w[0].i <= w[1].i && w[0].i < w[0].j),
            "the pair list is not in the build's order"
        );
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
        let wall_pairs = &list.wall_pairs;
        assert!(
            wall_pairs.windows(2).all(|w| w[0].i <= w[1].i),
            "the wall list is not in disk order"
        );
        self.walls = self
            .disks
            .iter()
            .map(|&h| wall_pairs.partition_point(|p| (p.i as usize) < h))
            .collect();
        self.deferred.clear();
        self.deferred.resize(n, false);
        for k in 0..threads {
            for p in &pairs[self.pairs[k]..self.pairs[k + 1]] {
                let j = p.j as usize;
                if j >= self.disks[k + 1] && !self.deferred[j] {
                    self.deferred[j] = true;
                }
            }
        }
        self.clean = (0..threads)
            .map(|k| {
                let end = self.disks[k + 1];
                let range = &pairs[self.pairs[k]..self.pairs[k + 1]];
                let shared = |p: &crate::engine::forces::DiskPair| {
                    let (i, j) = (p.i as usize, p.j as usize);
                    self.deferred[i] || j >= end || self.deferred[j]
                };
                let half = range.len() / 2;
                let c0 = range[..half].iter().rposition(shared).map_or(0, |x| x + 1);
                let c1 = range[half..]
                    .iter()
                    .position(shared)
                    .map_or(range.len(), |x| half + x);
                (c0, c1)
            })
            .collect();
        self.of = Some((list.builds, threads, n));
    }
}

/// The scratch of the threaded force pass, kept from step to step.
#[derive(Debug, Default)]
pub struct ThreadedPass {
    cuts: Cuts,
    /// Per thread: its contributions to deferred disks, in list order.
    filed: Vec<Vec<Filed>>,
    wall_forces: Vec<PairForce>,
}

impl ThreadedPass {
    /// The pair lists changed without a rebuild (a restored state): the cuts are stale.
    pub fn forget_lists(&mut self) {
        self.cuts.of = None;
    }

    /// The force pass and the second half kick on `threads` threads of the current pool (after
    /// a list rebuild); the pass's overlap watch and whether every disk's state is finite.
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
        self.broadcast(p, dt, half_dt, b, walls, list, threads, false)
            .expect("no drift, no staleness")
    }

    /// The whole step but the list rebuild in one parallel region: the first half kick and
    /// drift of each thread's range first; None when the list went stale (the kick and drift are
    /// done: rebuild, then `forces_and_kick`), or when the list is of other disks (nothing done).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        p: &EngineParams,
        dt: f64,
        b: &mut Bodies,
        walls: &[Wall],
        list: &mut NeighborList,
        threads: usize,
    ) -> Option<(OverlapWatch, bool)> {
        self.broadcast(p, dt, 0.5 * dt, b, walls, list, threads, true)
    }

    #[allow(clippy::too_many_arguments)]
    fn broadcast(
        &mut self,
        p: &EngineParams,
        dt: f64,
        half_dt: f64,
        b: &mut Bodies,
        walls: &[Wall],
        list: &mut NeighborList,
        threads: usize,
        drift: bool,
    ) -> Option<(OverlapWatch, bool)> {
        let n = b.len();
        if drift && list.anchor().len() != n {
            return None;
        }
        self.cuts.update(n, threads, list);
        self.filed.resize_with(threads, Vec::new);
        self.wall_forces
            .resize(list.wall_pairs.len(), PairForce::default());
        // The raw pointers first: the anchor's shared borrow of the list then lasts the step.
        let pairs = list.disk_pairs.as_mut_ptr();
        let wall_pair_count = list.wall_pairs.len();
        let wall_pairs = list.wall_pairs.as_mut_ptr();
        let skin = list.skin;
        let anchor: &[Vec2] = list.anchor();
        let shared = StepShared {
            arrays: RawArrays::of(b),
            bodies: b as *const Bodies,
            pairs,
            filed: self.filed.as_mut_ptr(),
            wall_pair_count,
            wall_pairs,
            wall_forces: self.wall_forces.as_mut_ptr(),
            cuts: &self.cuts,
            walls,
            p,
            barrier: StepBarrier::new(threads),
            drift: drift.then_some((anchor, skin)),
            stale: false.into(),
        };
        let results: Vec<Option<(OverlapWatch, OverlapWatch, bool)>> = rayon::broadcast(|ctx| {
            let k = ctx.index();
            if k >= threads {
                return None;
            }
            // SAFETY: phase by phase, each thread touches its own parts; see StepShared.
            unsafe { broadcast_step(&shared, k, threads, dt, half_dt) }
        });
        if shared.stale.load(std::sync::atomic::Ordering::Acquire) {
            return None;
        }
        let mut watch = OverlapWatch::default();
        let mut wall_watch = OverlapWatch::default();
        let mut finite = true;
        for (w, ww, f) in results.into_iter().flatten() {
            watch = watch.then(w);
            wall_watch = wall_watch.then(ww);
            finite &= f;
        }
        Some((watch.then(wall_watch), finite))
    }
}

/// A thread's range of disks, for the pairs near its ends.
struct Range<'a> {
    first: usize,
    end: usize,
    deferred: &'a [bool],
}

impl Range<'_> {
    /// Adds the forces of `pairs` (of this range's disks, in list order) into the range's own
    /// sums, and files those of deferred disks. As in the serial pass, disk i's sums ride in
    /// registers over the run of its pairs (none of the run's pairs touches them otherwise),
    /// unless i is deferred: then each contribution is filed, in list order.
    #[allow(clippy::too_many_arguments)]
    fn pairs_filing(
        &self,
        law: &crate::physics::ContactLaw,
        dt: f64,
        states: &forces::DiskStates,
        pairs: &mut [crate::engine::forces::DiskPair],
        force: &mut [Vec2],
        torque: &mut [f64],
        filed: &mut Vec<Filed>,
        w: &mut OverlapWatch,
    ) {
        let Some(head) = pairs.first() else {
            return;
        };
        let (first, end) = (self.first, self.end);
        let mut run = head.i as usize;
        let mut run_local = !self.deferred[run];
        let (mut force_i, mut torque_i) = (force[run - first], torque[run - first]);
        let mut disk_i = states.disk(run);
        for pair in pairs.iter_mut() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            if i != run {
                if run_local {
                    force[run - first] = force_i;
                    torque[run - first] = torque_i;
                }
                run = i;
                run_local = !self.deferred[i];
                (force_i, torque_i) = (force[i - first], torque[i - first]);
                disk_i = states.disk(i);
            }
            let disk_j = states.disk(j);
            if let Some((f, overlap)) =
                forces::pair_force(law, dt, &disk_i, &disk_j, &mut pair.zeta)
            {
                w.see(overlap, pair.i, pair.j, false);
                if run_local {
                    force_i += f.on_i;
                    torque_i += f.torque_i;
                } else {
                    filed.push((pair.i, f.on_i, f.torque_i));
                }
                if j < end && !self.deferred[j] {
                    force[j - first] -= f.on_i;
                    torque[j - first] += f.torque_j;
                } else {
                    filed.push((pair.j, -f.on_i, f.torque_j));
                }
            }
        }
        if run_local {
            force[run - first] = force_i;
            torque[run - first] = torque_i;
        }
    }
}

/// Phase 1's wall contacts of range `k` (the wall list is in disk order too), their forces kept
/// per entry for phase 2.
///
/// # Safety
/// As [`broadcast_step`]: only thread `k` touches range `k`'s entries of the wall lists.
unsafe fn range_walls(sh: &StepShared, k: usize, dt: f64) -> OverlapWatch {
    let (cuts, law, bodies) = (sh.cuts, &sh.p.contact, &*sh.bodies);
    let wall_pairs = std::slice::from_raw_parts_mut(
        sh.wall_pairs.add(cuts.walls[k]),
        cuts.walls[k + 1] - cuts.walls[k],
    );
    let wall_forces = std::slice::from_raw_parts_mut(
        sh.wall_forces.add(cuts.walls[k]),
        cuts.walls[k + 1] - cuts.walls[k],
    );
    let mut wall_watch = OverlapWatch::default();
    for (pair, wf) in wall_pairs.iter_mut().zip(wall_forces.iter_mut()) {
        *wf = match forces::wall_pair(law, dt, bodies, sh.walls, pair) {
            Some((f, overlap, _)) => {
                wall_watch.see(overlap, pair.i, pair.wall, true);
                f
            }
            None => PairForce::default(),
        };
    }
    wall_watch
}

/// One thread's part of a threaded step: (its pair watch, its wall watch, whether its disks
/// are finite).
///
/// # Safety
/// Called once per thread k < threads in one broadcast, with `threads` >= 2.
unsafe fn broadcast_step(
    sh: &StepShared,
    k: usize,
    threads: usize,
    dt: f64,
    half_dt: f64,
) -> Option<(OverlapWatch, OverlapWatch, bool)> {
    let cuts = sh.cuts;
    let law = &sh.p.contact;
    let (first, end) = (cuts.disks[k], cuts.disks[k + 1]);
    // Phase 0 (with the drift): this range's first half kick and drift, and the staleness.
    if let Some((anchor, skin)) = sh.drift {
        let run = DiskRun::from_raw(&sh.arrays, first, end);
        if run.kick_drift(half_dt, dt, Some(anchor), skin) {
            sh.stale.store(true, std::sync::atomic::Ordering::Release);
        }
        sh.barrier.wait();
        if sh.stale.load(std::sync::atomic::Ordering::Acquire) {
            return None;
        }
    }
    // Phase 1: this range's pairs, into this range's sums or filed.
    let bodies: &Bodies = &*sh.bodies;
    // The sums go straight into the range's own force and torque entries: a disk of another
    // range is deferred by definition, so no thread writes outside its range.
    let force = std::slice::from_raw_parts_mut(sh.arrays.force.add(first), end - first);
    let torque = std::slice::from_raw_parts_mut(sh.arrays.torque.add(first), end - first);
    let pairs = std::slice::from_raw_parts_mut(
        sh.pairs.add(cuts.pairs[k]),
        cuts.pairs[k + 1] - cuts.pairs[k],
    );
    let filed = &mut *sh.filed.add(k);
    force.fill(Vec2::zeros());
    torque.fill(0.0);
    filed.clear();
    let mut w = OverlapWatch::default();
    let states = forces::DiskStates::of(bodies);
    // The pairs that touch a deferred disk or one of a later range lie near the range's ends;
    // those between (`cuts.clean`) take the serial pass's loop.
    let (c0, c1) = cuts.clean[k];
    let (head, rest) = pairs.split_at_mut(c0);
    let (clean, tail) = rest.split_at_mut(c1 - c0);
    let range = Range {
        first,
        end,
        deferred: &cuts.deferred,
    };
    range.pairs_filing(law, dt, &states, head, force, torque, filed, &mut w);
    let sums = forces::PairSums {
        force: &mut *force,
        torque: &mut *torque,
        first,
    };
    forces::pair_sums_unlogged(law, dt, &states, clean, sums, &mut w);
    range.pairs_filing(law, dt, &states, tail, force, torque, filed, &mut w);
    let wall_watch = range_walls(sh, k, dt);
    sh.barrier.wait();
    // Phase 2: this range's deferred disks complete their sums from every thread's filings,
    // range by range (list order); then this range's disks gather their forces and are kicked.
    let run = DiskRun::from_raw(&sh.arrays, first, end);
    for t in 0..threads {
        for &(x, f, tq) in (*sh.filed.add(t)).iter() {
            let x = x as usize;
            if (first..end).contains(&x) {
                run.force[x - first] += f;
                run.torque[x - first] += tq;
            }
        }
    }
    // The range's wall contacts in the wall list's order (it is in disk order), then the belt
    // in a loop of its own, as in the serial pass: inside one per-disk loop with the walls, the
    // belt's divisions and square root did not overlap from disk to disk (that phase took 0.26-
    // 0.28 of the pair phase's CPU time, this one 0.21-0.25; docs/threads.md, 2026-12-17, the Zen 3
    // machine).
    let wall_forces = std::slice::from_raw_parts(sh.wall_forces, sh.wall_pair_count);
    let wall_pairs = std::slice::from_raw_parts(sh.wall_pairs, sh.wall_pair_count);
    for e in cuts.walls[k]..cuts.walls[k + 1] {
        let i = wall_pairs[e].i as usize - first;
        run.force[i] += wall_forces[e].on_i;
        run.torque[i] += wall_forces[e].torque_i;
    }
    let p = sh.p;
    let disks = forces::BeltDisks {
        force: &mut *run.force,
        torque: &mut *run.torque,
        belt_zeta: &mut *run.belt_zeta,
        vel: &*run.vel,
        omega: &*run.omega,
        radius: run.radius,
        mass: run.mass,
    };
    forces::belt_of(&p.belt, p.belt_velocity, dt, disks);
    let finite = run.kick_and_check(half_dt);
    Some((w, wall_watch, finite))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::NewDisk;

    /// The clean ranges are what lets the serial loop run inside the threaded step: a pair in
    /// one that touched a deferred disk or a later range's would be summed into the wrong place
    /// (or out of the range's sums). Every pair outside them must be one the filing loop handles,
    /// which any pair is; the test is that none inside is shared, and that the ranges are not
    /// empty on a pile (else the serial loop would never run there).
    #[test]
    fn clean_ranges_hold_only_pairs_of_their_own_undeferred_disks() {
        // A triangular lattice of touching disks, 60 wide and 40 deep.
        let disks: Vec<NewDisk> = (0..2400u32)
            .map(|id| {
                let (row, col) = ((id / 60) as f64, (id % 60) as f64);
                let x = col + 0.5 * (row as u32 % 2) as f64;
                NewDisk::at_rest(id, Vec2::new(x, row * 0.9))
            })
            .collect();
        let mut b = Bodies::new(&disks);
        let mut list = NeighborList::new(0.3);
        list.build(&mut b, &[], false);
        for threads in [2, 3, 5] {
            let mut cuts = Cuts::default();
            cuts.update(b.len(), threads, &list);
            for k in 0..threads {
                let (c0, c1) = cuts.clean[k];
                let end = cuts.disks[k + 1];
                let range = &list.disk_pairs[cuts.pairs[k]..cuts.pairs[k + 1]];
                assert!(c0 < c1, "{threads} threads, range {k}: no clean pairs");
                for p in &range[c0..c1] {
                    let (i, j) = (p.i as usize, p.j as usize);
                    assert!(!cuts.deferred[i] && !cuts.deferred[j] && j < end, "{p:?}");
                }
            }
        }
    }
}
