//! Random and mutated inputs thrown at the library (proptest): `--set` values, whole configs,
//! geometries and results files. Every case either runs a few steps on both engines or is
//! refused with an error naming the key, primitive or file; none panics, none takes long.
//! 6000 cases in all (1500 per property), about 11 s in release mode. And tiny systems drawn
//! from the whole config space run to their end: refused before placing by a key, or stopped
//! cleanly (64 cases, a second or two).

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

/// Longest a whole run of a tiny system may take: each is meant to take well under a second.
const RUN_BUDGET: Duration = Duration::from_secs(10);

/// A number in [lo, hi), now and then one no range allows.
fn num(lo: f64, hi: f64) -> BoxedStrategy<serde_json::Value> {
    prop_oneof![
        60 => (lo..hi).prop_map(|x| serde_json::json!(x)),
        1 => prop::sample::select(vec![0.0, -1.0, 1e308]).prop_map(|x| serde_json::json!(x)),
    ]
    .boxed()
}

fn one_of(names: &'static [&'static str]) -> BoxedStrategy<serde_json::Value> {
    prop::sample::select(names)
        .prop_map(|s| serde_json::json!(s))
        .boxed()
}

fn maybe(s: BoxedStrategy<serde_json::Value>) -> BoxedStrategy<serde_json::Value> {
    prop_oneof![1 => Just(serde_json::Value::Null), 2 => s].boxed()
}

fn sizes() -> BoxedStrategy<serde_json::Value> {
    use serde_json::json;
    prop_oneof![
        4 => Just(json!({"kind": "mono"})),
        1 => (1.0..2.5f64, 0.0..1.0f64)
            .prop_map(|(r, f)| json!({"kind": "bidisperse", "ratio": r, "large_fraction": f})),
        1 => (0.6..1.0f64, 1.0..1.6f64).prop_map(|(a, b)| json!({"kind": "uniform", "min": a, "max": b})),
        1 => (0.8..1.2f64, 0.0..0.3f64)
            .prop_map(|(m, s)| json!({"kind": "lognormal", "mean": m, "sigma": s, "min": 0.6, "max": 1.5})),
    ]
    .boxed()
}

/// The barrier section: any builder with its parameters; `custom` with a floor of two
/// segments and its outlet; now and then a named outlet anywhere across the frame.
fn barriers() -> impl Strategy<Value = serde_json::Value> {
    let kinds = &[
        "flat", "funnel", "slanted", "double", "obstacle", "custom", "disks",
    ];
    (
        (prop::sample::select(&kinds[..]), num(1.0, 8.0), 20.0..90.0f64, -40.0..40.0f64, 1.0..5.0f64),
        (1.0..4.0f64, 2.0..6.0f64, prop_oneof![3 => Just(0.0), 1 => 0.2..2.0f64]),
        (prop::sample::select(&["square", "round"][..]), 0.5..1.5f64, one_of(&["surfaces", "centres"])),
        prop_oneof![4 => Just(None), 1 => Just(Some((-4.0, 4.0))), 1 => (-15.0..0.0f64, 0.0..15.0f64).prop_map(Some)],
    )
        .prop_map(|((kind, a, half, angle, gap), (od, dist, thick), (edge, dd, between), named)| {
            use serde_json::json;
            // A thickness, and its edge, only where the builder has one: the other pairings are
            // refused by key, and would crowd out the runs.
            let (thick, edge) = if kind == "flat" { (thick, edge) } else { (0.0, "square") };
            let edge = if thick > 0.0 { edge } else { "square" };
            let mut b = json!({
                "kind": kind, "aperture": a, "half_angle": half, "angle": angle, "gap": gap,
                "obstacle_diameter": od, "obstacle_distance": dist, "thickness": thick,
                "edge": edge, "disk_diameter": dd, "aperture_between": between
            });
            let half_a = a.as_f64().unwrap_or(4.0).abs() / 2.0;
            let (from, to) = named.unwrap_or((-half_a, half_a));
            if kind == "custom" || named.is_some() {
                b["outlets"] = json!([{"name": "o", "from": [from, 0.0], "to": [to, 0.0]}]);
            }
            if kind == "custom" {
                b["extra"] = json!([
                    {"type": "segment", "from": [-30.0, 0.0], "to": [from.min(to), 0.0]},
                    {"type": "segment", "from": [from.max(to), 0.0], "to": [30.0, 0.0]}
                ]);
            }
            b
        })
}

/// A tiny system anywhere in the config space: at most 40 disks in a small frame, a few
/// sqrt(d/g) of settling and of discharge, a window that may open after a few crossings.
fn tiny_configs() -> impl Strategy<Value = serde_json::Value> {
    let disks = (prop_oneof![1 => Just(0u32), 30 => 1u32..40], sizes());
    let belt = (
        num(0.2, 5.0),
        num(0.3, 1.5),
        any::<bool>(),
        one_of(&["free", "braked"]),
    );
    let frame = (
        num(8.0, 20.0),
        prop_oneof![4 => Just(serde_json::Value::Null), 1 => num(4.0, 15.0)],
        num(0.25, 0.45),
    );
    let contact = (
        (
            num(1e4, 5e4),
            0.5..1.0f64,
            num(0.0, 500.0),
            num(0.0, 300.0),
            num(0.0, 1.0),
        ),
        (
            one_of(&["linear", "limit_damping"]),
            one_of(&["rescale", "paper_sign"]),
            one_of(&["effective", "constant", "per_unit_mass"]),
        ),
    );
    let time = (
        num(1.5e-4, 3e-4),
        prop_oneof![6 => Just(false), 1 => Just(true)],
    );
    // A loose settling criterion: the pack need only slow down for the discharge to start,
    // which is what the property is after.
    let settle = (
        num(1.5, 4.0),
        -1.5..0.3f64,
        num(2.0, 8.0),
        prop_oneof![6 => Just("reference"), 1 => Just("rapier")],
    );
    let run = (
        num(1.0, 5.0),
        maybe((1u32..60).prop_map(|n| serde_json::json!(n)).boxed()),
        one_of(&["discharge", "continuous"]),
        num(0.5, 5.0),
        num(0.01, 0.3),
        maybe(num(0.5, 3.0)),
    );
    let measure = (
        0u32..6,
        0u32..10,
        prop_oneof![1 => Just(1u32), 20 => 2u32..5],
        num(0.001, 0.1),
        one_of(&["at_least", "within"]),
    );
    (any::<u64>(), disks, belt, barriers(), frame, contact, time, settle, run, measure, num(0.05, 0.5))
        .prop_map(|(seed, (n, size), belt, barrier, frame, (c, laws), time, settle, run, m, skin)| {
            serde_json::json!({
                "seed": seed,
                "disks": {"count": n, "size": size},
                "belt": {"velocity": belt.0, "friction": belt.1, "shear_spring": belt.2, "spin": belt.3},
                "barrier": barrier,
                "frame": {"width": frame.0, "height": frame.1, "placement_fraction": frame.2},
                "contact": {
                    "kn": c.0, "kt": c.0.as_f64().map(|k| k * c.1), "gamma_n": c.2, "gamma_t": c.3,
                    "friction": c.4, "damping": laws.0, "tangential": laws.1, "damping_mass": laws.2
                },
                "time": {"dt": time.0, "force_dt": time.1},
                "settle": {"velocity": settle.0, "kinetic_energy": 10f64.powf(settle.1), "max_time": settle.2, "engine": settle.3},
                "run": {
                    "max_time": run.0, "max_crossings": run.1, "mode": run.2,
                    "removal_distance": run.3, "max_overlap": run.4, "clog_time": run.5
                },
                "measure": {
                    "transient_crossings": m.0, "min_pile": m.1, "batches": m.2,
                    "belt_velocity_tolerance": m.3, "p_criterion": m.4
                },
                "neighbor": {"skin": skin}
            })
        })
}

/// Whether a message names a documented key (or, for a run that blew up, the step and disk).
fn names_a_key(e: &str) -> bool {
    e.contains("config key `")
        || e.contains("blew up")
        || beltsim::scenario::keys::KEYS
            .iter()
            .any(|k| e.contains(k.key))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn tiny_systems_from_the_whole_config_space_are_refused_by_key_or_stop_cleanly(config in tiny_configs(), rapier in prop::bool::weighted(0.2), margin in prop::option::weighted(0.6, 0.5..3.0f64)) {
        let start = Instant::now();
        let loaded = Scenario::from_json_str(&config.to_string(), "case", &[])
            .and_then(|s| s.check_window_can_open().map(|_| s));
        match loaded {
            Err(e) => {
                let m = e.to_string();
                eprintln!("refused: {m}");
                prop_assert!(m.starts_with("config key `"), "refused without naming a key: {}", m);
            }
            Ok(mut s) => {
                // A pack settles no sooner than a disk from the back of the frame rides down to
                // the barrier (`min_settle_time`); most random `settle.max_time`s are shorter, so
                // in most cases the settling is given that long and a little more, and the
                // discharge is run too. The rapier engine only where the case stays short.
                let crossing = beltsim::protocol::min_settle_time(&s);
                if let Some(extra) = margin {
                    s.settle.max_time = crossing + extra;
                }
                let quick = crossing.min(s.settle.max_time) + s.run.max_time < 6.0;
                if !quick {
                    s.settle.engine = EngineKind::Reference;
                }
                let kind = if rapier && quick { EngineKind::Rapier } else { EngineKind::Reference };
                match beltsim::protocol::run(&s, kind, Default::default()) {
                    Ok(r) => {
                        eprintln!("ran to {} in {:?}: {} crossings", r.stop, start.elapsed(), r.crossings.len());
                        prop_assert!(r.discharge_time <= s.run.max_time + 0.2, "ran past run.max_time: {}", r.discharge_time);
                        prop_assert!(r.measurement.as_ref().unwrap().flow_rate.is_finite() && r.measurement.as_ref().unwrap().flow_rate >= 0.0);
                        prop_assert!(r.measurement.as_ref().unwrap().flow_rate_err.is_finite());
                    }
                    Err(e) => {
                        let m = e.to_string();
                        eprintln!("stopped in {:?}: {m}", start.elapsed());
                        prop_assert!(names_a_key(&m), "a run error naming no key: {}", m);
                    }
                }
            }
        }
        prop_assert!(start.elapsed() < RUN_BUDGET, "the case took {:?}: {}", start.elapsed(), config);
    }
}
