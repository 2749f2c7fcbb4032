//! The rapier engine against the physics: analytic head-on collisions, the belt's Eq. (1),
//! persistence of the shear history, no missed contacts, determinism.

use beltsim::engine::rapier::RapierEngine;
use beltsim::engine::{self, Bodies, Engine, EngineKind, EngineParams, NewDisk};
use beltsim::geometry::{Segment, Wall};
use beltsim::physics::{units, Vec2};
use beltsim::protocol::engine_params;
use beltsim::scenario::Scenario;

fn disk(id: u32, pos: (f64, f64), vel: (f64, f64)) -> NewDisk {
    NewDisk {
        id,
        pos: Vec2::new(pos.0, pos.1),
        vel: Vec2::new(vel.0, vel.1),
        omega: 0.0,
    }
}

/// Paper parameters, belt at rest and (almost) frictionless: a free flight stays free.
fn free_params(dt: f64) -> EngineParams {
    let mut p = engine_params(&Scenario::default(), 0.0);
    p.dt = dt;
    p.belt.friction = 1e-12;
    p
}

/// Restitution and contact duration of a damped linear spring of effective mass `m_eff`.
fn analytic(p: &EngineParams, m_eff: f64) -> (f64, f64) {
    let beta = p.contact.gamma_n / (2.0 * m_eff);
    let w = (p.contact.kn / m_eff - beta * beta).sqrt();
    (
        (-std::f64::consts::PI * beta / w).exp(),
        std::f64::consts::PI / w,
    )
}

/// Steps `e` until a contact measured by `overlap` has begun and ended; returns
/// (restitution along `normal`, contact time).
fn collide(
    e: &mut dyn Engine,
    dt: f64,
    overlap: impl Fn(&Bodies) -> f64,
    rel_normal_velocity: impl Fn(&Bodies) -> f64,
) -> (f64, f64) {
    let before = rel_normal_velocity(e.bodies());
    let mut touching_steps = 0u64;
    let mut started = false;
    for _ in 0..2_000_000 {
        e.step().unwrap();
        if overlap(e.bodies()) > 0.0 {
            started = true;
            touching_steps += 1;
        } else if started {
            let after = rel_normal_velocity(e.bodies());
            return (-after / before, touching_steps as f64 * dt);
        }
    }
    panic!("the contact did not end");
}

fn head_on_disk_disk(dt: f64, tol: f64) {
    let p = free_params(dt);
    let (e_th, tc_th) = analytic(&p, 0.5 * units::MASS);
    let gap = 0.01;
    let x0 = units::RADIUS + 0.5 * gap;
    let disks = [
        disk(0, (-x0, 3.0), (0.5, 0.0)),
        disk(1, (x0, 3.0), (-0.5, 0.0)),
    ];
    let mut e = engine::build(EngineKind::Rapier, p, &[], &disks);
    // n points from disk 1 to disk 0: (-1, 0); approaching means (v0 - v1) . n < 0.
    let (e_m, tc_m) = collide(
        e.as_mut(),
        dt,
        |b| units::DIAMETER - (b.pos[0] - b.pos[1]).norm(),
        |b| (b.vel[0] - b.vel[1]).dot(&Vec2::new(-1.0, 0.0)),
    );
    assert!(
        (e_m / e_th - 1.0).abs() < tol,
        "dt {dt}: restitution {e_m} vs analytic {e_th}"
    );
    assert!(
        (tc_m / tc_th - 1.0).abs() < tol,
        "dt {dt}: contact time {tc_m} vs analytic {tc_th}"
    );
    println!("disk-disk dt {dt}: e {e_m} (analytic {e_th}), t_c {tc_m} (analytic {tc_th})");
    let b = e.bodies();
    assert!(
        b.omega.iter().all(|w| w.abs() < 1e-12),
        "a head-on impact spins nothing"
    );
    assert!(b.vel.iter().all(|v| v.y.abs() < 1e-12));
}

fn head_on_disk_wall(dt: f64, tol: f64) {
    let p = free_params(dt);
    let (e_th, tc_th) = analytic(&p, units::MASS);
    let wall = Wall::Segment(Segment::new((-5.0, 0.0), (5.0, 0.0)));
    let disks = [disk(0, (0.3, units::RADIUS + 0.005), (0.0, -1.0))];
    let mut e = engine::build(EngineKind::Rapier, p, std::slice::from_ref(&wall), &disks);
    let (e_m, tc_m) = collide(
        e.as_mut(),
        dt,
        |b| units::RADIUS - wall.distance(b.pos[0]),
        |b| b.vel[0].y,
    );
    println!("disk-wall dt {dt}: e {e_m} (analytic {e_th}), t_c {tc_m} (analytic {tc_th})");
    assert!(
        (e_m / e_th - 1.0).abs() < tol,
        "dt {dt}: restitution {e_m} vs analytic {e_th}"
    );
    assert!(
        (tc_m / tc_th - 1.0).abs() < tol,
        "dt {dt}: contact time {tc_m} vs analytic {tc_th}"
    );
}

#[test]
fn head_on_disk_disk_matches_the_damped_spring_at_fine_dt() {
    head_on_disk_disk(1e-5, 0.01);
}

#[test]
fn head_on_disk_disk_is_close_to_the_damped_spring_at_the_paper_dt() {
    head_on_disk_disk(1e-4, 0.06);
}

#[test]
fn head_on_disk_wall_matches_the_damped_spring_at_fine_dt() {
    head_on_disk_wall(1e-5, 0.01);
}

#[test]
fn head_on_disk_wall_is_close_to_the_damped_spring_at_the_paper_dt() {
    head_on_disk_wall(1e-4, 0.06);
}

/// Eq. (1): a disk released at rest on a belt moving at v reaches v after v/(mu g), having
/// travelled v^2/(2 mu g), and then rides with the belt.
fn released_on_the_belt(mu: f64) {
    let v = 1.0;
    let mut p = engine_params(&Scenario::default(), v);
    p.belt.friction = mu;
    let dt = p.dt;
    let belt = p.belt_velocity;
    assert!((belt.norm() - v).abs() < 1e-12);
    let dir = belt / v;
    let mut e = engine::build(
        EngineKind::Rapier,
        p,
        &[],
        &[disk(0, (0.0, 0.0), (0.0, 0.0))],
    );
    let t_th = v / (mu * units::GRAVITY);
    let s_th = v * v / (2.0 * mu * units::GRAVITY);
    let mut t_reach = None;
    let steps = ((t_th + 1.0) / dt) as u64;
    for k in 1..=steps {
        e.step().unwrap();
        let b = e.bodies();
        let t = k as f64 * dt;
        let along = b.vel[0].dot(&dir);
        match t_reach {
            None if along >= v => {
                let s = b.pos[0].dot(&dir);
                assert!(
                    (t / t_th - 1.0).abs() < 0.01,
                    "mu {mu}: reached v after {t}, Eq. (1) gives {t_th}"
                );
                assert!(
                    (s / s_th - 1.0).abs() < 0.01,
                    "mu {mu}: travelled {s}, Eq. (1) gives {s_th}"
                );
                println!("mu {mu}: reached v after {t} (Eq. 1: {t_th}), travelled {s} ({s_th})");
                t_reach = Some(t);
            }
            // Past the spring-dashpot transient (decay rate gamma_s / 2m), it rides the belt.
            Some(t0) if t > t0 + 0.1 => {
                assert!(
                    (b.vel[0] - belt).norm() < 1e-3 * v,
                    "mu {mu}: at t = {t} the disk moves at {:?}, the belt at {belt:?}",
                    b.vel[0]
                );
            }
            _ => {}
        }
    }
    assert!(
        t_reach.is_some(),
        "mu {mu}: never reached the belt velocity"
    );
}

#[test]
fn a_disk_released_on_the_belt_follows_eq_1_at_mu_0_5() {
    released_on_the_belt(0.5);
}

#[test]
fn a_disk_released_on_the_belt_follows_eq_1_at_mu_0_2() {
    released_on_the_belt(0.2);
}

/// A belt pulling a disk into a wall and along it: the disk rolls on the wall without
/// slipping, which only the persistent tangential spring can hold (with the history forgotten
/// every step, the static friction would be a dashpot and the contact would creep).
#[test]
fn the_wall_shear_history_persists_and_the_disk_rolls_without_slipping() {
    let mut p = engine_params(&Scenario::default(), 0.0);
    p.belt_velocity = Vec2::new(0.3, -1.0);
    let dt = p.dt;
    let wall = Wall::Segment(Segment::new((-50.0, 0.0), (50.0, 0.0)));
    let mut e = engine::build(
        EngineKind::Rapier,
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
    println!("rolled {rolled}, slip {slip}, creep without history {creep}");
    assert!(rolled > 0.01, "the disk rolled {rolled}");
    assert!(
        slip.abs() < 0.01 * creep,
        "slip {slip} over the window; a forgotten history would give {creep}"
    );
}

/// Every pair that overlaps is found: the contact count of each force pass equals a brute
/// force count over the configuration the pass started from, while the pack is pushed
/// against the barrier, the aperture opens, disks leave and are put back.
#[test]
fn no_contact_is_ever_missed() {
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
    let mut e = engine::build(EngineKind::Rapier, p, &g.closed, &disks);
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
        let expected = brute(e.bodies(), &walls);
        e.step().unwrap();
        assert_eq!(e.contact_count(), expected, "step {k}");
        max_contacts = max_contacts.max(expected);
    }
    let b = e.bodies();
    let ymin = b.pos.iter().map(|p| p.y).fold(f64::MAX, f64::min);
    println!(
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

#[test]
fn two_identical_runs_are_identical() {
    let s = Scenario::default();
    let g = s.geometry();
    let run = || {
        let disks = beltsim::placement::place(150, g.placement, &g.closed, 3).unwrap();
        let mut e = engine::build(
            EngineKind::Rapier,
            engine_params(&s, 3.0),
            &g.closed,
            &disks,
        );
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

#[test]
fn a_blow_up_is_reported() {
    // Two disks started deep inside each other: the overlap bound stops the run.
    let p = free_params(1e-4);
    let disks = [
        disk(0, (0.0, 3.0), (0.0, 0.0)),
        disk(1, (0.5, 3.0), (0.0, 0.0)),
    ];
    let mut e = engine::build(EngineKind::Rapier, p, &[], &disks);
    match e.step() {
        Err(beltsim::engine::SimError::Overlap { .. }) => {}
        other => panic!("expected an overlap error, got {other:?}"),
    }
}

/// Throughput on a packed pile of 2000 disks pushed against the closed barrier (run with
/// `cargo test --release --test rapier_engine -- --ignored --nocapture`).
#[test]
#[ignore]
fn throughput_of_a_packed_pile() {
    let s = Scenario::default();
    let g = s.geometry();
    let n = 2000;
    let half = 0.5 * s.frame.width - units::RADIUS - 0.02;
    let mut disks = Vec::new();
    let (dx, dy) = (1.0, 0.75f64.sqrt());
    let mut row = 0;
    while disks.len() < n {
        let y = 0.5 + row as f64 * dy;
        let mut x = -half + if row % 2 == 1 { 0.5 * dx } else { 0.0 };
        while x <= half && disks.len() < n {
            disks.push(disk(disks.len() as u32, (x, y), (0.0, 0.0)));
            x += dx;
        }
        row += 1;
    }
    for kind in [EngineKind::Reference, EngineKind::Rapier] {
        let mut e = engine::build(kind, engine_params(&s, 1.0), &g.closed, &disks);
        for _ in 0..2000 {
            e.step().unwrap();
        }
        let steps = 5000;
        let t = std::time::Instant::now();
        for _ in 0..steps {
            e.step().unwrap();
        }
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{}: {:.3e} particle-steps/s, {} contacts",
            kind.name(),
            (steps * n) as f64 / secs,
            e.contact_count()
        );
    }
    let mut e = RapierEngine::new(engine_params(&s, 1.0), &g.closed, &disks);
    e.enable_timing();
    for _ in 0..5000 {
        e.step().unwrap();
    }
    println!(
        "rapier stages {:?}, candidates {:?}, graph refreshes {}",
        e.stage_seconds().unwrap(),
        e.candidate_counts(),
        e.graph_refreshes()
    );
}
