//! `validate --quick`: every analytic case and the seeded discharge cross-check, on both engines.

use crate::common;

#[test]
fn validate_quick_passes_on_both_engines() {
    let out_file = common::scratch("validate").join("engines.md");
    let out = common::bin()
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
