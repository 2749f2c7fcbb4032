//! The force pass's pair loop (`BELTSIM_PAIR_LOOP`, `beltsim::engine::lanes`) changes the
//! speed, never the result: the lane pass runs the one contact law on four pairs at a time with
//! the scalar's IEEE operations, and adds the forces in the list's order, so a discharge gives
//! the same crossings to the bit, on one thread or two and on either engine. (The unit test in `engine::lanes`
//! compares the two passes' sums on every pair of 400 random disks under every law variant.)

use crate::common;

/// A short discharge's crossings.csv text (numbers in shortest round-trip form: equal text is
/// equal bits) with the pair loop `pairs` on `threads` threads.
fn crossings(pairs: &str, engine: &str, threads: &str) -> String {
    let dir = common::scratch(&format!("pair-loop-{pairs}-{engine}-x{threads}"));
    let mut args = vec!["run", "--out", dir.to_str().unwrap()];
    args.extend(common::SMALL_RUN);
    // 32 crossings (about 50 000 steps): a difference in the last bit of one force grows
    // through the contacts to the printed digits of the crossings long before that.
    args.extend(["--set", "run.max_crossings=32", "--engine", engine]);
    args.extend(["--threads", threads]);
    let out = common::bin()
        .args(&args)
        .env("BELTSIM_PAIR_LOOP", pairs)
        // Threads from 20 disks each, so that 150 disks take the threaded pass with --threads 2.
        .env("BELTSIM_MIN_DISKS_PER_THREAD", "20")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{pairs} {engine} x{threads}: {err}");
    let text = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    assert_eq!(
        text.lines().count(),
        33,
        "32 crossings and a header: {text}"
    );
    text
}

#[test]
fn scalar_and_lane_pair_loops_give_the_same_crossings_bit_for_bit() {
    // The rapier engine's force pass is the shared one: the same choice of loop.
    for (engine, threads) in [("reference", "1"), ("reference", "2"), ("rapier", "1")] {
        let scalar = crossings("scalar", engine, threads);
        let lanes = crossings("lanes", engine, threads);
        assert_eq!(
            scalar, lanes,
            "{engine} x{threads}: the two pair loops differ"
        );
    }
}

#[test]
fn an_unknown_pair_loop_is_refused_by_name() {
    let out = common::bin()
        .args(["run", "--set", "disks.count=10"])
        .env("BELTSIM_PAIR_LOOP", "avx512")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "BELTSIM_PAIR_LOOP=avx512 was accepted"
    );
    assert!(
        err.contains("BELTSIM_PAIR_LOOP") && err.contains("avx512") && !err.contains("panicked"),
        "{err}"
    );
}
