//! `sweep`: a killed sweep resumes without losing or duplicating a point; bad sweeps are refused.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{bin, scratch};

const TINY: &str = r#"{ "name": "tiny", "engine": "reference",
  "set": { "disks.count": 120, "run.max_crossings": 40, "measure.transient_crossings": 5, "measure.min_pile": 20, "measure.batches": 4 },
  "grid": { "belt.velocity": [1, 3], "barrier.aperture": [6, 9] } }"#;

/// index -> flow rate, for every line of a results file (panics on a duplicate).
fn read(path: &Path) -> BTreeMap<u64, f64> {
    let mut out = BTreeMap::new();
    for line in std::fs::read_to_string(path).unwrap().lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let prev = out.insert(
            v["index"].as_u64().unwrap(),
            v["summary"]["flow_rate"].as_f64().unwrap(),
        );
        assert!(prev.is_none(), "point {} recorded twice", v["index"]);
    }
    out
}

fn sweep(dir: &Path, file: &Path) -> std::process::Output {
    bin()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--jobs",
            "2",
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .output()
        .unwrap()
}

#[test]
fn killed_and_truncated_sweeps_resume_exactly() {
    let dir = scratch("sweep-resume");
    let file = dir.join("tiny.json");
    std::fs::write(&file, TINY).unwrap();
    let results = dir.join("out/results.jsonl");

    // A complete sweep: the reference answer.
    assert!(sweep(&dir, &file).status.success());
    let complete = read(&results);
    assert_eq!(
        complete.keys().copied().collect::<Vec<_>>(),
        vec![0, 1, 2, 3]
    );

    // A writer killed in the middle of a line: keep two lines and half of the third.
    let text = std::fs::read_to_string(&results).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(
        &results,
        format!(
            "{}\n{}\n{}",
            lines[0],
            lines[1],
            &lines[2][..lines[2].len() / 2]
        ),
    )
    .unwrap();
    let out = sweep(&dir, &file);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("last line (3) is incomplete"),
        "the repair is reported: {stderr}"
    );
    // Same points, once each, and the re-run points give the same numbers (same seed, engine).
    assert_eq!(read(&results), complete);

    // A process killed mid-sweep, then started again. One job, so that after the first point is
    // recorded three remain: the kill lands while the sweep is still running, which the test
    // checks (the process had not exited, and the file holds some but not all points).
    std::fs::remove_dir_all(dir.join("out")).unwrap();
    let mut child = bin()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--jobs",
            "1",
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let complete_lines = || {
        std::fs::read_to_string(&results)
            .map(|t| t.matches('\n').count())
            .unwrap_or(0)
    };
    common::wait_while_running(
        &mut child,
        || complete_lines() > 0,
        "a recorded point",
        120,
        5,
    );
    let still_running = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let _ = child.wait();
    assert!(still_running, "the sweep had finished before the kill");
    let recorded = complete_lines();
    assert!(
        (1..4).contains(&recorded),
        "the kill interrupted the sweep: {recorded} of 4 points recorded"
    );
    assert!(sweep(&dir, &file).status.success());
    assert_eq!(read(&results), complete);
}

fn refused(sweep_text: &str, must_name: &[&str]) {
    let dir = scratch("sweep-bad");
    let file = dir.join("bad.json");
    std::fs::write(&file, sweep_text).unwrap();
    let out = sweep(&dir, &file);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error line: {stderr}"));
    for w in must_name {
        assert!(line.contains(w), "{line:?} does not name {w:?}");
    }
}

#[test]
fn bad_sweeps_are_refused_with_the_key() {
    refused(r#"{"grid": {}}"#, &["grid is empty"]);
    refused(
        r#"{"grid": {"belt.velocity": []}}"#,
        &["belt.velocity", "non-empty list"],
    );
    refused(r#"{"grid": {"belt.speed": [1, 2]}}"#, &["belt.speed"]);
    refused(
        r#"{"grid": {"belt.velocity": [1, -2]}}"#,
        &["point 1", "belt.velocity", "-2"],
    );
    refused(
        r#"{"grid": {"belt.velocity": [1]}, "colour": 1}"#,
        &["colour"],
    );
}

#[test]
fn results_of_another_sweep_are_refused() {
    let dir = scratch("sweep-other");
    let file = dir.join("s.json");
    std::fs::write(
        &file,
        TINY.replace("\"tiny\"", "\"first\"")
            .replace("[1, 3]", "[3]")
            .replace("[6, 9]", "[9]"),
    )
    .unwrap();
    assert!(sweep(&dir, &file).status.success());
    std::fs::write(
        &file,
        TINY.replace("\"tiny\"", "\"first\"")
            .replace("[1, 3]", "[2]")
            .replace("[6, 9]", "[9]"),
    )
    .unwrap();
    let out = sweep(&dir, &file);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("belongs to sweep"));
}

#[test]
fn a_resume_on_another_engine_or_settling_is_refused() {
    // The sweep id names neither the engine given by --engine nor `settle.engine`, so the resume
    // must check each finished line: a results file holds points run one way.
    let dir = scratch("sweep-settling");
    let file = dir.join("s.json");
    let one_point = TINY.replace("[1, 3]", "[3]").replace("[6, 9]", "[9]");
    std::fs::write(&file, &one_point).unwrap();
    assert!(sweep(&dir, &file).status.success());
    let results = dir.join("out/results.jsonl");
    let line = std::fs::read_to_string(&results).unwrap();
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    assert!(v["pack"]["key"].as_str().unwrap().starts_with("reference-"));

    let out = bin()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--engine",
            "rapier",
            "--out",
        ])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "resumed on another engine");
    assert!(
        err.contains("point 0") && err.contains("reference engine"),
        "{err}"
    );

    // A sweep of the rapier engine made when packs were settled by the engine that discharged
    // them: with `settle.engine = "rapier"` it resumes (its id leaves that key out), without it
    // the same sweep would settle on the reference engine, the default, and is refused.
    let rapier = one_point.replace("\"engine\": \"reference\"", "\"engine\": \"rapier\"");
    let pinned = rapier.replace(
        "\"measure.batches\": 4",
        "\"measure.batches\": 4, \"settle.engine\": \"rapier\"",
    );
    std::fs::write(&file, &pinned).unwrap();
    let sw = beltsim::sweep::Sweep::load(&file).unwrap();
    let key = beltsim::protocol::pack_key(&sw.points[0].scenario);
    assert!(key.starts_with("rapier-"), "{key}");
    let mut old = v.clone();
    old["sweep"] = sw.id.clone().into();
    old["pack"]["key"] = key.clone().into();
    old["summary"]["engine"] = "rapier".into();
    std::fs::write(&results, format!("{old}\n")).unwrap();
    let out = sweep(&dir, &file);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::write(&file, &rapier).unwrap();
    assert_eq!(beltsim::sweep::Sweep::load(&file).unwrap().id, sw.id);
    let out = sweep(&dir, &file);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "resumed on another settling");
    assert!(
        err.contains(&key) && err.contains("reference-") && err.contains("settle.engine"),
        "{err}"
    );
}

// The committed sweep files (paper, model, sizes, ablation, ...) are what `validation/` says was
// run: each must still load, every point a valid scenario, so a documented command cannot fail
// on a key renamed since.
#[test]
fn every_committed_sweep_file_loads() {
    fn visit(dir: &Path, found: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                visit(&p, found);
            } else if p.extension().is_some_and(|x| x == "json")
                && std::fs::read_to_string(&p).unwrap().contains("\"grid\"")
            {
                found.push(p);
            }
        }
    }
    let mut files = Vec::new();
    visit(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("configs"),
        &mut files,
    );
    assert!(files.len() >= 20, "{files:?}");
    for f in files {
        if let Err(e) = beltsim::sweep::Sweep::load(&f) {
            panic!("{}: {e}", f.display());
        }
    }
}
