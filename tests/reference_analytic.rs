//! The reference engine against the analytic results of SPEC.md.

use beltsim::engine::EngineKind::Reference;
use beltsim::physics::ContactLaw;
use beltsim::protocol::engine_params;
use beltsim::scenario::Scenario;
use beltsim::validation::analytic;

fn law() -> ContactLaw {
    engine_params(&Scenario::default(), 0.0).contact
}

fn within(measured: f64, expected: f64, rel: f64, what: &str) {
    assert!(
        ((measured - expected) / expected).abs() <= rel,
        "{what}: measured {measured}, analytic {expected}, allowed relative error {rel}"
    );
}

// SPEC.md: e = 0.0583, t_c = 0.00947 (disk–disk); e = 0.184, t_c = 0.01128 (disk–wall). At
// dt = 1e-5 the integrator must be within 1 %; at the paper's dt = 1e-4 the half-step damping
// is visibly off (an established code gives 0.0554, 5 % low), so 6 % is allowed there.
#[test]
fn disk_disk_restitution_and_contact_time() {
    let (e, tc) = law().head_on(0.5).unwrap();
    within(e, 0.0583, 1e-3, "analytic disk-disk restitution");
    let fine = analytic::head_on_disk_disk(Reference, 1e-5);
    within(fine.restitution, e, 0.01, "disk-disk e at dt=1e-5");
    within(fine.contact_time, tc, 0.01, "disk-disk t_c at dt=1e-5");
    let paper = analytic::head_on_disk_disk(Reference, 1e-4);
    within(paper.restitution, e, 0.06, "disk-disk e at dt=1e-4");
    within(paper.contact_time, tc, 0.06, "disk-disk t_c at dt=1e-4");
}

#[test]
fn disk_wall_restitution_and_contact_time() {
    let (e, tc) = law().head_on(1.0).unwrap();
    within(e, 0.184, 2e-3, "analytic disk-wall restitution");
    let fine = analytic::head_on_disk_wall(Reference, 1e-5);
    within(fine.restitution, e, 0.01, "disk-wall e at dt=1e-5");
    within(fine.contact_time, tc, 0.01, "disk-wall t_c at dt=1e-5");
    let paper = analytic::head_on_disk_wall(Reference, 1e-4);
    within(paper.restitution, e, 0.06, "disk-wall e at dt=1e-4");
    within(paper.contact_time, tc, 0.06, "disk-wall t_c at dt=1e-4");
}

// Eq. (1): a disk at rest reaches the belt speed after v/(mu g), having travelled v^2/(2 mu g);
// then it rides with the belt (static friction regime).
#[test]
fn disk_on_belt_reaches_belt_speed_after_v_over_mu_g() {
    for (v, mu) in [(1.0, 0.5), (2.0, 0.2)] {
        let r = analytic::belt_start(Reference, v, mu, 1e-4);
        within(r.reach_time, v / mu, 0.01, "time to belt speed");
        within(
            r.distance,
            v * v / (2.0 * mu),
            0.01,
            "distance to belt speed",
        );
        assert!(
            r.max_slip_after < 1e-6,
            "slip after reaching the belt speed: {}",
            r.max_slip_after
        );
    }
}

// A spinning disk pressed onto a wall by the belt (F_n = mu m g): while it slides, the friction
// is exactly the Coulomb cap mu_p F_n (never above), so it accelerates at mu_p F_n / m; it rolls
// from v_x = omega0 r / 3 on, and keeps that speed: the rescaled history stores no spring that
// would snap back once sliding stops.
#[test]
fn coulomb_cap_holds_for_a_spinning_disk_on_a_wall() {
    let omega0 = 6.0;
    let r = analytic::spinning_disk_on_wall(Reference, omega0, 1e-4);
    let mu_p = law().friction;
    assert!(
        r.max_friction_ratio <= 1.0 + 1e-6,
        "|F_t| / (mu_p F_n) reached {}",
        r.max_friction_ratio
    );
    // The normal load fluctuates with the spring's oscillation about mu m g; 2 % covers it.
    within(
        r.max_friction_ratio,
        1.0,
        0.02,
        "friction at the cap while sliding",
    );
    within(
        r.sliding_acceleration,
        mu_p * r.normal_load,
        0.02,
        "sliding acceleration",
    );
    within(
        r.rolling_speed,
        omega0 * 0.5 / 3.0,
        0.01,
        "speed when rolling starts",
    );
    within(
        r.rolling_speed_later,
        r.rolling_speed,
        1e-3,
        "rolling speed 2 time units later",
    );
}
