//! The reference engine's threads and `run`'s pack cache change the speed, never the result:
//! `--threads 1` and `--threads 2` step the same trajectory (the threaded force pass sums in the
//! serial pass's order), and a second `run` of the same system reads the settled pack from the
//! user's cache instead of settling, with the same crossings to the last digit.

use crate::common;

use std::path::Path;

/// A short discharge on the reference engine (150 disks, v = 3 sqrt(d g), 60 crossings): the
/// crossings.csv text (numbers in shortest round-trip form: equal text is equal bits), stderr.
fn crossings(tag: &str, extra: &[&str], cache: &Path) -> (String, String) {
    let dir = common::scratch(&format!("threads-packs-{tag}"));
    let mut args = common::reference_run(&dir);
    args.extend(common::SMALL_RUN);
    args.extend(extra);
    let out = common::bin()
        .args(&args)
        .env("XDG_CACHE_HOME", cache)
        // Threads from 20 disks each, so that 150 disks take the threaded pass.
        .env("BELTSIM_MIN_DISKS_PER_THREAD", "20")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{err}");
    let text = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    let wanted = args
        .iter()
        .rev()
        .find_map(|a| a.strip_prefix("run.max_crossings="))
        .expect("SMALL_RUN sets run.max_crossings")
        .parse::<usize>()
        .unwrap();
    assert_eq!(
        text.lines().count(),
        wanted + 1,
        "{wanted} crossings and a header: {text}"
    );
    (text, err)
}

#[test]
fn one_and_two_threads_give_the_same_crossings_bit_for_bit() {
    let cache = common::scratch("threads-cache");
    // 32 crossings (about 50 000 steps): a difference in the last bit of one force grows
    // through the contacts to the printed digits of the crossings long before that.
    let short = ["--set", "run.max_crossings=32"];
    let one = crossings("t1", &[&short[..], &["--threads", "1"]].concat(), &cache);
    // The threaded runs discharge the pack the first settled (the cache's; the next test shows
    // it is what a fresh settling gives): with 20 disks per thread a step takes microseconds,
    // and a thread without a core (three threads on this 2-core machine, or the other tests
    // running) holds up every phase of it, so a threaded settling would take minutes here.
    let two = crossings("t2", &[&short[..], &["--threads", "2"]].concat(), &cache);
    assert!(two.1.contains("(settling skipped)"), "{}", two.1);
    assert_eq!(one.0, two.0);
    // Three ranges: a middle one both receives from an earlier range and gives to a later one.
    let three = crossings("t3", &[&short[..], &["--threads", "3"]].concat(), &cache);
    assert_eq!(one.0, three.0);
}

#[test]
fn a_second_run_reads_its_pack_from_the_cache_and_gives_the_same_crossings() {
    let cache = common::scratch("packs-cache");
    let (first, said) = crossings("p1", &["--threads", "1"], &cache);
    assert!(said.contains("settled pack kept in"), "{said}");
    let (second, said) = crossings("p2", &["--threads", "1"], &cache);
    assert!(said.contains("(settling skipped)"), "{said}");
    assert_eq!(first, second);
    // The cache holds what a fresh settling gives.
    let (fresh, said) = crossings("p3", &["--threads", "1", "--no-pack-cache"], &cache);
    assert!(!said.contains("settled pack"), "{said}");
    assert_eq!(first, fresh);
}

#[test]
fn zero_threads_is_refused_by_name() {
    let (ok, _, err) = common::run_bin(&["run", "--threads", "0", "--set", "disks.count=10"]);
    assert!(!ok && err.contains("--threads = 0"), "{err}");
}

/// The user's cache is kept per build of the source: a pack another build kept (here the old
/// layout, one folder per crate version, with every disk given a sideways push, so that reading
/// it would move every crossing) is not read back; the run settles afresh, gives what it gave
/// before, and the other build's folder is gone.
#[test]
fn a_pack_kept_by_another_build_is_not_read_back() {
    let cache = common::scratch("packs-other-build");
    let (first, said) = crossings("o1", &["--threads", "1"], &cache);
    assert!(said.contains("settled pack kept in"), "{said}");
    let root = cache.join("beltsim-rapier");
    let ours: Vec<_> = std::fs::read_dir(&root).unwrap().flatten().collect();
    assert_eq!(ours.len(), 1, "one folder for this build");
    let other = root.join(format!("packs-{}", env!("CARGO_PKG_VERSION")));
    std::fs::rename(ours[0].path(), &other).unwrap();
    for f in std::fs::read_dir(&other).unwrap().flatten() {
        let mut pack: serde_json::Value =
            serde_json::from_slice(&std::fs::read(f.path()).unwrap()).unwrap();
        for d in pack["disks"].as_array_mut().unwrap() {
            d["vx"] = serde_json::json!(d["vx"].as_f64().unwrap() + 0.5);
        }
        std::fs::write(f.path(), pack.to_string()).unwrap();
    }
    let (second, said) = crossings("o2", &["--threads", "1"], &cache);
    assert!(said.contains("settled pack kept in"), "{said}");
    assert_eq!(first, second);
    assert!(!other.exists(), "the other build's packs are removed");
}
