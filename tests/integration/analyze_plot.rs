//! `analyze` and `plot` on a synthetic sweep shaped like the paper's laws: Q = (A - 3) v at low v,
//! saturating at C sqrt(mu) (A - k)^(3/2) (C = 0.866, k = 3.23), P = 0.8 falling linearly from
//! 0.3 v_c to 0 at v_c = 1.3 sqrt(mu A). Two seeds per point, Q = model (1 ± 1 %): the mean is
//! the model, so the fits must return the model's constants (to 1e-4; the LM and the
//! interpolation are exact on such data).

use crate::common;

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

use common::scratch;
const VS: [f64; 15] = [
    0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0,
];

fn tmpdir(name: &str) -> PathBuf {
    scratch(&format!("analyze-{name}"))
}

fn line(index: usize, a: f64, mu: f64, v: f64, seed: u64) -> String {
    let vc = 1.3 * (mu * a).sqrt();
    let qsat = 0.866 * mu.sqrt() * (a - 3.23f64).powf(1.5);
    let sign = if seed == 1 { 1.0 } else { -1.0 };
    let q = ((a - 3.0) * v).min(qsat) * (1.0 + 0.01 * sign);
    let p = (0.8 * (vc - v) / (0.7 * vc)).clamp(0.0, 0.8);
    let summary = json!({
        "engine": "reference", "flow_rate": q, "flow_rate_err": 0.01 * q,
        "p_belt_velocity": p, "p_slower": 1.0 - p, "p_at": p, "p_faster": 0.0,
        "exits": 600, "window_exits": 550, "steady_window": [10.0, 100.0], "pile_window": [950, 400],
        "stop": "max_crossings", "settle_time": 40.0, "discharge_time": 100.0, "steps": 1000000,
        "wall_seconds": 30.0, "particle_steps_per_second": 3.0e7, "disks": 1000,
        "belt_velocity": v, "belt_friction": mu, "aperture": a, "seed": seed,
        "units": {"length": "d"}, "scenario": {"seed": seed}
    });
    json!({"sweep": "synthetic", "index": index,
           "point": {"belt.velocity": v, "barrier.aperture": a, "belt.friction": mu, "seed": seed},
           "summary": summary})
    .to_string()
}

/// Two shards: a sweep over A at mu = 0.5 and one over mu at A = 8 (sharing A = 8, mu = 0.5).
fn write_results(dir: &Path) -> Vec<PathBuf> {
    let sweeps: [Vec<(f64, f64)>; 2] = [
        [6.0, 7.0, 8.0, 9.0, 10.0]
            .iter()
            .map(|&a| (a, 0.5))
            .collect(),
        [0.1, 0.3, 0.5, 1.0].iter().map(|&mu| (8.0, mu)).collect(),
    ];
    let mut files = Vec::new();
    for (k, cases) in sweeps.iter().enumerate() {
        let mut text = String::new();
        let mut i = 0;
        for &(a, mu) in cases {
            for &v in &VS {
                for seed in [1, 2] {
                    text.push_str(&line(i, a, mu, v, seed));
                    text.push('\n');
                    i += 1;
                }
            }
        }
        let f = dir.join(format!("results-{k}.jsonl"));
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    files
}

fn get<'a>(v: &'a Value, path: &str) -> &'a Value {
    path.split('.').fold(v, |v, k| &v[k])
}

fn num(v: &Value, path: &str) -> f64 {
    get(v, path)
        .as_f64()
        .unwrap_or_else(|| panic!("{path} is not a number: {}", get(v, path)))
}

fn close(v: &Value, path: &str, want: f64, tol: f64) {
    let got = num(v, path);
    assert!(
        (got - want).abs() <= tol,
        "{path} = {got}, want {want} ± {tol}"
    );
}

#[test]
fn analyze_recovers_the_model_and_plot_draws_every_figure() {
    let dir = tmpdir("ok");
    let files = write_results(&dir);
    let out = dir.join("out");
    let run = common::bin()
        .arg("analyze")
        .args(&files)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("Beverloo C") && stdout.contains("0.866"),
        "{stdout}"
    );
    // the shared point A = 8, mu = 0.5 is in both shards: counted once, with a warning
    assert!(stderr.contains("counted once"), "{stderr}");

    let fits: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fits.json")).unwrap()).unwrap();
    assert_eq!(fits["groups"].as_array().unwrap().len(), 8);
    let f = &fits["fits"];
    assert_eq!(get(f, "beverloo.status"), "ok");
    close(f, "beverloo.c.ours.value", 0.866, 1e-4);
    close(f, "beverloo.k.ours.value", 3.23, 1e-4);
    close(f, "beverloo.c.paper", 0.866, 0.0);
    close(f, "free_exponents.a.ours.value", 0.5, 1e-4);
    close(f, "free_exponents.b.ours.value", 1.5, 1e-4);
    close(f, "free_exponents.k.value", 3.23, 1e-3);
    close(f, "critical_velocity.c_c.ours.value", 1.3, 1e-4);
    close(f, "critical_power_law.alpha.ours.value", 0.5, 1e-3);
    close(f, "critical_power_law.beta.ours.value", 0.5, 1e-3);
    close(f, "critical_exponent.gamma.ours.value", 0.5, 1e-3);
    close(f, "p_low.mean", 0.8, 1e-9);
    close(f, "slope_spread_over_mu.aperture", 8.0, 0.0);
    close(f, "slope_spread_over_mu.spread_percent", 0.0, 1e-6);
    close(f, "slope_vs_aperture.c.ours.value", 1.0, 1e-6);
    close(f, "slope_vs_aperture.k_low.ours.value", 3.0, 1e-6);
    // per group: A = 8, mu = 0.5 has slope 5, Q_sat, v_c = 1.3 sqrt(4) = 2.6
    let g = fits["groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["aperture"] == 8.0 && g["friction"] == 0.5)
        .unwrap();
    close(g, "slope.value.value", 5.0, 1e-9);
    close(
        g,
        "q_sat.value.value",
        0.866 * 0.5f64.sqrt() * 4.77f64.powf(1.5),
        1e-9,
    );
    close(g, "v_c.value", 2.6, 1e-9);
    close(g, "p_low.value.value", 0.8, 1e-12);
    let text = std::fs::read_to_string(out.join("fits.json")).unwrap();
    assert!(!text.contains("NaN") && !text.contains("inf"));

    let run = common::bin()
        .arg("plot")
        .args(&files)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("8 of 8 figures written"), "{stdout}");
    for name in [
        "fig2a", "fig2b", "fig3a", "fig3b", "fig4a", "fig4b", "fig5a", "fig5b",
    ] {
        let png = std::fs::read(out.join(format!("{name}.png"))).unwrap();
        assert!(png.len() > 20_000, "{name}.png is {} bytes", png.len());
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.len() > 10_000 && svg.contains("<svg"), "{name}.svg");
        // text is there: the axis labels with their units
        assert!(
            svg.contains("belt velocity") || svg.contains("aperture A") || svg.contains("friction")
        );
    }
    // no temporary files left behind
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_data_skip_figures_and_fits_without_failing() {
    let dir = tmpdir("one");
    // one group: A = 8, mu = 0.5 only
    let text: String = VS
        .iter()
        .enumerate()
        .map(|(i, &v)| line(i, 8.0, 0.5, v, 1) + "\n")
        .collect();
    let f = dir.join("r.jsonl");
    std::fs::write(&f, text).unwrap();
    let run = common::bin().arg("analyze").arg(&f).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}");
    assert!(stdout.contains("not fitted"), "{stdout}");
    // --out defaults to the results' directory
    let fits: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fits.json")).unwrap()).unwrap();
    assert_eq!(get(&fits, "fits.beverloo.status"), "not_available");
    assert_eq!(get(&fits, "fits.critical_velocity.status"), "ok");
    let run = common::bin().arg("plot").arg(&f).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}");
    assert!(
        stdout.contains("skipped fig3a") && stdout.contains("skipped fig5b"),
        "{stdout}"
    );
    assert!(dir.join("fig2a.png").exists() && dir.join("fig4b.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_malformed_line_is_an_error_naming_file_and_line() {
    let dir = tmpdir("bad");
    let good = line(0, 8.0, 0.5, 1.0, 1);
    for (name, text, want) in [
        (
            "truncated.jsonl",
            format!("{good}\n{good}\n{}\n", &good[..40]),
            ":3: not a results line",
        ),
        (
            "blank.jsonl",
            format!("{good}\n\n{good}\n"),
            ":2: blank line",
        ),
        (
            "garbage.jsonl",
            "hello\n".to_string(),
            ":1: not a results line",
        ),
    ] {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        for cmd in ["analyze", "plot"] {
            let run = common::bin().arg(cmd).arg(&f).output().unwrap();
            let stderr = String::from_utf8_lossy(&run.stderr);
            assert!(!run.status.success(), "{cmd} {name} succeeded");
            let expect = format!("{}{want}", f.display());
            assert!(stderr.contains(&expect), "{cmd} {name}: {stderr}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A hand-edited or damaged file: a value no run writes is refused, naming the file, the line
/// and the field, rather than fitted.
#[test]
fn a_value_no_run_writes_is_refused_by_file_line_and_field() {
    let dir = tmpdir("corrupt");
    let good = line(0, 8.0, 0.5, 1.0, 1);
    let v: Value = serde_json::from_str(&good).unwrap();
    for (field, bad, shown) in [
        ("flow_rate", json!(-4.9), "-4.9"),
        ("flow_rate_err", json!(0.0), "0"),
        ("flow_rate_err", json!(-0.05), "-0.05"),
    ] {
        let mut w = v.clone();
        w["summary"][field] = bad.clone();
        let f = dir.join(format!("{field}.jsonl"));
        std::fs::write(&f, format!("{good}\n{w}\n")).unwrap();
        let run = common::bin().arg("analyze").arg(&f).output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{field} = {bad} was analysed");
        let expect = format!("error: {}:2: summary.{field} = {shown}:", f.display());
        assert!(stderr.starts_with(&expect), "{stderr} (wanted {expect})");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_results_file_is_said_once() {
    let f = tmpdir("missing").join("none.jsonl");
    let run = common::bin().arg("analyze").arg(&f).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert_eq!(
        stderr.trim(),
        format!("error: cannot read {}: no such file", f.display())
    );
}

// `plot --variants`: each results file a variant named by its directory. On the synthetic
// sweep (the paper's law exactly), each variant's Q_sat points at mu = 0.5 are the law's
// C sqrt(mu) (A - k)^(3/2), its fitted curve passes through them, and the paper's curve is drawn.
#[test]
fn plot_variants_draws_each_variants_plateau_against_the_aperture() {
    let dir = tmpdir("variants");
    let mut files = Vec::new();
    for name in ["first", "second"] {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        let f = write_results(&d).remove(0);
        let target = d.join("results.jsonl");
        std::fs::rename(&f, &target).unwrap();
        files.push(target);
    }
    let variants: Vec<(String, beltsim::analysis::Analysis)> = files
        .iter()
        .map(|f| {
            let name = f
                .parent()
                .unwrap()
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            (
                name,
                beltsim::analysis::analyze_files(std::slice::from_ref(f)).unwrap(),
            )
        })
        .collect();
    let fig = beltsim::figures::ablation::qsat_of_aperture(&variants).unwrap();
    assert_eq!(fig.series.len(), 2);
    assert_eq!(fig.series[0].label, "first");
    let law = |a: f64| 0.866 * 0.5f64.sqrt() * (a - 3.23f64).powf(1.5);
    for s in &fig.series {
        assert_eq!(s.pts.len(), 5, "A = 6 to 10");
        for p in &s.pts {
            assert!(
                (p.y / law(p.x) - 1.0).abs() < 1e-3,
                "Q_sat({}) = {}",
                p.x,
                p.y
            );
        }
    }
    // Two fits and the paper's curve; the paper's at A = 8 is the law's.
    assert_eq!(fig.lines.len(), 3);
    let paper = fig.lines.last().unwrap();
    let at8 = paper
        .pts
        .iter()
        .min_by(|a, b| (a.0 - 8.0).abs().total_cmp(&(b.0 - 8.0).abs()))
        .unwrap();
    assert!((at8.1 / law(at8.0) - 1.0).abs() < 1e-9);

    let out = dir.join("figs");
    let args: Vec<String> = ["plot", "--variants"]
        .map(String::from)
        .into_iter()
        .chain(files.iter().map(|f| f.display().to_string()))
        .chain(["--out".into(), out.display().to_string()])
        .collect();
    let (ok, _, err) = common::run_bin(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert!(ok, "{err}");
    assert!(out.join("ablation_qsat.png").exists() && out.join("ablation_qsat.svg").exists());
}
