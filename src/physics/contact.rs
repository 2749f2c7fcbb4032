//! The disk–disk and disk–wall contact law of the paper (Eqs. 4–5), composed like LAMMPS's
//! granular models: a normal spring, a normal damping sub-model and a tangential sub-model.
//!
//! Conventions: `n` is the unit normal pointing from the partner j towards disk i, `s = perp(n)`.
//! The force on i is `fn * n + ft * s`; the force on j is its opposite. The disks may differ in
//! size: the overlap is r_i + r_j - |x_i - x_j|, and the tangential force acts at the contact
//! point, so each disk gets the torque `-r * ft` with its own radius r (same sign for both).
//! Between disks of unequal mass the damping follows [`DampingMass`].

use super::real::{Real, V2};
use super::{units, Vec2};
use serde::{Deserialize, Serialize};

/// How the normal damping force behaves at the end of a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalDamping {
    /// The paper's law: F_n = k_n xi + gamma_n dxi/dt may turn attractive as the disks separate.
    Linear,
    /// F_n is clipped at zero (LAMMPS's `limit_damping`).
    LimitDamping,
}

/// How the tangential force is capped by the Coulomb limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialModel {
    /// Cundall–Strack with history; when |F_s| > mu_p |F_n| the force is capped in the direction
    /// of F_s and the shear displacement rescaled to match it (LAMMPS `gran/hooke/history`).
    Rescale,
    /// The paper's Eq. (5) literally: F_t = -min(mu_p |F_n|, |F_s|) sign(zeta), no rescaling.
    PaperSign,
}

/// How the damping coefficients of a contact depend on the masses of its two bodies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingMass {
    /// LAMMPS's convention (`gran/hooke/history`): damping per unit effective mass. gamma_n and
    /// gamma_s are the coefficients of a contact between two disks of mass m (m_eff = m/2), or of
    /// a disk of mass m and a wall (m_eff = m); a contact of effective mass m_eff gets them times
    /// m_eff / (that m_eff), so every contact has the same damping rate gamma / (2 m_eff) (with
    /// one k_n, heavier pairs then bounce less: docs/model.md tabulates it). The same numbers as
    /// `constant` between disks of one size.
    #[default]
    Effective,
    /// The paper's constant coefficients: every contact has gamma_n and gamma_s whatever the
    /// masses (lighter pairs then bounce less).
    Constant,
    /// gamma_n and gamma_s read as coefficients per unit effective mass (what the numbers mean
    /// when typed into LAMMPS's `gran/hooke/history`): a contact of effective mass m_eff gets
    /// gamma m_eff / m. For equal disks this halves the disk–disk damping (m_eff = m/2) and
    /// keeps the disk–wall one (m_eff = m): one of the paper's possible readings, for the
    /// ablation (configs/ablation/).
    PerUnitMass,
}

impl DampingMass {
    /// The documented name (`contact.damping_mass`'s value).
    pub fn name(self) -> &'static str {
        match self {
            DampingMass::Effective => "effective",
            DampingMass::Constant => "constant",
            DampingMass::PerUnitMass => "per_unit_mass",
        }
    }

    pub fn is_default(&self) -> bool {
        *self == DampingMass::default()
    }
}

/// The parameters of one contact law (shared by disk–disk and disk–wall contacts); the config's
/// `contact` section.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactLaw {
    /// Normal stiffness k_n [m g / d].
    pub kn: f64,
    /// Normal damping gamma_n [m sqrt(g/d)].
    pub gamma_n: f64,
    /// Tangential stiffness k_s [m g / d].
    pub kt: f64,
    /// Tangential damping gamma_s [m sqrt(g/d)].
    pub gamma_t: f64,
    /// Interparticle (and disk–wall) friction coefficient mu_p (static = dynamic).
    pub friction: f64,
    /// `linear` (paper) or `limit_damping` (F_n clipped at 0).
    pub damping: NormalDamping,
    /// `rescale` (LAMMPS convention, default) or `paper_sign` (Eq. 5 literally).
    pub tangential: TangentialModel,
    /// `effective` (default: damping per unit effective mass, LAMMPS's) or `constant` (the
    /// paper's gamma for every pair); the same between disks of one size. Left out of the
    /// serialized scenario when it is the default, so that pack keys and sweep ids stay.
    #[serde(default, skip_serializing_if = "DampingMass::is_default")]
    pub damping_mass: DampingMass,
}

/// The relative geometry and motion of one contact (or of a lane of contacts), seen from disk i.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactKinematics<R = f64> {
    /// Overlap xi [d]; the contact exists only while it is positive.
    pub overlap: R,
    /// Unit normal from the partner towards disk i.
    pub normal: V2<R>,
    /// d xi / dt: positive while the surfaces approach [sqrt(d g)].
    pub approach_rate: R,
    /// Relative tangential velocity of the contact points along s = perp(n) [sqrt(d g)].
    pub vt: R,
}

/// The force on disk i, in the contact frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce<R = f64> {
    /// Along n (positive pushes the disks apart) [m g].
    pub normal: R,
    /// Along s = perp(n) [m g].
    pub tangential: R,
}

impl<R: Real> ContactForce<R> {
    /// The force on disk i as a vector.
    #[inline(always)]
    pub fn on_i(&self, k: &ContactKinematics<R>) -> V2<R> {
        k.normal.scale(self.normal) + k.normal.perp().scale(self.tangential)
    }

    /// The torque the tangential force gives a disk of radius `r` on either side of the contact.
    #[inline(always)]
    pub fn torque(&self, r: R) -> R {
        -r * self.tangential
    }
}

/// Where two bodies are relative to each other: the first half of the kinematics, which tells
/// whether they touch before anything is divided (most candidate pairs do not).
#[derive(Clone, Copy, Debug)]
pub struct Separation<R> {
    /// From the partner's centre (or the wall's closest point) to disk i's centre [d].
    pub r: V2<R>,
    /// |r|^2 [d^2].
    pub dist2: R,
    /// The distance below which they touch: the sum of the radii, or the disk's radius [d].
    pub reach: R,
}

impl<R: Real> Separation<R> {
    /// Two disks at `xi`, `xj` of radii `ri`, `rj`.
    #[inline(always)]
    pub fn of_disks(xi: V2<R>, xj: V2<R>, ri: R, rj: R) -> Self {
        let r = xi - xj;
        Separation {
            r,
            dist2: r.norm_squared(),
            reach: ri + rj,
        }
    }

    /// Whether they overlap.
    #[inline(always)]
    pub fn touching(&self) -> R::Mask {
        self.dist2.lt(self.reach * self.reach)
    }

    /// The kinematics of the contact, given the relative velocity `dv` = v_i - v_j of the
    /// centres and the rolling speed r_i w_i + r_j w_j of the contact points (r w for a wall).
    /// Meaningful only where [`Separation::touching`].
    #[inline(always)]
    pub fn kinematics(&self, dv: V2<R>, rolling: R) -> ContactKinematics<R> {
        let dist = self.dist2.sqrt();
        let n = self.r.div(dist);
        ContactKinematics {
            overlap: self.reach - dist,
            normal: n,
            approach_rate: -dv.dot(n),
            vt: dv.dot(n.perp()) - rolling,
        }
    }
}

/// Kinematics of a contact between disk i and disk j, or `None` if they do not overlap.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn disk_disk(
    xi: Vec2,
    xj: Vec2,
    vi: Vec2,
    vj: Vec2,
    wi: f64,
    wj: f64,
    ri: f64,
    rj: f64,
) -> Option<ContactKinematics> {
    let s = Separation::of_disks(xi.into(), xj.into(), ri, rj);
    if !s.touching() {
        return None;
    }
    Some(s.kinematics((vi - vj).into(), ri * wi + rj * wj))
}

/// Kinematics of a contact between a disk and a wall at rest (an infinite-mass, infinite-radius
/// disk), given the point of the wall closest to the disk centre; `None` without overlap.
#[inline(always)]
pub fn disk_wall(x: Vec2, v: Vec2, w: f64, r: f64, closest: Vec2) -> Option<ContactKinematics> {
    let d = x - closest;
    let s = Separation {
        r: d.into(),
        dist2: d.norm_squared(),
        reach: r,
    };
    if !s.touching() || s.dist2 == 0.0 {
        return None;
    }
    Some(s.kinematics(v.into(), r * w))
}

/// The effective mass m_i m_j / (m_i + m_j) of two bodies [m].
#[inline(always)]
pub fn effective_mass<R: Real>(mi: R, mj: R) -> R {
    mi * mj / (mi + mj)
}

/// The law of one contact in the number type `R`: the coefficients of [`ContactLaw`] with the
/// damping of that contact's masses ([`ContactLaw::between`], [`ContactLaw::against_wall`]).
#[derive(Clone, Copy, Debug)]
pub struct PairLaw<R> {
    pub kn: R,
    pub gamma_n: R,
    pub kt: R,
    pub gamma_t: R,
    pub friction: R,
    pub damping: NormalDamping,
    pub tangential: TangentialModel,
}

impl ContactLaw {
    /// The law with its damping coefficients times `scale` (None: as they are).
    #[inline(always)]
    fn damped<R: Real>(&self, scale: Option<R>) -> PairLaw<R> {
        let (gamma_n, gamma_t) = (R::splat(self.gamma_n), R::splat(self.gamma_t));
        let (gamma_n, gamma_t) = match scale {
            Some(k) => (gamma_n * k, gamma_t * k),
            None => (gamma_n, gamma_t),
        };
        PairLaw {
            kn: R::splat(self.kn),
            gamma_n,
            kt: R::splat(self.kt),
            gamma_t,
            friction: R::splat(self.friction),
            damping: self.damping,
            tangential: self.tangential,
        }
    }

    /// The law of a contact between disks of masses `mi` and `mj` [m] (see [`DampingMass`]).
    #[inline(always)]
    pub fn between<R: Real>(&self, mi: R, mj: R) -> PairLaw<R> {
        let m_eff = || effective_mass(mi, mj);
        match self.damping_mass {
            DampingMass::Constant => self.damped(None),
            DampingMass::Effective => self.damped(Some(
                m_eff() / R::splat(effective_mass(units::MASS, units::MASS)),
            )),
            DampingMass::PerUnitMass => self.damped(Some(m_eff() / R::splat(units::MASS))),
        }
    }

    /// The law of a contact between a disk of mass `mi` [m] and a wall (infinite mass).
    #[inline(always)]
    pub fn against_wall(&self, mi: f64) -> PairLaw<f64> {
        match self.damping_mass {
            DampingMass::Constant => self.damped(None),
            // m_eff = m_i against a wall: per unit effective mass, or scaled from m_eff = m.
            DampingMass::Effective | DampingMass::PerUnitMass => {
                self.damped(Some(mi / units::MASS))
            }
        }
    }

    /// The law of a contact between two disks of mass m (the tests' contact).
    #[cfg(test)]
    pub fn of_unit_disks(&self) -> PairLaw<f64> {
        self.between(units::MASS, units::MASS)
    }
}

impl<R: Real> PairLaw<R> {
    /// Normal sub-model: linear spring plus linear dashpot, F_n = k_n xi + gamma_n dxi/dt.
    #[inline(always)]
    pub fn normal_force(&self, overlap: R, approach_rate: R) -> R {
        let f = self.kn * overlap + self.gamma_n * approach_rate;
        match self.damping {
            NormalDamping::Linear => f,
            NormalDamping::LimitDamping => f.max(R::splat(0.0)),
        }
    }

    /// Tangential sub-model: advances the shear displacement `zeta` by `vt dt` and returns the
    /// capped tangential force. `zeta` is the contact's history; the caller keeps it while the
    /// contact lasts and forgets it when the contact ends.
    #[inline(always)]
    pub fn tangential_force(&self, normal: R, vt: R, zeta: &mut R, dt: f64) -> R {
        *zeta += vt * R::splat(dt);
        let z = *zeta;
        let fs = -self.kt * z - self.gamma_t * vt;
        let cap = self.friction * normal.abs();
        match self.tangential {
            TangentialModel::Rescale => {
                let slides = fs.abs().gt(cap);
                let ft = R::pick(slides, || cap.copysign(fs), || fs);
                // Rescale zeta so that the spring and dashpot together give the capped force.
                *zeta = R::pick(slides, || -(ft + self.gamma_t * vt) / self.kt, || z);
                ft
            }
            TangentialModel::PaperSign => {
                let magnitude = fs.abs().min(cap);
                R::pick(
                    z.eq(R::splat(0.0)),
                    || R::splat(0.0),
                    || -magnitude.copysign(z),
                )
            }
        }
    }

    /// The whole law for one contact: normal, then tangential with the normal force as its cap.
    #[inline(always)]
    pub fn force(&self, k: &ContactKinematics<R>, zeta: &mut R, dt: f64) -> ContactForce<R> {
        let normal = self.normal_force(k.overlap, k.approach_rate);
        let tangential = self.tangential_force(normal, k.vt, zeta, dt);
        ContactForce { normal, tangential }
    }
}

impl PairLaw<f64> {
    /// The analytic head-on collision of two bodies of effective mass `m_eff` under the normal
    /// law without damping clipping: (restitution coefficient, contact duration), or `None` if
    /// the contact is overdamped.
    pub fn head_on(&self, m_eff: f64) -> Option<(f64, f64)> {
        let beta = self.gamma_n / (2.0 * m_eff);
        let w2 = self.kn / m_eff - beta * beta;
        if w2 <= 0.0 {
            return None;
        }
        let w = w2.sqrt();
        Some((
            (-std::f64::consts::PI * beta / w).exp(),
            std::f64::consts::PI / w,
        ))
    }
}

impl ContactLaw {
    /// The analytic head-on collision of two bodies of effective mass `m_eff` under the
    /// coefficients as they stand (see [`PairLaw::head_on`]).
    pub fn head_on(&self, m_eff: f64) -> Option<(f64, f64)> {
        self.damped::<f64>(None).head_on(m_eff)
    }

    /// The shortest time scale of a contact, for the time-step check: the half-period of the
    /// undamped disk–disk oscillation (it is shorter than the damped one).
    pub fn contact_time_scale(&self, m_eff: f64) -> f64 {
        std::f64::consts::PI * (m_eff / self.kn).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> ContactLaw {
        crate::scenario::Scenario::default().contact
    }

    #[test]
    fn analytic_head_on_matches_spec_values() {
        let (e, tc) = paper().head_on(0.5).unwrap();
        assert!((e - 0.0583).abs() < 5e-5, "e = {e}");
        assert!((tc - 0.00947).abs() < 5e-6, "tc = {tc}");
        let (e, tc) = paper().head_on(1.0).unwrap();
        assert!((e - 0.184).abs() < 5e-4, "e = {e}");
        assert!((tc - 0.01128).abs() < 5e-6, "tc = {tc}");
    }

    #[test]
    fn coulomb_cap_rescales_history() {
        let law = paper().of_unit_disks();
        let mut zeta = 0.0;
        // A fast slide: the spring-dashpot force exceeds the cap at once.
        let ft = law.tangential_force(10.0, 1.0, &mut zeta, 1e-4);
        assert!((ft.abs() - 5.0).abs() < 1e-12 && ft < 0.0);
        // The rescaled zeta reproduces the capped force exactly.
        assert!((-law.kt * zeta - law.gamma_t * 1.0 - ft).abs() < 1e-9);
    }

    #[test]
    fn rolling_torque_opposes_slip() {
        // Disk i slides along +s over a wall below it; the friction torque must spin it so that
        // the contact point slows down (omega > 0 reduces vt = v.s - r w).
        let law = paper().against_wall(units::MASS);
        let k = disk_wall(
            Vec2::new(0.0, 0.499),
            Vec2::new(-1.0, 0.0),
            0.0,
            0.5,
            Vec2::zeros(),
        )
        .unwrap();
        assert!(k.vt > 0.0);
        let mut zeta = 0.0;
        let f = law.force(&k, &mut zeta, 1e-4);
        assert!(f.tangential < 0.0 && f.torque(0.5) > 0.0);
    }
}
