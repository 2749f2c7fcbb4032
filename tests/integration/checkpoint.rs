//! Checkpoints: a run killed at any moment and resumed gives the uninterrupted run's records byte
//! for byte; a damaged checkpoint is refused by name and the previous one used; signals stop a
//! run cleanly; a checkpoint that cannot be written leaves the previous one intact.

use crate::common;

use beltsim::checkpoint::{format, Checkpoint, Control, Phase, Store, LATEST, PREVIOUS};
use beltsim::engine::EngineKind;
use beltsim::output::summary::crossings_csv;
use beltsim::protocol::{self, PackSource, RunError, RunOptions};
use beltsim::scenario::Scenario;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::{Child, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// 200 disks, 80 crossings at v = 1: settling takes about 21 sqrt(d/g), the discharge 14.
const SMALL: [&str; 6] = [
    "disks.count=200",
    "run.max_crossings=80",
    "measure.transient_crossings=5",
    "measure.min_pile=20",
    "measure.batches=4",
    "belt.velocity=1",
];

fn sets(extra: &[&str]) -> Vec<String> {
    SMALL.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn set_args(extra: &[&str]) -> Vec<String> {
    sets(extra)
        .into_iter()
        .flat_map(|s| ["--set".to_string(), s])
        .collect()
}

/// summary.json without its wall-clock fields.
fn summary_without_clock(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("wall_seconds");
    o.remove("particle_steps_per_second");
    v
}

fn spawn_run(args: &[String]) -> Child {
    common::bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

/// Waits until the run's latest checkpoint satisfies `reached`, then kills it with SIGKILL;
/// asserts it was still running (not finished) when killed. Returns the checkpoint seen.
fn kill_when(mut child: Child, store: &Store, reached: impl Fn(&Checkpoint) -> bool) -> Checkpoint {
    let start = Instant::now();
    loop {
        if let Ok((c, _)) = store.load() {
            if reached(&c) {
                assert!(
                    child.try_wait().unwrap().is_none(),
                    "the run had finished before the kill"
                );
                child.kill().unwrap();
                let status = child.wait().unwrap();
                assert!(!status.success(), "the killed run reported success");
                return c;
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before the moment to kill it");
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint reached the moment"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn killed_three_times_and_resumed_the_run_writes_the_uninterrupted_records() {
    let dir = common::scratch("ckpt-kill9");
    let (whole, pieces, ck) = (dir.join("whole"), dir.join("pieces"), dir.join("ck"));
    let mut base: Vec<String> = vec!["run".into(), "--engine".into(), "reference".into()];
    base.extend(set_args(&[]));
    let mut args = base.clone();
    args.extend(["--out".into(), whole.display().to_string()]);
    let (ok, _, err) = common::run_bin(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(ok, "{err}");

    let seed: u64 = rand::rng().random();
    eprintln!("kill moments from seed {seed}");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let t_settle = rng.random_range(2.0..14.0);
    let t_early = rng.random_range(0.5..4.0);
    let late = rng.random_range(50..70usize);
    let store = Store::new(&ck);
    let every = ["--checkpoint-every".to_string(), "0.5".into()];
    let out = ["--out".to_string(), pieces.display().to_string()];
    let mut first = base.clone();
    first.extend(["--checkpoint".into(), ck.display().to_string()]);
    first.extend(every.clone());
    first.extend(out.clone());
    let resume: Vec<String> = ["run", "--resume", ck.to_str().unwrap()]
        .iter()
        .map(|s| s.to_string())
        .chain(every)
        .chain(out)
        .collect();
    let dt = 1e-4;
    let c = kill_when(spawn_run(&first), &store, |c| {
        c.phase == Phase::Settling && c.phase_time(dt) >= t_settle
    });
    eprintln!(
        "killed while settling, checkpoint at t = {}",
        c.phase_time(dt)
    );
    let c = kill_when(spawn_run(&resume), &store, |c| {
        c.phase == Phase::Discharging && c.phase_time(dt) >= t_early
    });
    assert!(c.crossings.len() < late);
    eprintln!(
        "killed early in the discharge, checkpoint at t = {}",
        c.phase_time(dt)
    );
    let c = kill_when(spawn_run(&resume), &store, |c| c.crossings.len() >= late);
    eprintln!(
        "killed late, {} of 80 crossings in the checkpoint",
        c.crossings.len()
    );
    assert!(
        !pieces.join("summary.json").exists(),
        "a killed run left a summary"
    );
    let ra: Vec<&str> = resume.iter().map(String::as_str).collect();
    let (ok, _, err) = common::run_bin(&ra);
    assert!(ok, "{err}");
    let a = std::fs::read(whole.join("crossings.csv")).unwrap();
    let b = std::fs::read(pieces.join("crossings.csv")).unwrap();
    assert!(
        a == b,
        "the resumed crossings.csv differs from the uninterrupted run's"
    );
    assert_eq!(
        summary_without_clock(&whole),
        summary_without_clock(&pieces)
    );
}

/// Runs `s` on `kind` with checkpoints into `store`, stopping it by the stop request once the
/// discharge reaches `t_stop`; returns the checkpoint it left.
pub(crate) fn interrupted_at(
    s: &Scenario,
    kind: EngineKind,
    store: &Store,
    t_stop: f64,
) -> Checkpoint {
    let flag = AtomicUsize::new(0);
    let ctl = Control {
        store: Some(store),
        every: Some(1.0),
        interrupt: Some(&flag),
    };
    let mut observe = |m: &protocol::Moment, _: &mut dyn beltsim::engine::Engine| {
        if m.t >= t_stop {
            flag.store(15, Ordering::Relaxed);
        }
        Ok(())
    };
    let opts = RunOptions {
        observer: Some(&mut observe),
        control: Some(&ctl),
        ..Default::default()
    };
    let r = protocol::run(s, kind, opts);
    assert!(
        matches!(r, Err(RunError::Stopped(_))),
        "the run was not stopped: {r:?}"
    );
    store.load().unwrap().0
}

fn checkpointed_run(
    s: &Scenario,
    kind: EngineKind,
    store: &Store,
    from: Option<&Checkpoint>,
) -> String {
    let ctl = Control {
        store: Some(store),
        every: Some(1.0),
        interrupt: None,
    };
    let opts = RunOptions {
        control: Some(&ctl),
        pack: from.map_or(PackSource::Settle, PackSource::Checkpoint),
        ..Default::default()
    };
    let r = protocol::run(s, kind, opts).unwrap();
    crossings_csv(&r.crossings)
}

#[test]
fn a_rapier_run_resumed_mid_discharge_repeats_the_checkpointed_run_bit_for_bit() {
    // With checkpoints the rapier engine sums its pairs in disk-index order, so the rebuilt
    // contact graph's different internal order cannot change a bit.
    let dir = common::scratch("ckpt-rapier");
    let s = Scenario::load(None, &sets(&[])).unwrap();
    let whole = checkpointed_run(&s, EngineKind::Rapier, &Store::new(dir.join("a")), None);
    let store = Store::new(dir.join("b"));
    let c = interrupted_at(&s, EngineKind::Rapier, &store, 6.0);
    assert_eq!(c.phase, Phase::Discharging);
    assert!(c.crossings.len() < 80);
    let resumed = checkpointed_run(&s, EngineKind::Rapier, &store, Some(&c));
    assert!(whole == resumed, "the resumed rapier crossings differ");
}

#[test]
fn a_rapier_run_discharges_the_reference_engines_pack_and_resumes_mid_settling_bit_for_bit() {
    // `settle.engine` defaults to the reference engine: a rapier run is that engine's settling,
    // then rapier's discharge of the very pack, and its settling checkpoint holds the reference
    // engine's state (restored into the rapier engine, the resumed settling would differ).
    let dir = common::scratch("ckpt-rapier-settling");
    let s = Scenario::load(None, &sets(&[])).unwrap();
    assert_eq!(s.settle.engine, EngineKind::Reference);
    assert!(protocol::pack_key(&s).starts_with("reference-"));
    let pack = crate::common::settle(&s).unwrap();
    let run = protocol::run(&s, EngineKind::Rapier, Default::default()).unwrap();
    let of_pack = RunOptions {
        pack: PackSource::Pack(&pack, None),
        ..Default::default()
    };
    let of_pack = protocol::run(&s, EngineKind::Rapier, of_pack).unwrap();
    assert_eq!(run.settle_time, pack.settle_time);
    assert!(
        crossings_csv(&run.crossings) == crossings_csv(&of_pack.crossings),
        "the rapier run is not the discharge of the reference engine's pack"
    );
    let own = crate::common::settle(&s.clone().settled_by(EngineKind::Rapier)).unwrap();
    assert!(
        own.disks != pack.disks,
        "rapier's own settling is another pack"
    );

    let whole = checkpointed_run(&s, EngineKind::Rapier, &Store::new(dir.join("a")), None);
    let store = Store::new(dir.join("b"));
    let flag = AtomicUsize::new(0);
    let ctl = Control {
        store: Some(&store),
        every: Some(1.0),
        interrupt: Some(&flag),
    };
    let mut progress = |p: protocol::Progress| {
        if p.settling && p.time >= 6.0 {
            flag.store(15, Ordering::Relaxed);
        }
    };
    let opts = RunOptions {
        progress: Some(&mut progress),
        control: Some(&ctl),
        ..Default::default()
    };
    let stopped = protocol::run(&s, EngineKind::Rapier, opts);
    assert!(matches!(stopped, Err(RunError::Stopped(_))), "{stopped:?}");
    let c = store.load().unwrap().0;
    assert_eq!(c.phase, Phase::Settling);
    assert_eq!(c.engine, EngineKind::Rapier, "the run's engine");
    let resumed = checkpointed_run(&s, EngineKind::Rapier, &store, Some(&c));
    assert!(whole == resumed, "the resumed rapier run differs");
}

#[test]
fn a_continuous_feed_resumes_with_its_random_state() {
    // The feed puts removed disks back at random spots: a resumed run must draw the same ones.
    let dir = common::scratch("ckpt-feed");
    let s = Scenario::load(
        None,
        &sets(&[
            "run.mode=\"continuous\"",
            "run.max_crossings=150",
            "run.max_time=25",
        ]),
    )
    .unwrap();
    let plain = protocol::run(&s, EngineKind::Reference, Default::default()).unwrap();
    let store = Store::new(dir.join("b"));
    let c = interrupted_at(&s, EngineKind::Reference, &store, 18.0);
    assert!(
        c.next_id > s.disks.count,
        "no disk was fed back before the stop"
    );
    let resumed = checkpointed_run(&s, EngineKind::Reference, &store, Some(&c));
    assert!(
        crossings_csv(&plain.crossings) == resumed,
        "the resumed feed differs"
    );
}

#[test]
fn a_damaged_checkpoint_is_refused_by_name_and_the_previous_one_used() {
    let dir = common::scratch("ckpt-corrupt");
    let s = Scenario::load(None, &sets(&[])).unwrap();
    let store = Store::new(dir.join("ck"));
    let good = interrupted_at(&s, EngineKind::Reference, &store, 3.0);
    let (latest, previous) = (store.dir.join(LATEST), store.dir.join(PREVIOUS));
    let bytes = std::fs::read(&latest).unwrap();
    assert!(previous.exists(), "the previous checkpoint was kept");
    let older = format::decode(&std::fs::read(&previous).unwrap()).unwrap();
    assert!(older.engine_state.steps < good.engine_state.steps);

    let mut flipped = bytes.clone();
    let k = bytes.len() / 2;
    flipped[k] ^= 0x10;
    let mut version = bytes.clone();
    version[8] = 99;
    let damaged: [(&str, Vec<u8>, &str); 4] = [
        (
            "truncated",
            bytes[..bytes.len() - 100].to_vec(),
            "truncated",
        ),
        ("flipped byte", flipped, "CRC-32"),
        ("other version", version, "version 99"),
        ("not a checkpoint", b"{\"disks\": []}".to_vec(), "magic"),
    ];
    for (what, b, says) in damaged {
        std::fs::write(&latest, &b).unwrap();
        let (c, warning) = store.load().unwrap();
        let w = warning.unwrap_or_else(|| panic!("{what}: no warning"));
        assert!(
            w.contains(says) && w.contains(LATEST) && w.contains(PREVIOUS),
            "{what}: {w}"
        );
        assert_eq!(
            c, older,
            "{what}: the previous checkpoint was not the one used"
        );
    }
    std::fs::write(&previous, &bytes[..30]).unwrap();
    let e = store.load().unwrap_err().to_string();
    assert!(
        e.contains(LATEST) && e.contains(PREVIOUS) && e.contains("truncated"),
        "{e}"
    );

    std::fs::write(&latest, &bytes).unwrap();
    let other = Scenario::load(None, &sets(&["belt.velocity=2"])).unwrap();
    let e = store
        .load_for(&other, EngineKind::Reference)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("another scenario") && e.contains("belt.velocity"),
        "{e}"
    );
    let e = store
        .load_for(&s, EngineKind::Rapier)
        .unwrap_err()
        .to_string();
    assert!(e.contains("reference engine"), "{e}");
}

#[test]
fn a_checkpoint_that_cannot_be_written_is_one_error_and_the_previous_one_stays() {
    let dir = common::scratch("ckpt-unwritable");
    let s = Scenario::load(None, &sets(&[])).unwrap();
    let store = Store::new(dir.join("ck"));
    let good = interrupted_at(&s, EngineKind::Reference, &store, 1.0);
    // A directory where the temporary file would go makes the write fail (as a full or
    // read-only disk would, and root ignores permissions).
    let blocker = store
        .dir
        .join(format!(".{LATEST}.tmp.{}", std::process::id()));
    std::fs::create_dir(&blocker).unwrap();
    let e = store.save(&good).unwrap_err().to_string();
    assert!(
        e.contains("cannot write checkpoint") && e.contains("intact"),
        "{e}"
    );
    assert_eq!(store.load().unwrap(), (good, None));

    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let mut args = vec![
        "run",
        "--engine",
        "reference",
        "--checkpoint",
        file.to_str().unwrap(),
    ];
    let extra = set_args(&[]);
    args.extend(extra.iter().map(String::as_str));
    let (ok, _, err) = common::run_bin(&args);
    assert!(!ok && err.contains("cannot write checkpoint"), "{err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error")).count(),
        1,
        "{err}"
    );
}

fn signalled(child: &Child, sig: i32) {
    // SAFETY: kill(2) on our own child's pid.
    let pid = child.id() as i32;
    assert_eq!(unsafe { libc_kill(pid, sig) }, 0);
}

extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

#[test]
fn sigterm_checkpoints_and_says_how_to_resume_sigint_without_checkpoint_writes_nothing() {
    let dir = common::scratch("ckpt-signals");
    let ck = dir.join("ck");
    let mut args: Vec<String> = vec!["run".into(), "--engine".into(), "reference".into()];
    args.extend(set_args(&[]));
    args.extend(["--out".into(), dir.join("out").display().to_string()]);
    let mut with = args.clone();
    with.extend(["--checkpoint".into(), ck.display().to_string()]);
    let store = Store::new(&ck);
    let child = spawn_run(&with);
    let start = Instant::now();
    // The end-of-settling checkpoint shows the run is under way.
    while store.load().is_err() {
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(10));
    }
    signalled(&child, 15);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert!(
        err.contains("SIGTERM") && err.contains(&format!("--resume {}", ck.display())),
        "{err}"
    );
    assert!(store.load().is_ok());

    // Settling afresh, so that the run is still under way when the signal comes.
    args.push("--no-pack-cache".into());
    let child = spawn_run(&args);
    std::thread::sleep(Duration::from_millis(500));
    signalled(&child, 2);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("nothing was written"), "{err}");
    assert!(!dir.join("out").join("summary.json").exists());
}

#[test]
fn a_sweep_point_interrupted_mid_run_continues_from_its_checkpoint_which_is_then_removed() {
    use beltsim::sweep::run::{run, RunOptions};
    use beltsim::sweep::{Shard, Sweep};
    let dir = common::scratch("ckpt-sweep");
    let file = dir.join("one.json");
    std::fs::write(
        &file,
        r#"{ "name": "one", "engine": "reference",
  "set": { "disks.count": 200, "run.max_crossings": 80, "measure.transient_crossings": 5, "measure.min_pile": 20, "measure.batches": 4 },
  "grid": { "belt.velocity": [1] } }"#,
    )
    .unwrap();
    let sweep = Sweep::load(&file).unwrap();
    let opts = |out: &str, every: Option<f64>| RunOptions {
        engine: EngineKind::Reference,
        shard: Shard::ALL,
        jobs: 1,
        out: dir.join(out),
        checkpoint_every: every,
        keep_crossings: true,
        fields: None,
    };
    // The point's run as a killed sweep left it: its checkpoint mid-discharge.
    let s = &sweep.points[0].scenario;
    let pack = crate::common::settle(s).unwrap();
    let store = Store::new(dir.join("resumed").join("checkpoints").join("point-0"));
    let flag = AtomicUsize::new(0);
    let ctl = Control {
        store: Some(&store),
        every: Some(1.0),
        interrupt: Some(&flag),
    };
    let mut observe = |m: &protocol::Moment, _: &mut dyn beltsim::engine::Engine| {
        if m.t >= 5.0 {
            flag.store(9, Ordering::Relaxed);
        }
        Ok(())
    };
    let point_run = protocol::RunOptions {
        observer: Some(&mut observe),
        control: Some(&ctl),
        pack: PackSource::Pack(&pack, None),
        ..Default::default()
    };
    let r = protocol::run(s, EngineKind::Reference, point_run);
    assert!(matches!(r, Err(RunError::Stopped(_))));
    let left = store.load().unwrap().0;
    assert!(left.phase == Phase::Discharging && !left.crossings.is_empty());

    std::fs::create_dir_all(dir.join("whole")).unwrap();
    run(&sweep, &opts("whole", None)).unwrap();
    let done = run(&sweep, &opts("resumed", Some(1.0))).unwrap();
    assert!(done.failures.is_empty(), "{:?}", done.failures);
    let line = |out: &str| {
        let text = std::fs::read_to_string(dir.join(out).join("results.jsonl")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
        let sm = v["summary"].as_object_mut().unwrap();
        sm.remove("wall_seconds");
        sm.remove("particle_steps_per_second");
        v
    };
    assert_eq!(line("whole"), line("resumed"));
    // The kept crossings of the resumed point are the whole record, those from before the
    // interruption (held in its checkpoint) included.
    let kept = |out: &str| {
        let p = beltsim::sweep::results::crossings_path(&dir.join(out), 0);
        std::fs::read_to_string(p).unwrap()
    };
    // A header and at least run.max_crossings = 80 rows (the stop comes after the 80th).
    assert!(kept("whole").lines().count() > 80);
    assert_eq!(kept("whole"), kept("resumed"));
    assert!(
        !store.dir.exists(),
        "the finished point's checkpoints were not removed"
    );
}

/// `bench --checkpoint-cost`: a checkpoint holds at least each disk's position, velocity and
/// spin (five 8-byte numbers), reads back as written (measure refuses otherwise), and its write
/// times are ordered.
#[test]
fn checkpoint_cost_counts_at_least_the_state_of_every_disk() {
    let dir = common::scratch("checkpoint-cost");
    let c = beltsim::bench::checkpoint_cost::measure(40, &dir).expect("measured");
    assert_eq!(c.disks, 40);
    assert!(
        c.bytes >= 40 * 5 * 8,
        "{} bytes for 40 disks: less than their positions, velocities and spins",
        c.bytes
    );
    assert!(c.write_min <= c.write_median && c.write_median <= c.write_max);
    assert!(c.read > 0.0 && c.write_min > 0.0);
}
