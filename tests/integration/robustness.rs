//! Random and mutated inputs thrown at the library (proptest): `--set` values, whole configs,
//! geometries and results files. Every case either runs a few steps on both engines or is
//! refused with an error naming the key, primitive or file; none panics, none takes long.
//! 6000 cases in all (1500 per property), about 11 s in release mode.

use beltsim::engine::{self, EngineKind};
use beltsim::protocol::engine_params;
use beltsim::protocol::{memory as resources, placement};
use beltsim::scenario::Scenario;
use proptest::prelude::*;
use std::time::{Duration, Instant};

/// The longest a case may take: a hang shows as a failure, not as a stuck test.
const CASE_BUDGET: Duration = Duration::from_secs(20);
/// Systems above this are validated, not stepped, to keep each case short.
const STEPPED_DISKS: u32 = 400;

/// A config error names its key (or the --set argument, or the file's JSON); a run error
/// names the key that caused it or says where the run blew up.
fn names_its_cause(e: &str) -> bool {
    [
        "config key `",
        "--set `",
        "malformed JSON",
        "disks.count",
        "blew up",
        "overlaps",
    ]
    .iter()
    .any(|k| e.contains(k))
}

/// Runs a few steps of an accepted scenario on both engines; any error must name its cause.
fn exercise(s: &Scenario) -> Result<(), String> {
    if s.disks.count > STEPPED_DISKS {
        let _ = s.geometry();
        return Ok(());
    }
    let run = || -> Result<(), String> {
        resources::check_memory(s, EngineKind::Rapier).map_err(|e| e.to_string())?;
        let g = s.geometry();
        let disks = placement::place(&s.diameters(), g.placement, &g.closed, s.seed)
            .map_err(|e| e.to_string())?;
        for kind in [EngineKind::Reference, EngineKind::Rapier] {
            let mut e = engine::build(kind, engine_params(s, s.belt.velocity), &g.open, &disks);
            for _ in 0..20 {
                e.step().map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    };
    run().map_err(|e| {
        assert!(names_its_cause(&e), "an error that names no cause: {e}");
        e
    })
}

/// Loads `text` with `sets` over a small system and runs it; returns the outcome's message.
fn case(text: &str, sets: &[String]) -> String {
    let start = Instant::now();
    let mut all = vec!["disks.count=60".to_string(), "frame.height=30".to_string()];
    all.extend_from_slice(sets);
    let out = match Scenario::from_json_str(text, "case", &all) {
        Ok(s) => exercise(&s).err().unwrap_or_default(),
        Err(e) => {
            let m = e.to_string();
            assert!(names_its_cause(&m), "a config error that names no key: {m}");
            assert!(
                m.len() < 2000,
                "an unreadable message of {} characters",
                m.len()
            );
            m
        }
    };
    assert!(
        start.elapsed() < CASE_BUDGET,
        "the case took {:?}",
        start.elapsed()
    );
    out
}

const KEYS: &[&str] = &[
    "seed",
    "disks.count",
    "belt.velocity",
    "belt.friction",
    "belt.shear_spring",
    "belt.kt",
    "barrier.aperture",
    "barrier.kind",
    "barrier.gap",
    "frame.width",
    "frame.height",
    "frame.placement_fraction",
    "contact.kn",
    "contact.gamma_n",
    "contact.kt",
    "contact.friction",
    "time.dt",
    "time.force_dt",
    "settle.velocity",
    "settle.max_time",
    "run.max_time",
    "run.max_crossings",
    "run.removal_distance",
    "run.max_overlap",
    "run.mode",
    "measure.batches",
    "measure.min_pile",
    "neighbor.skin",
    "no.such.key",
    "belt",
];

fn any_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x}")),
        any::<i64>().prop_map(|x| x.to_string()),
        (-100.0..100.0f64).prop_map(|x| format!("{x}")),
        prop::sample::select(vec![
            "1e308",
            "-1e308",
            "1e-320",
            "0",
            "-0",
            "NaN",
            "inf",
            "true",
            "null",
            "\"x\"",
            "[1,2]",
            "{}",
            "",
            "=",
            "\"continuous\"",
            "\"funnel\"",
            "99999999999999999999",
        ])
        .prop_map(String::from),
    ]
}

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -40.0..40.0f64, 1 => prop::sample::select(vec![0.0, 1e308, -1e12, 1e-9])]
}

fn point() -> impl Strategy<Value = String> {
    (coord(), coord()).prop_map(|(x, y)| format!("[{x:?}, {y:?}]"))
}

/// A random primitive of the geometry grammar, often degenerate.
fn primitive() -> impl Strategy<Value = String> {
    let pts = || prop::collection::vec(point(), 0..7).prop_map(|p| p.join(", "));
    prop_oneof![
        (point(), point())
            .prop_map(|(a, b)| format!(r#"{{"type": "segment", "from": {a}, "to": {b}}}"#)),
        pts().prop_map(|p| format!(r#"{{"type": "polyline", "points": [{p}]}}"#)),
        pts().prop_map(|p| format!(r#"{{"type": "polygon", "points": [{p}]}}"#)),
        (point(), coord())
            .prop_map(|(c, r)| format!(r#"{{"type": "circle", "center": {c}, "radius": {r:?}}}"#)),
        (point(), coord(), coord(), coord()).prop_map(|(c, r, a, b)| format!(
            r#"{{"type": "arc", "center": {c}, "radius": {r:?}, "start": {a:?}, "end": {b:?}}}"#
        )),
    ]
}

const CONFIGS: &[&str] = &[
    include_str!("../../configs/paper.json"),
    include_str!("../../configs/geometries/double.json"),
    include_str!("../../configs/geometries/funnel.json"),
    include_str!("../../configs/geometries/obstacle.json"),
    include_str!("../../configs/geometries/polyline.json"),
    include_str!("../../configs/geometries/slanted.json"),
];

/// Every leaf of a JSON value, as a JSON pointer.
fn leaves(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| leaves(x, format!("{at}/{k}"), out)),
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| leaves(x, format!("{at}/{i}"), out)),
        _ => out.push(at),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_set_values_run_or_are_refused_by_key(pairs in prop::collection::vec((prop::sample::select(KEYS), any_value()), 1..4)) {
        let sets: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        case("{}", &sets);
    }

    #[test]
    fn random_results_files_are_read_or_refused_by_file(cut in 0.0..1.0f64, flips in prop::collection::vec((0.0..1.0f64, any::<u8>()), 0..4), retype in any::<bool>(), other in any::<bool>()) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/paper/tangential_check/results.jsonl");
        let mut text = std::fs::read(&path).unwrap();
        text.truncate((cut * text.len() as f64) as usize + 1);
        for (at, b) in &flips {
            let k = (*at * (text.len() - 1) as f64) as usize;
            text[k] = *b;
        }
        let mut s = String::from_utf8_lossy(&text).into_owned();
        if retype { s = s.replacen("\"flow_rate\":", "\"flow_rate\":\"fast\",\"x\":", 1); }
        if other { s = s.replace("tangential_check-", "another-sweep-"); }
        let start = Instant::now();
        if let Err(e) = beltsim::analysis::results::parse_results(&path, &s) {
            prop_assert!(e.to_string().contains("results.jsonl"), "{}", e);
        }
        let dir = std::env::temp_dir().join(format!("beltsim-robust-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("results.jsonl");
        std::fs::write(&file, &s).unwrap();
        if let Err(e) = beltsim::sweep::results::resume(&file, "tangential_check-7ea2471483f23ff9") {
            prop_assert!(e.to_string().contains("results.jsonl"), "{}", e);
        }
        prop_assert!(start.elapsed() < CASE_BUDGET);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_geometries_run_or_are_refused_by_primitive(prims in prop::collection::vec(primitive(), 1..4), aperture in 1.0..30.0f64) {
        let text = format!(
            r#"{{"barrier": {{"kind": "custom", "extra": [{}], "outlets": [{{"name": "o", "from": [-{a}, 0.0], "to": [{a}, 0.0]}}]}}}}"#,
            prims.join(", "), a = aperture / 2.0
        );
        let out = case(&text, &[]);
        prop_assert!(out.is_empty() || out.contains("barrier") || names_its_cause(&out), "{}", out);
    }

    #[test]
    fn mutated_configs_run_or_are_refused_by_key(which in 0..CONFIGS.len(), pick in 0.0..1.0f64, value in any_value(), drop in any::<bool>()) {
        let mut v: serde_json::Value = serde_json::from_str(CONFIGS[which]).unwrap();
        let mut all = Vec::new();
        leaves(&v, String::new(), &mut all);
        let at = &all[((pick * all.len() as f64) as usize).min(all.len() - 1)];
        let new = serde_json::from_str(&value).unwrap_or(serde_json::Value::String(value.clone()));
        if drop {
            let (parent, key) = at.rsplit_once('/').unwrap();
            if let Some(serde_json::Value::Object(m)) = v.pointer_mut(parent) { m.remove(key); }
        } else if let Some(slot) = v.pointer_mut(at) {
            *slot = new;
        }
        case(&v.to_string(), &[]);
    }
}

/// Found by `mutated_configs_run_or_are_refused_by_key`: a polyline point at -2.2e43 d made the
/// reachability grid's cell count wrap around and index out of bounds.
#[test]
fn regression_a_polyline_point_far_away_is_refused_not_a_panic() {
    let mut v: serde_json::Value = serde_json::from_str(CONFIGS[4]).unwrap();
    v["barrier"]["extra"][0]["points"][0][0] = serde_json::json!(-2.245_820_221_161_97e43);
    let e = Scenario::from_json_str(&v.to_string(), "case", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("barrier.extra[0]") && e.contains("-2.24582022116197e43"),
        "{e}"
    );
}

/// Found by `mutated_configs_run_or_are_refused_by_key`: an outlet end at -1.8e18 d saturated
/// the grid's column count, which then wrapped round to zero.
#[test]
fn regression_an_outlet_end_far_away_is_refused_not_a_panic() {
    let mut v: serde_json::Value = serde_json::from_str(CONFIGS[4]).unwrap();
    v["barrier"]["outlets"][0]["to"][0] = serde_json::json!(-1844674407370955136.0);
    let e = Scenario::from_json_str(&v.to_string(), "case", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("barrier.outlets[0]"), "{e}");
}
