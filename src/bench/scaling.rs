//! `bench --scaling`: particle-steps per second and bytes per disk of each engine against N,
//! on one thread and on all, as one table (Markdown and JSON) and one figure in two panels
//! (two files: the rate, the memory; drawn by `figures::scaling`).

use super::BenchResult;
use crate::bench;
use crate::engine::EngineKind;
use crate::files::write_atomic;
use std::path::Path;

/// The system sizes of the table [disks]; above 2000 each is built from copies of the
/// 2000-disk pack ([`bench::bench_pack`]).
pub const SIZES: [u32; 5] = [500, 2000, 20_000, 100_000, 1_000_000];

/// Rapier is timed up to this N: at ~3e6 particle-steps/s and ~4 kB per disk, 10^6 disks would
/// hold 4 GB and take minutes for a few hundred steps, to say what 10^5 already says.
pub const RAPIER_MAX: u32 = 100_000;

/// Steps timed at N disks: about 6e7 particle-steps (a second or two of the reference engine:
/// with 2e7, half a second, one run in three at 20 000 disks caught the other vCPU busy and
/// timed two threads as one), at least 50 steps (at 10^6 disks fewer steps than a list
/// rebuild's worth of motion: the rebuild, about 1 % of the time at N = 2000, is then left out).
pub fn steps_for(disks: u32) -> u64 {
    (6e7 / disks as f64).clamp(50.0, 20_000.0) as u64
}

/// Times every engine at every size: the reference engine on 1 and on `all` threads, rapier up
/// to [`RAPIER_MAX`], LAMMPS (one process) when `lammps`. `say` gets each line as it comes.
pub fn measure(
    all: usize,
    cache: Option<&Path>,
    lammps: bool,
    say: &mut dyn FnMut(&BenchResult),
) -> anyhow::Result<Vec<BenchResult>> {
    let mut rows = Vec::new();
    for n in SIZES {
        let (s, steps) = (bench::scenario(n), steps_for(n));
        let pack = bench::bench_pack(n, cache)?;
        let mut runs: Vec<(EngineKind, usize)> = vec![(EngineKind::Reference, 1)];
        if all > 1 {
            runs.push((EngineKind::Reference, all));
        }
        if n <= RAPIER_MAX {
            runs.push((EngineKind::Rapier, 1));
        }
        for (kind, t) in runs {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let r = pool.install(|| bench::time_engine(kind, &s, &pack, steps, false))?;
            say(&r);
            rows.push(r);
        }
        if lammps {
            let r = bench::time_lammps(&s, &pack, steps, 1)?;
            say(&r);
            rows.push(r);
        }
    }
    Ok(rows)
}

/// The table as Markdown, one row per measurement.
pub fn table(rows: &[BenchResult]) -> String {
    let mut t = String::from(
        "| N [disks] | engine | threads | steps | particle-steps/s | bytes per disk |\n\
         | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in rows {
        let bytes = r.bytes_per_disk.map_or("-".into(), |b| format!("{b:.0}"));
        t += &format!(
            "| {} | {} | {} | {} | {:.3e} | {bytes} |\n",
            r.disks, r.engine, r.threads, r.steps, r.particle_steps_per_second
        );
    }
    t
}

/// Writes DIR/scaling.md, DIR/scaling.json and the figure DIR/scaling_rate.{png,svg} and
/// DIR/scaling_memory.{png,svg}; `header` heads the Markdown (the machine, its load, the command).
pub fn write(dir: &Path, rows: &[BenchResult], header: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_atomic(
        &dir.join("scaling.md"),
        format!("{header}\n\n{}", table(rows)).as_bytes(),
    )?;
    write_atomic(
        &dir.join("scaling.json"),
        serde_json::to_string_pretty(rows)?.as_bytes(),
    )?;
    crate::figures::scaling::write_figures(dir, rows)?;
    Ok(())
}

/// Measures ([`measure`]) and writes ([`write`]) the table and the figure into `dir`.
pub fn run(
    all: usize,
    cache: Option<&Path>,
    lammps: bool,
    dir: &Path,
    say: &mut dyn FnMut(&BenchResult),
) -> anyhow::Result<()> {
    let load = load_average();
    let rows = measure(all, cache, lammps, say)?;
    write(dir, &rows, &header(all, &load, &load_average()))
}

/// The head of the table: what was measured, on how many cores, under what load.
pub fn header(all: usize, load_before: &str, load_after: &str) -> String {
    format!(
        "# bench --scaling\n\nThe bench system (A = 8 d, mu = 0.5, v = 1 sqrt(d g), aperture open) \
         at each N; above 2000 disks an odd number of copies of a settled pack side by side, every \
         other one mirrored (`bench::tiling`: 20 000 = 5 x 4000, 10^5 = 25 x 4000, 10^6 = \
         125 x 8000). Made by \
         `beltsim-rapier bench --scaling --lammps` ({build} build, {isa} loops) on {all} cores; load average (1, 5, 15 min) \
         {load_before} at the start and {load_after} at the end (a load above zero: other work may \
         have shared the cores), so compare rows measured together (ratios), not with other machines. Bytes per disk: the \
         growth of the resident set over the engine's build and steps (ours; noisy below 10^4 \
         disks), LAMMPS's own per-process allocation.\n\n![particle-steps per second against N](scaling_rate.png)\n\
         ![memory per disk against N](scaling_memory.png)",
        build = crate::bench::build_kind(),
        isa = crate::engine::isa::current().name(),
    )
}

/// The system's load averages, "1-min 5-min 15-min" (Linux; "unknown" elsewhere).
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(", "))
        .unwrap_or_else(|| "unknown".into())
}
