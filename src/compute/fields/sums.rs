//! The kernel sums of one sample of the disks (Goldhirsch 2010; Weinhart et al. 2012), kept at
//! a set of probes and added over samples. With m_i the mass of disk i (m for a disk of diameter
//! d; several sizes, one material density: m_i = m (d_i/d)^2):
//! - number density n(r) = sum_i phi(r - r_i) and number flux j(r) = sum_i v_i phi(r - r_i)
//!   (what the sensor counts: a disk is one, whatever its size);
//! - mass density rho(r) = sum_i m_i phi(r - r_i) (times the area per unit mass, pi d^2/(4 m),
//!   the area fraction) and momentum density p(r) = sum_i m_i v_i phi(r - r_i), whose ratio is
//!   the velocity (MercuryCG's definition);
//! - kinetic sum sum_i m_i v_i v_i phi(r - r_i) (the kinetic stress once the mean flow is removed);
//! - contact stress sigma^c(r) = sum_c f_c (x) b_c int_0^1 phi(r - r_i + s b_c) ds, over each
//!   contact once, with f_c the force on disk i and b_c the branch vector from the partner (a
//!   disk centre, or the contact point on a wall) to disk i, so that a compressive contact gives
//!   a positive stress (the granular sign);
//! - the number density of disks at belt speed (the sensor's "at" class).
//!
//! For equal disks (m_i = m = 1) the mass and number sums are the same numbers, bit for bit.

use super::kernel::Kernel;
use super::probes::Probes;
use crate::compute::sensor::SpeedClass;
use crate::engine::ContactRecord;
use crate::physics::Vec2;

/// The index of each sum at a probe.
pub const N: usize = 0;
pub const PX: usize = 1;
pub const PY: usize = 2;
pub const KXX: usize = 3;
pub const KXY: usize = 4;
pub const KYY: usize = 5;
pub const CXX: usize = 6;
pub const CXY: usize = 7;
pub const CYX: usize = 8;
pub const CYY: usize = 9;
pub const AT: usize = 10;
pub const RHO: usize = 11;
pub const JX: usize = 12;
pub const JY: usize = 13;
pub const COUNT: usize = 14;

/// Gauss-Legendre nodes and weights on [0, 1] for the kernel's integral along a branch vector
/// (five points: exact for a polynomial of degree 9 over a branch of at most a diameter).
const BRANCH_RULE: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_095),
    (0.230_765_344_947_158, 0.239_314_335_249_683),
    (0.5, 0.284_444_444_444_444),
    (0.769_234_655_052_842, 0.239_314_335_249_683),
    (0.953_089_922_969_332, 0.118_463_442_528_095),
];

/// What a disk sample is measured against: the belt and the sensor's tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeltFrame {
    pub direction: Vec2,
    pub speed: f64,
    /// The sensor's "at belt speed" tolerance, a fraction of the speed.
    pub tolerance: f64,
}

/// Sums at each probe, added over samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Sums {
    pub at: Vec<[f64; COUNT]>,
    pub samples: usize,
}

impl Sums {
    pub fn new(probes: usize) -> Self {
        Sums {
            at: vec![[0.0; COUNT]; probes],
            samples: 0,
        }
    }

    /// Adds the kernel sums of the disks at `pos` with velocities `vel` and masses `mass` [m].
    pub fn add_disks(
        &mut self,
        probes: &impl Probes,
        k: &Kernel,
        pos: &[Vec2],
        vel: &[Vec2],
        mass: &[f64],
        belt: &BeltFrame,
    ) {
        debug_assert_eq!(pos.len(), mass.len());
        for ((p, v), &m) in pos.iter().zip(vel).zip(mass) {
            let along = v.dot(&belt.direction);
            let at = SpeedClass::of(along, belt.speed, belt.tolerance) == SpeedClass::At;
            let at = if at { 1.0 } else { 0.0 };
            probes.near(*p, k.cutoff, |q, r2| {
                let w = k.at(r2);
                let s = &mut self.at[q];
                let wm = w * m;
                s[N] += w;
                s[JX] += w * v.x;
                s[JY] += w * v.y;
                s[RHO] += wm;
                s[PX] += wm * v.x;
                s[PY] += wm * v.y;
                s[KXX] += wm * v.x * v.x;
                s[KXY] += wm * v.x * v.y;
                s[KYY] += wm * v.y * v.y;
                s[AT] += w * at;
            });
        }
    }

    /// Adds the contact stress of the contacts of one force pass.
    pub fn add_contacts(&mut self, probes: &impl Probes, k: &Kernel, contacts: &[ContactRecord]) {
        for c in contacts {
            let (f, b) = (c.force, c.branch);
            for (s, gw) in BRANCH_RULE {
                probes.near(c.pos - b * s, k.cutoff, |q, r2| {
                    let w = gw * k.at(r2);
                    let t = &mut self.at[q];
                    t[CXX] += w * f.x * b.x;
                    t[CXY] += w * f.x * b.y;
                    t[CYX] += w * f.y * b.x;
                    t[CYY] += w * f.y * b.y;
                });
            }
        }
    }

    /// Adds another set of sums over the same probes.
    pub fn merge(&mut self, other: &Sums) {
        for (a, b) in self.at.iter_mut().zip(&other.at) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self.samples += other.samples;
    }

    /// The time average at probe `q`.
    pub fn mean(&self, q: usize) -> [f64; COUNT] {
        let mut m = self.at[q];
        let n = self.samples.max(1) as f64;
        m.iter_mut().for_each(|x| *x /= n);
        m
    }
}
