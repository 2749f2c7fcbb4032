//! Both engines against the physics: the analytic results of docs/model.md (the cases and
//! tolerances `validate` uses, from `beltsim::validate::cases`), persistence of the shear history, no missed contacts, determinism and
//! blow-up detection. Every test runs on every engine.

use crate::common;

use beltsim::engine::{self, Bodies, EngineKind, EngineParams, NewDisk};
use beltsim::geometry::{Segment, Wall};
use beltsim::physics::{units, ContactLaw, Vec2};
use beltsim::protocol::engine_params;
use beltsim::scenario::Scenario;
use beltsim::validate::engines::ENGINES;
use beltsim::validate::{analytic, cases};

fn law() -> ContactLaw {
    engine_params(&Scenario::default(), 0.0).contact
}

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    assert!(
        ((measured - expected) / expected).abs() <= rel,
        "{what}: measured {measured}, analytic {expected}, allowed relative error {rel}"
    );
}

use common::assert_cases;

// The model's head-on values (docs/model.md): e = 0.0583, t_c = 0.00947 sqrt(d/g) disk–disk;
// e = 0.184, t_c = 0.01128 sqrt(d/g) disk–wall. The law's closed form must give them to the
// digits quoted: 1e-3 relative is one unit in the last digit of 0.0583 and 0.00947, 2e-3 of 0.184,
// 1e-3 about two units of 0.01128 (the quoted value is rounded from 0.011285).
#[test]
fn the_contact_law_gives_the_model_s_head_on_values() {
    let (e, tc) = law().head_on(0.5).unwrap();
    within(e, 0.0583, 1e-3, "analytic disk-disk restitution");
    within(tc, 0.00947, 1e-3, "analytic disk-disk contact time");
    let (e, tc) = law().head_on(1.0).unwrap();
    within(e, 0.184, 2e-3, "analytic disk-wall restitution");
    within(tc, 0.01128, 1e-3, "analytic disk-wall contact time");
}

#[test]
fn disk_disk_restitution_and_contact_time() {
    assert_cases(|k| cases::head_on(k, false));
}

#[test]
fn disk_wall_restitution_and_contact_time() {
    assert_cases(|k| cases::head_on(k, true));
}

// The ablation's damping reading (contact.damping_mass = per_unit_mass): half the disk–disk
// damping, the same disk–wall damping, each with its own analytic restitution.
#[test]
fn per_unit_mass_damping_gives_its_own_analytic_restitution() {
    assert_cases(cases::head_on_per_unit_mass);
}

// Where a contact begins within a step moves the discrete restitution: if the first step in
// contact has (almost) zero overlap, velocity Verlet still applies one full step of damping,
// gamma_n v dt, before the spring acts, which takes gamma_n dt = 3 % (wall, dt = 1e-4) of the
// incoming speed. So at every onset phase e lies between the scheme's value times (1 - gamma_n dt)
// and the scheme's value; LAMMPS shows the same (validation/lammps/REPORT.md).
#[test]
fn disk_wall_restitution_moves_with_the_onset_phase_by_at_most_one_step_of_damping() {
    let dt = 1e-4;
    // gamma_n / m_eff with m_eff = m = 1 for a wall.
    let gamma_dt = law().gamma_n * dt;
    for kind in ENGINES {
        let e: Vec<f64> = [0.0, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9]
            .iter()
            .map(|s| analytic::head_on_disk_wall_from(kind, dt, 0.02 + s * dt).restitution)
            .collect();
        eprintln!("engine {}: e by onset phase {e:?}", kind.name());
        let hi = e.iter().cloned().fold(f64::MIN, f64::max);
        let lo = e.iter().cloned().fold(f64::MAX, f64::min);
        let (e_analytic, _) = law().head_on(1.0).unwrap();
        // Without the extra step the half-step damping still lags by O(gamma_n dt).
        within(
            hi,
            e_analytic,
            gamma_dt,
            "largest disk-wall e over onset phases at dt=1e-4",
        );
        // One step of damping at most, to first order in gamma_n dt (the second-order term is
        // allowed for).
        assert!(
            lo >= hi * (1.0 - gamma_dt - gamma_dt * gamma_dt),
            "{}: e spreads from {lo} to {hi} over onset phases, more than one step of damping \
             (gamma_n dt = {gamma_dt})",
            kind.name()
        );
    }
}

// Eq. (1): a disk at rest reaches the belt speed after v/(mu g), having travelled v^2/(2 mu g);
// then it rides with the belt (static friction regime).
#[test]
fn disk_on_belt_reaches_belt_speed_after_v_over_mu_g() {
    assert_cases(cases::belt);
}

#[test]
fn coulomb_cap_holds_for_a_spinning_disk_on_a_wall() {
    assert_cases(cases::coulomb_cap);
}

// The belt's spin brake (belt.spin = braked) and its absence (the paper's free spin).
#[test]
fn the_belt_brakes_a_spin_by_the_face_s_coulomb_torque_or_not_at_all() {
    assert_cases(cases::belt_spin);
}

fn disk(id: u32, pos: (f64, f64), vel: (f64, f64)) -> NewDisk {
    NewDisk {
        vel: Vec2::new(vel.0, vel.1),
        ..NewDisk::at_rest(id, Vec2::new(pos.0, pos.1))
    }
}

/// Paper parameters, belt at rest and (almost) frictionless: a free flight stays free.
fn free_params(dt: f64) -> EngineParams {
    let mut p = engine_params(&Scenario::default(), 0.0);
    p.dt = dt;
    p.belt.friction = 1e-12;
    p
}

/// A belt pulling a disk into a wall and along it: the disk rolls on the wall without
/// slipping, which only the persistent tangential spring can hold (with the history forgotten
/// every step, the static friction would be a dashpot and the contact would creep).
fn the_wall_shear_history_persists_and_the_disk_rolls_without_slipping_on(kind: EngineKind) {
    let mut p = engine_params(&Scenario::default(), 0.0);
    p.belt_velocity = Vec2::new(0.3, -1.0);
    let dt = p.dt;
    let wall = Wall::Segment(Segment::new((-50.0, 0.0), (50.0, 0.0)));
    let mut e = engine::build(
        kind,
        p.clone(),
        &[wall],
        &[disk(0, (0.0, units::RADIUS), (0.0, 0.0))],
    );
    // The belt's pull into the wall and along it, and the static friction rolling needs.
    let pull = p.belt.friction * units::MASS * units::GRAVITY / p.belt_velocity.norm();
    let normal = pull * 1.0;
    let along = pull * 0.3;
    let rolling_friction = along * (units::INERTIA / (units::RADIUS * units::RADIUS))
        / (units::MASS + units::INERTIA / (units::RADIUS * units::RADIUS));
    assert!(
        rolling_friction < p.contact.friction * normal,
        "the test needs static contact"
    );
    for _ in 0..(0.2 / dt) as u64 {
        e.step().unwrap();
    }
    let (x0, steps) = (e.bodies().pos[0].x, (1.0 / dt) as u64);
    let mut slip = 0.0;
    for _ in 0..steps {
        e.step().unwrap();
        let b = e.bodies();
        slip += (b.vel[0].x + b.omega[0] * units::RADIUS) * dt;
    }
    let rolled = e.bodies().pos[0].x - x0;
    // Without history the contact point would creep at (static friction) / gamma_s.
    let creep = rolling_friction / p.contact.gamma_t * 1.0;
    eprintln!("rolled {rolled}, slip {slip}, creep without history {creep}");
    assert!(rolled > 0.01, "the disk rolled {rolled}");
    assert!(
        slip.abs() < 0.01 * creep,
        "slip {slip} over the window; a forgotten history would give {creep}"
    );
}

/// Every pair that overlaps is found: the contact count of each force pass equals a brute
/// force count over the configuration the pass started from, while the pack is pushed
/// against the barrier, the aperture opens, disks leave and are put back.
fn no_contact_is_ever_missed_on(kind: EngineKind) {
    let s = Scenario::default();
    let g = s.geometry();
    let p = engine_params(&s, 2.0);
    let half = 0.5 * s.frame.width - units::RADIUS - 0.02;
    let mut disks = Vec::new();
    let (dx, dy) = (1.03, 1.03 * 0.75f64.sqrt());
    let mut row = 0;
    while disks.len() < 200 {
        let y = 0.6 + row as f64 * dy;
        let mut x = -half + if row % 2 == 1 { 0.5 * dx } else { 0.0 };
        while x <= half && disks.len() < 200 {
            disks.push(disk(disks.len() as u32, (x, y), (0.0, 0.0)));
            x += dx;
        }
        row += 1;
    }
    let mut e = engine::build(kind, p, &g.closed, &disks);
    let mut walls = g.closed.clone();
    let brute = |b: &Bodies, walls: &[Wall]| -> usize {
        let mut n = 0;
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                if (b.pos[i] - b.pos[j]).norm_squared() < units::DIAMETER * units::DIAMETER {
                    n += 1;
                }
            }
            for w in walls {
                let d2 = (b.pos[i] - w.closest_point(b.pos[i])).norm_squared();
                if d2 < units::RADIUS * units::RADIUS && d2 != 0.0 {
                    n += 1;
                }
            }
        }
        n
    };
    let mut next_id = disks.len() as u32;
    let mut max_contacts = 0;
    for k in 0..70_000u64 {
        if k == 10_000 {
            e.set_walls(&g.open);
            walls = g.open.clone();
        }
        if k % 250 == 0 {
            let b = e.bodies();
            let gone: Vec<u32> = (0..b.len())
                .filter(|&i| g.is_removed(b.pos[i]))
                .map(|i| b.id[i])
                .collect();
            if !gone.is_empty() {
                e.remove(&gone);
                let b = e.bodies();
                let free = (0..20)
                    .map(|k| Vec2::new(-10.0 + 1.1 * k as f64, 20.0))
                    .find(|x| b.pos.iter().all(|p| (p - x).norm() > 1.05));
                if let Some(x) = free {
                    e.insert(disk(next_id, (x.x, x.y), (0.0, 0.0)));
                    next_id += 1;
                }
            }
        }
        // The configuration a step's force pass sees: velocity Verlet (reference) computes the
        // forces at the positions it has just drifted to, rapier's symplectic Euler at those the
        // step starts from.
        let before = brute(e.bodies(), &walls);
        e.step().unwrap();
        let expected = match kind {
            EngineKind::Reference => brute(e.bodies(), &walls),
            EngineKind::Rapier => before,
        };
        assert_eq!(
            e.contact_count(),
            expected,
            "{} engine, step {k}",
            kind.name()
        );
        max_contacts = max_contacts.max(expected);
    }
    let b = e.bodies();
    let ymin = b.pos.iter().map(|p| p.y).fold(f64::MAX, f64::min);
    eprintln!(
        "max contacts {max_contacts}, inserted {}, remaining {}, lowest y {ymin}",
        next_id - disks.len() as u32,
        b.len()
    );
    assert!(
        max_contacts > 200,
        "the pack was in contact ({max_contacts})"
    );
    assert!(
        next_id > disks.len() as u32,
        "disks left through the aperture"
    );
}

fn two_identical_runs_are_identical_on(kind: EngineKind) {
    let s = Scenario::default();
    let g = s.geometry();
    let run = || {
        let disks =
            beltsim::protocol::placement::place(&[1.0; 150], g.placement, &g.closed, 3).unwrap();
        let mut e = engine::build(kind, engine_params(&s, 3.0), &g.closed, &disks);
        for _ in 0..5000 {
            e.step().unwrap();
        }
        e.set_walls(&g.open);
        for _ in 0..5000 {
            e.step().unwrap();
        }
        e.bodies().clone()
    };
    let (a, b) = (run(), run());
    assert_eq!(a.pos, b.pos);
    assert_eq!(a.vel, b.vel);
    assert_eq!(a.omega, b.omega);
}

fn a_blow_up_is_reported_on(kind: EngineKind) {
    // Two disks started deep inside each other: the overlap bound stops the run.
    let p = free_params(1e-4);
    let disks = [
        disk(0, (0.0, 3.0), (0.0, 0.0)),
        disk(1, (0.5, 3.0), (0.0, 0.0)),
    ];
    let mut e = engine::build(kind, p, &[], &disks);
    match e.step() {
        Err(beltsim::engine::SimError::Overlap { .. }) => {}
        other => panic!("expected an overlap error, got {other:?}"),
    }
}

/// Throughput on a packed pile of 2000 disks pushed against the closed barrier (run with
/// `cargo test --release --test rapier_engine -- --ignored --nocapture`).

#[test]
fn the_wall_shear_history_persists_and_the_disk_rolls_without_slipping() {
    for kind in ENGINES {
        the_wall_shear_history_persists_and_the_disk_rolls_without_slipping_on(kind);
    }
}

#[test]
fn no_contact_is_ever_missed() {
    for kind in ENGINES {
        no_contact_is_ever_missed_on(kind);
    }
}

#[test]
fn two_identical_runs_are_identical() {
    for kind in ENGINES {
        two_identical_runs_are_identical_on(kind);
    }
}

#[test]
fn a_blow_up_is_reported() {
    for kind in ENGINES {
        a_blow_up_is_reported_on(kind);
    }
}
