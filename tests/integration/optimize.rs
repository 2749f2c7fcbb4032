//! `optimize`: a study on the synthetic objective finds its known optimum, a killed study
//! resumes to the same points (killed mid-run with `checkpoint_every`, to the same evaluation),
//! an infeasible design is recorded and not fatal, best.json runs, a design proposed again is not
//! run again, and bad studies are refused naming the key.

use crate::common;

use common::{bin, refused, run_bin, scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn optimize(study: &Path, out: &Path) -> std::process::Output {
    bin()
        .args(["optimize", study.to_str().unwrap(), "--jobs", "2", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

fn lines(out: &Path) -> Vec<Value> {
    std::fs::read_to_string(out.join("evaluations.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The synthetic bump f = exp(-((x - x0) / w)^2 / 2) with noise sigma per seed: a design within
/// `dx` of x0 is below the peak by (dx / w)^2 / 2, which three standard errors of the mean over
/// the seeds cannot tell from the peak when dx = w sqrt(6 sigma / sqrt(seeds)); the best design
/// found must lie that close (plus half a step of the parameter's grid).
fn tolerance(width: f64, sigma: f64, seeds: f64, step: f64) -> f64 {
    width * (6.0 * sigma / seeds.sqrt()).sqrt() + 0.5 * step
}

fn best_parameters(out: &Path) -> serde_json::Map<String, Value> {
    let all = lines(out);
    let best = all
        .iter()
        .filter(|l| l["status"] == "ok")
        .min_by(|a, b| {
            a["score"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["score"].as_f64().unwrap())
        })
        .unwrap();
    best["parameters"].as_object().unwrap().clone()
}

const EGO_1D: &str = r#"{ "name": "bump", "engine": "reference",
  "base": "funnel.json",
  "parameters": { "barrier.half_angle": { "min": 20, "max": 90, "step": 0.5 } },
  "objective": { "maximise": "synthetic" },
  "synthetic": { "optimum": { "barrier.half_angle": 55 }, "width": { "barrier.half_angle": 12 }, "noise": 0.02 },
  "seeds": 3, "budget": 20, "method": "ego", "batch": 2, "initial": 4 }"#;

const CMAES_2D: &str = r#"{ "name": "bump2", "engine": "reference",
  "scenario": { "barrier": { "kind": "obstacle" } },
  "parameters": { "barrier.obstacle_diameter": { "min": 1, "max": 6 },
                  "barrier.obstacle_distance": { "min": 3, "max": 12 } },
  "objective": { "maximise": "synthetic" },
  "synthetic": { "optimum": { "barrier.obstacle_diameter": 3.5, "barrier.obstacle_distance": 8 },
                 "width": { "barrier.obstacle_diameter": 1.5, "barrier.obstacle_distance": 3 }, "noise": 0.01 },
  "seeds": 2, "budget": 72, "method": "cmaes", "batch": 6 }"#;

fn funnel_base(dir: &Path) {
    write(
        dir,
        "funnel.json",
        r#"{ "barrier": { "kind": "funnel", "aperture": 8.0 } }"#,
    );
}

#[test]
fn a_synthetic_study_finds_its_optimum() {
    let dir = scratch("optimize-synthetic");
    funnel_base(&dir);
    let study = write(&dir, "bump.json", EGO_1D);
    let out = dir.join("ego");
    let o = optimize(&study, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(lines(&out).len(), 20);
    let x = best_parameters(&out)["barrier.half_angle"]
        .as_f64()
        .unwrap();
    let tol = tolerance(12.0, 0.02, 3.0, 0.5);
    assert!(
        (x - 55.0).abs() <= tol,
        "best half-angle {x}, optimum 55 ± {tol}"
    );
    // The report's outputs are there, the surrogate's figure among them.
    for f in [
        "best.json",
        "REPORT.md",
        "objective.png",
        "surrogate_barrier_half_angle.png",
        "best-1.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }

    let study = write(&dir, "bump2.json", CMAES_2D);
    let out = dir.join("cmaes");
    let o = optimize(&study, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let best = best_parameters(&out);
    for (key, x0, w) in [
        ("barrier.obstacle_diameter", 3.5, 1.5),
        ("barrier.obstacle_distance", 8.0, 3.0),
    ] {
        let x = best[key].as_f64().unwrap();
        let tol = tolerance(w, 0.01, 2.0, 0.0);
        assert!(
            (x - x0).abs() <= tol,
            "cmaes: best {key} = {x}, optimum {x0} ± {tol}"
        );
    }
}

#[test]
fn a_killed_study_resumes_to_the_same_points() {
    let dir = scratch("optimize-resume");
    funnel_base(&dir);
    for (name, text, keep) in [("ego", EGO_1D, 7), ("cmaes", CMAES_2D, 15)] {
        let study = write(&dir, &format!("{name}.json"), text);
        let whole = dir.join(format!("{name}-whole"));
        assert!(optimize(&study, &whole).status.success());
        let reference = lines(&whole);
        // Killed in the middle of a batch and of a line: `keep` whole lines and half the next.
        let cut = dir.join(format!("{name}-cut"));
        std::fs::create_dir_all(&cut).unwrap();
        let text = std::fs::read_to_string(whole.join("evaluations.jsonl")).unwrap();
        let all: Vec<&str> = text.split_inclusive('\n').collect();
        let partial = all[..keep].concat() + &all[keep][..all[keep].len() / 2];
        std::fs::write(cut.join("evaluations.jsonl"), partial).unwrap();
        let o = optimize(&study, &cut);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("incomplete"));
        assert_eq!(
            lines(&cut),
            reference,
            "{name}: the resumed study went elsewhere"
        );
        // A finished study run again proposes nothing and changes nothing.
        assert!(optimize(&study, &cut).status.success());
        assert_eq!(lines(&cut), reference);
    }
}

/// A DEM study's line without its wall-clock time.
fn without_clock(mut l: Value) -> Value {
    l.as_object_mut().unwrap().remove("run_seconds");
    l
}

#[test]
fn a_checkpointed_study_killed_mid_run_resumes_to_the_same_evaluation() {
    let dir = scratch("optimize-checkpoint");
    funnel_base(&dir);
    // One design, one seed, a short discharge (about 25 sqrt(d/g), a checkpoint every 1).
    let study = write(
        &dir,
        "dem.json",
        r#"{ "name": "dem", "engine": "reference", "base": "funnel.json",
  "set": { "disks.count": 150, "run.max_crossings": 40, "measure.transient_crossings": 5,
           "measure.min_pile": 20, "measure.batches": 4, "belt.velocity": 1 },
  "parameters": { "barrier.half_angle": { "min": 40, "max": 80, "step": 5 } },
  "objective": { "maximise": "flow_rate" }, "seeds": 1, "budget": 1, "method": "ego",
  "batch": 1, "initial": 1, "checkpoint_every": 1 }"#,
    );
    let whole = dir.join("whole");
    let o = optimize(&study, &whole);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let killed = dir.join("killed");
    let point = killed.join("runs/batch-0/checkpoints/point-0");
    let mut child = bin()
        .args(["optimize", study.to_str().unwrap(), "--jobs", "1", "--out"])
        .arg(&killed)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let latest = point.join(beltsim::checkpoint::LATEST);
    common::wait_while_running(&mut child, || latest.exists(), "a checkpoint", 120, 20);
    child.kill().unwrap();
    child.wait().unwrap();
    // A discharge's checkpoint: what the sweep's runner continues a point from (a settling one it
    // would not use; that it continues from it is tests/integration/checkpoint.rs's sweep test).
    let (c, _) = beltsim::checkpoint::Store::new(&point).load().unwrap();
    assert_eq!(c.phase, beltsim::checkpoint::Phase::Discharging);
    assert!(!killed.join("evaluations.jsonl").exists() || lines(&killed).is_empty());
    let o = optimize(&study, &killed);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b): (Vec<Value>, Vec<Value>) = (
        lines(&whole).into_iter().map(without_clock).collect(),
        lines(&killed).into_iter().map(without_clock).collect(),
    );
    assert_eq!(a.len(), 1);
    assert_eq!(b, a, "the continued run gave another evaluation");
    assert!(
        !point.exists(),
        "the recorded run's checkpoints are left behind"
    );
}

#[test]
fn an_infeasible_design_is_recorded_not_fatal() {
    let dir = scratch("optimize-infeasible");
    funnel_base(&dir);
    // Above 90 degrees a funnel cannot be built: the initial design's upper strata are there.
    let study = write(
        &dir,
        "wide.json",
        &EGO_1D
            .replace(r#""max": 90"#, r#""max": 130"#)
            .replace(r#""budget": 20"#, r#""budget": 6"#)
            .replace(r#""initial": 4"#, r#""initial": 6"#),
    );
    let out = dir.join("out");
    let o = optimize(&study, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let all = lines(&out);
    let infeasible: Vec<&Value> = all.iter().filter(|l| l["status"] == "infeasible").collect();
    assert!(!infeasible.is_empty(), "no infeasible design among {all:?}");
    for l in &infeasible {
        assert!(l["parameters"]["barrier.half_angle"].as_f64().unwrap() > 90.0);
        assert!(
            l["reason"].as_str().unwrap().contains("barrier.half_angle"),
            "{l}"
        );
        assert!(l["score"].is_null());
    }
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("Infeasible designs"));
}

#[test]
fn best_json_runs_renders_and_opens_in_the_playground() {
    let dir = scratch("optimize-best");
    funnel_base(&dir);
    let study = write(
        &dir,
        "tiny.json",
        r#"{ "name": "tiny", "engine": "reference", "base": "funnel.json",
  "set": { "disks.count": 120, "run.max_crossings": 40, "measure.transient_crossings": 5, "measure.min_pile": 20, "measure.batches": 4, "belt.velocity": 1 },
  "parameters": { "barrier.half_angle": { "min": 40, "max": 80, "integer": true } },
  "objective": { "maximise": "flow_rate" }, "seeds": 1, "budget": 2, "batch": 2, "initial": 2 }"#,
    );
    let out = dir.join("out");
    let o = optimize(&study, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let all = lines(&out);
    assert_eq!(all.len(), 2);
    for l in &all {
        assert_eq!(l["status"], "ok", "{l}");
        assert!(l["summary"]["flow_rate"].as_f64().unwrap() > 0.0);
        assert!(l["summary"]["flow_rate_err"].as_f64().unwrap() > 0.0);
    }
    let best = out.join("best.json");
    let best_s = best.to_str().unwrap();
    let run_dir = dir.join("run");
    let (ok, _, err) = run_bin(&[
        "run",
        best_s,
        "--engine",
        "reference",
        "--json",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let png = dir.join("best.png");
    let (ok, _, err) = run_bin(&["render", best_s, "--out", png.to_str().unwrap()]);
    assert!(ok && png.exists(), "{err}");
    // The playground validates it as it does any config the page sends.
    let text = std::fs::read_to_string(&best).unwrap();
    assert!(beltsim::serve::api::scenario_of(&text).is_ok());
}

#[test]
fn a_design_proposed_again_is_not_run_again() {
    // Two designs only (half-angles 40 and 80 on a grid of step 40), four evaluations: at
    // least two of them propose a design again. The same values and seeds give the same runs,
    // so a repeat copies its first evaluation and runs nothing.
    let dir = scratch("optimize-repeat");
    funnel_base(&dir);
    let study = write(
        &dir,
        "two.json",
        r#"{ "name": "two", "engine": "reference", "base": "funnel.json",
  "set": { "disks.count": 120, "run.max_crossings": 40, "measure.transient_crossings": 5, "measure.min_pile": 20, "measure.batches": 4, "belt.velocity": 1 },
  "parameters": { "barrier.half_angle": { "min": 40, "max": 80, "step": 40 } },
  "objective": { "maximise": "flow_rate" }, "seeds": 1, "budget": 4, "batch": 2, "initial": 2 }"#,
    );
    let out = dir.join("out");
    let o = optimize(&study, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let all = lines(&out);
    assert_eq!(all.len(), 4);
    let mut distinct = 0;
    for (k, l) in all.iter().enumerate() {
        match all[..k].iter().find(|e| e["parameters"] == l["parameters"]) {
            Some(first) => {
                assert_eq!(l["repeat_of"], first["index"], "{l}");
                assert_eq!(l["summary"], first["summary"]);
                assert_eq!(l["run_seconds"].as_f64(), Some(0.0));
            }
            None => {
                assert!(l.get("repeat_of").is_none(), "{l}");
                distinct += 1;
            }
        }
    }
    assert!(distinct <= 2);
    // Only the distinct designs were run: one results line per design and seed.
    let runs: usize = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .flatten()
        .filter_map(|d| std::fs::read_to_string(d.path().join("results.jsonl")).ok())
        .map(|t| t.lines().count())
        .sum();
    assert_eq!(runs, distinct);
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        report.contains(&format!("of {distinct} distinct designs")),
        "{report}"
    );
}

#[test]
fn bad_studies_are_refused_naming_the_key() {
    let dir = scratch("optimize-bad");
    funnel_base(&dir);
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            r#""min": 20, "max": 90"#,
            r#""min": 90, "max": 20"#,
            &["parameters.barrier.half_angle", "min < max"],
        ),
        (
            r#""barrier.half_angle""#,
            r#""barrier.kind""#,
            &["parameters.barrier.kind"],
        ),
        (
            r#""maximise": "synthetic""#,
            r#""maximise": "synthetic", "minimise": "x""#,
            &["objective"],
        ),
        (r#""budget": 20"#, r#""budget": 0"#, &["budget", "0"]),
        (
            r#""budget": 20"#,
            r#""budget": 20, "checkpoint_every": 0"#,
            &["checkpoint_every", "0"],
        ),
    ];
    for (i, (from, to, names)) in cases.iter().enumerate() {
        let text = EGO_1D.replacen(from, to, 1);
        let p = write(&dir, &format!("bad{i}.json"), &text);
        refused(&["optimize", p.to_str().unwrap(), "--out", o], names);
    }
}
