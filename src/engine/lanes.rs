//! The reference engine's pair loop four pairs at a time: the contact law of `physics::contact`,
//! generic over its number type, on `wide`'s `f64x4` lanes.
//!
//! Four consecutive candidates of the pair list are gathered into lanes (both disks' positions,
//! velocities, spins, radii and masses); the law runs on all four at once, with masks where the
//! scalar law branches (contact or not, the Coulomb cap, the damping limit); the forces are
//! then added into the sums pair by pair in the list's order, so every sum receives the same
//! additions in the same order as in the scalar loop. Each lane's operations are the scalar's
//! (`physics::real`), hence the same bits on the same pair order: the test below, and
//! `tests/integration/pair_loop.rs` for whole runs.
//!
//! Which loop runs: above [`LANES_FROM`] disks the lane pass, below it the scalar one, as
//! measured on the Zen 5 machine (validation/bench/isa.md): below, the disks' states fit the
//! core's cache and the lanes' gathers and scatters (14 numbers in, 5 out per pair; a disk has
//! about 1.3 listed pairs, so it cannot be held in a register over a run of partners) cost what
//! their arithmetic saves (0.92-0.97 of the scalar loop at N = 2000); above, the states come
//! from memory, and four pairs' loads issued before any branch on their data run 1.3-1.4 times
//! faster than one pair's at a time behind its contact test (2e4 and 10^6 disks).
//! `BELTSIM_PAIR_LOOP=scalar` or `lanes` fixes the choice, for `bench` and the tests; the
//! choice is made in `forces.rs`, the scalar loop is `pairs.rs`'s.

use super::pairs::{
    pair_force, ContactLog, DiskPair, DiskState, DiskStates, OverlapWatch, PairForce, PairSums,
};
use crate::physics::real::V2;
use crate::physics::{ContactLaw, Vec2};
use std::sync::OnceLock;
use wide::f64x4;

/// How the reference engine walks its disk–disk candidates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairLoop {
    /// One pair at a time.
    Scalar,
    /// Four pairs at a time on SIMD lanes.
    Lanes,
}

impl PairLoop {
    pub fn name(self) -> &'static str {
        match self {
            PairLoop::Scalar => "scalar",
            PairLoop::Lanes => "lanes",
        }
    }
}

/// The environment variable that chooses the pair loop.
pub const ENV: &str = "BELTSIM_PAIR_LOOP";

/// The pair loop `BELTSIM_PAIR_LOOP` asks for (None when unset or empty), or the error naming
/// its value. The CLI checks it before anything runs.
pub fn from_env() -> Result<Option<PairLoop>, String> {
    let Some(v) = std::env::var_os(ENV).filter(|v| !v.is_empty()) else {
        return Ok(None);
    };
    match v.to_str() {
        Some("scalar") => Ok(Some(PairLoop::Scalar)),
        Some("lanes") => Ok(Some(PairLoop::Lanes)),
        _ => Err(format!(
            "{ENV} = {v:?}: unknown pair loop, allowed \"scalar\", \"lanes\""
        )),
    }
}

/// The number of disks from which the lane pass runs by default.
pub const LANES_FROM: usize = 10_000;

/// The pair loop for a pass over `disks` disks: `BELTSIM_PAIR_LOOP`'s when set and valid (read
/// once per process), else the lanes from [`LANES_FROM`] disks on.
#[inline(always)]
pub fn for_disks(disks: usize) -> PairLoop {
    static CHOICE: OnceLock<Option<PairLoop>> = OnceLock::new();
    match *CHOICE.get_or_init(|| from_env().ok().flatten()) {
        Some(chosen) => chosen,
        None if disks >= LANES_FROM => PairLoop::Lanes,
        None => PairLoop::Scalar,
    }
}

/// Four disks' states, lane k holding the disk of the chunk's k-th pair.
struct DiskLanes {
    pos: V2<f64x4>,
    vel: V2<f64x4>,
    omega: f64x4,
    radius: f64x4,
    mass: f64x4,
}

impl DiskLanes {
    #[inline(always)]
    fn gather(d: [DiskState; 4]) -> Self {
        // Written out lane by lane: an array's `map` here was left as calls through closures.
        macro_rules! lane {
            ($($f:tt)+) => {
                f64x4::new([d[0].$($f)+, d[1].$($f)+, d[2].$($f)+, d[3].$($f)+])
            };
        }
        DiskLanes {
            pos: V2::new(lane!(pos.x), lane!(pos.y)),
            vel: V2::new(lane!(vel.x), lane!(vel.y)),
            omega: lane!(omega),
            radius: lane!(radius),
            mass: lane!(mass),
        }
    }
}

/// What one chunk's law gives, lane by lane: the force on disk i, the torques of i and j, the
/// overlap and the advanced shear history, and which lanes touch (bit k: lane k).
struct ChunkForces {
    fx: [f64; 4],
    fy: [f64; 4],
    torque_i: [f64; 4],
    torque_j: [f64; 4],
    overlap: [f64; 4],
    zeta: [f64; 4],
    touching: u32,
}

/// The law on four pairs at once.
#[inline(always)]
fn chunk_forces(
    law: &ContactLaw,
    dt: f64,
    i: &DiskLanes,
    j: &DiskLanes,
    zeta: [f64; 4],
) -> ChunkForces {
    let sep = crate::physics::contact::Separation::of_disks(i.pos, j.pos, i.radius, j.radius);
    let touching = sep.touching().to_bitmask();
    if touching == 0 {
        return ChunkForces {
            fx: [0.0; 4],
            fy: [0.0; 4],
            torque_i: [0.0; 4],
            torque_j: [0.0; 4],
            overlap: [0.0; 4],
            zeta: [0.0; 4],
            touching,
        };
    }
    let k = sep.kinematics(i.vel - j.vel, i.radius * i.omega + j.radius * j.omega);
    let mut z = f64x4::new(zeta);
    let f = law.between(i.mass, j.mass).force(&k, &mut z, dt);
    let on_i = f.on_i(&k);
    ChunkForces {
        fx: on_i.x.to_array(),
        fy: on_i.y.to_array(),
        torque_i: f.torque(i.radius).to_array(),
        torque_j: f.torque(j.radius).to_array(),
        overlap: k.overlap.to_array(),
        zeta: z.to_array(),
        touching,
    }
}

/// [`super::pairs::pair_sums`] four pairs at a time: the same sums, to the bit.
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
    let PairSums {
        force,
        torque,
        first,
    } = sums;
    let len = force.len();
    let torque = &mut torque[..len];
    let n = states.len();
    let local = |p: &DiskPair| {
        let (i, j) = (p.i as usize, p.j as usize);
        let (li, lj) = (i.wrapping_sub(first), j.wrapping_sub(first));
        assert!(
            li < len && lj < len && j < n,
            "pair ({i}, {j}) outside disks {first}..{}",
            first + len
        );
        (i, j, li, lj)
    };
    // One touching pair into the sums, in the list's order (both loops below).
    let mut add = |p: &DiskPair,
                   (i, j, li, lj): (usize, usize, usize, usize),
                   f: &PairForce,
                   overlap: f64,
                   watch: &mut OverlapWatch,
                   log: &mut ContactLog| {
        watch.see(overlap, p.i, p.j, false);
        force[li] += f.on_i;
        force[lj] -= f.on_i;
        if LOG {
            log.see(states.pos(i), states.pos(i) - states.pos(j), f.on_i, false);
        }
        torque[li] += f.torque_i;
        torque[lj] += f.torque_j;
    };
    let mut chunks = pairs.chunks_exact_mut(4);
    for chunk in &mut chunks {
        let ids = [
            local(&chunk[0]),
            local(&chunk[1]),
            local(&chunk[2]),
            local(&chunk[3]),
        ];
        let disks = |k: fn(&(usize, usize, usize, usize)) -> usize| {
            DiskLanes::gather([
                states.disk(k(&ids[0])),
                states.disk(k(&ids[1])),
                states.disk(k(&ids[2])),
                states.disk(k(&ids[3])),
            ])
        };
        let (di, dj) = (disks(|p| p.0), disks(|p| p.1));
        let zeta = [chunk[0].zeta, chunk[1].zeta, chunk[2].zeta, chunk[3].zeta];
        let c = chunk_forces(law, dt, &di, &dj, zeta);
        for (k, p) in chunk.iter_mut().enumerate() {
            if c.touching & (1 << k) == 0 {
                p.zeta = 0.0;
                continue;
            }
            p.zeta = c.zeta[k];
            let f = PairForce {
                on_i: Vec2::new(c.fx[k], c.fy[k]),
                torque_i: c.torque_i[k],
                torque_j: c.torque_j[k],
            };
            add(p, ids[k], &f, c.overlap[k], watch, log);
        }
    }
    // The last pairs, fewer than four: the same law on f64.
    for p in chunks.into_remainder() {
        let ids = local(p);
        let (di, dj) = (states.disk(ids.0), states.disk(ids.1));
        if let Some((f, overlap)) = pair_force(law, dt, &di, &dj, &mut p.zeta) {
            add(p, ids, &f, overlap, watch, log);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{Bodies, NewDisk};
    use crate::physics::{DampingMass, NormalDamping, TangentialModel};

    /// 400 disks of radii 0.35-0.65 d packed in a 12 d square (overlaps up to a few percent of
    /// d, spins and velocities of order one), every pair within 1.5 d listed once (i < j, in
    /// increasing i), with random shear histories, some of them zero; then two pairs exactly at
    /// contact (dist = r_i + r_j, which is not a contact) and a pair sliding fast (capped).
    fn disks_and_pairs() -> (Bodies, Vec<DiskPair>) {
        let mut normal = crate::stats::samples::normals(7);
        let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * (0.5 + 0.5 * normal().tanh());
        let mut disks: Vec<NewDisk> = (0..400)
            .map(|id| NewDisk {
                id,
                pos: Vec2::new(uniform(0.0, 12.0), uniform(0.0, 12.0)),
                vel: Vec2::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0)),
                omega: uniform(-2.0, 2.0),
                radius: uniform(0.35, 0.65),
            })
            .collect();
        let at = |id: u32, x: f64, y: f64, vx: f64| NewDisk {
            id,
            pos: Vec2::new(x, y),
            vel: Vec2::new(vx, 0.0),
            omega: 0.0,
            radius: 0.5,
        };
        disks.extend([
            at(400, 100.0, 100.0, 0.0),
            at(401, 101.0, 100.0, 0.0),
            at(402, 100.0, 101.0, 0.0),
            at(403, 200.0, 200.0, 5.0),
            at(404, 200.0, 200.99, -5.0),
        ]);
        let b = Bodies::new(&disks);
        let mut pairs = Vec::new();
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                if (b.pos[i] - b.pos[j]).norm() < 1.5 {
                    let zeta = match (i, pairs.len() % 3) {
                        // Far past the Coulomb cap: the sliding pair's spring is rescaled.
                        (403, _) => 0.5,
                        (_, 0) => 0.0,
                        _ => uniform(-0.02, 0.02),
                    };
                    pairs.push(DiskPair {
                        i: i as u32,
                        j: j as u32,
                        zeta,
                    });
                }
            }
        }
        (b, pairs)
    }

    /// The bits of the sums, histories, overlap watch and contact log of one pass, on lanes or not.
    fn pass(
        law: &ContactLaw,
        b: &Bodies,
        pairs: &[DiskPair],
        lanes: bool,
    ) -> (Vec<u64>, Vec<u64>, Vec<u64>, OverlapWatch, Vec<[u64; 6]>) {
        let (mut force, mut torque) = (vec![Vec2::zeros(); b.len()], vec![0.0; b.len()]);
        let mut pairs = pairs.to_vec();
        let mut watch = OverlapWatch::default();
        let mut log = ContactLog::default();
        log.recording.set(true);
        let states = DiskStates::of(b);
        let sums = PairSums {
            force: &mut force,
            torque: &mut torque,
            first: 0,
        };
        if lanes {
            pair_sums::<true>(law, 1e-4, &states, &mut pairs, sums, &mut watch, &mut log);
        } else {
            crate::engine::pairs::pair_sums::<true>(
                law, 1e-4, &states, &mut pairs, sums, &mut watch, &mut log,
            );
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let forces: Vec<f64> = force.iter().flat_map(|f| [f.x, f.y]).collect();
        let zetas: Vec<f64> = pairs.iter().map(|p| p.zeta).collect();
        let logged = log
            .contacts
            .iter()
            .map(|c| {
                [
                    c.pos.x, c.pos.y, c.branch.x, c.branch.y, c.force.x, c.force.y,
                ]
                .map(f64::to_bits)
            })
            .collect();
        (bits(&forces), bits(&torque), bits(&zetas), watch, logged)
    }

    #[test]
    fn the_lane_pass_gives_the_scalar_pass_bits_under_every_law_variant() {
        let (b, pairs) = disks_and_pairs();
        // The test is only as good as the cases it meets: contacts, apart pairs, sliding and
        // sticking ones, and an odd tail of fewer than four pairs.
        let law0 = crate::scenario::Scenario::default().contact;
        let touching = pairs
            .iter()
            .filter(|p| {
                let (i, j) = (p.i as usize, p.j as usize);
                (b.pos[i] - b.pos[j]).norm() < b.radius[i] + b.radius[j]
            })
            .count();
        assert!(touching > 50 && touching + 50 < pairs.len() && pairs.len() % 4 != 0);
        let sliding = pairs.iter().position(|p| p.i == 403).unwrap();
        for damping in [NormalDamping::Linear, NormalDamping::LimitDamping] {
            for tangential in [TangentialModel::Rescale, TangentialModel::PaperSign] {
                for damping_mass in [
                    DampingMass::Effective,
                    DampingMass::Constant,
                    DampingMass::PerUnitMass,
                ] {
                    let law = ContactLaw {
                        damping,
                        tangential,
                        damping_mass,
                        ..law0
                    };
                    let scalar = pass(&law, &b, &pairs, false);
                    let lanes = pass(&law, &b, &pairs, true);
                    let what = format!("{damping:?} {tangential:?} {damping_mass:?}");
                    assert_eq!(scalar.0, lanes.0, "forces, {what}");
                    assert_eq!(scalar.1, lanes.1, "torques, {what}");
                    assert_eq!(scalar.2, lanes.2, "shear histories, {what}");
                    assert_eq!(scalar.3, lanes.3, "overlap watch, {what}");
                    assert_eq!(scalar.4, lanes.4, "contact log, {what}");
                    assert_eq!(scalar.3.contacts, touching, "{what}");
                    if tangential == TangentialModel::Rescale {
                        // Capped: its history is cut from 0.5 + vt dt to what the cap allows.
                        let zeta = f64::from_bits(scalar.2[sliding]);
                        assert!(zeta.abs() < 0.1, "{what}: zeta = {zeta}");
                    }
                }
            }
        }
    }
}
