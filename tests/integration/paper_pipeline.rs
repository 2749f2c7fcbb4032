//! The paper's pipeline at CI size: `sweep` → `analyze` → `plot` on a few hundred disks, asserting
//! the qualitative physics the paper claims: Q ∝ v at low v, a plateau at high v that grows with
//! A and with mu, P high at low v and zero at high v.
//!
//! Each claim is tested as a ratio that tells the two regimes apart: doubling v doubles Q in the
//! linear regime and leaves it unchanged on the plateau. One 300-disk run has a relative error
//! of about 10 % (its batch-means error, and as much again from seed to seed), so a ratio of two
//! runs is good to about 15 %; the bands below are about three times that, and still exclude
//! the other regime.

use crate::common;

use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const COMMON: &str = r#""disks.count": 300, "run.max_crossings": null, "run.max_time": 300.0,
    "measure.transient_crossings": 15, "measure.min_pile": 100, "measure.batches": 6"#;

fn sweep(dir: &Path, name: &str, grid: &str) -> PathBuf {
    let file = dir.join(format!("{name}.json"));
    std::fs::write(&file, format!(r#"{{ "name": "{name}", "engine": "reference", "set": {{ {COMMON} }}, "grid": {grid} }}"#)).unwrap();
    let out = dir.join(name);
    let run = common::bin()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--jobs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "sweep {name}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    out.join("results.jsonl")
}

/// (A, mu, v) -> (Q, err, P)
fn read(path: &Path) -> HashMap<(u64, u64, u64), (f64, f64, f64)> {
    let key = |x: f64| (x * 1000.0).round() as u64;
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let s = serde_json::from_str::<Value>(l).unwrap()["summary"].clone();
            let f = |k: &str| s[k].as_f64().unwrap();
            (
                (
                    key(f("aperture")),
                    key(f("belt_friction")),
                    key(f("belt_velocity")),
                ),
                (f("flow_rate"), f("flow_rate_err"), f("p_belt_velocity")),
            )
        })
        .collect()
}

/// Asserts lo <= hi_run / lo_run <= hi.
fn ratio(num: (f64, f64), den: (f64, f64), lo: f64, hi: f64, what: &str) {
    let r = num.0 / den.0;
    assert!(
        (lo..=hi).contains(&r),
        "{what}: {} / {} = {r:.3}, expected in [{lo}, {hi}]",
        num.0,
        den.0
    );
}

/// Runs `analyze` or `plot` on the results files, writing into `out`.
fn read_out(command: &str, files: &[&str], out: &Path) {
    let run = common::bin()
        .arg(command)
        .args(files)
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{command}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn sweep_analyze_plot_show_the_two_regimes() {
    let dir = common::scratch("pipeline");
    let by_a = sweep(
        &dir,
        "aperture",
        r#"{ "barrier.aperture": [6, 10], "belt.velocity": [0.2, 0.4, 6, 10] }"#,
    );
    let by_mu = sweep(
        &dir,
        "friction",
        r#"{ "barrier.aperture": [8], "belt.friction": [0.25, 1.0], "belt.velocity": [8] }"#,
    );
    let mut r = read(&by_a);
    r.extend(read(&by_mu));
    let q = |a: u64, mu: u64, v: u64| {
        let x = r[&(a * 1000, mu, v)];
        (x.0, x.1)
    };
    let p = |a: u64, mu: u64, v: u64| r[&(a * 1000, mu, v)].2;
    for a in [6, 10] {
        // Linear regime (0.4 is a sixth of v_c = 1.3 sqrt(mu g A) at A = 6): 2 (a plateau would give 1).
        ratio(
            q(a, 500, 400),
            q(a, 500, 200),
            1.5,
            2.5,
            &format!("A = {a}: Q(0.4) / Q(0.2)"),
        );
        // Plateau: 1 (the linear regime would give 1.67).
        ratio(
            q(a, 500, 10_000),
            q(a, 500, 6000),
            0.75,
            1.3,
            &format!("A = {a}: Q(10) / Q(6)"),
        );
        // The paper: about 80 % reach the belt velocity at low v; none do far above v_c.
        assert!(p(a, 500, 200) > 0.6, "A = {a}: P(0.2) = {}", p(a, 500, 200));
        assert_eq!(p(a, 500, 10_000), 0.0, "A = {a}: P(10)");
    }
    // Beverloo: ((10 - k) / (6 - k))^(3/2) is 1.7 for k = 0 and 3.6 for the paper's k = 3.2.
    ratio(
        q(10, 500, 10_000),
        q(6, 500, 10_000),
        1.4,
        6.0,
        "plateau grows with A: Q_sat(10) / Q_sat(6)",
    );
    // sqrt(mu): 2.
    ratio(
        q(8, 1000, 8000),
        q(8, 250, 8000),
        1.4,
        2.8,
        "plateau grows with mu: Q_sat(1) / Q_sat(0.25)",
    );

    let out = dir.join("analysis");
    let files = [by_a.to_str().unwrap(), by_mu.to_str().unwrap()];
    read_out("analyze", &files, &out);
    let fits: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fits.json")).unwrap()).unwrap();
    let groups = fits["groups"].as_array().unwrap();
    assert_eq!(
        groups.len(),
        4,
        "(A, mu) = (6, .5), (10, .5), (8, .25), (8, 1)"
    );
    let qsat = |a: f64, mu: f64| {
        let g = groups
            .iter()
            .find(|g| g["aperture"] == a && g["friction"] == mu)
            .unwrap();
        g["q_sat"]["value"]["value"]
            .as_f64()
            .unwrap_or_else(|| panic!("no plateau for A = {a}, mu = {mu}: {g}"))
    };
    assert!(qsat(10.0, 0.5) > qsat(6.0, 0.5) && qsat(8.0, 1.0) > qsat(8.0, 0.25));
    read_out("plot", &files, &out);
    for fig in ["fig2a", "fig4a"] {
        assert!(
            std::fs::metadata(out.join(format!("{fig}.png")))
                .unwrap()
                .len()
                > 20_000,
            "{fig}.png"
        );
    }
}
