//! Every bad input gets one clear error line naming the key and value, a non-zero exit, no panic
//! and no output left looking complete.

use crate::common;

use common::{refused, run_bin as run, scratch};

fn temp_file(name: &str, text: &str) -> String {
    let p = scratch(&format!("bad-input-{name}")).join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn unknown_key_in_a_config_file() {
    let f = temp_file(
        "unknown.json",
        r#"{"disks": {"count": 100, "colour": "red"}}"#,
    );
    refused(&["run", &f], &["disks", "colour"]);
}

#[test]
fn belt_shear_spring_must_be_a_boolean() {
    refused(
        &["run", "--set", "belt.shear_spring=maybe"],
        &["belt.shear_spring", "boolean"],
    );
}

#[test]
fn belt_spin_must_be_free_or_braked() {
    refused(
        &["run", "--set", "belt.spin=spinning"],
        &["belt.spin", "spinning", "free", "braked"],
    );
}

#[test]
fn settle_engine_must_be_one_of_ours() {
    refused(
        &["run", "--set", "settle.engine=lammps"],
        &["settle.engine", "lammps", "reference", "rapier"],
    );
}

#[test]
fn export_of_a_braked_belt_spin_names_the_key() {
    refused(
        &[
            "export",
            "lammps",
            "--set",
            "belt.shear_spring=false",
            "--set",
            "belt.spin=braked",
            "--out",
            &scratch("bad-export-spin").to_string_lossy(),
        ],
        &["belt.spin"],
    );
}

#[test]
fn export_of_a_belt_lammps_cannot_integrate_names_the_key() {
    refused(
        &[
            "export",
            "lammps",
            "--out",
            &scratch("bad-export").to_string_lossy(),
        ],
        &["belt.shear_spring"],
    );
}

#[test]
fn unknown_key_in_set() {
    refused(&["run", "--set", "belt.speed=2"], &["belt.speed"]);
}

#[test]
fn malformed_json() {
    let f = temp_file("malformed.json", r#"{"disks": {"count": 100,}"#);
    refused(&["run", &f], &["malformed", "line 1"]);
}

#[test]
fn malformed_set() {
    refused(
        &["run", "--set", "belt.velocity"],
        &["belt.velocity", "KEY=VALUE"],
    );
}

#[test]
fn negative_count() {
    refused(&["run", "--set", "disks.count=-5"], &["disks.count", "-5"]);
}

#[test]
fn wrong_type() {
    refused(
        &["run", "--set", "belt.velocity=fast"],
        &["belt.velocity", "fast"],
    );
}

#[test]
fn aperture_wider_than_frame() {
    refused(
        &["run", "--set", "barrier.aperture=30"],
        &["barrier.aperture", "30", "25"],
    );
}

#[test]
fn negative_velocity() {
    refused(
        &["run", "--set", "belt.velocity=-1"],
        &["belt.velocity", "-1"],
    );
}

#[test]
fn dt_too_large_for_the_contact() {
    // The disk–disk contact lasts about pi sqrt(m_eff / k_n) = 7.0e-3: dt = 1e-3 gives 7 steps.
    refused(
        &["run", "--set", "time.dt=0.001"],
        &["time.dt", "0.001", "force_dt"],
    );
}

#[test]
fn disks_that_do_not_fit() {
    refused(
        &[
            "run",
            "--set",
            "disks.count=2000",
            "--set",
            "frame.height=20",
        ],
        &["disks.count = 2000", "frame"],
    );
}

#[test]
fn blow_up_stops_with_step_time_and_disk() {
    // A soft contact (k_n = 1) lets the pack pushed by the belt overlap far beyond the bound.
    let dir = scratch("blowup");
    let (ok, stdout, stderr) = run(&[
        "run",
        "--set",
        "contact.kn=1",
        "--set",
        "contact.kt=0.67",
        "--set",
        "disks.count=200",
        "--set",
        "measure.min_pile=20",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok && stdout.is_empty());
    assert!(!stderr.contains("panicked"), "{stderr}");
    let line = stderr.lines().find(|l| l.starts_with("error:")).unwrap();
    for word in ["step", "t =", "disk", "run.max_overlap"] {
        assert!(line.contains(word), "{line:?} does not say {word:?}");
    }
    assert!(
        !dir.join("summary.json").exists(),
        "a failed run left a summary behind"
    );
}

// `beltsim-rapier predict ... | head -1`: the reader has gone away when the table is written.
// The process must end as a Unix filter does (status 141, killed by SIGPIPE in the shell's
// terms), not panic in println! (status 101, a backtrace on stderr). The pipe's read end is
// closed before the child starts, so its first write meets it closed.
#[test]
fn a_closed_stdout_ends_the_process_quietly() {
    use std::process::Stdio;
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let out = common::bin()
        .args([
            "predict",
            "--aperture",
            "8",
            "--friction",
            "0.5",
            "--velocity",
            "1",
        ])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(141), "stderr: {stderr}");
}

/// serde's own words ("expected u32", "struct Disks", "internally tagged enum") reach no user.
#[test]
fn a_value_of_the_wrong_kind_is_named_in_the_projects_words() {
    for (set, words) in [
        (
            "disks.count=-3",
            &["`disks.count` = -3", "a whole number in [1, 4294967295]"][..],
        ),
        (
            "belt.velocity=\"x\"",
            &["`belt.velocity` = \"x\"", "expected a number"],
        ),
        (
            "disks.size=\"x\"",
            &[
                "`disks.size`",
                "\"kind\"",
                "mono, bidisperse, uniform, lognormal",
            ],
        ),
        (
            "frame=3",
            &["`frame` = 3", "width, height, placement_fraction"],
        ),
        ("run.mode=5", &["`run.mode` = 5", "discharge, continuous"]),
    ] {
        refused(&["run", "--set", set], words);
        let (_, _, stderr) = run(&["run", "--set", set]);
        for serde_word in ["u32", "f64", "struct ", "internally tagged", "invalid type"] {
            assert!(!stderr.contains(serde_word), "{set}: {stderr}");
        }
    }
}

#[test]
fn a_set_value_that_starts_as_json_but_is_not_is_malformed_json() {
    refused(
        &["run", "--set", "belt.velocity=[1,"],
        &["`belt.velocity` = [1,", "malformed JSON", "EOF"],
    );
    refused(
        &["run", "--set", r#"disks.size={"kind":"#],
        &["`disks.size`", "malformed JSON"],
    );
}

#[test]
fn a_key_given_twice_in_a_config_file_names_its_path_and_line() {
    let f = temp_file(
        "twice.json",
        "{\"seed\": 1,\n \"belt\": {\"velocity\": 2, \"velocity\": 3}}",
    );
    refused(&["run", &f], &["`belt.velocity`", "given twice", "line 2"]);
}

#[test]
fn an_outlet_past_a_side_wall_is_refused_before_placing() {
    let polyline = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/geometries/polyline.json"
    );
    refused(
        &[
            "run",
            polyline,
            "--set",
            r#"barrier.outlets=[{"name": "slot", "from": [-20, 0], "to": [4, 0]}]"#,
        ],
        &[
            "`barrier.outlets[0]`",
            "\"slot\"",
            "x = -20 d",
            "left side wall",
            "[-12.5, 12.5]",
        ],
    );
    refused(
        &[
            "run",
            "--set",
            r#"barrier.outlets=[{"name": "wide", "from": [-14, 0], "to": [14, 0]}]"#,
        ],
        &["`barrier.outlets[0]`", "x = -14 d", "side wall"],
    );
    // A builder's apertures and barrier that need more than the frame's width.
    refused(
        &[
            "run",
            "--set",
            "barrier.kind=double",
            "--set",
            "barrier.aperture=12",
        ],
        &[
            "`barrier.gap`",
            "barrier.aperture = 12 d",
            "frame.width = 25 d",
        ],
    );
}

/// A run that measures Q needs a pile that can stay above measure.min_pile for the whole
/// window; the exact disk count is stated by the check (see `check_window_can_open`).
#[test]
fn a_pile_that_could_never_open_the_window_is_refused_by_the_count() {
    let s = beltsim::scenario::Scenario::from_json_str(
        "{}",
        "test",
        &["disks.count=300".into(), "measure.min_pile=250".into()],
    )
    .unwrap();
    let e = s.check_window_can_open().unwrap_err().to_string();
    for word in [
        "`disks.count` = 300",
        "at least 321",
        "measure.min_pile",
        "250",
    ] {
        assert!(e.contains(word), "{e:?} does not name {word:?}");
    }
}
