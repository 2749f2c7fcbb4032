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
//!
//! `belt.spin` says whether the belt resists a disk's spin. The paper's belt exerts no torque
//! (`free`, the default). A real disk lying flat on a belt is braked in spin by the same
//! friction over its face (`braked`): the belt's dashpot spread evenly over the face gives
//! tau = -gamma_s (r²/2) omega, and Coulomb friction over the face caps it at (2/3) mu m g r. The
//! brake is uncoupled from the slip (each capped on its own), so it overstates the torque of a
//! disk that slides and spins at once, where the face's friction is shared between the two
//! (the Contensou effect): an upper bound of the spin's effect, for the ablation.

use serde::{Deserialize, Serialize};

use super::{units, Vec2};

/// Whether the belt brakes a disk's spin (see the module's header).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BeltSpin {
    /// No torque from the belt (the paper's model).
    #[default]
    Free,
    /// A capped dashpot on the spin: -omega min(gamma_s r²/2, (2/3) mu m g r / |omega|).
    Braked,
}

impl BeltSpin {
    pub fn is_default(&self) -> bool {
        *self == BeltSpin::default()
    }
}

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
    /// Whether the belt brakes the disks' spin.
    pub spin: BeltSpin,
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
        // Both outcomes are computed and one is selected, so that the loop over the disks has
        // no branch and runs two disks per vector instruction (the divisions and the square
        // root, which bound it; a held disk's unused quotient may be 0/0, never selected).
        let sliding = f2 > cap * cap;
        let capped = f * (cap / f2.sqrt());
        let rescaled = -(capped + u * self.gamma_t) / self.kt;
        *zeta = if sliding { rescaled } else { *zeta };
        if sliding {
            capped
        } else {
            f
        }
    }

    /// The belt's torque on a disk of radius `radius` [d] and mass `mass` [m] spinning at
    /// `omega` [sqrt(g/d)] (the belt does not rotate): zero unless the spin is braked.
    #[inline(always)]
    pub fn torque(&self, omega: f64, radius: f64, mass: f64) -> f64 {
        match self.spin {
            BeltSpin::Free => 0.0,
            BeltSpin::Braked => {
                let dashpot = self.gamma_t * 0.5 * radius * radius;
                let cap = (2.0 / 3.0) * self.cap(mass) * radius;
                if dashpot * omega.abs() > cap {
                    -cap * omega.signum()
                } else {
                    -dashpot * omega
                }
            }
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
            spin: BeltSpin::Free,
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
            spin: BeltSpin::Free,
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

    #[test]
    fn a_braked_spin_feels_the_face_s_coulomb_torque_and_a_free_one_none() {
        let mut belt = BeltLaw {
            kt: 2e5 / 3.0,
            gamma_t: 200.0,
            friction: 0.5,
            shear_spring: true,
            spin: BeltSpin::Free,
        };
        assert_eq!(belt.torque(3.0, 0.5, 1.0), 0.0);
        belt.spin = BeltSpin::Braked;
        // Fast spin: Coulomb friction mu g dm at lever rho over a uniform face, integral of rho
        // dm = (2/3) m r, against the spin.
        let (r, m) = (0.7, 1.96);
        let cap = 0.5 * m * (2.0 / 3.0) * r;
        assert!((belt.torque(4.0, r, m) + cap).abs() < 1e-12);
        assert!((belt.torque(-4.0, r, m) - cap).abs() < 1e-12);
        // Slow spin: the belt's dashpot gamma_s spread over the face, integral of rho² dA / (pi
        // r²) = r²/2.
        let slow = 1e-4;
        assert!((belt.torque(slow, r, m) + 200.0 * r * r / 2.0 * slow).abs() < 1e-15);
        assert_eq!(belt.torque(0.0, r, m), 0.0);
    }
}
