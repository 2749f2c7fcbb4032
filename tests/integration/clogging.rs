//! `run.clog_time`: a discharge stops once no disk has crossed for that long, and says that the
//! outlet clogged; when it does not trigger it changes nothing.

use crate::common;

/// A short discharge of 150 disks on the reference engine with `extra` settings: (success,
/// crossings.csv text or "", stderr).
fn discharge(tag: &str, extra: &[&str]) -> (bool, String, String) {
    let dir = common::scratch(&format!("clogging-{tag}"));
    let mut args = vec![
        "run",
        "--engine",
        "reference",
        "--out",
        dir.to_str().unwrap(),
    ];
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
