//! `predict`, `fit-model` and their range checks (the outflow model, src/outflow_model/).
//! No simulation: every test takes well under a second.

use crate::common;

use common::{refused, run_bin as run, scratch};
use serde_json::Value;

/// A model file's constants (n0, lambda, beta) and its packing factor n/n0 as a function of
/// x = beta r d/W, written here from the laws' definitions (docs: validation/outflow_model/REPORT.md).
fn constants(path: &str) -> (f64, f64, f64, fn(f64) -> f64) {
    let text = std::fs::read_to_string(path).unwrap();
    let m: Value = serde_json::from_str(&text).unwrap();
    let c = &m["constants"];
    let f = |k: &str| c[k].as_f64().unwrap();
    let factor: fn(f64) -> f64 = match c["packing"].as_str() {
        None | Some("linear") => |x| 1.0 - x,
        Some("specific_volume") => |x| 1.0 / (1.0 + x),
        Some(other) => panic!("{path}: unknown packing law {other}"),
    };
    (f("density"), f("arch_height_ratio"), f("dilatancy"), factor)
}

/// The committed model, as `predict` compiles it in.
fn committed() -> (f64, f64, f64, fn(f64) -> f64) {
    constants("assets/outflow_model.json")
}

fn predict_json(args: &[&str]) -> Value {
    let mut all = vec!["predict", "--json"];
    all.extend_from_slice(args);
    let (ok, stdout, stderr) = run(&all);
    assert!(ok, "{all:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn predict_reproduces_the_low_v_line_and_the_plateau_of_the_model() {
    let (n0, lambda, beta, factor) = committed();
    let (a, mu) = (9.0, 0.6);
    let w = a - 1.0;
    let u0 = (mu * lambda * w).sqrt(); // sqrt(2 mu g H0), H0 = lambda W / 2, g = 1
    let q_sat = std::f64::consts::FRAC_PI_4 * n0 * factor(beta / w) * w * u0;
    let vs = [1e-4 * u0, 1e-3 * u0, u0, 1.5 * u0, 10.0 * u0];
    let args: Vec<String> = vs
        .iter()
        .flat_map(|v| ["--velocity".into(), v.to_string()])
        .collect();
    let mut all = vec!["--aperture", "9", "--friction", "0.6"];
    all.extend(args.iter().map(|s| s.as_str()));
    let p = predict_json(&all);
    assert!((p["critical_velocity"].as_f64().unwrap() / u0 - 1.0).abs() < 1e-12);
    assert_eq!(p["in_range"], Value::Bool(true));
    let points = p["points"].as_array().unwrap();
    assert_eq!(points.len(), vs.len());
    for (pt, &v) in points.iter().zip(&vs) {
        for key in [
            "aperture",
            "friction",
            "belt_velocity",
            "flow_rate",
            "p_belt_velocity",
        ] {
            assert!(pt[key].is_number(), "{key} missing in {pt}");
        }
        let (q, pb) = (
            pt["flow_rate"].as_f64().unwrap(),
            pt["p_belt_velocity"].as_f64().unwrap(),
        );
        let r = v / u0;
        if r < 0.01 {
            // Q/v = n0 W f(beta r/W)(1 - r^2/6 + O(r^4)), |f(x) - 1| <= x for both laws;
            // P = 1 - O(r^2)
            let bound = beta * r / w + r * r / 6.0 + 1e-12;
            assert!(
                (q / (n0 * w * v) - 1.0).abs() <= bound,
                "v = {v}: Q/v = {}",
                q / v
            );
            assert!(1.0 - pb <= r * r, "v = {v}: P = {pb}");
        } else {
            // at and above v_c every lane is arch-limited: the plateau, P = 0
            assert!(
                (q / q_sat - 1.0).abs() < 1e-12,
                "v = {v}: Q = {q}, plateau {q_sat}"
            );
            assert_eq!(pb, 0.0, "v = {v}");
        }
    }
    assert!((p["low_v_slope"].as_f64().unwrap() / (n0 * w) - 1.0).abs() < 1e-12);
    assert!((p["plateau_flow_rate"].as_f64().unwrap() / q_sat - 1.0).abs() < 1e-12);
}

#[test]
fn predict_with_the_linear_law_has_its_own_plateau_and_the_same_low_v_line() {
    let path = "validation/outflow_model/model_linear.json";
    let (n0, lambda, beta, _) = constants(path);
    let (a, mu) = (12.0, 0.4);
    let w = a - 1.0;
    let u0 = (mu * lambda * w).sqrt();
    // The plateau with the packing factor 1 - beta d/W; the low-v line n0 W, as the other law's.
    let q_sat = std::f64::consts::FRAC_PI_4 * n0 * (1.0 - beta / w) * w * u0;
    let p = predict_json(&[
        "--model",
        path,
        "--aperture",
        "12",
        "--friction",
        "0.4",
        "--velocity",
        &(2.0 * u0).to_string(),
    ]);
    let q = p["points"][0]["flow_rate"].as_f64().unwrap();
    assert!((q / q_sat - 1.0).abs() < 1e-12, "Q = {q}, plateau {q_sat}");
    assert!((p["plateau_flow_rate"].as_f64().unwrap() / q_sat - 1.0).abs() < 1e-12);
    assert!((p["low_v_slope"].as_f64().unwrap() / (n0 * w) - 1.0).abs() < 1e-12);
}

/// A results line of `sweep` with the given measurement (the other fields as a run has them).
fn results_line(a: f64, mu: f64, v: f64, q: f64) -> String {
    format!(
        r#"{{"sweep":"synthetic","index":0,"point":{{}},"summary":{{"engine":"reference","flow_rate":{q},"flow_rate_err":{e},"p_belt_velocity":0.5,"p_slower":0.5,"p_at":0.5,"p_faster":0.0,"exits":600,"window_exits":550,"steady_window":[10.0,100.0],"pile_window":[950,400],"disks":1000,"belt_velocity":{v},"belt_friction":{mu},"aperture":{a},"seed":1}}}}"#,
        e = 0.02 * q
    )
}

#[test]
fn fit_model_recovers_known_constants_from_synthetic_data() {
    fit_recovers("linear", |x| 1.0 - x);
}

#[test]
fn fit_model_recovers_known_constants_of_the_specific_volume_law() {
    fit_recovers("specific_volume", |x| 1.0 / (1.0 + x));
}

/// Q and the outlet packing made by the model's own laws with the packing factor `pack(x)`,
/// x = beta r d/W (written out here, not called), noise-free: `fit-model --packing LAW` must
/// land on the constants to the solver's precision.
fn fit_recovers(law: &str, pack: fn(f64) -> f64) {
    let (n0, lambda, beta, phi0) = (1.2, 2.1, 1.3, 0.8);
    let flow = |a: f64, mu: f64, v: f64| {
        let w = a - 1.0;
        let u0 = (mu * lambda * w).sqrt();
        let r = (v / u0).min(1.0);
        n0 * pack(beta * r / w) * w / 2.0 * (v.min(u0) * (1.0 - r * r).sqrt() + u0 * r.asin())
    };
    let dir = scratch(&format!("fit-model-{law}"));
    let vs = [0.05, 0.1, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0, 10.0];
    let text: String = vs
        .iter()
        .map(|&v| results_line(8.0, 0.5, v, flow(8.0, 0.5, v)) + "\n")
        .collect();
    let results = dir.join("results.jsonl");
    std::fs::write(&results, text).unwrap();
    let mut args = vec![
        "fit-model".to_string(),
        results.display().to_string(),
        "--packing".into(),
        law.into(),
    ];
    for v in [0.3, 1.0, 2.0, 3.0, 6.0] {
        let u0 = (0.5 * lambda * 7.0f64).sqrt();
        let phi = phi0 * pack(beta * (v / u0).min(1.0) / 7.0);
        let d = dir.join(format!("fields-v{v}"));
        std::fs::create_dir_all(&d).unwrap();
        let j = serde_json::json!({"belt_velocity": v, "scenario": {"belt": {"friction": 0.5}},
            "outlets": [{"aperture": 8.0, "phi_fit": {"y0": {"value": phi, "err": 0.005}}}]});
        std::fs::write(d.join("fields.json"), j.to_string()).unwrap();
        args.extend(["--fields".into(), d.display().to_string()]);
    }
    let out = dir.join("model.json");
    args.extend(["--out".into(), out.display().to_string()]);
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let (ok, stdout, stderr) = run(&args);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("12 flow points and 5 packings"), "{stdout}");
    assert!(stdout.contains(&format!("packing law {law}")), "{stdout}");
    let m: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for (key, want) in [
        ("density", n0),
        ("arch_height_ratio", lambda),
        ("dilatancy", beta),
    ] {
        let got = m["constants"][key].as_f64().unwrap();
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "{key}: {got} against {want}"
        );
    }
    let got = m["fit"]["reference_packing"]["value"].as_f64().unwrap();
    assert!((got / phi0 - 1.0).abs() < 1e-6, "phi0: {got}");
    assert_eq!(m["fitted_on"]["groups"], serde_json::json!([[8.0, 0.5]]));
    // the fitted file is a model `predict --model` takes, and it reproduces the data
    let p = predict_json(&[
        "--model",
        out.to_str().unwrap(),
        "--aperture",
        "8",
        "--friction",
        "0.5",
        "--velocity",
        "1.5",
    ]);
    let q = p["points"][0]["flow_rate"].as_f64().unwrap();
    assert!((q / flow(8.0, 0.5, 1.5) - 1.0).abs() < 1e-6, "{q}");
}

#[test]
fn out_of_range_and_bad_input_are_refused_or_flagged_by_name() {
    // (A, mu, v) as the command line gives them, and what the error must name
    for (a, mu, v, names) in [
        ("3", "0.5", "1", ["aperture", "3"]),
        ("8", "-0.5", "1", ["friction", "-0.5"]),
        ("8", "0.5", "0", ["velocity", "0"]),
        ("8", "0.5", "NaN", ["velocity", "NaN"]),
    ] {
        let (a, mu, v) = (
            format!("--aperture={a}"),
            format!("--friction={mu}"),
            format!("--velocity={v}"),
        );
        refused(&["predict", &a, &mu, &v], &names);
    }
    let dir = scratch("predict-bad-model");
    let bad = dir.join("model.json");
    let text = std::fs::read_to_string("assets/outflow_model.json").unwrap();
    let mut m: Value = serde_json::from_str(&text).unwrap();
    m["constants"]["dilatancy"] = serde_json::json!(-1.0);
    std::fs::write(&bad, m.to_string()).unwrap();
    let b = bad.to_str().unwrap();
    let with_model = [
        "predict",
        "--model",
        b,
        "--aperture",
        "8",
        "--friction",
        "0.5",
        "--velocity",
        "1",
    ];
    refused(&with_model, &["constants.dilatancy", "-1"]);
    m["constants"].as_object_mut().unwrap().remove("density");
    std::fs::write(&bad, m.to_string()).unwrap();
    refused(&with_model, &["density"]);
    refused(
        &[
            "fit-model",
            b,
            "--out",
            dir.join("x.json").to_str().unwrap(),
        ],
        &[b],
    );
    let results = dir.join("results.jsonl");
    std::fs::write(&results, results_line(8.0, 0.5, 1.0, 6.0) + "\n").unwrap();
    let r = results.to_str().unwrap();
    refused(
        &[
            "fit-model",
            r,
            "--fields",
            dir.to_str().unwrap(),
            "--out",
            "x.json",
        ],
        &["--fields", "fields.json"],
    );
    // a friction more than a factor 2 outside the fitted mu = 0.5 is computed but flagged
    for mu in ["0.2", "1.2"] {
        let p = predict_json(&["--aperture", "8", "--friction", mu, "--velocity", "1"]);
        assert_eq!(p["in_range"], Value::Bool(false), "mu = {mu}");
        assert!(p["warnings"][0]
            .as_str()
            .unwrap()
            .contains(&format!("friction = {mu}")));
    }
    let p = predict_json(&["--aperture", "8", "--friction", "0.3", "--velocity", "1"]);
    assert_eq!(p["in_range"], Value::Bool(true));
    let p = predict_json(&["--aperture", "4.5", "--friction", "0.5", "--velocity", "1"]);
    assert_eq!(
        p["in_range"],
        Value::Bool(false),
        "A = 4.5 d is below the validated 5 d"
    );
    assert!(p["warnings"][0]
        .as_str()
        .unwrap()
        .contains("aperture = 4.5"));
}

/// Far outside what the model was fitted on (an aperture as wide as the frame, a friction or a
/// belt 10 times beyond the fitted ones) `predict` refuses, naming the input, unless told to
/// extrapolate; what overflows is refused even then.
#[test]
fn far_outside_its_range_predict_refuses_unless_told_to_extrapolate() {
    for (a, mu, v, names) in [
        (
            "30",
            "0.5",
            "1",
            &["aperture = 30 d", "[4, 25) d", "--extrapolate"][..],
        ),
        ("25", "0.5", "1", &["aperture = 25 d", "--extrapolate"]),
        (
            "1e308",
            "0.5",
            "1",
            &["aperture = 1e308 d", "--extrapolate"],
        ),
        (
            "8",
            "0.5",
            "1e308",
            &["velocity = 1e308 sqrt(d g)", "v <= 100", "--extrapolate"],
        ),
        (
            "8",
            "1e308",
            "1",
            &["friction = 1e308", "[0.05, 5]", "--extrapolate"],
        ),
        ("8", "0.01", "1", &["friction = 0.01", "--extrapolate"]),
        ("8", "0.5", "-1", &["velocity = -1", "positive"]),
        ("NaN", "0.5", "1", &["aperture = NaN"]),
    ] {
        let args = [
            "predict",
            "--aperture",
            a,
            "--friction",
            mu,
            "--velocity",
            v,
        ];
        refused(&args, names);
    }
    // With the flag: computed, flagged, never passed off as covered.
    let p = predict_json(&[
        "--aperture",
        "30",
        "--friction",
        "0.5",
        "--velocity",
        "1",
        "--extrapolate",
    ]);
    assert_eq!(p["in_range"], Value::Bool(false));
    assert!(p["warnings"][0]
        .as_str()
        .unwrap()
        .contains("aperture = 30 d"));
    assert!(p["points"][0]["flow_rate"].as_f64().unwrap().is_finite());
    refused(
        &[
            "predict",
            "--aperture",
            "1e308",
            "--friction",
            "0.5",
            "--velocity",
            "1",
            "--extrapolate",
        ],
        &["aperture = 1e308 d", "not a finite number"],
    );
    // Within the range, the flag changes nothing.
    let args = ["--aperture", "8", "--friction", "0.5", "--velocity", "1"];
    let mut flagged = args.to_vec();
    flagged.push("--extrapolate");
    assert_eq!(predict_json(&args), predict_json(&flagged));
}
