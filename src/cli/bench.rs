//! `beltsim-rapier bench`: particle-steps per second of an engine on a settled, packed system
//! (the benchmark is `crate::bench`).

use crate::bench::{self, BenchResult};
use crate::engine::EngineKind;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Engine(s) to time; give it twice (or `--engine all`) to compare them in one run.
    #[arg(long, value_enum, default_values = ["rapier"])]
    pub engine: Vec<BenchEngine>,
    /// Number of disks N.
    #[arg(long, default_value_t = 2000)]
    pub disks: u32,
    /// Steps S to time (dt = 1e-4 sqrt(d/g)).
    #[arg(long, default_value_t = 2000)]
    pub steps: u64,
    /// Print one JSON object per engine on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also time LAMMPS (the system's lmp) on the same settled pack, from its own loop time.
    #[arg(long)]
    pub lammps: bool,
    /// Sum the pair forces in canonical order, as runs with --checkpoint do.
    #[arg(long)]
    pub canonical_pairs: bool,
    /// MPI processes for LAMMPS (1: plain lmp, no mpirun).
    #[arg(long, default_value_t = 1, value_name = "P")]
    pub lammps_procs: usize,
    /// Thread counts to time the reference engine on, e.g. 1,2 (default: all cores).
    #[arg(long, value_delimiter = ',', value_name = "T,...")]
    pub threads: Vec<usize>,
    /// Settle the pack afresh instead of reading it from the user's pack cache.
    #[arg(long)]
    pub no_pack_cache: bool,
    /// Time every engine from N = 500 to 10^6 (1 and all threads); table and figure into --out.
    #[arg(long)]
    pub scaling: bool,
    /// Instead of timing steps: a checkpoint's size and write time at each N, e.g. 1000,100000.
    #[arg(long, value_delimiter = ',', value_name = "N,...")]
    pub checkpoint_cost: Vec<u32>,
    /// Where --scaling writes.
    #[arg(long, default_value = "validation/bench", value_name = "DIR")]
    pub out: std::path::PathBuf,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchEngine {
    Reference,
    Rapier,
    All,
}

/// The engines asked for, each once, in the order given.
fn engines(asked: &[BenchEngine]) -> Vec<EngineKind> {
    let (r, p) = (EngineKind::Reference, EngineKind::Rapier);
    let mut kinds: Vec<EngineKind> = Vec::new();
    for k in asked.iter().flat_map(|e| match e {
        BenchEngine::Reference => vec![r],
        BenchEngine::Rapier => vec![p],
        BenchEngine::All => vec![r, p],
    }) {
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    kinds
}

fn print(r: &BenchResult, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_value(r)?);
    } else {
        println!("{}", r.text());
        if let Some(split) = r.split_text() {
            println!("{split}");
        }
    }
    Ok(())
}

pub fn execute(args: BenchArgs) -> anyhow::Result<()> {
    let procs = args.lammps.then_some(args.lammps_procs);
    bench::check_options(args.disks, args.steps, procs, &args.threads)
        .map_err(anyhow::Error::msg)?;
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = if args.threads.is_empty() {
        vec![all]
    } else {
        args.threads.clone()
    };
    let cache = (!args.no_pack_cache)
        .then(crate::protocol::pack_cache::user_cache)
        .flatten();
    if !args.checkpoint_cost.is_empty() {
        let dir = std::env::temp_dir().join(format!("beltsim-ckpt-cost-{}", std::process::id()));
        for &n in &args.checkpoint_cost {
            println!("{}", bench::checkpoint_cost::measure(n, &dir)?.text());
        }
        return Ok(std::fs::remove_dir_all(&dir)?);
    }
    if args.scaling {
        let say = &mut |r: &BenchResult| print(r, args.json).unwrap_or(());
        crate::bench::scaling::run(all, cache.as_deref(), args.lammps, &args.out, say)?;
        eprintln!("wrote {}/scaling.md and its figure", args.out.display());
        return Ok(());
    }
    let s = bench::scenario(args.disks);
    eprintln!(
        "packing {} disks (frame {} d wide, A = {} d, mu = {}) ...",
        args.disks, s.frame.width, s.barrier.aperture, s.belt.friction
    );
    let pack = bench::bench_pack(args.disks, cache.as_deref())?;
    let mut results = Vec::new();
    for kind in engines(&args.engine) {
        let counts = if kind == EngineKind::Reference {
            &threads[..]
        } else {
            &threads[..1]
        };
        for &t in counts {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let c = args.canonical_pairs;
            let time = |steps, stages| {
                pool.install(|| bench::time_engine_ordered(kind, &s, &pack, steps, stages, c))
            };
            let mut r = time(args.steps, false)?;
            // The stage split comes from a separate, shorter run, so that the timers do not
            // tax the headline figure.
            r.stages = time((args.steps / 4).max(1), true)?.stages;
            print(&r, args.json)?;
            results.push(r);
        }
    }
    if args.lammps {
        let r = bench::time_lammps(&s, &pack, args.steps, args.lammps_procs)?;
        print(&r, args.json)?;
        results.push(r);
    }
    if let Some(line) = bench::ratios_text(&results).filter(|_| !args.json) {
        println!("{line}");
    }
    Ok(())
}
