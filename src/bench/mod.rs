//! The benchmark behind `beltsim-rapier bench`: a settled, packed paper system (A = 8, mu = 0.5)
//! with the aperture open and the belt at v = 1, stepped S times on one engine.

pub mod checkpoint_cost;
pub mod scaling;

use crate::engine::{self, Engine, EngineKind, NewDisk, Simulator, StageSeconds};
use crate::protocol::{self, engine_params, RunError};
use crate::scenario::Scenario;
use serde::Serialize;
use std::time::Instant;

/// The bench's options in range, or the error naming the one that is not (`lammps_procs`: when
/// LAMMPS is timed).
pub fn check_options(
    disks: u32,
    steps: u64,
    lammps_procs: Option<usize>,
    threads: &[usize],
) -> Result<(), String> {
    if disks < 10 {
        return Err(format!(
            "--disks = {disks}: out of range, allowed [10, 4294967295]"
        ));
    }
    if steps == 0 {
        return Err("--steps = 0: out of range, allowed [1, ...]".into());
    }
    if lammps_procs == Some(0) {
        return Err("--lammps-procs = 0: out of range, allowed [1, ...]".into());
    }
    for &t in threads {
        crate::engine::reference::threads::check_count("--threads", t)?;
    }
    Ok(())
}

/// The benchmark scenario for `disks` disks. Above 2000 disks the frame widens in proportion
/// (L = 25 d per 2000 disks), so the pack keeps the paper's depth and settles in the same time.
pub fn scenario(disks: u32) -> Scenario {
    let width = 25.0 * (disks as f64 / 2000.0).max(1.0);
    let sets = [
        format!("disks.count={disks}"),
        format!("frame.width={width}"),
        "frame.placement_fraction=0.45".into(),
        "settle.velocity=5".into(),
    ];
    Scenario::from_json_str("{}", "bench", &sets).expect("the bench scenario is valid")
}

/// A settled pack (on `settle.engine`: the bench's scenario keeps the default, the reference
/// engine, the faster one), as disks at rest.
pub fn settled_pack(s: &Scenario) -> Result<Vec<NewDisk>, RunError> {
    let ctl = crate::checkpoint::Control::default();
    Ok(protocol::settle(s, s.settle.engine, &mut |_| {}, &ctl, None)?.new_disks())
}

/// The disks of the smallest bench pack that widens ([`scenario`]): a larger one is built from
/// copies of a pack of this many times a power of two ([`tiling`]).
pub const TILE_DISKS: u32 = 2000;

/// How a bench pack of `disks` disks is built: (disks of one copy, copies). A multiple of
/// [`TILE_DISKS`] is an odd number of copies of a pack of [`TILE_DISKS`] times a power of two
/// (20 000 = 5 x 4000, 10^6 = 125 x 8000), anything else one pack settled whole. With an odd
/// number the aperture at the frame's centre lies in the middle of the central copy, where a
/// pack settled whole has it, not under a seam.
pub fn tiling(disks: u32) -> (u32, u32) {
    if disks <= TILE_DISKS || !disks.is_multiple_of(TILE_DISKS) {
        return (disks, 1);
    }
    let mut copies = disks / TILE_DISKS;
    while copies.is_multiple_of(2) {
        copies /= 2;
    }
    (disks / copies, copies)
}

/// `copies` of a pile settled in a frame `width` wide, side by side (the frame widens by
/// `width` per copy), every other copy mirrored, so that each seam joins a column to its own
/// mirror image. Each copy's outer columns settled flat against a side wall; two such columns
/// placed face to face do not interlock, and under the pile's lateral pressure they slid into
/// each other's gaps and set the whole pack moving (10 x 2000 disks, unmirrored: 0.45 contacts
/// per disk after 0.3 sqrt(d/g) against the single pile's 1.55). Mirror images touch where each
/// touched the wall, and a mirror plane stays one, so the seam holds as the wall did, but
/// without its friction: against the closed barrier the columns beside it settle a little
/// (88 to 93 % of the contacts kept), and discharging, as the bench runs, three mirrored copies
/// of 2000 disks have the single pile's contacts per disk (1.513 against 1.513 after 5000 steps).
pub fn side_by_side(tile: &[NewDisk], width: f64, copies: u32) -> Vec<NewDisk> {
    let ids = tile.iter().map(|d| d.id + 1).max().unwrap_or(0);
    (0..copies)
        .flat_map(|k| {
            let shift = (k as f64 - 0.5 * (copies - 1) as f64) * width;
            let mirror = if k % 2 == 1 { -1.0 } else { 1.0 };
            tile.iter().map(move |d| NewDisk {
                id: d.id + k * ids,
                pos: crate::physics::Vec2::new(mirror * d.pos.x + shift, d.pos.y),
                ..*d
            })
        })
        .collect()
}

/// The bench's settled pack of `disks` disks, through the pack cache in `cache` (settled there
/// on first use; None: settled now): the copies of [`tiling`] side by side ([`side_by_side`]),
/// packed and at rest as a pack settled whole, but ready in seconds where settling 10^6 disks
/// would take hours.
pub fn bench_pack(disks: u32, cache: Option<&std::path::Path>) -> Result<Vec<NewDisk>, RunError> {
    let (tile_disks, copies) = tiling(disks);
    let packs = protocol::PackCache::new(cache.map(|c| c.to_path_buf()));
    let tile = scenario(tile_disks);
    let (pack, _) = packs.get(&tile, tile.settle.engine, &mut |_| {}, None)?;
    let width = scenario(tile_disks).frame.width;
    Ok(side_by_side(&pack.new_disks(), width, copies))
}

#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub engine: Simulator,
    /// Threads the step ran on (LAMMPS: MPI processes).
    pub threads: usize,
    pub disks: usize,
    pub steps: u64,
    pub seconds: f64,
    pub particle_steps_per_second: f64,
    /// Contacts with positive overlap at the end.
    pub contacts: usize,
    /// Memory the engine holds per disk: the growth of the resident set from before its build
    /// to the end of the timed steps (ours), or LAMMPS's own per-process allocation [bytes].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bytes_per_disk: Option<f64>,
    /// Seconds per stage, where the engine measures them.
    pub stages: Option<StageSeconds>,
    /// LAMMPS's own timing breakdown (section: share of the loop time, in %), for LAMMPS.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lammps_sections: Option<Vec<(String, f64)>>,
    /// How this binary was built (ours: [`build_kind`]; None for LAMMPS).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub build: Option<&'static str>,
    /// The instruction set the step's loops ran on (ours: [`crate::engine::isa`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub isa: Option<&'static str>,
    /// The pair loop of the shared force pass ([`crate::engine::lanes`]); None for LAMMPS.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pair_loop: Option<&'static str>,
}

/// How this binary was built: "pgo" from `validation/bench/pgo-build.sh` (a profile-guided
/// build of the same source: the same bits, another speed), else "release" or "debug". A
/// rate is only comparable with rates of the same kind of build.
pub fn build_kind() -> &'static str {
    match option_env!("BELTSIM_BUILD") {
        Some("pgo") => "pgo",
        _ if cfg!(debug_assertions) => "debug",
        _ => "release",
    }
}

/// An engine of `kind` on the settled `pack`, aperture open, belt at `belt.velocity`: where the
/// bench (and the LAMMPS bench deck) start.
pub fn engine_on_pack(kind: EngineKind, s: &Scenario, pack: &[NewDisk]) -> Box<dyn Engine> {
    engine::build(
        kind,
        engine_params(s, s.belt.velocity),
        &s.geometry().open,
        pack,
    )
}

/// Times `steps` steps of `kind` from the settled `pack`, discharging through the open aperture.
pub fn time_engine(
    kind: EngineKind,
    s: &Scenario,
    pack: &[NewDisk],
    steps: u64,
    stages: bool,
) -> Result<BenchResult, crate::engine::SimError> {
    time_engine_ordered(kind, s, pack, steps, stages, false)
}

/// [`time_engine`], with the pair forces summed in canonical order when `canonical` (what a
/// run with checkpoints does; see `Engine::set_canonical_pair_order`).
pub fn time_engine_ordered(
    kind: EngineKind,
    s: &Scenario,
    pack: &[NewDisk],
    steps: u64,
    stages: bool,
    canonical: bool,
) -> Result<BenchResult, crate::engine::SimError> {
    let resident_before = resident_bytes();
    let mut e = engine_on_pack(kind, s, pack);
    e.set_canonical_pair_order(canonical);
    if stages {
        e.enable_timing();
    }
    let mut particle_steps = 0u64;
    let start = Instant::now();
    for _ in 0..steps {
        e.step()?;
        particle_steps += e.bodies().len() as u64;
    }
    let seconds = start.elapsed().as_secs_f64();
    let held = resident_bytes()
        .zip(resident_before)
        .map(|(a, b)| a.saturating_sub(b));
    Ok(BenchResult {
        engine: kind.into(),
        bytes_per_disk: held.map(|h| h as f64 / pack.len() as f64),
        threads: match kind {
            EngineKind::Reference => crate::engine::reference::threads::for_disks(pack.len()),
            EngineKind::Rapier => 1,
        },
        disks: pack.len(),
        steps,
        seconds,
        particle_steps_per_second: particle_steps as f64 / seconds,
        contacts: e.contact_count(),
        stages: e.stage_seconds(),
        lammps_sections: None,
        build: Some(build_kind()),
        isa: Some(crate::engine::isa::current().name()),
        pair_loop: Some(crate::engine::lanes::for_disks(pack.len()).name()),
    })
}

/// Times `steps` steps of LAMMPS (on `procs` MPI processes) from the same settled `pack`: the
/// exported timing deck with the spring-free belt (the only one LAMMPS can run; its cost is the
/// same as the spring's in our engines). The time is LAMMPS's own loop time, startup excluded.
pub fn time_lammps(
    s: &Scenario,
    pack: &[NewDisk],
    steps: u64,
    procs: usize,
) -> Result<BenchResult, crate::lammps::LammpsError> {
    use crate::lammps::{self, deck, LammpsError};
    let mut s = s.clone();
    s.belt.shear_spring = false;
    let dir = std::env::temp_dir().join(format!("beltsim-bench-lammps-{}", std::process::id()));
    deck::export_bench(&s, &dir, deck::Bench { pack, steps })?;
    lammps::run_deck(&dir, procs)?;
    let log_path = dir.join(deck::LOG);
    let log = std::fs::read_to_string(&log_path).map_err(|e| LammpsError::Io {
        path: log_path.clone(),
        reason: e.to_string(),
    })?;
    let _ = std::fs::remove_dir_all(&dir);
    let bad = || {
        LammpsError::Import("no `Loop time` line in the LAMMPS log of the bench deck".to_string())
    };
    // "Loop time of T on P procs for S steps with N atoms"
    let loop_line = log
        .lines()
        .filter_map(|l| l.trim().strip_prefix("Loop time of "))
        .next_back()
        .ok_or_else(bad)?;
    let w: Vec<&str> = loop_line.split_whitespace().collect();
    let seconds: f64 = w.first().and_then(|x| x.parse().ok()).ok_or_else(bad)?;
    let done: u64 = w.get(5).and_then(|x| x.parse().ok()).ok_or_else(bad)?;
    let atoms: u64 = w.get(8).and_then(|x| x.parse().ok()).ok_or_else(bad)?;
    // The timing breakdown: "Pair    | min | avg | max | %varavg | %total".
    let sections = log
        .lines()
        .filter_map(|l| {
            let c: Vec<&str> = l.split('|').map(str::trim).collect();
            (c.len() == 6 && ["Pair", "Neigh", "Comm", "Output", "Modify", "Other"].contains(&c[0]))
                .then(|| c[5].parse().ok().map(|p: f64| (c[0].to_string(), p)))
                .flatten()
        })
        .collect();
    // "Per MPI rank memory allocation (min/avg/max) = 3.2 | 3.2 | 3.2 Mbytes"
    let mbytes = log
        .lines()
        .filter_map(|l| l.trim().strip_prefix("Per MPI rank memory allocation"))
        .filter_map(|l| l.split('|').nth(1)?.trim().parse::<f64>().ok())
        .next_back();
    Ok(BenchResult {
        engine: Simulator::Lammps,
        bytes_per_disk: mbytes.map(|m| m * procs as f64 * 1048576.0 / atoms as f64),
        threads: procs,
        disks: pack.len(),
        steps: done,
        seconds,
        particle_steps_per_second: (done * atoms) as f64 / seconds,
        contacts: 0,
        stages: None,
        lammps_sections: Some(sections),
        build: None,
        isa: None,
        pair_loop: None,
    })
}

/// The resident set of this process [bytes] (Linux; None elsewhere).
pub fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

impl BenchResult {
    /// The engine and its thread count, e.g. "reference x2".
    pub fn label(&self) -> String {
        format!("{} x{}", self.engine, self.threads)
    }

    /// One line: the rate in particle-steps per second and what it was measured on.
    pub fn text(&self) -> String {
        match &self.lammps_sections {
            None => format!(
                "{:<14} N = {:>7} disks, {} steps in {:.3} s: {:.3e} particle-steps/s ({} contacts){}{}",
                self.label(), self.disks, self.steps, self.seconds, self.particle_steps_per_second, self.contacts,
                if self.build == Some("pgo") { ", profile-guided build" } else { "" },
                self.isa.map(|i| format!(", {i} loops")).unwrap_or_default()
                    + &self.pair_loop.map(|p| format!(", {p} pair loop")).unwrap_or_default()
            ),
            Some(_) => format!(
                "{:<14} N = {:>7} disks, {} steps in {:.3} s (its loop time): {:.3e} particle-steps/s",
                self.label(), self.disks, self.steps, self.seconds, self.particle_steps_per_second
            ),
        }
    }

    /// The split of the time over the stages (ours), or LAMMPS's own breakdown.
    pub fn split_text(&self) -> Option<String> {
        if let Some(sec) = &self.lammps_sections {
            let parts: Vec<String> = sec.iter().map(|(k, p)| format!("{k} {p:.0} %")).collect();
            return Some(format!(
                "          LAMMPS's split: {} (Modify: the belt's atom-style variables, walls, integration)\n          LAMMPS's deck: the one `export lammps` writes (its belt in two dynamic groups, the fastest form found: validation/bench/lammps_deck.md), in its timing form (deck::export_bench: the same setup, walls and belt; no settling, no dump)",
                parts.join(", ")
            ));
        }
        let st = self.stages?;
        let total = st.total();
        let parts: Vec<String> = st
            .named()
            .iter()
            .filter(|(_, x)| *x > 0.0)
            .map(|(name, x)| format!("{name} {:.0} %", 100.0 * x / total))
            .collect();
        Some(format!("          split: {}", parts.join(", ")))
    }
}

/// "ratios    first / other = r, ...": how many times faster the first result is than each other.
pub fn ratios_text(results: &[BenchResult]) -> Option<String> {
    let (base, rest) = results.split_first()?;
    if rest.is_empty() {
        return None;
    }
    let ratios: Vec<String> = rest
        .iter()
        .map(|r| {
            let ratio = base.particle_steps_per_second / r.particle_steps_per_second;
            format!("{} / {} = {ratio:.2}", base.label(), r.label())
        })
        .collect();
    Some(format!("ratios    {}", ratios.join(", ")))
}
