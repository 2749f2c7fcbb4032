//! The belt friction (paper Section 3): every disk is always on the belt with normal load m_i g
//! (its own weight); the belt acts through a 2-D shear spring–dashpot with per-disk history,
//! capped at mu m_i g. The spring and dashpot are the same for every disk.
//! This is a per-step force (a LAMMPS "fix"), not a contact: it is applied to every disk.
//!
//! `belt.shear_spring = false` drops the spring: F = -u min(gamma_s, mu m g / |u|), a capped
//! dashpot with no history. That is what a LAMMPS deck can express (`fix addforce` with
//! atom-style variables of the velocity; LAMMPS has no per-atom 2-D history to integrate), so
//! the comparison with LAMMPS runs this law on both sides. It differs from the model's law (docs/model.md) only
//! while a disk is held against the belt: the spring sticks it exactly (u = 0) up to mu m g,
//! the dashpot lets it creep at u = F / gamma_s.

use super::{units, Vec2};

/// The belt law's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeltLaw {
    /// Shear stiffness k_s of the disk–belt contact [m g / d].
    pub kt: f64,
    /// Shear damping gamma_s of the disk–belt contact [m sqrt(g/d)].
    pub gamma_t: f64,
    /// Belt–disk dynamic friction coefficient mu.
    pub friction: f64,
    /// The model's shear spring (true), or the spring-free capped dashpot (false).
    pub shear_spring: bool,
}

impl BeltLaw {
    /// The largest belt force on a disk of mass `mass` [m], mu m g [m g].
    #[inline(always)]
    pub fn cap(&self, mass: f64) -> f64 {
        self.friction * mass * units::GRAVITY
    }

    /// Advances the belt shear displacement `zeta` of a disk of mass `mass` [m] by `u dt` (u =
    /// disk velocity minus belt velocity) and returns the belt force. Over the cap the force is mu m g along the
    /// spring–dashpot force and zeta is rescaled to match it: without that, a long slide would
    /// wind zeta up and throw the disk past the belt speed.
    ///
    /// Without the shear spring zeta stays zero and the force is the capped dashpot
    /// -u min(gamma_s, mu m g / |u|).
    #[inline(always)]
    pub fn force(&self, u: Vec2, zeta: &mut Vec2, dt: f64, mass: f64) -> Vec2 {
        if !self.shear_spring {
            let cap = self.cap(mass);
            let f = -u * self.gamma_t;
            let f2 = f.norm_squared();
            return if f2 > cap * cap {
                f * (cap / f2.sqrt())
            } else {
                f
            };
        }
        *zeta += u * dt;
        let f = -*zeta * self.kt - u * self.gamma_t;
        let cap = self.cap(mass);
        let f2 = f.norm_squared();
        if f2 > cap * cap {
            let capped = f * (cap / f2.sqrt());
            *zeta = -(capped + u * self.gamma_t) / self.kt;
            capped
        } else {
            f
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sliding_disk_feels_exactly_mu_m_g_against_the_slip() {
        let belt = BeltLaw {
            kt: 2e5 / 3.0,
            gamma_t: 200.0,
            friction: 0.3,
            shear_spring: true,
        };
        let mut zeta = Vec2::zeros();
        let mut f = Vec2::zeros();
        for _ in 0..1000 {
            f = belt.force(Vec2::new(0.0, 2.0), &mut zeta, 1e-4, units::MASS);
        }
        assert!((f.norm() - 0.3).abs() < 1e-12);
        assert!(f.y < 0.0 && f.x.abs() < 1e-15);
        // No wind-up: the spring part never exceeds the cap plus what damping cancels.
        assert!((belt.kt * zeta.norm() - (200.0 * 2.0 - 0.3)).abs() < 1e-9);
    }

    #[test]
    fn without_the_spring_a_held_disk_creeps_at_force_over_gamma() {
        let belt = BeltLaw {
            kt: 2e5 / 3.0,
            gamma_t: 200.0,
            friction: 0.5,
            shear_spring: false,
        };
        let mut zeta = Vec2::zeros();
        // Below the cap the force is the dashpot's: a disk held with F = 0.1 m g creeps at
        // u = F / gamma_s = 5e-4 sqrt(d g).
        let f = belt.force(Vec2::new(0.0, 0.1 / 200.0), &mut zeta, 1e-4, units::MASS);
        assert!((f.y + 0.1).abs() < 1e-12 && f.x == 0.0);
        // Sliding: mu m g against the slip, and no history is kept.
        let f = belt.force(Vec2::new(3.0, -4.0), &mut zeta, 1e-4, units::MASS);
        assert!((f.norm() - 0.5).abs() < 1e-12);
        assert!((f.x / f.norm() + 0.6).abs() < 1e-12);
        assert_eq!(zeta, Vec2::zeros());
        // At rest relative to the belt: no force (the 0/0 of mu m g / |u| never arises).
        assert_eq!(
            belt.force(Vec2::zeros(), &mut zeta, 1e-4, units::MASS),
            Vec2::zeros()
        );
    }
}
