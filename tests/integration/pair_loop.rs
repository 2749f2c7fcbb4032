//! The force pass's pair loop (`BELTSIM_PAIR_LOOP`, `beltsim::engine::lanes`) changes the
//! speed, never the result: the lane pass runs the one contact law on four pairs at a time with
//! the scalar's IEEE operations, and adds the forces in the list's order, so a discharge gives
//! the same crossings to the bit, on one thread or two and on either engine. (The unit test in `engine::lanes`
//! compares the two passes' sums on every pair of 400 random disks under every law variant.)

use crate::common;

#[test]
fn scalar_and_lane_pair_loops_give_the_same_crossings_bit_for_bit() {
    // The rapier engine's force pass is the shared one: the same choice of loop.
    for (engine, threads) in [("reference", "1"), ("reference", "2"), ("rapier", "1")] {
        let extra = ["--engine", engine, "--threads", threads];
        let scalar = common::short_crossings_under("BELTSIM_PAIR_LOOP", "scalar", &extra);
        let lanes = common::short_crossings_under("BELTSIM_PAIR_LOOP", "lanes", &extra);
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
