//! `validate --quick`: every analytic case and the seeded discharge cross-check, on both engines.

#[test]
fn validate_quick_passes_on_both_engines() {
    let out_file = std::env::temp_dir().join(format!("beltsim-validate-{}.md", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_beltsim-rapier"))
        .args(["validate", "--quick", "--out", out_file.to_str().unwrap()])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "validate --quick failed:\n{table}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // One row per case, each with both engines, none failing.
    assert!(table.contains("| case | analytic | reference | rapier | tolerance | pass |"));
    assert!(!table.contains("**NO**"));
    for case in [
        "disk–disk restitution",
        "disk–wall contact time",
        "stop distance",
        "Coulomb cap",
        "discharge",
    ] {
        assert!(table.contains(case), "no {case} row");
    }
    assert!(std::fs::read_to_string(&out_file)
        .unwrap()
        .contains("cases pass"));
}
