//! The instruction set the step's loops run on (`BELTSIM_ISA`, `beltsim::engine::isa`) changes
//! the speed, never the result: the baseline and the AVX2 copies of the loops perform the same
//! IEEE operations in the same order, so a discharge gives the same crossings to the bit, on
//! either engine and on one thread or two.

use crate::common;

#[test]
fn baseline_and_avx2_loops_give_the_same_crossings_bit_for_bit() {
    if !beltsim::engine::isa::has_avx2() {
        // The refusal is what this CPU can check; the test below asserts it.
        eprintln!("this CPU has no AVX2: only the baseline loops exist here");
        return;
    }
    let cases: [(&str, &[&str]); 3] = [
        ("reference-x1", &["--engine", "reference", "--threads", "1"]),
        ("reference-x2", &["--engine", "reference", "--threads", "2"]),
        ("rapier", &["--engine", "rapier"]),
    ];
    for (tag, extra) in cases {
        let base = common::short_crossings_under("BELTSIM_ISA", "baseline", extra);
        let avx2 = common::short_crossings_under("BELTSIM_ISA", "avx2", extra);
        assert_eq!(base, avx2, "{tag}: the two instruction sets differ");
    }
}

/// A tiny `run` under `BELTSIM_ISA=isa`: (success, stderr).
fn run_under(isa: &str) -> (bool, String) {
    let out = common::bin()
        .args(["run", "--set", "disks.count=10"])
        .env("BELTSIM_ISA", isa)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn an_unknown_or_missing_instruction_set_is_refused_by_name() {
    let (ok, err) = run_under("avx512");
    assert!(!ok, "BELTSIM_ISA=avx512 was accepted");
    assert!(
        err.contains("BELTSIM_ISA") && err.contains("avx512") && !err.contains("panicked"),
        "{err}"
    );
    if !beltsim::engine::isa::has_avx2() {
        let (ok, err) = run_under("avx2");
        assert!(!ok && err.contains("no AVX2"), "{err}");
    }
}
