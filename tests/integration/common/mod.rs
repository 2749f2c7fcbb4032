//! What the integration tests share: the binary under test and fresh scratch directories.
//! (Each test crate uses a part of it, hence the allow.)
#![allow(dead_code)]

pub mod server;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `beltsim-rapier` binary cargo built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_beltsim-rapier");

/// A command running the binary. Its user cache is a scratch folder of this test process, so
/// no test reads the packs a developer's own runs keep (nor leaves its own there).
pub fn bin() -> Command {
    let mut c = Command::new(BIN);
    c.env("XDG_CACHE_HOME", user_cache());
    c
}

/// The `XDG_CACHE_HOME` the binary gets in these tests, one per test process.
pub fn user_cache() -> PathBuf {
    std::env::temp_dir().join(format!("beltsim-user-cache-{}", std::process::id()))
}

/// Runs the binary with `args`: (success, stdout, stderr).
pub fn run_bin(args: &[&str]) -> (bool, String, String) {
    let out: Output = bin().args(args).output().expect("the test binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// The arguments that start a `run` on the reference engine writing into `dir`.
pub fn reference_run(dir: &Path) -> Vec<&str> {
    let dir = dir.to_str().expect("scratch paths are UTF-8");
    vec!["run", "--engine", "reference", "--out", dir]
}

/// The `--set` arguments of a short discharge: 150 disks at v = 3 sqrt(d g), 60 crossings.
pub const SMALL_RUN: [&str; 10] = [
    "--set",
    "disks.count=150",
    "--set",
    "run.max_crossings=60",
    "--set",
    "measure.transient_crossings=10",
    "--set",
    "measure.min_pile=20",
    "--set",
    "belt.velocity=3",
];

/// Asserts every case of a group on every engine (the cases and their tolerances are
/// `beltsim::validate::cases`, the same `validate` tabulates).
pub fn assert_cases(
    group: impl Fn(beltsim::engine::EngineKind) -> Vec<beltsim::validate::cases::Checked>,
) {
    for kind in beltsim::validate::engines::ENGINES {
        for c in group(kind) {
            eprintln!("{}: {}", kind.name(), c.describe());
            assert!(c.pass(), "{}: {}", kind.name(), c.describe());
        }
    }
}

/// An empty directory of its own for one test: `beltsim-NAME-PID` under the system's temporary
/// directory, emptied first if a previous run left it.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("beltsim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a scratch directory can be created");
    d
}

/// The pack of `s`, settled on its `settle.engine` with nothing watching.
pub fn settle(
    s: &beltsim::scenario::Scenario,
) -> Result<beltsim::protocol::Pack, beltsim::protocol::RunError> {
    let ctl = beltsim::checkpoint::Control::default();
    beltsim::protocol::settle(s, s.settle.engine, &mut |_| {}, &ctl, None)
}

/// One whole run of `s` on `kind`, with `observe` called after every step of the discharge.
pub fn run_observed(
    s: &beltsim::scenario::Scenario,
    kind: beltsim::engine::EngineKind,
    observe: &mut beltsim::protocol::Observer,
) -> Result<beltsim::protocol::RunRecord, beltsim::protocol::RunError> {
    let opts = beltsim::protocol::RunOptions {
        observer: Some(observe),
        ..Default::default()
    };
    beltsim::protocol::run(s, kind, opts)
}

/// Runs the binary with `args` and asserts it refused them: no result on stdout, no panic,
/// and an `error:` line that names every word of `must_name`.
pub fn refused(args: &[&str], must_name: &[&str]) {
    let (ok, stdout, stderr) = run_bin(args);
    assert!(!ok, "{args:?} was accepted");
    assert!(stdout.is_empty(), "{args:?} printed a result: {stdout}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("{args:?}: no error line in {stderr}"));
    for word in must_name {
        assert!(
            line.contains(word),
            "{args:?}: error line {line:?} does not name {word:?}"
        );
    }
}

/// Polls every `every_ms` until `done()` holds, asserting that `child` is still running (it
/// must not finish first) and that it happens within `limit_s` seconds; `what` names it.
pub fn wait_while_running(
    child: &mut std::process::Child,
    done: impl Fn() -> bool,
    what: &str,
    limit_s: u64,
    every_ms: u64,
) {
    let start = std::time::Instant::now();
    while !done() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "it exited before {what}"
        );
        assert!(
            start.elapsed().as_secs() < limit_s,
            "no {what} within {limit_s} s"
        );
        std::thread::sleep(std::time::Duration::from_millis(every_ms));
    }
}

/// The crossings.csv text of a short discharge (SMALL_RUN, 32 crossings; numbers in shortest
/// round-trip form: equal text is equal bits) under the environment variable `var` = `value`,
/// with the extra arguments `extra`; for the tests that a choice of loop changes no bit. 32
/// crossings are about 50 000 steps: a difference in the last bit of one force grows through
/// the contacts to the printed digits of the crossings long before that.
pub fn short_crossings_under(var: &str, value: &str, extra: &[&str]) -> String {
    let dir = scratch(&format!(
        "under-{var}-{value}-{}",
        extra.join("_").replace('-', "")
    ));
    let mut args = vec!["run", "--out", dir.to_str().unwrap()];
    args.extend(SMALL_RUN);
    args.extend(["--set", "run.max_crossings=32"]);
    args.extend(extra);
    let out = bin()
        .args(&args)
        .env(var, value)
        // Threads from 20 disks each, so that 150 disks take the threaded pass with --threads 2.
        .env("BELTSIM_MIN_DISKS_PER_THREAD", "20")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{var}={value} {extra:?}: {err}");
    let text = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    assert_eq!(
        text.lines().count(),
        33,
        "32 crossings and a header: {text}"
    );
    text
}
