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
    fn see(&mut self, overlap: f64, i: u32, partner: u32, with_wall: bool) {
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
    fn see(&mut self, pos: Vec2, branch: Vec2, force: Vec2, with_wall: bool) {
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

/// Adds the contact forces of the disk–disk candidates.
pub fn disk_disk(
    law: &ContactLaw,
    dt: f64,
    b: &mut Bodies,
    pairs: &mut [DiskPair],
    watch: &mut OverlapWatch,
    log: &mut ContactLog,
) {
    for p in pairs.iter_mut() {
        let (i, j) = (p.i as usize, p.j as usize);
        let (ri, rj) = (b.radius[i], b.radius[j]);
        match contact::disk_disk(
            b.pos[i], b.pos[j], b.vel[i], b.vel[j], b.omega[i], b.omega[j], ri, rj,
        ) {
            None => p.zeta = 0.0,
            Some(k) => {
                watch.see(k.overlap, p.i, p.j, false);
                let f = law.between(b.mass[i], b.mass[j]).force(&k, &mut p.zeta, dt);
                let fi = f.on_i(&k);
                b.force[i] += fi;
                b.force[j] -= fi;
                log.see(b.pos[i], b.pos[i] - b.pos[j], fi, false);
                b.torque[i] += f.torque(ri);
                b.torque[j] += f.torque(rj);
            }
        }
    }
}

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
        let i = p.i as usize;
        let r = b.radius[i];
        let closest = walls[p.wall as usize].closest_point(b.pos[i]);
        match contact::disk_wall(b.pos[i], b.vel[i], b.omega[i], r, closest) {
            None => p.zeta = 0.0,
            Some(k) => {
                watch.see(k.overlap, p.i, p.wall, true);
                let f = law.against_wall(b.mass[i]).force(&k, &mut p.zeta, dt);
                let fi = f.on_i(&k);
                b.force[i] += fi;
                b.torque[i] += f.torque(r);
                log.see(b.pos[i], b.pos[i] - closest, fi, true);
            }
        }
    }
}

/// Adds the belt force to every disk (capped at mu m_i g, each disk's own weight).
pub fn belt(law: &BeltLaw, belt_velocity: Vec2, dt: f64, b: &mut Bodies) {
    for (((f, v), zeta), m) in b
        .force
        .iter_mut()
        .zip(&b.vel)
        .zip(b.belt_zeta.iter_mut())
        .zip(&b.mass)
    {
        *f += law.force(*v - belt_velocity, zeta, dt, *m);
    }
}
