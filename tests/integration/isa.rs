//! The instruction set the step's loops run on (`BELTSIM_ISA`, `beltsim::engine::isa`) changes
//! the speed, never the result: the baseline and the AVX2 copies of the loops perform the same
//! IEEE operations in the same order, so a discharge gives the same crossings to the bit, on
//! either engine and on one thread or two.

use crate::common;

/// A short discharge's crossings.csv text (numbers in shortest round-trip form: equal text is
/// equal bits) under the instruction set `isa`, with the extra arguments `extra`.
fn crossings(tag: &str, isa: &str, extra: &[&str]) -> String {
    let dir = common::scratch(&format!("isa-{tag}-{isa}"));
    let mut args = vec!["run", "--out", dir.to_str().unwrap()];
    args.extend(common::SMALL_RUN);
    // 32 crossings (about 50 000 steps): a difference in the last bit of one force grows
    // through the contacts to the printed digits of the crossings long before that.
    args.extend(["--set", "run.max_crossings=32"]);
    args.extend(extra);
    let out = common::bin()
        .args(&args)
        .env("BELTSIM_ISA", isa)
        // Threads from 20 disks each, so that 150 disks take the threaded pass with --threads 2.
        .env("BELTSIM_MIN_DISKS_PER_THREAD", "20")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{isa} {extra:?}: {err}");
    let text = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    assert_eq!(
        text.lines().count(),
        33,
        "32 crossings and a header: {text}"
    );
    text
}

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
        let base = crossings(tag, "baseline", extra);
        let avx2 = crossings(tag, "avx2", extra);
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
