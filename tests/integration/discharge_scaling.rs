//! Small discharges on the reference engine that test the scaling laws the paper claims.
//!
//! Each comparison allows three combined standard errors of the two flow rates (means over seeds,
//! see `q`), and each mean must be precise enough (relative error below 10 %) for that
//! tolerance to mean something.

use beltsim::engine::EngineKind;
use beltsim::protocol;
use beltsim::scenario::Scenario;

/// A small discharge: the window runs from crossing 30 until 250 disks remain (170 crossings).
/// The window must close before the pile has drained down to the dead zones beside the aperture
/// (at low v, a pile of L = 25 d, A = 8 d flows at a third of its rate once under 200 disks are
/// left).
fn small(sets: &[&str]) -> Scenario {
    let mut all: Vec<String> = [
        "disks.count=450",
        "run.max_crossings=null",
        "measure.transient_crossings=30",
        "measure.min_pile=250",
        "measure.batches=8",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    all.extend(sets.iter().map(|s| s.to_string()));
    Scenario::from_json_str("{}", "test", &all).unwrap()
}

/// Q over `seeds` seeds (run in parallel), as mean and standard error (the spread between seeds,
/// floored by the runs' own errors: one run's batch-means error misses the seed-to-seed
/// variation of the pack, which is as large again at high v).
fn q(sets: &[&str], seeds: u64) -> (f64, f64) {
    let runs: Vec<(f64, f64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..=seeds)
            .map(|seed| {
                scope.spawn(move || {
                    let mut all = sets.to_vec();
                    let seed_set = format!("seed={seed}");
                    all.push(&seed_set);
                    let m = protocol::run(&small(&all), EngineKind::Reference, Default::default())
                        .unwrap()
                        .measurement
                        .expect("a discharge has its steady window");
                    (m.flow_rate, m.flow_rate_err)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let (mean, err) = beltsim::stats::mean_over_runs(&runs);
    assert!(
        err / mean < 0.10,
        "{sets:?}: Q = {mean} ± {err} is too noisy to test anything ({runs:?})"
    );
    (mean, err)
}

fn assert_ratio(a: (f64, f64), b: (f64, f64), ratio: f64, what: &str) {
    // Test a = ratio * b; the error of the difference combines both.
    let diff = a.0 - ratio * b.0;
    let sigma = (a.1 * a.1 + ratio * ratio * b.1 * b.1).sqrt();
    eprintln!(
        "{what}: {:.4} ± {:.4} vs {ratio} x ({:.4} ± {:.4}) disks/sqrt(d/g)",
        a.0, a.1, b.0, b.1
    );
    assert!(
        diff.abs() <= 3.0 * sigma,
        "{what}: {} vs {ratio} x {} (difference {diff:.3}, 3 sigma = {:.3})",
        a.0,
        b.0,
        3.0 * sigma
    );
}

// Low v (v << v_c = 1.3 sqrt(mu g A) = 2.6): every disk leaves at the belt velocity, Q ∝ v.
#[test]
fn low_velocity_flow_is_proportional_to_v() {
    let q1 = q(&["belt.velocity=0.1"], 2);
    let q2 = q(&["belt.velocity=0.2"], 2);
    assert_ratio(q2, q1, 2.0, "Q(0.2) = 2 Q(0.1)");
}

// High v (v >> v_c): Q no longer depends on v.
#[test]
fn high_velocity_flow_is_a_plateau() {
    let q6 = q(&["belt.velocity=6"], 3);
    let q10 = q(&["belt.velocity=10"], 3);
    assert_ratio(q10, q6, 1.0, "Q(10) = Q(6)");
}

// On the plateau the effective gravity is mu g, so Q ∝ sqrt(mu): Q(mu=1) = 2 Q(mu=0.25).
#[test]
fn plateau_flow_scales_with_sqrt_mu() {
    let q_hi = q(&["belt.velocity=10", "belt.friction=1.0"], 3);
    let q_lo = q(&["belt.velocity=10", "belt.friction=0.25"], 3);
    assert_ratio(q_hi, q_lo, 2.0, "Q(mu=1) = 2 Q(mu=0.25)");
}

// Same seed, same engine, same machine: the same crossings, bit for bit.
#[test]
fn same_seed_gives_identical_crossings() {
    let s = Scenario::from_json_str(
        "{}",
        "test",
        &[
            "disks.count=150",
            "run.max_crossings=40",
            "measure.transient_crossings=5",
            "measure.min_pile=20",
            "measure.batches=4",
            "belt.velocity=2",
        ]
        .map(String::from),
    )
    .unwrap();
    let a = protocol::run(&s, EngineKind::Reference, Default::default()).unwrap();
    let b = protocol::run(&s, EngineKind::Reference, Default::default()).unwrap();
    assert_eq!(a.crossings.len(), 40);
    assert_eq!(a.crossings, b.crossings);
    let other = Scenario { seed: 2, ..s };
    let c = protocol::run(&other, EngineKind::Reference, Default::default()).unwrap();
    assert_ne!(
        a.crossings, c.crossings,
        "a different seed must give a different discharge"
    );
}
