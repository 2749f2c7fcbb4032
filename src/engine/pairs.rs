//! The candidate pairs, what a pass of the contact law over them reads and writes, and that
//! pass one pair at a time (the scalar loop; `lanes.rs` is the same pass four pairs at a time,
//! and `forces.rs` chooses between them).

use super::{Bodies, SimError};
use crate::physics::{contact, ContactLaw, Vec2};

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
    pub(super) pos: &'a [Vec2],
    pub(super) vel: &'a [Vec2],
    pub(super) omega: &'a [f64],
    pub(super) radius: &'a [f64],
    pub(super) mass: &'a [f64],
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
