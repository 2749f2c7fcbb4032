//! The analytic cases, defined once: what is measured on an engine, the exact value from the
//! model (docs/model.md), the tolerance and why it is that wide. `validate` tabulates them over
//! every engine; `tests/integration/engines.rs` asserts them on every engine.

use super::analytic;
use crate::engine::EngineKind;
use crate::protocol;
use crate::scenario::Scenario;

/// How close a measurement must come.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// |measured - analytic| / analytic at most this.
    Relative(f64),
    /// measured below this (the analytic value is 0).
    Below(f64),
    /// measured in [lo, hi].
    Within(f64, f64),
}

impl std::fmt::Display for Tolerance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Tolerance::Relative(r) => write!(f, "{} %", r * 100.0),
            Tolerance::Below(b) => write!(f, "< {b:e}"),
            Tolerance::Within(lo, hi) => write!(f, "[{lo}, {hi}]"),
        }
    }
}

/// One analytic case measured on one engine.
#[derive(Clone, Debug)]
pub struct Checked {
    pub case: String,
    pub analytic: f64,
    pub measured: f64,
    pub tolerance: Tolerance,
    /// Why the tolerance is what it is.
    pub why: &'static str,
}

impl Checked {
    pub fn pass(&self) -> bool {
        let m = self.measured;
        match self.tolerance {
            Tolerance::Relative(r) => ((m - self.analytic) / self.analytic).abs() <= r,
            Tolerance::Below(b) => m < b,
            Tolerance::Within(lo, hi) => m >= lo && m <= hi,
        }
    }

    /// The case, the numbers and the reason, for a failed assertion.
    pub fn describe(&self) -> String {
        format!(
            "{}: measured {}, analytic {}, tolerance {} ({})",
            self.case, self.measured, self.analytic, self.tolerance, self.why
        )
    }
}

/// The restitution of collision `c` against the analytic `e`, named "`what`: restitution".
fn restitution_check(
    what: &str,
    e: f64,
    c: &analytic::Collision,
    tol: Tolerance,
    why: &'static str,
) -> Checked {
    checked(format!("{what}: restitution"), e, c.restitution, tol, why)
}

/// The contact time of collision `c` against the analytic `tc` [sqrt(d/g)].
fn contact_time_check(
    what: &str,
    tc: f64,
    c: &analytic::Collision,
    tol: Tolerance,
    why: &'static str,
) -> Checked {
    checked(
        format!("{what}: contact time [sqrt(d/g)]"),
        tc,
        c.contact_time,
        tol,
        why,
    )
}

fn checked(
    case: String,
    analytic: f64,
    measured: f64,
    tolerance: Tolerance,
    why: &'static str,
) -> Checked {
    Checked {
        case,
        analytic,
        measured,
        tolerance,
        why,
    }
}

/// The time steps of the head-on collisions and their relative tolerances.
pub const HEAD_ON_STEPS: [(f64, f64, &str); 2] = [
    (
        1e-5,
        0.01,
        "at dt = 1e-5 the contact spans about 1000 steps: the scheme's error is far below 1 %",
    ),
    (
        1e-4,
        0.06,
        "at the paper's dt = 1e-4 the damping at the half-step velocity is visibly off: an \
         established code (LAMMPS) gives 0.0554 against the analytic 0.0583, 5 % low",
    ),
];

/// Head-on collision, disk–disk (`wall = false`) or disk–wall: restitution and contact time at
/// each of [`HEAD_ON_STEPS`].
pub fn head_on(kind: EngineKind, wall: bool) -> Vec<Checked> {
    let law = protocol::engine_params(&Scenario::default(), 0.0).contact;
    // The effective mass of the pair: m/2 between two disks, m against a wall.
    let (e, tc) = law
        .head_on(if wall { 1.0 } else { 0.5 })
        .expect("the paper's contact is underdamped");
    let what = if wall { "disk–wall" } else { "disk–disk" };
    let mut out = Vec::new();
    for (dt, rel, why) in HEAD_ON_STEPS {
        let c = if wall {
            analytic::head_on_disk_wall(kind, dt)
        } else {
            analytic::head_on_disk_disk(kind, dt)
        };
        let tol = Tolerance::Relative(rel);
        out.push(checked(
            format!("{what} restitution, dt = {dt:e}"),
            e,
            c.restitution,
            tol,
            why,
        ));
        out.push(checked(
            format!("{what} contact time [sqrt(d/g)], dt = {dt:e}"),
            tc,
            c.contact_time,
            tol,
            why,
        ));
    }
    out
}

/// The radii of the unequal head-on collision [d]: d and sqrt(2) d, masses m and 2 m.
pub const UNEQUAL_RADII: [f64; 2] = [0.5, std::f64::consts::FRAC_1_SQRT_2];

/// The time step at which the unequal pair's restitution is held to 1 % under `effective`
/// damping (see [`head_on_unequal`]).
pub const UNEQUAL_CONVERGED_DT: f64 = 1e-6;

/// Head-on collision of two unequal disks (mass ratio 1:2) under each damping convention:
/// restitution and contact time from the analytic solution with the effective mass
/// m_1 m_2 / (m_1 + m_2) = 2m/3 (and, under `effective`, the damping that mass gives).
///
/// The contact time is held to the equal-disk tolerances at each of [`HEAD_ON_STEPS`], and so is
/// the restitution under `constant`. Under `effective` the pair is damped nearer to critical
/// (beta/omega = 1.22 against 0.90 for two disks of diameter d: the damping grows with m_eff, the
/// frequency falls), where e = exp(-pi beta/omega) is the more sensitive to the scheme's
/// O(gamma_n dt / m_eff) damping error: its discrete restitution lies 1.1 % (dt = 1e-5) and 12 %
/// (dt = 1e-4) below analytic, and LAMMPS integrating the same contact gives the same to four
/// digits (tests/integration/lammps.rs holds both engines to it). So under `effective` the
/// restitution is held to 1 % of analytic at [`UNEQUAL_CONVERGED_DT`], where it has converged.
pub fn head_on_unequal(kind: EngineKind) -> Vec<Checked> {
    use crate::physics::{contact::effective_mass, units, DampingMass};
    let [m1, m2] = UNEQUAL_RADII.map(|r| units::mass_of(2.0 * r));
    let mut out = Vec::new();
    for damping in [DampingMass::Effective, DampingMass::Constant] {
        let mut law = protocol::engine_params(&Scenario::default(), 0.0).contact;
        law.damping_mass = damping;
        let (e, tc) = law
            .between(m1, m2)
            .head_on(effective_mass(m1, m2))
            .expect("underdamped");
        let converged = (
            UNEQUAL_CONVERGED_DT,
            0.01,
            "at dt = 1e-6 the contact spans 13 000 steps: the scheme has converged to well within 1 %",
        );
        let steps = HEAD_ON_STEPS
            .iter()
            .map(|&(dt, rel, why)| (dt, rel, why, true));
        let steps = steps.chain(std::iter::once((
            converged.0,
            converged.1,
            converged.2,
            false,
        )));
        for (dt, rel, why, equal_disk_step) in steps {
            let mut p = analytic::beltless_params(dt);
            p.contact = law;
            let c = analytic::head_on_disks(kind, p, UNEQUAL_RADII);
            let what = format!(
                "disks 1:2 in mass, damping_mass = {}, dt = {dt:e}",
                damping.name()
            );
            let tol = Tolerance::Relative(rel);
            if damping == DampingMass::Constant || !equal_disk_step {
                out.push(restitution_check(&what, e, &c, tol, why));
            }
            if equal_disk_step {
                out.push(contact_time_check(&what, tc, &c, tol, why));
            }
        }
    }
    out
}

/// Head-on collisions under `contact.damping_mass = per_unit_mass` (the paper's gamma read as
/// LAMMPS's per-unit-effective-mass coefficients: gamma_n m/2 between two disks of diameter d,
/// gamma_n m against a wall): restitution and contact time from the analytic solution with that
/// damping, at each of [`HEAD_ON_STEPS`] with their tolerances (the pair is less damped than
/// under the default, so the scheme's error is smaller than the tolerances allow for).
pub fn head_on_per_unit_mass(kind: EngineKind) -> Vec<Checked> {
    use crate::physics::{contact::effective_mass, units, DampingMass};
    let mut law = protocol::engine_params(&Scenario::default(), 0.0).contact;
    law.damping_mass = DampingMass::PerUnitMass;
    let m = units::MASS;
    let mut out = Vec::new();
    for wall in [false, true] {
        let (pair_law, m_eff) = if wall {
            (law.against_wall(m), m)
        } else {
            (law.between(m, m), effective_mass(m, m))
        };
        let (e, tc) = pair_law.head_on(m_eff).expect("underdamped");
        for (dt, rel, why) in HEAD_ON_STEPS {
            let mut p = analytic::beltless_params(dt);
            p.contact = law;
            let c = if wall {
                analytic::head_on_disk_wall_with(kind, p)
            } else {
                analytic::head_on_disks(kind, p, [units::RADIUS; 2])
            };
            let what = format!(
                "{}, damping_mass = per_unit_mass, dt = {dt:e}",
                if wall { "disk–wall" } else { "disk–disk" }
            );
            let tol = Tolerance::Relative(rel);
            out.push(restitution_check(&what, e, &c, tol, why));
            out.push(contact_time_check(&what, tc, &c, tol, why));
        }
    }
    out
}

/// The belt cases: (v, mu) of the disk started at rest on the belt.
pub const BELT_CASES: [(f64, f64); 2] = [(1.0, 0.5), (2.0, 0.2)];

/// A disk at rest on the belt reaches the belt speed after v/(mu g), having travelled
/// v²/(2 mu g), and then rides with it (the static regime).
pub fn belt(kind: EngineKind) -> Vec<Checked> {
    belt_of(kind, crate::physics::units::RADIUS)
}

/// Diameters of the belt cases of [`belt_sizes`] [d].
pub const BELT_DIAMETERS: [f64; 2] = [0.5, 1.4];

/// [`belt`] for disks of other sizes: the belt's force mu m_i g is proportional to the mass, so
/// the times and distances are those of the unit disk.
pub fn belt_sizes(kind: EngineKind) -> Vec<Checked> {
    BELT_DIAMETERS
        .iter()
        .flat_map(|&d| {
            belt_of(kind, 0.5 * d).into_iter().map(move |mut c| {
                c.case = format!("d = {d} d, {}", c.case);
                c
            })
        })
        .collect()
}

fn belt_of(kind: EngineKind, radius: f64) -> Vec<Checked> {
    let why_time = "the acceleration is mu g exactly while the disk slides; 1 % covers the last \
                    step and the shear spring's loading as it sticks";
    let why_slip = "once stuck, the belt's shear spring holds the disk: only rounding is left";
    let mut out = Vec::new();
    for (v, mu) in BELT_CASES {
        let r = analytic::belt_start_of(kind, v, mu, 1e-4, radius);
        let rel = Tolerance::Relative(0.01);
        out.push(checked(
            format!("belt: time to v = {v}, mu = {mu} [sqrt(d/g)]"),
            v / mu,
            r.reach_time,
            rel,
            why_time,
        ));
        out.push(checked(
            format!("belt: stop distance v²/(2 mu g), v = {v}, mu = {mu} [d]"),
            v * v / (2.0 * mu),
            r.distance,
            rel,
            why_time,
        ));
        out.push(checked(
            format!("belt: slip once at belt speed, v = {v}, mu = {mu}"),
            0.0,
            r.max_slip_after,
            Tolerance::Below(1e-6),
            why_slip,
        ));
    }
    out
}

/// A disk spinning at omega0 on a belt at rest. `belt.spin = braked`: Coulomb friction over the
/// face, (2/3) mu m g r, decelerates it at (4/3) mu g / r, so it stops after 3 omega0 r / (4 mu g)
/// (the dashpot's last, exponential approach at the rate gamma_s / m = 200 sqrt(g/d) adds about
/// 0.03 sqrt(d/g)); `free` (the paper's belt): no torque, the spin stays omega0 exactly. Neither
/// moves the centre. Unit disk and a large one (the torque and the inertia scale alike with m).
pub fn belt_spin(kind: EngineKind) -> Vec<Checked> {
    use crate::physics::BeltSpin;
    let (omega0, mu, dt) = (6.0, 0.5, 1e-4);
    let mut out = Vec::new();
    for d in [1.0, 1.4] {
        let r = 0.5 * d;
        let stop = 3.0 * omega0 * r / (4.0 * mu);
        let braked = analytic::spin_on_belt(kind, omega0, mu, BeltSpin::Braked, dt, r, stop + 1.0);
        out.push(checked(
            format!("belt spin braked: stop time 3 omega0 r/(4 mu g), d = {d} d, omega0 = {omega0} [sqrt(d/g)]"),
            stop,
            braked.stop_time.unwrap_or(f64::INFINITY),
            Tolerance::Relative(0.01),
            "constant Coulomb torque while it spins; 1 % covers the dashpot's last 0.03 sqrt(d/g)",
        ));
        out.push(checked(
            format!("belt spin braked: |omega| 1 sqrt(d/g) after the stop, d = {d} d [sqrt(g/d)]"),
            0.0,
            braked.omega_end.abs(),
            Tolerance::Below(1e-9),
            "the dashpot decays the rest at 200 per sqrt(d/g)",
        ));
        let free = analytic::spin_on_belt(kind, omega0, mu, BeltSpin::Free, dt, r, stop);
        out.push(checked(
            format!("belt spin free: omega after {stop} sqrt(d/g), d = {d} d [sqrt(g/d)]"),
            omega0,
            free.omega_end,
            Tolerance::Relative(1e-12),
            "the paper's belt exerts no torque",
        ));
        out.push(checked(
            format!("belt spin: largest centre speed, d = {d} d [sqrt(d g)]"),
            0.0,
            braked.max_speed.max(free.max_speed),
            Tolerance::Below(1e-12),
            "a torque does not move the centre",
        ));
    }
    out
}

/// The initial spin of the disk pressed onto a wall [sqrt(g/d)].
pub const SPIN_OMEGA0: f64 = 6.0;

/// A spinning disk pressed onto a wall by the belt (F_n = mu m g): while it slides the friction
/// is the Coulomb cap mu_p F_n (never above), so it accelerates at mu_p F_n / m; it rolls from
/// v_x = omega0 r / 3 on and keeps that speed (the rescaled history stores no spring that would
/// snap back once sliding stops).
pub fn coulomb_cap(kind: EngineKind) -> Vec<Checked> {
    let mu_p = protocol::engine_params(&Scenario::default(), 0.0)
        .contact
        .friction;
    let r = analytic::spinning_disk_on_wall(kind, SPIN_OMEGA0, 1e-4);
    let why_load = "the normal load oscillates with the wall spring about mu m g; 2 % covers it";
    vec![
        checked(
            "Coulomb cap: max |F_t| / (mu_p F_n) while sliding".into(),
            1.0,
            r.max_friction_ratio,
            Tolerance::Within(0.98, 1.0 + 1e-6),
            "the cap is exact (1 up to rounding, never above); the ratio is the largest seen \
             while the load oscillates, 2 % below covers that",
        ),
        checked(
            "Coulomb cap: sliding acceleration mu_p F_n / m [g]".into(),
            mu_p * r.normal_load,
            r.sliding_acceleration,
            Tolerance::Relative(0.02),
            why_load,
        ),
        checked(
            "Coulomb cap: rolling speed omega0 r / 3 [sqrt(d g)]".into(),
            SPIN_OMEGA0 * 0.5 / 3.0,
            r.rolling_speed,
            Tolerance::Relative(0.01),
            "rolling starts within a step of the analytic time; 1 % covers the step and the load's oscillation",
        ),
        checked(
            "Coulomb cap: rolling speed 2 sqrt(d/g) later [sqrt(d g)]".into(),
            r.rolling_speed,
            r.rolling_speed_later,
            Tolerance::Relative(1e-3),
            "a rolling disk on a wall keeps its speed; 0.1 % allows the belt's creep at rest",
        ),
    ]
}

/// Every analytic case on one engine, in table order.
pub fn all(kind: EngineKind) -> Vec<Checked> {
    let mut out = head_on(kind, false);
    out.extend(head_on(kind, true));
    out.extend(head_on_unequal(kind));
    out.extend(head_on_per_unit_mass(kind));
    out.extend(belt(kind));
    out.extend(belt_sizes(kind));
    out.extend(coulomb_cap(kind));
    out.extend(belt_spin(kind));
    out
}
