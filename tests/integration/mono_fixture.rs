//! `disks.size = mono` is the model before disks had sizes, bit for bit: a short discharge on each
//! engine reproduces the crossings and the summary committed in `tests/fixtures/mono/` (made by
//! `tests/fixtures/mono/make.sh` from the code before sizes existed; see the README there).
//!
//! Every column and every summary value the fixture has must come out identical, to the last
//! digit (numbers are written in their shortest round-trip form, so equal text is equal bits).
//! What sizes added (the diameter column, the order of the pack) may appear besides them, and is
//! checked for what mono means: every diameter 1 d.

use crate::common;

use serde_json::Value;
use std::path::Path;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/mono");

/// The summary keys that measure the computer, not the physics.
const CLOCK_KEYS: [&str; 2] = ["wall_seconds", "particle_steps_per_second"];

/// The summary keys added since the fixture: by disks of several sizes (`psi_6`,
/// `size_classes`), and by `settle.engine` (`settle_engine`).
const ADDED_KEYS: [&str; 3] = ["psi_6", "size_classes", "settle_engine"];

fn rerun(engine: &str) -> std::path::PathBuf {
    let dir = common::scratch(&format!("mono-fixture-{engine}"));
    let config = format!("{FIXTURE}/config.json");
    let (ok, _, err) = common::run_bin(&[
        "run",
        &config,
        "--engine",
        engine,
        // The fixture's packs were settled by the engine that discharged them, as every pack
        // was before `settle.engine` (whose default, the reference engine, settles rapier runs).
        "--set",
        &format!("settle.engine={engine}"),
        "--out",
        dir.to_str().unwrap(),
        // The whole run, settling included: a pack read from a cache may have been settled by
        // other code (the fixture's README tells how that once made this fixture).
        "--no-pack-cache",
    ]);
    assert!(ok, "{err}");
    dir
}

/// The rows of a CSV file as (header, rows of fields).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn same_crossings(engine: &str, dir: &Path) {
    let (want_h, want) = csv(&Path::new(FIXTURE).join(engine).join("crossings.csv"));
    let (got_h, got) = csv(&dir.join("crossings.csv"));
    assert_eq!(got.len(), want.len(), "{engine}: number of crossings");
    for (c, name) in want_h.iter().enumerate() {
        let k = got_h
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{engine}: crossings.csv lost its column {name}"));
        for (r, (w, g)) in want.iter().zip(&got).enumerate() {
            assert_eq!(g[k], w[c], "{engine}: crossing {r}, column {name}");
        }
    }
    if let Some(k) = got_h.iter().position(|h| h == "diameter") {
        assert!(
            got.iter().all(|r| r[k] == "1"),
            "{engine}: a mono disk is 1 d"
        );
    }
}

/// Every value of `want` is in `got`, equal (objects compared key by key, recursively).
fn contains(path: &str, want: &Value, got: &Value) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, wv) in w {
                let gv = g
                    .get(k)
                    .unwrap_or_else(|| panic!("summary lost the key {path}{k}"));
                contains(&format!("{path}{k}."), wv, gv);
            }
        }
        _ => assert_eq!(got, want, "summary key {path}"),
    }
}

fn same_summary(engine: &str, dir: &Path) {
    let read = |p: &Path| -> Value {
        let mut v: Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
        for k in CLOCK_KEYS {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    let want = read(&Path::new(FIXTURE).join(engine).join("summary.json"));
    let got = read(&dir.join("summary.json"));
    contains("", &want, &got);
    for k in got.as_object().unwrap().keys() {
        assert!(
            want.get(k).is_some() || ADDED_KEYS.contains(&k.as_str()),
            "{engine}: the summary has a key the fixture does not explain: {k}"
        );
    }
    assert_eq!(got["settle_engine"], engine, "{engine}: the pack's engine");
    // mono is not written into the scenario, so pack keys and sweep ids stay what they were.
    assert!(got["scenario"]["disks"].get("size").is_none());
}

fn reproduces(engine: &str) {
    let dir = rerun(engine);
    same_crossings(engine, &dir);
    same_summary(engine, &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mono_reproduces_the_fixture_bit_for_bit_on_the_reference_engine() {
    reproduces("reference");
}

#[test]
fn mono_reproduces_the_fixture_bit_for_bit_on_rapier() {
    reproduces("rapier");
}
