//! Small systems with an analytic answer, run on any engine. Each function returns what the
//! engine measured; the tests and `validate` compare it with the analytic value.

use crate::engine::{self, EngineKind, EngineParams, NewDisk};
use crate::geometry::{Segment, Wall};
use crate::physics::{units, Vec2};
use crate::protocol::engine_params;
use crate::scenario::Scenario;

/// The paper's parameters with the belt switched off (a friction of 1e-12 caps its force at
/// 1e-12 m g) and time step `dt`.
pub fn beltless_params(dt: f64) -> EngineParams {
    let mut p = engine_params(&Scenario::default(), 0.0);
    p.belt.friction = 1e-12;
    p.dt = dt;
    p
}

/// What a head-on collision measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// Normal relative speed after the contact over the one before.
    pub restitution: f64,
    /// Time with positive overlap [sqrt(d/g)].
    pub contact_time: f64,
}

fn collide(
    kind: EngineKind,
    params: EngineParams,
    walls: &[Wall],
    disks: &[NewDisk],
    gap: impl Fn(&crate::engine::Bodies) -> (f64, f64),
) -> Collision {
    let dt = params.dt;
    let mut e = engine::build(kind, params, walls, disks);
    let (_, before) = gap(e.bodies());
    let (mut touching, mut steps_in_contact, mut ended) = (false, 0u64, false);
    for _ in 0..(1.0 / dt) as u64 {
        e.step().expect("a head-on collision does not blow up");
        let (overlap, _) = gap(e.bodies());
        if overlap > 0.0 {
            touching = true;
            steps_in_contact += 1;
        } else if touching {
            ended = true;
            break;
        }
    }
    assert!(ended, "the contact did not end within 1 sqrt(d/g)");
    let (_, after) = gap(e.bodies());
    Collision {
        restitution: -after / before,
        contact_time: steps_in_contact as f64 * dt,
    }
}

/// Two disks approaching head-on at relative speed 2 sqrt(d g), no spin.
pub fn head_on_disk_disk(kind: EngineKind, dt: f64) -> Collision {
    head_on_disks(kind, beltless_params(dt), [units::RADIUS, units::RADIUS])
}

/// Two disks of these radii [d] approaching head-on at 1 sqrt(d g) each, no spin, from 0.04 d
/// apart, under `params` (their contact law, its damping convention, dt).
pub fn head_on_disks(kind: EngineKind, params: EngineParams, radii: [f64; 2]) -> Collision {
    head_on_disks_from(kind, params, radii, 0.04)
}

/// The same from a start `gap` [d] between the surfaces (see [`head_on_disk_wall_from`] on the
/// onset phase).
pub fn head_on_disks_from(
    kind: EngineKind,
    params: EngineParams,
    radii: [f64; 2],
    gap: f64,
) -> Collision {
    let at = |id: u32, x: f64, vx: f64, radius: f64| NewDisk {
        vel: Vec2::new(vx, 0.0),
        radius,
        ..NewDisk::at_rest(id, Vec2::new(x, 0.0))
    };
    let disks = [
        at(0, -(radii[0] + 0.5 * gap), 1.0, radii[0]),
        at(1, radii[1] + 0.5 * gap, -1.0, radii[1]),
    ];
    collide(kind, params, &[], &disks, |b| {
        // (overlap, normal relative velocity of 0 with respect to 1 along +x)
        (
            radii[0] + radii[1] - (b.pos[1] - b.pos[0]).norm(),
            b.vel[0].x - b.vel[1].x,
        )
    })
}

/// A disk hitting a flat wall head-on at 1 sqrt(d g), no spin, from 0.02 d away.
pub fn head_on_disk_wall(kind: EngineKind, dt: f64) -> Collision {
    head_on_disk_wall_from(kind, dt, 0.02)
}

/// The same from a start `gap` [d] to the wall: where the contact begins within a time step (its
/// onset phase) moves the discrete restitution by up to one step of damping at zero overlap.
pub fn head_on_disk_wall_from(kind: EngineKind, dt: f64, gap: f64) -> Collision {
    let walls = [Wall::Segment(Segment::new((-5.0, 0.0), (5.0, 0.0)))];
    let up = Vec2::new(0.0, 1.0);
    head_on_at(kind, dt, &walls, Vec2::zeros(), up, gap)
}

/// [`head_on_disk_wall`] under `params` (their contact law and dt), from 0.02 d away.
pub fn head_on_disk_wall_with(kind: EngineKind, params: EngineParams) -> Collision {
    let walls = [Wall::Segment(Segment::new((-5.0, 0.0), (5.0, 0.0)))];
    let up = Vec2::new(0.0, 1.0);
    head_on_at_with(kind, params, &walls, Vec2::zeros(), up, 0.02)
}

/// A disk hitting the walls head-on at the point `at`, moving along -`normal` (a unit vector)
/// at 1 sqrt(d g), no spin, from `gap` [d] away: a corner or an edge of any shape, whose
/// restitution and contact time must be one wall contact's.
pub fn head_on_at(
    kind: EngineKind,
    dt: f64,
    walls: &[Wall],
    at: Vec2,
    normal: Vec2,
    gap: f64,
) -> Collision {
    head_on_at_with(kind, beltless_params(dt), walls, at, normal, gap)
}

fn head_on_at_with(
    kind: EngineKind,
    params: EngineParams,
    walls: &[Wall],
    at: Vec2,
    normal: Vec2,
    gap: f64,
) -> Collision {
    let disks = [NewDisk {
        vel: -normal,
        ..NewDisk::at_rest(0, at + normal * (units::RADIUS + gap))
    }];
    collide(kind, params, walls, &disks, |b| {
        (
            units::RADIUS - (b.pos[0] - at).dot(&normal),
            -b.vel[0].dot(&normal),
        )
    })
}

/// What a disk released at rest on the belt measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeltStart {
    /// Time until its speed first reaches (1 - 1e-3) v [sqrt(d/g)].
    pub reach_time: f64,
    /// Distance travelled by then [d].
    pub distance: f64,
    /// Largest |v_disk - v_belt| / v from 0.2 to 5.2 sqrt(d/g) later (the static regime; the
    /// first 0.2 let the disk–belt spring, of period about 0.03, come to rest).
    pub max_slip_after: f64,
}

/// A lone disk released at rest on a belt of speed `v` and friction `mu`.
pub fn belt_start(kind: EngineKind, v: f64, mu: f64, dt: f64) -> BeltStart {
    belt_start_of(kind, v, mu, dt, units::RADIUS)
}

/// [`belt_start`] for a disk of radius `radius` [d].
pub fn belt_start_of(kind: EngineKind, v: f64, mu: f64, dt: f64, radius: f64) -> BeltStart {
    let mut p = beltless_params(dt);
    p.belt.friction = mu;
    p.belt_velocity = Vec2::new(0.0, -v);
    let disks = [NewDisk {
        radius,
        ..NewDisk::at_rest(0, Vec2::zeros())
    }];
    let mut e = engine::build(kind, p, &[], &disks);
    let limit = (2.0 * v / mu / dt) as u64;
    let mut reached = None;
    for _ in 0..limit {
        e.step().expect("a lone disk does not blow up");
        let b = e.bodies();
        if -b.vel[0].y >= (1.0 - 1e-3) * v {
            reached = Some((e.steps() as f64 * dt, -b.pos[0].y));
            break;
        }
    }
    let (reach_time, distance) = reached.expect("the disk never reached the belt speed");
    let mut max_slip_after: f64 = 0.0;
    for k in 0..(5.2 / dt) as u64 {
        e.step().expect("a lone disk does not blow up");
        if k as f64 * dt >= 0.2 {
            max_slip_after =
                max_slip_after.max((e.bodies().vel[0] - Vec2::new(0.0, -v)).norm() / v);
        }
    }
    BeltStart {
        reach_time,
        distance,
        max_slip_after,
    }
}

/// What a disk spinning on a belt at rest measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinOnBelt {
    /// First time |omega| fell below 1e-3 omega0 [sqrt(d/g)], if it did.
    pub stop_time: Option<f64>,
    /// omega after `duration` [sqrt(g/d)].
    pub omega_end: f64,
    /// Largest speed of the centre seen [sqrt(d g)] (the spin must not move the disk).
    pub max_speed: f64,
}

/// A lone disk of radius `radius` spinning at `omega0` on a belt at rest with friction `mu` and
/// the belt's spin law `spin`, followed for `duration`.
pub fn spin_on_belt(
    kind: EngineKind,
    omega0: f64,
    mu: f64,
    spin: crate::physics::BeltSpin,
    dt: f64,
    radius: f64,
    duration: f64,
) -> SpinOnBelt {
    let mut p = beltless_params(dt);
    p.belt.friction = mu;
    p.belt.spin = spin;
    let disks = [NewDisk {
        radius,
        omega: omega0,
        ..NewDisk::at_rest(0, Vec2::zeros())
    }];
    let mut e = engine::build(kind, p, &[], &disks);
    let (mut stop_time, mut max_speed) = (None, 0.0f64);
    for _ in 0..(duration / dt).round() as u64 {
        e.step().expect("a lone disk does not blow up");
        let b = e.bodies();
        max_speed = max_speed.max(b.vel[0].norm());
        if stop_time.is_none() && b.omega[0].abs() < 1e-3 * omega0.abs() {
            stop_time = Some(e.steps() as f64 * dt);
        }
    }
    SpinOnBelt {
        stop_time,
        omega_end: e.bodies().omega[0],
        max_speed,
    }
}

/// What a spinning disk pressed onto a wall measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinningDisk {
    /// Normal load on the wall, the belt's mu m g [m g].
    pub normal_load: f64,
    /// Largest |F_t| / (mu_p F_n) seen while the disk slides (F_t = torque / r).
    pub max_friction_ratio: f64,
    /// Mean acceleration along the wall while sliding [g].
    pub sliding_acceleration: f64,
    /// Speed along the wall once rolling, and the same 2 sqrt(d/g) later [sqrt(d g)].
    pub rolling_speed: f64,
    pub rolling_speed_later: f64,
}

/// A disk spinning at `omega0` with no translation, pressed onto a long flat wall by a fast belt
/// (v = 500 sqrt(d g), so that the belt's pull along the wall, mu m g v_x / v, is negligible).
/// While it slides, friction mu_p F_n accelerates it and slows its spin; it rolls once
/// v_x = omega r, which for I = m r^2 / 2 happens at v_x = omega0 r / 3.
pub fn spinning_disk_on_wall(kind: EngineKind, omega0: f64, dt: f64) -> SpinningDisk {
    let mu_belt = 0.5;
    let mut p = beltless_params(dt);
    p.belt.friction = mu_belt;
    p.belt_velocity = Vec2::new(0.0, -500.0);
    let mu_p = p.contact.friction;
    let walls = [Wall::Segment(Segment::new((-200.0, 0.0), (200.0, 0.0)))];
    // Rest on the wall at the static overlap mu m g / k_n, so the contact starts loaded.
    let y0 = units::RADIUS - mu_belt / p.contact.kn;
    let disks = [NewDisk {
        omega: omega0,
        ..NewDisk::at_rest(0, Vec2::new(0.0, y0))
    }];
    let mut e = engine::build(kind, p, &walls, &disks);
    let normal_load = mu_belt * units::MASS * units::GRAVITY;
    let r = units::RADIUS;
    let mut max_ratio: f64 = 0.0;
    let mut t_roll = None;
    let limit = (10.0 * omega0.abs() * r / (mu_p * normal_load) / dt) as u64;
    for _ in 0..limit {
        e.step().expect("a rolling disk does not blow up");
        let b = e.bodies();
        let ft = b.torque[0] / r;
        let slip = b.vel[0].x + b.omega[0] * r; // contact-point speed (rolling: v_x = -omega r)
        if slip.abs() > 1e-3 * omega0.abs() * r {
            max_ratio = max_ratio.max(ft.abs() / (mu_p * normal_load));
        } else {
            t_roll = Some(e.steps() as f64 * dt);
            break;
        }
    }
    let t_roll = t_roll.expect("the disk never started rolling");
    let rolling_speed = e.bodies().vel[0].x.abs();
    for _ in 0..(2.0 / dt) as u64 {
        e.step().expect("a rolling disk does not blow up");
    }
    SpinningDisk {
        normal_load,
        max_friction_ratio: max_ratio,
        sliding_acceleration: rolling_speed / t_roll,
        rolling_speed,
        rolling_speed_later: e.bodies().vel[0].x.abs(),
    }
}
