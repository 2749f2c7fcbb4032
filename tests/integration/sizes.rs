//! Disks of several sizes (`disks.size`): the unequal contact, the belt on any size, the order of
//! a bidisperse pack against a mono one, the continuous feed, the outputs and bad input.

use crate::common;

use beltsim::engine::EngineKind;
use beltsim::protocol;
use beltsim::scenario::Scenario;
use beltsim::validate::cases;

use common::assert_cases;

const BIDISPERSE: &str = r#"{"kind": "bidisperse", "ratio": 1.4, "large_fraction": 0.5}"#;

#[test]
fn unequal_head_on_collision_has_the_effective_mass_restitution_and_contact_time() {
    assert_cases(cases::head_on_unequal);
}

#[test]
fn a_disk_of_any_size_reaches_the_belt_speed_after_v_over_mu_g() {
    assert_cases(cases::belt_sizes);
}

fn scenario(sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_json_str("{}", "test", &sets).unwrap()
}

fn size_set() -> String {
    format!("disks.size={BIDISPERSE}")
}

// A settled pack of equal disks crystallises (triangular order along the barrier and the walls);
// one of two sizes 1.4 apart in equal numbers cannot. 300 disks, reference engine, one seed:
// measured psi_6 = MONO_MEASURED for mono and BIDISPERSE_MEASURED for bidisperse (see the
// constants); the test asks mono above the midpoint's upper half and bidisperse below its lower
// half, a margin of a quarter of the gap on each side.
const MONO_MEASURED: f64 = 0.7734;
const BIDISPERSE_MEASURED: f64 = 0.5478;

#[test]
fn a_bidisperse_pack_is_far_less_ordered_than_a_mono_one() {
    let base = ["disks.count=300", "settle.kinetic_energy=1e-5"];
    let mono = scenario(&base);
    let size = size_set();
    let bi = scenario(&[base[0], base[1], &size]);
    let psi = |s: &Scenario| crate::common::settle(s).unwrap().psi_6();
    let (pm, pb) = (psi(&mono), psi(&bi));
    eprintln!("psi_6: mono {pm:.4}, bidisperse {pb:.4}");
    let mid = 0.5 * (MONO_MEASURED + BIDISPERSE_MEASURED);
    let quarter = 0.25 * (MONO_MEASURED - BIDISPERSE_MEASURED);
    assert!(pm > mid + quarter, "mono psi_6 = {pm}");
    assert!(pb < mid - quarter, "bidisperse psi_6 = {pb}");
}

#[test]
fn the_continuous_feed_puts_each_disk_back_with_its_size() {
    let size = size_set();
    let s = scenario(&[
        "disks.count=150",
        &size,
        "run.mode=\"continuous\"",
        "run.max_crossings=80",
        "measure.transient_crossings=10",
        "measure.min_pile=20",
        "belt.velocity=3",
    ]);
    let n = s.disks.count;
    let (mut removed, mut inserted) = (Vec::new(), Vec::new());
    let mut last: std::collections::HashMap<u32, f64> = Default::default();
    crate::common::run_observed(
        &s,
        EngineKind::Reference,
        &mut |_, e: &mut dyn beltsim::engine::Engine| {
            let b = e.bodies();
            let now: std::collections::HashMap<u32, f64> =
                b.id.iter().copied().zip(b.radius.iter().copied()).collect();
            let mut gone: Vec<(u32, f64)> = last
                .iter()
                .filter(|(id, _)| !now.contains_key(id))
                .map(|(id, r)| (*id, *r))
                .collect();
            gone.sort_by_key(|g| g.0);
            removed.extend(gone.into_iter().map(|g| g.1));
            let mut new: Vec<(u32, f64)> = now
                .iter()
                .filter(|(id, _)| **id >= n && !last.contains_key(id))
                .map(|(id, r)| (*id, *r))
                .collect();
            new.sort_by_key(|g| g.0);
            inserted.extend(new.into_iter().map(|g| g.1));
            last = now;
            Ok(())
        },
    )
    .unwrap();
    assert!(
        inserted.len() > 20,
        "only {} disks were put back",
        inserted.len()
    );
    // Put back in the order they left, each with its radius (ids removed at the same check are
    // taken in id order here, so compare the counts of each size within what was put back).
    let count = |v: &[f64], r: f64| v.iter().filter(|&&x| x == r).count();
    let back = &removed[..inserted.len()];
    for r in [0.5, 0.7] {
        assert_eq!(count(&inserted, r), count(back, r), "radius {r}");
    }
    assert!(count(&inserted, 0.7) > 0 && count(&inserted, 0.5) > 0);
}

#[test]
fn a_bidisperse_run_writes_diameters_classes_and_order() {
    let dir = common::scratch("sizes-run");
    let size = size_set();
    let mut args = common::reference_run(&dir);
    args.extend(["--set", &size]);
    args.extend(common::SMALL_RUN);
    let (ok, _, err) = common::run_bin(&args);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == "diameter").unwrap();
    let d: Vec<String> = lines
        .map(|l| l.split(',').nth(k).unwrap().to_string())
        .collect();
    assert!(d.iter().all(|x| x == "1" || x == "1.4"), "{d:?}");
    assert!(d.iter().any(|x| x == "1.4") && d.iter().any(|x| x == "1"));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["scenario"]["disks"]["size"]["kind"], "bidisperse");
    let classes = &v["size_classes"];
    let (small, large) = (&classes["small"], &classes["large"]);
    // The class diameter is the mean over its crossings: 1.4 d to rounding.
    let d = |c: &serde_json::Value| c["diameter"].as_f64().unwrap();
    assert!((d(small) - 1.0).abs() < 1e-12 && (d(large) - 1.4).abs() < 1e-12);
    // The classes split the window: their crossings and flow rates add up to the whole.
    let n = |c: &serde_json::Value| c["window_exits"].as_u64().unwrap();
    assert_eq!(n(small) + n(large), v["window_exits"].as_u64().unwrap());
    let q = |c: &serde_json::Value| c["flow_rate"].as_f64().unwrap();
    assert!((q(small) + q(large) - q(&v)).abs() < 1e-9 * q(&v));
    let psi = v["psi_6"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&psi), "psi_6 = {psi}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_pack_key_holds_the_distribution_and_mono_keeps_its_old_key() {
    let mono = Scenario::default();
    let explicit = scenario(&["disks.size={\"kind\": \"mono\"}"]);
    let size = size_set();
    let bi = scenario(&[&size]);
    let key = |s: &Scenario| protocol::pack_key(s);
    assert_eq!(key(&mono), key(&explicit));
    assert_ne!(key(&mono), key(&bi));
    let other = scenario(&[
        "disks.size={\"kind\": \"bidisperse\", \"ratio\": 1.2, \"large_fraction\": 0.5}",
    ]);
    assert_ne!(key(&bi), key(&other));
    // mono is not serialized: the digest of a scenario of equal disks is what it was before sizes.
    assert!(serde_json::to_value(&mono).unwrap()["disks"]
        .get("size")
        .is_none());
}

/// The config error for these --set values.
fn config_error(sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_json_str("{}", "test", &sets)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_sizes_are_refused_naming_the_key_and_the_range() {
    let cases: [(&str, &str, &str); 7] = [
        (
            r#"{"kind": "uniform", "min": -1, "max": 2}"#,
            "disks.size.min",
            "[0.1, 10] d",
        ),
        (
            r#"{"kind": "uniform", "min": 0, "max": 2}"#,
            "disks.size.min",
            "[0.1, 10] d",
        ),
        (
            r#"{"kind": "bidisperse", "ratio": 0.8, "large_fraction": 0.5}"#,
            "disks.size.ratio",
            "[1, 10]",
        ),
        (
            r#"{"kind": "bidisperse", "ratio": 1.4, "large_fraction": 1.5}"#,
            "disks.size.large_fraction",
            "[0, 1]",
        ),
        (
            r#"{"kind": "uniform", "min": 0.5, "max": 8}"#,
            "disks.size.max",
            "at most 10 times",
        ),
        (
            r#"{"kind": "lognormal", "mean": 1, "sigma": -0.1, "min": 0.5, "max": 2}"#,
            "disks.size.sigma",
            "[0, 2]",
        ),
        (
            r#"{"kind": "bidisperse", "ratio": 1.4}"#,
            "disks.size",
            "large_fraction",
        ),
    ];
    for (value, key, allowed) in cases {
        let e = config_error(&[&format!("disks.size={value}")]);
        assert!(e.contains(key) && e.contains(allowed), "{value}: {e}");
    }
    // A diameter the time step cannot resolve: the smallest pair's contact spans < 20 steps.
    let e = config_error(&["disks.size={\"kind\": \"uniform\", \"min\": 0.1, \"max\": 1}"]);
    assert!(
        e.contains("time.dt") && e.contains("smallest disks (0.1 d)"),
        "{e}"
    );
}

#[test]
fn a_distribution_that_does_not_fit_the_frame_is_refused_with_its_sizes() {
    let size = size_set();
    let s = scenario(&["disks.count=400", &size, "frame.height=12"]);
    let e = crate::common::settle(&s).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("disks.count = 400") && msg.contains("diameters 1 to 1.4 d"),
        "{msg}"
    );
}
