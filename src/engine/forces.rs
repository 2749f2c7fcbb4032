//! The shared force pass: given the candidate pairs an engine found, applies the contact law to
//! each and the belt law to every disk, accumulating forces and torques into [`Bodies`].
//!
//! A candidate pair carries its shear history; the history is reset to zero whenever the pair is
//! found apart, so a contact that ends forgets it and a new one starts from zero.

pub use super::pairs::{
    pair_force, pair_sums, ContactLog, ContactRecord, DiskPair, DiskState, DiskStates,
    OverlapWatch, PairForce, PairSums, WallPair,
};
use super::{Bodies, EngineParams};
use crate::geometry::Wall;
use crate::physics::{contact, BeltLaw, ContactLaw, Vec2};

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
