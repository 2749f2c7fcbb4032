//! The shared force pass: given the candidate pairs an engine found, applies the contact law to
//! each and the belt law to every disk, accumulating forces and torques into [`Bodies`].
//!
//! A candidate pair carries its shear history; the history is reset to zero whenever the pair is
//! found apart, so a contact that ends forgets it and a new one starts from zero.

use super::{Bodies, EngineParams, SimError};
use crate::geometry::Wall;
use crate::physics::{contact, BeltLaw, ContactLaw, Vec2};

/// A candidate disk–disk contact (indices into [`Bodies`]) with its shear displacement [d].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskPair {
    pub i: u32,
    pub j: u32,
    pub zeta: f64,
}

/// A candidate disk–wall contact with its shear displacement [d].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallPair {
    pub i: u32,
    pub wall: u32,
    pub zeta: f64,
}

/// The largest overlap seen in a force pass, and where.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OverlapWatch {
    pub max: f64,
    pub i: u32,
    /// The partner: a disk index, or a wall index when `with_wall`.
    pub partner: u32,
    pub with_wall: bool,
    /// Contacts with positive overlap.
    pub contacts: usize,
}

impl OverlapWatch {
    #[inline(always)]
    pub fn see(&mut self, overlap: f64, i: u32, partner: u32, with_wall: bool) {
        self.contacts += 1;
        if overlap > self.max {
            *self = OverlapWatch {
                max: overlap,
                i,
                partner,
                with_wall,
                contacts: self.contacts,
            };
        }
    }

    /// The watch over this pass's contacts followed by `later`'s: the same as one watch over
    /// both in that order (the first of equal largest overlaps is kept).
    pub fn then(self, later: OverlapWatch) -> OverlapWatch {
        let contacts = self.contacts + later.contacts;
        let first = if later.max > self.max { later } else { self };
        OverlapWatch { contacts, ..first }
    }

    /// An error if the largest overlap exceeds `bound`.
    pub fn check(&self, bound: f64, bodies: &Bodies, step: u64, time: f64) -> Result<(), SimError> {
        if self.max > bound {
            let partner = if self.with_wall {
                format!("wall {}", self.partner)
            } else {
                format!("disk {}", bodies.id[self.partner as usize])
            };
            return Err(SimError::Overlap {
                step,
                time,
                id: bodies.id[self.i as usize],
                partner,
                overlap: self.max,
                bound,
            });
        }
        Ok(())
    }
}

/// One contact of a recorded force pass, for measurements such as the contact stress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// Centre of disk i at the force pass [d].
    pub pos: Vec2,
    /// Branch vector from the partner (a disk centre, or the contact point on a wall) to the
    /// centre of disk i [d].
    pub branch: Vec2,
    /// The contact force on disk i [m g].
    pub force: Vec2,
    pub with_wall: bool,
}

/// The contacts of the last force pass, kept only while recording is on: a measurement turns
/// it on for the steps it samples, so an unsampled step pays one predictable branch per contact.
/// (A cell, so that turning it on needs no mutable access to the engine's report.)
#[derive(Clone, Debug, Default)]
pub struct ContactLog {
    pub recording: std::cell::Cell<bool>,
    pub contacts: Vec<ContactRecord>,
}

impl ContactLog {
    /// Empties the log at the start of a force pass (nothing to do while not recording).
    #[inline(always)]
    pub fn start_pass(&mut self) {
        if self.recording.get() || !self.contacts.is_empty() {
            self.contacts.clear();
        }
    }

    #[inline(always)]
    pub(super) fn see(&mut self, pos: Vec2, branch: Vec2, force: Vec2, with_wall: bool) {
        if self.recording.get() {
            self.contacts.push(ContactRecord {
                pos,
                branch,
                force,
                with_wall,
            });
        }
    }
}

/// The force pass of one step: clears the forces, then adds the contact law over the disk–disk
/// and disk–wall candidates and the belt law on every disk. Returns the pass's overlap watch
/// (largest overlap, contacts); `log` keeps the contacts while it records.
pub fn force_pass(
    p: &EngineParams,
    dt: f64,
    b: &mut Bodies,
    walls: &[Wall],
    disk_pairs: &mut [DiskPair],
    wall_pairs: &mut [WallPair],
    log: &mut ContactLog,
) -> OverlapWatch {
    let mut watch = OverlapWatch::default();
    clear(b);
    log.start_pass();
    disk_disk(&p.contact, dt, b, disk_pairs, &mut watch, log);
    disk_wall(&p.contact, dt, b, walls, wall_pairs, &mut watch, log);
    belt(&p.belt, p.belt_velocity, dt, b);
    watch
}

/// Sets every force and torque to zero.
pub fn clear(b: &mut Bodies) {
    b.force.iter_mut().for_each(|f| *f = Vec2::zeros());
    b.torque.iter_mut().for_each(|t| *t = 0.0);
}

/// The force of one disk–disk contact on disk i, and its torque on each disk.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairForce {
    /// On disk i; disk j gets its opposite [m g].
    pub on_i: Vec2,
    /// Torques on disk i and disk j [m g d].
    pub torque_i: f64,
    pub torque_j: f64,
}

/// What the contact law reads of the disks, as slices of one length: a pair then needs one
/// bounds check on its two indices (the rest are proved by it), not one per array read.
#[derive(Clone, Copy)]
pub struct DiskStates<'a> {
    pos: &'a [Vec2],
    vel: &'a [Vec2],
    omega: &'a [f64],
    radius: &'a [f64],
    mass: &'a [f64],
}

impl<'a> DiskStates<'a> {
    pub fn of(b: &'a Bodies) -> Self {
        let n = b.pos.len();
        DiskStates {
            pos: &b.pos[..n],
            vel: &b.vel[..n],
            omega: &b.omega[..n],
            radius: &b.radius[..n],
            mass: &b.mass[..n],
        }
    }
}

/// What the contact law reads of one disk.
#[derive(Clone, Copy, Debug)]
pub struct DiskState {
    pub pos: Vec2,
    pub vel: Vec2,
    pub omega: f64,
    pub radius: f64,
    pub mass: f64,
}

impl DiskStates<'_> {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Disk i's centre [d].
    #[inline(always)]
    pub fn pos(&self, i: usize) -> Vec2 {
        self.pos[i]
    }

    /// Disk i's state; `i` must be below the number of disks.
    #[inline(always)]
    pub fn disk(&self, i: usize) -> DiskState {
        DiskState {
            pos: self.pos[i],
            vel: self.vel[i],
            omega: self.omega[i],
            radius: self.radius[i],
            mass: self.mass[i],
        }
    }
}

/// The contact law on one disk–disk candidate, with the pair's shear history `zeta`: its force
/// and overlap [d], or `None` when the disks are apart (and the history is reset).
#[inline(always)]
pub fn pair_force(
    law: &ContactLaw,
    dt: f64,
    di: &DiskState,
    dj: &DiskState,
    zeta: &mut f64,
) -> Option<(PairForce, f64)> {
    let (ri, rj) = (di.radius, dj.radius);
    match contact::disk_disk(di.pos, dj.pos, di.vel, dj.vel, di.omega, dj.omega, ri, rj) {
        None => {
            *zeta = 0.0;
            None
        }
        Some(k) => {
            let f = law.between(di.mass, dj.mass).force(&k, zeta, dt);
            let on_i = f.on_i(&k).into();
            let (torque_i, torque_j) = (f.torque(ri), f.torque(rj));
            Some((
                PairForce {
                    on_i,
                    torque_i,
                    torque_j,
                },
                k.overlap,
            ))
        }
    }
}

/// The contact law on one disk–wall candidate: the force on the disk (its torque in
/// `torque_i`), the overlap [d] and the wall's closest point, or `None` apart (history reset).
#[inline(always)]
pub fn wall_pair(
    law: &ContactLaw,
    dt: f64,
    b: &Bodies,
    walls: &[Wall],
    p: &mut WallPair,
) -> Option<(PairForce, f64, Vec2)> {
    let i = p.i as usize;
    let r = b.radius[i];
    let closest = walls[p.wall as usize].closest_point(b.pos[i]);
    match contact::disk_wall(b.pos[i], b.vel[i], b.omega[i], r, closest) {
        None => {
            p.zeta = 0.0;
            None
        }
        Some(k) => {
            let f = law.against_wall(b.mass[i]).force(&k, &mut p.zeta, dt);
            let (on_i, torque_i) = (f.on_i(&k).into(), f.torque(r));
            Some((
                PairForce {
                    on_i,
                    torque_i,
                    torque_j: 0.0,
                },
                k.overlap,
                closest,
            ))
        }
    }
}

crate::dispatched! {
    /// Adds the contact forces of the disk–disk candidates.
    pub fn disk_disk(
        law: &ContactLaw,
        dt: f64,
        b: &mut Bodies,
        pairs: &mut [DiskPair],
        watch: &mut OverlapWatch,
        log: &mut ContactLog,
    ) {
        // The recording test is taken out of the loop: an unsampled pass has no branch per contact.
        if log.recording.get() {
            disk_disk_logged::<true>(law, dt, b, pairs, watch, log)
        } else {
            disk_disk_logged::<false>(law, dt, b, pairs, watch, log)
        }
    }
}

/// [`disk_disk`] with the contact log on (`LOG`) or off; inlined into both of its copies.
#[inline(always)]
fn disk_disk_logged<const LOG: bool>(
    law: &ContactLaw,
    dt: f64,
    b: &mut Bodies,
    pairs: &mut [DiskPair],
    watch: &mut OverlapWatch,
    log: &mut ContactLog,
) {
    // The fields borrowed apart, every one cut to n (see `DiskStates`).
    let n = b.pos.len();
    let states = DiskStates {
        pos: &b.pos[..n],
        vel: &b.vel[..n],
        omega: &b.omega[..n],
        radius: &b.radius[..n],
        mass: &b.mass[..n],
    };
    let sums = PairSums {
        force: &mut b.force[..n],
        torque: &mut b.torque[..n],
        first: 0,
    };
    pair_pass::<LOG>(law, dt, &states, pairs, sums, watch, log);
}

crate::dispatched! {
    /// [`pair_sums`] without the contact log, as a function of its own: the threaded step calls
    /// it, and inlined into that step's larger body the loop ran 10 % slower than here.
    #[inline(never)]
    pub fn pair_sums_unlogged(
        law: &ContactLaw,
        dt: f64,
        states: &DiskStates,
        pairs: &mut [DiskPair],
        sums: PairSums,
        watch: &mut OverlapWatch,
    ) {
        let mut no_log = ContactLog::default();
        pair_pass::<false>(law, dt, states, pairs, sums, watch, &mut no_log);
    }
}

/// The pair loop for this many disks ([`super::lanes::for_disks`]): the same sums either way.
#[inline(always)]
fn pair_pass<const LOG: bool>(
    law: &ContactLaw,
    dt: f64,
    states: &DiskStates,
    pairs: &mut [DiskPair],
    sums: PairSums,
    watch: &mut OverlapWatch,
    log: &mut ContactLog,
) {
    match super::lanes::for_disks(states.len()) {
        super::lanes::PairLoop::Scalar => {
            pair_sums::<LOG>(law, dt, states, pairs, sums, watch, log)
        }
        super::lanes::PairLoop::Lanes => {
            super::lanes::pair_sums::<LOG>(law, dt, states, pairs, sums, watch, log)
        }
    }
}

/// The force and torque sums of the disks `first..first + force.len()`.
pub struct PairSums<'a> {
    pub force: &'a mut [Vec2],
    pub torque: &'a mut [f64],
    pub first: usize,
}

/// Adds the contact forces of `pairs` into `sums`, which must hold both disks of every pair
/// (the serial pass: all disks; a thread: its own range, for the pairs that touch no other).
///
/// The sums of disk i are carried in registers over each run of consecutive pairs (i, ·) and
/// stored when the run ends: no pair of the run writes disk i's sums otherwise (its partners
/// are other disks), so these are the same additions in the same order as adding into the
/// arrays pair by pair — bit for bit — with a load and a store per pair less. The list is in
/// increasing i, so a disk has one run.
#[inline(always)]
pub fn pair_sums<const LOG: bool>(
    law: &ContactLaw,
    dt: f64,
    states: &DiskStates,
    pairs: &mut [DiskPair],
    sums: PairSums,
    watch: &mut OverlapWatch,
    log: &mut ContactLog,
) {
    let Some(first_pair) = pairs.first() else {
        return;
    };
    let PairSums {
        force,
        torque,
        first,
    } = sums;
    let len = force.len();
    let torque = &mut torque[..len];
    let mut run = first_pair.i as usize;
    let (mut force_i, mut torque_i) = (force[run - first], torque[run - first]);
    let mut disk_i = states.disk(run);
    for p in pairs.iter_mut() {
        let (i, j) = (p.i as usize, p.j as usize);
        if i != run {
            force[run - first] = force_i;
            torque[run - first] = torque_i;
            run = i;
            (force_i, torque_i) = (force[i - first], torque[i - first]);
            disk_i = states.disk(i);
        }
        let local_j = j.wrapping_sub(first);
        assert!(
            local_j < len && j < states.pos.len(),
            "pair ({i}, {j}) outside disks {first}..{}",
            first + len
        );
        if let Some((f, overlap)) = pair_force(law, dt, &disk_i, &states.disk(j), &mut p.zeta) {
            watch.see(overlap, p.i, p.j, false);
            force_i += f.on_i;
            force[local_j] -= f.on_i;
            if LOG {
                log.see(states.pos[i], states.pos[i] - states.pos[j], f.on_i, false);
            }
            torque_i += f.torque_i;
            torque[local_j] += f.torque_j;
        }
    }
    force[run - first] = force_i;
    torque[run - first] = torque_i;
}

crate::dispatched! {
    /// Adds the contact forces of the disk–wall candidates.
    pub fn disk_wall(
        law: &ContactLaw,
        dt: f64,
        b: &mut Bodies,
        walls: &[Wall],
        pairs: &mut [WallPair],
        watch: &mut OverlapWatch,
        log: &mut ContactLog,
    ) {
        for p in pairs.iter_mut() {
            if let Some((f, overlap, closest)) = wall_pair(law, dt, b, walls, p) {
                let i = p.i as usize;
                watch.see(overlap, p.i, p.wall, true);
                b.force[i] += f.on_i;
                b.torque[i] += f.torque_i;
                log.see(b.pos[i], b.pos[i] - closest, f.on_i, true);
            }
        }
    }
}

/// Adds the belt force to every disk (capped at mu m_i g, each disk's own weight), and the belt's
/// torque where the spin is braked.
pub fn belt(law: &BeltLaw, belt_velocity: Vec2, dt: f64, b: &mut Bodies) {
    let n = b.len();
    let disks = BeltDisks {
        force: &mut b.force[..n],
        torque: &mut b.torque[..n],
        belt_zeta: &mut b.belt_zeta[..n],
        vel: &b.vel[..n],
        omega: &b.omega[..n],
        radius: &b.radius[..n],
        mass: &b.mass[..n],
    };
    belt_of(law, belt_velocity, dt, disks);
}

/// What the belt law reads and writes of a run of disks (all of them, or a thread's range).
pub struct BeltDisks<'a> {
    pub force: &'a mut [Vec2],
    pub torque: &'a mut [f64],
    pub belt_zeta: &'a mut [Vec2],
    pub vel: &'a [Vec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
}

crate::dispatched! {
    /// [`belt`] on a run of disks. A loop of its own: its divisions and square roots then overlap
    /// from disk to disk, two disks to a vector instruction.
    pub fn belt_of(law: &BeltLaw, belt_velocity: Vec2, dt: f64, d: BeltDisks) {
        for (((f, v), zeta), m) in d
            .force
            .iter_mut()
            .zip(d.vel)
            .zip(d.belt_zeta.iter_mut())
            .zip(d.mass)
        {
            *f += law.force(*v - belt_velocity, zeta, dt, *m);
        }
        if !law.spin.is_default() {
            for (((t, w), r), m) in d.torque.iter_mut().zip(d.omega).zip(d.radius).zip(d.mass) {
                *t += law.torque(*w, *r, *m);
            }
        }
    }
}
