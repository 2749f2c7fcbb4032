//! `run.mode = "avalanches"`: a narrow outlet clogs, the perturbation undoes the clog, the flow
//! goes on with N constant; the avalanches and their arches are recorded; a checkpointed run
//! resumes bit for bit.

use crate::checkpoint::interrupted_at;
use crate::common;
use beltsim::checkpoint::{Control, Store};
use beltsim::compute::arch::TOUCH_GAP;
use beltsim::compute::avalanches::{self, Avalanche, Cause};
use beltsim::engine::EngineKind;
use beltsim::protocol::{self, PackSource, RunOptions, RunRecord, StopReason};
use beltsim::scenario::Scenario;

/// 100 disks at v = 1 sqrt(d g) before an outlet of 2.5 d, which an arch of a few disks spans
/// after a handful of crossings (tests/integration/clogging.rs); a clog is 5 sqrt(d/g) without
/// a crossing (the flow between clogs sends a disk every ~1 sqrt(d/g)); K avalanches.
fn scenario(k: u32, extra: &[&str]) -> Scenario {
    let mut sets: Vec<String> = [
        "disks.count=100",
        "barrier.aperture=2.5",
        "belt.velocity=1",
        "run.mode=\"avalanches\"",
        "run.max_crossings=null",
        "run.max_time=400",
        "measure.min_pile=20",
        "measure.transient_crossings=0",
        "measure.batches=2",
        "clogging.clog_time=5",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    sets.push(format!("clogging.avalanches={k}"));
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scenario::load(None, &sets).unwrap()
}

fn avalanches_of(r: &RunRecord) -> &[Avalanche] {
    r.avalanches
        .as_deref()
        .expect("an avalanche run records its avalanches")
}

/// The physical facts of every avalanche run: K avalanches after a perturbation, each of at
/// least one disk (the flow went again), sizes summing to the crossings, N constant.
fn check_run(s: &Scenario, r: &RunRecord, cause: Cause) {
    assert_eq!(r.stop, StopReason::Avalanches, "stopped at {}", r.stop);
    let list = avalanches_of(r);
    let after: Vec<&Avalanche> = list.iter().filter(|a| a.cause != Cause::Opening).collect();
    assert_eq!(after.len(), s.clogging.avalanches as usize);
    assert!(after.iter().all(|a| a.cause == cause && a.size >= 1));
    let total: u64 = list.iter().map(|a| a.size).sum();
    assert_eq!(total as usize, r.crossings.len(), "sizes and crossings");
    // Each avalanche ends at its last crossing, and the next starts a clog time later.
    for w in list.windows(2) {
        assert!(w[1].t_start >= w[0].t_clog + s.clogging.clog_time_at(s.belt.velocity) - 1e-9);
    }
    // N constant: a crossed disk leaves the count of the frame until it is removed 5 d beyond
    // the exit (5 sqrt(d/g) at the belt speed) and put back at the next check; at the ~1
    // disk per sqrt(d/g) of this outlet, a handful are away at once, never 20.
    let n = s.disks.count;
    assert!(
        r.crossings.iter().all(|c| c.pile < n && c.pile + 20 > n),
        "the pile left the constant N = {n}"
    );
}

#[test]
fn a_narrow_outlet_clogs_is_unclogged_by_the_jet_and_flows_again_with_n_constant() {
    let s = scenario(3, &[]);
    let r = protocol::run(&s, EngineKind::Reference, Default::default()).unwrap();
    check_run(&s, &r, Cause::Jet);
}

#[test]
fn the_belt_reversal_unclogs_it_too_on_the_rapier_engine() {
    // One avalanche after a reversal: the flow went again, and it clogged again once the belt ran
    // forward (a belt left reversed would send no disk through, and no clog would end it).
    let s = scenario(1, &["clogging.perturbation=\"reversal\""]);
    let r = protocol::run(&s, EngineKind::Rapier, Default::default()).unwrap();
    check_run(&s, &r, Cause::Reversal);
}

#[test]
fn the_arch_at_a_clog_spans_the_outlet_and_its_disks_touch_in_a_chain() {
    let s = scenario(3, &[]);
    let r = protocol::run(&s, EngineKind::Reference, Default::default()).unwrap();
    let g = s.geometry();
    let o = &g.outlets[0];
    let centre = 0.5 * (o.span.a + o.span.b);
    let along = (o.span.b - o.span.a).normalize();
    let half = 0.5 * s.barrier.aperture;
    let mut found = 0;
    for a in avalanches_of(&r) {
        let Some(arch) = &a.arch else { continue };
        found += 1;
        let at = |d: &beltsim::compute::arch::ArchDisk| beltsim::physics::Vec2::new(d.x, d.y);
        for w in arch.disks.windows(2) {
            let gap = (at(&w[0]) - at(&w[1])).norm() - w[0].r - w[1].r;
            assert!(gap <= TOUCH_GAP, "two arch disks {gap} d apart");
        }
        // The feet stand on the barrier (its face or its edge) beyond either edge: each end
        // disk touches a wall, at least half the aperture minus a radius from the centre, on
        // opposite sides.
        let (first, last) = (&arch.disks[0], arch.disks.last().unwrap());
        for foot in [first, last] {
            let p = at(foot);
            let wall = g
                .open
                .iter()
                .map(|w| (w.closest_point(p) - p).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                wall - foot.r <= TOUCH_GAP,
                "a foot is {wall} d from the barrier"
            );
            assert!((p - centre).dot(&along).abs() >= half - foot.r);
        }
        let (u, v) = (
            (at(first) - centre).dot(&along),
            (at(last) - centre).dot(&along),
        );
        assert!(u * v < 0.0, "both feet on one side");
        assert!(arch.span >= s.barrier.aperture, "span {} d", arch.span);
        // A chain over 2.5 d needs at least three disks of 1 d.
        assert!(arch.disks.len() >= 3);
    }
    assert!(found >= 3, "{found} arches found at 4 clogs");
}

#[test]
fn an_avalanche_run_resumes_from_a_checkpoint_bit_for_bit() {
    let dir = common::scratch("avalanches-resume");
    let s = scenario(3, &[]);
    let kind = EngineKind::Reference;
    let whole = protocol::run(&s, kind, Default::default()).unwrap();
    // Stopped after the first perturbation, inside the second avalanche.
    let list = avalanches_of(&whole);
    let t_stop = 0.5 * (list[1].t_start + list[1].t_clog);
    let store = Store::new(dir.join("ck"));
    let c = interrupted_at(&s, kind, &store, t_stop);
    assert!(
        !c.avalanches.is_empty(),
        "the checkpoint holds the avalanche state"
    );
    let ctl = Control {
        store: Some(&store),
        every: Some(1.0),
        interrupt: None,
    };
    let opts = RunOptions {
        control: Some(&ctl),
        pack: PackSource::Checkpoint(&c),
        ..Default::default()
    };
    let resumed = protocol::run(&s, kind, opts).unwrap();
    assert!(avalanches::csv(list) == avalanches::csv(avalanches_of(&resumed)));
    let csv = beltsim::output::summary::crossings_csv;
    assert!(csv(&whole.crossings) == csv(&resumed.crossings));
}

/// `run --out DIR` on the reference engine of the 2.5 d outlet of [`scenario`] with `extra`
/// settings (the protocol's own): DIR, and whether the run succeeded with its stderr.
fn run_out(name: &str, extra: &[&str]) -> (std::path::PathBuf, bool, String) {
    let dir = common::scratch(name);
    let mut args = common::reference_run(&dir);
    args.push("--no-pack-cache");
    let base = [
        "disks.count=100",
        "barrier.aperture=2.5",
        "run.mode=avalanches",
        "run.max_crossings=null",
        "run.max_time=400",
        "measure.min_pile=20",
        "clogging.clog_time=5",
    ];
    for s in base.iter().chain(extra) {
        args.extend(["--set", s]);
    }
    let (ok, _, err) = common::run_bin(&args);
    (dir, ok, err)
}

#[test]
fn run_out_writes_avalanches_csv_and_the_summary_object() {
    let (dir, ok, err) = run_out(
        "avalanches-out",
        &[
            "measure.transient_crossings=0",
            "measure.batches=2",
            "clogging.avalanches=2",
        ],
    );
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(dir.join("avalanches.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in ["size", "t_start", "t_clog", "arch_disks"] {
        assert!(header.contains(&col), "no column {col}");
    }
    assert_eq!(
        csv.lines().count(),
        1 + 3,
        "a header, the opening and 2 avalanches"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let a = &summary["avalanches"];
    assert_eq!(a["count"], 2);
    for key in [
        "mean_size",
        "mean_size_err",
        "std_size",
        "tail_rate",
        "tail_rate_err",
        "clog_probability",
        "mean_arch_disks",
    ] {
        assert!(a.get(key).is_some(), "no avalanches.{key}");
    }
    assert!(std::fs::read_to_string(dir.join("arches.svg"))
        .unwrap()
        .contains("<svg"));
}

#[test]
fn the_clogging_section_refuses_bad_values_naming_key_and_value() {
    for (set, key) in [
        ("clogging.avalanches=0", "clogging.avalanches"),
        ("clogging.jet_impulse=-1", "clogging.jet_impulse"),
        ("clogging.reversal_time=0", "clogging.reversal_time"),
        ("clogging.clog_time=-3", "clogging.clog_time"),
    ] {
        let e = Scenario::load(None, &[set.to_string()])
            .unwrap_err()
            .to_string();
        let value = set.split('=').nth(1).unwrap();
        assert!(e.contains(key) && e.contains(value), "{set}: {e}");
    }
    let both = [
        "run.mode=\"avalanches\"".to_string(),
        "run.clog_time=5".into(),
    ];
    let e = Scenario::load(None, &both).unwrap_err().to_string();
    assert!(
        e.contains("run.clog_time") && e.contains("clogging.clog_time"),
        "{e}"
    );
}

/// A clog the perturbation cannot open: a jet of 1e-9 m sqrt(g d) is too weak to break an
/// arch the belt presses on, so a clog ends only if its arch gives way by itself. With
/// `clogging.max_retries = 3` the run stops "arrested" at the third failed retry in a row: that
/// clog is seen one clog time after the last crossing, and each retry one clog time after the
/// one before, so the stop comes four clog times after the last crossing (to the step), long
/// before `run.max_time`.
#[test]
fn a_clog_no_perturbation_opens_stops_the_run_as_arrested_after_max_retries() {
    let s = scenario(
        5,
        &[
            "clogging.jet_impulse=1e-9",
            "clogging.max_retries=3",
            "run.max_time=2000",
        ],
    );
    let r = protocol::run(&s, EngineKind::Reference, Default::default());
    let ct = s.clogging.clog_time_at(s.belt.velocity);
    match r {
        Ok(r) => {
            assert_eq!(r.stop, StopReason::Arrested, "stopped at {}", r.stop);
            let last = r.crossings.last().expect("the opening let disks through").t;
            let expected = last + 4.0 * ct;
            // Each of the four waits ends at the first step at or past its clog time.
            assert!(
                (r.discharge_time - expected).abs() <= 4.0 * s.time.dt + 1e-9,
                "stopped at {} sqrt(d/g), expected {expected}",
                r.discharge_time
            );
            let list = avalanches_of(&r);
            let total: u64 = list.iter().map(|a| a.size).sum();
            assert_eq!(total as usize, r.crossings.len(), "sizes and crossings");
            assert!(r.discharge_time < s.run.max_time);
        }
        Err(e) => panic!("{e}"),
    }
}

/// An arrested run whose steady window never filled (its Q is unknown) still writes what it
/// measured: the opening's avalanche in avalanches.csv, the summary without a flow rate.
#[test]
fn an_arrested_run_without_a_steady_window_keeps_its_avalanches() {
    let (dir, ok, err) = run_out(
        "avalanches-arrested",
        &[
            // More crossings than 100 disks at a 2.5 d outlet make before they clog for good.
            "measure.transient_crossings=100000",
            "clogging.jet_impulse=1e-9",
            "clogging.max_retries=2",
        ],
    );
    assert!(ok, "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop"], "arrested");
    assert!(summary.get("flow_rate").is_none(), "a Q without a window");
    assert_eq!(
        summary["avalanches"]["count"], 0,
        "no perturbation opened it"
    );
    let csv = std::fs::read_to_string(dir.join("avalanches.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "the opening's avalanche: {csv}");
    let crossings = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    let size: u64 = rows[0].split(',').nth(2).unwrap().parse().unwrap();
    assert_eq!(
        size as usize,
        crossings.lines().count() - 1,
        "its size is the crossings"
    );
}
