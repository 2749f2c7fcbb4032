//! `run.clog_time`: a discharge stops once no disk has crossed for that long, and says that the
//! outlet clogged; when it does not trigger it changes nothing.

use crate::common;

/// A short discharge of 150 disks on the reference engine with `extra` settings: (success,
/// crossings.csv text or "", stderr).
fn discharge(tag: &str, extra: &[&str]) -> (bool, String, String) {
    let dir = common::scratch(&format!("clogging-{tag}"));
    let mut args = common::reference_run(&dir);
    args.extend(["--set", "disks.count=150", "--set", "measure.min_pile=20"]);
    args.extend(["--set", "measure.transient_crossings=10", "--no-pack-cache"]);
    args.extend(extra);
    let (ok, _, err) = common::run_bin(&args);
    let text = std::fs::read_to_string(dir.join("crossings.csv")).unwrap_or_default();
    (ok, text, err)
}

#[test]
fn an_outlet_of_two_and_a_half_diameters_clogs_and_the_run_stops_saying_so() {
    // A 2-D outlet narrower than about three diameters is spanned by an arch of two or three
    // disks within the first few crossings, and it holds: no disk crosses again. With
    // run.clog_time = 5 sqrt(d/g) the run stops 5 after the last crossing, not at max_time.
    let (ok, _, err) = discharge(
        "narrow-clog",
        &[
            "--set",
            "barrier.aperture=2.5",
            "--set",
            "belt.velocity=1",
            "--set",
            "run.clog_time=5",
        ],
    );
    assert!(!ok);
    let line = err.lines().find(|l| l.starts_with("error:")).unwrap_or("");
    assert!(
        line.contains("the outlet clogged") && line.contains("run.clog_time = 5"),
        "{err}"
    );
    // The arch forms after a handful of disks: far fewer than the 150 in the frame.
    let after: usize = line
        .split("after ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no crossing count in {line}"));
    assert!(after < 30, "{after} crossings before the clog: {line}");
}

#[test]
fn a_clog_time_that_never_triggers_changes_nothing() {
    // At A = 8 d and v = 3 disks cross every few hundredths of sqrt(d/g): a clog time of 5
    // never passes without a crossing, so the run is the same to the last digit.
    let base = ["--set", "belt.velocity=3", "--set", "run.max_crossings=60"];
    let (ok, plain, err) = discharge("flowing", &base);
    assert!(ok, "{err}");
    let mut with = base.to_vec();
    with.extend(["--set", "run.clog_time=5"]);
    let (ok, clog, err) = discharge("flowing-clog", &with);
    assert!(ok, "{err}");
    assert!(plain.lines().count() > 60);
    assert_eq!(plain, clog);
}

#[test]
fn a_sweep_lists_its_clogged_point_in_failed_jsonl_and_records_the_others() {
    // Two points: A = 8 d flows, A = 2.5 d clogs (see above). The flowing one is recorded, the
    // clogged one is listed with its error beside the results, and the sweep exits non-zero.
    let dir = common::scratch("clogging-sweep");
    let file = dir.join("clog.json");
    std::fs::write(
        &file,
        r#"{ "name": "clog", "engine": "reference",
  "set": { "disks.count": 150, "run.max_crossings": 60, "run.clog_time": 5, "belt.velocity": 3,
           "measure.transient_crossings": 10, "measure.min_pile": 20 },
  "grid": { "barrier.aperture": [8, 2.5] } }"#,
    )
    .unwrap();
    let out = dir.join("out");
    let (ok, _, err) = common::run_bin(&[
        "sweep",
        file.to_str().unwrap(),
        "--jobs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok, "{err}");
    assert!(err.contains("failed.jsonl"), "{err}");
    let results = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
    assert_eq!(results.lines().count(), 1, "{results}");
    let failed = std::fs::read_to_string(out.join("failed.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = failed
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 1, "{failed}");
    assert_eq!(lines[0]["index"], 1);
    assert!(lines[0]["error"]
        .as_str()
        .unwrap()
        .contains("the outlet clogged"));
}
