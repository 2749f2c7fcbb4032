//! The fits recover known parameters from synthetic series generated from the paper's laws:
//! Q = min((A - 3) v, C sqrt(mu) (A - k)^b mu^(a - 1/2)), P = 0.8 falling linearly from 0.3 v_c to
//! 0 at v_c = C_c sqrt(mu A).
//!
//! Tolerances: noise-free data must give the parameters to 1e-6 (relative; the LM stops at a
//! relative chi^2 change of 1e-14, far below that). With noise (Q and P multiplied by
//! 1 + eps N(0, 1), and error bars eps Q), every parameter must lie within 4 of its own reported
//! sigmas of the truth (a 6e-5 chance per parameter to fail for a correct fit; the seed is
//! fixed, so the test is deterministic), and the sigmas must be small enough to be a test: at
//! eps = 1 %, with 8 groups, sigma_C/C < 5 %, sigma_k < 0.5, sigma_Cc/Cc < 3 %, sigma_a < 0.1.

use super::global::{self, GlobalFits};
use super::regimes::{self, GroupAnalysis};
use super::series::{Point, Series};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const VS: [f64; 15] = [
    0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0,
];

struct Truth {
    c: f64,
    k: f64,
    a: f64,
    b: f64,
    c_c: f64,
}

const PAPERLIKE: Truth = Truth {
    c: 1.1,
    k: 2.7,
    a: 0.5,
    b: 1.5,
    c_c: 1.45,
};

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random::<f64>().max(1e-300);
    let w: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * w).cos()
}

fn groups(t: &Truth, eps: f64, seed: u64) -> Vec<GroupAnalysis> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cases: Vec<(f64, f64)> = [6.0, 7.0, 8.0, 9.0, 10.0]
        .iter()
        .map(|&a| (a, 0.5))
        .collect();
    cases.extend([0.1, 0.3, 1.0].iter().map(|&mu| (8.0, mu)));
    cases
        .into_iter()
        .map(|(a, mu)| {
            let vc = t.c_c * (mu * a).sqrt();
            let qsat = t.c * mu.powf(t.a) * (a - t.k).powf(t.b);
            let points = VS
                .iter()
                .map(|&v| {
                    let q = ((a - 3.0) * v).min(qsat) * (1.0 + eps * gauss(&mut rng));
                    let p = (0.8 * (vc - v) / (0.7 * vc)).clamp(0.0, 0.8)
                        * (1.0 + eps * gauss(&mut rng));
                    Point {
                        v,
                        q,
                        q_err: if eps > 0.0 { eps * q } else { 0.0 },
                        p,
                        p_err: if eps > 0.0 { eps * p.max(0.01) } else { 0.0 },
                        p_slower: 1.0 - p,
                        p_at: p,
                        p_faster: 0.0,
                        seeds: 1,
                    }
                })
                .collect();
            regimes::analyze_series(&Series {
                aperture: a,
                friction: mu,
                points,
                engines: vec![crate::engine::Simulator::Reference],
                disks: vec![1000],
            })
        })
        .collect()
}

fn within(name: &str, got: f64, err: Option<f64>, truth: f64, rel_tol: f64, nsigma: f64) {
    let tol = match err {
        Some(e) if nsigma > 0.0 => nsigma * e,
        _ => rel_tol * truth.abs(),
    };
    assert!(
        (got - truth).abs() <= tol,
        "{name}: {got} vs {truth} (err {err:?}, tolerance {tol})"
    );
}

fn check(f: &GlobalFits, t: &Truth, nsigma: f64) {
    let b = f.beverloo.ok().expect("Beverloo fit");
    within("C", b.c.ours.value, b.c.ours.err, t.c, 1e-6, nsigma);
    within("k", b.k.ours.value, b.k.ours.err, t.k, 1e-6, nsigma);
    let fe = f.free_exponents.ok().expect("free-exponent fit");
    let a = fe.a.ok().expect("a");
    let bb = fe.b.ok().expect("b");
    let k = fe.k.ok().expect("k");
    within("a", a.ours.value, a.ours.err, t.a, 1e-6, nsigma);
    within("b", bb.ours.value, bb.ours.err, t.b, 1e-5, nsigma);
    within("k (free)", k.value, k.err, t.k, 1e-5, nsigma);
    within("C (free)", fe.c.value, fe.c.err, t.c, 1e-5, nsigma);
    let vc = f.critical_velocity.ok().expect("v_c fit");
    within(
        "C_c",
        vc.c_c.ours.value,
        vc.c_c.ours.err,
        t.c_c,
        1e-6,
        nsigma,
    );
    let ce = f.critical_exponent.ok().expect("v_c exponent of mu A");
    within(
        "gamma",
        ce.exponent.ours.value,
        ce.exponent.ours.err,
        0.5,
        1e-6,
        nsigma,
    );
    let pl = f.critical_power_law.ok().expect("v_c power law");
    within(
        "alpha",
        pl.alpha.ok().unwrap().ours.value,
        pl.alpha.ok().unwrap().ours.err,
        0.5,
        1e-6,
        nsigma,
    );
    within(
        "beta",
        pl.beta.ok().unwrap().ours.value,
        pl.beta.ok().unwrap().ours.err,
        0.5,
        1e-6,
        nsigma,
    );
}

#[test]
fn noise_free_data_give_the_parameters() {
    let g = groups(&PAPERLIKE, 0.0, 1);
    let f = global::global_fits(&g);
    check(&f, &PAPERLIKE, 0.0);
    // The low-v slope is A - 3 for every mu: zero spread at A = 8; slope = 1 (A - 3).
    let s = f.slope_spread_over_mu.ok().unwrap();
    assert_eq!(s.aperture, 8.0);
    assert!(s.spread_percent.abs() < 1e-9);
    let sv = f.slope_vs_aperture.ok().unwrap();
    within("c_low", sv.c.ours.value, None, 1.0, 1e-9, 0.0);
    within("k_low", sv.k_low.ours.value, None, 3.0, 1e-9, 0.0);
    let p = f.p_low.ok().unwrap();
    assert!((p.mean - 0.8).abs() < 1e-12 && p.groups == 8);
    // other exponents are recovered as well
    let t = Truth {
        c: 0.7,
        k: 3.5,
        a: 0.3,
        b: 1.8,
        c_c: 1.0,
    };
    let f = global::global_fits(&groups(&t, 0.0, 1));
    let fe = f.free_exponents.ok().unwrap();
    within("a", fe.a.ok().unwrap().ours.value, None, 0.3, 1e-5, 0.0);
    within("b", fe.b.ok().unwrap().ours.value, None, 1.8, 1e-5, 0.0);
    within("k", fe.k.ok().unwrap().value, None, 3.5, 1e-5, 0.0);
}

#[test]
fn noisy_data_give_the_parameters_within_their_errors() {
    for seed in 1..=5 {
        let g = groups(&PAPERLIKE, 0.01, seed);
        let f = global::global_fits(&g);
        check(&f, &PAPERLIKE, 4.0);
        let b = f.beverloo.ok().unwrap();
        assert!(b.c.ours.err.unwrap() / b.c.ours.value < 0.05, "{:?}", b.c);
        assert!(b.k.ours.err.unwrap() < 0.5, "{:?}", b.k);
        let vc = f.critical_velocity.ok().unwrap();
        assert!(vc.c_c.ours.err.unwrap() / vc.c_c.ours.value < 0.03);
        let a = f.free_exponents.ok().unwrap().a.ok().unwrap().ours;
        assert!(a.err.unwrap() < 0.1, "{a:?}");
    }
}

#[test]
fn too_few_groups_are_reported_not_fitted() {
    let g: Vec<GroupAnalysis> = groups(&PAPERLIKE, 0.0, 1).into_iter().take(2).collect();
    let f = global::global_fits(&g);
    assert!(f.beverloo.ok().is_none());
    assert!(f.free_exponents.ok().is_none());
    assert!(f.slope_spread_over_mu.ok().is_none());
    // one parameter from two groups is fine
    assert!(f.critical_velocity.ok().is_some());
    let json = serde_json::to_string(&f).unwrap();
    assert!(
        json.contains("not_available") && !json.contains("NaN") && !json.contains("null,\"paper")
    );
}
