//! `beltsim-rapier sweep`: a grid of runs in parallel, resumable, shardable across a cluster.

use crate::engine::EngineKind;
use crate::output::summary::Summary;
use crate::protocol;
use crate::sweep::packs::{PackCache, Source};
use crate::sweep::results::{self, Appender};
use crate::sweep::{Point, Shard, Sweep};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The sweep file (base scenario, fixed keys, grid of values).
    pub sweep: PathBuf,
    /// Points run at once (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only the points whose index is I modulo N (0 <= I < N), e.g. a Slurm array task.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Results directory (default: sweeps/NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Engine, overriding the sweep file's `engine` (default: the sweep file's, else rapier).
    #[arg(long, value_enum)]
    pub engine: Option<EngineKind>,
    /// Do not run: write DIR/sweep.slurm, a Slurm job array of --array tasks that runs the shards.
    #[arg(long)]
    pub emit_slurm: bool,
    /// Number of array tasks (shards) for --emit-slurm.
    #[arg(long, default_value_t = 8)]
    pub array: usize,
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

fn emit_slurm(
    sweep: &Sweep,
    args: &SweepArgs,
    out: &Path,
    engine: EngineKind,
) -> anyhow::Result<()> {
    if args.array == 0 {
        anyhow::bail!("--array = 0: out of range, allowed [1, number of points]");
    }
    let tasks = args.array.min(sweep.points.len());
    let exe = std::env::current_exe().context("cannot locate this binary for the Slurm script")?;
    let script = format!(
        "#!/bin/bash\n\
         # Slurm job array for sweep `{name}` ({points} points, {tasks} shards). Submit: sbatch {script}\n\
         # Each task runs one shard; results land in {out}/results.shard-I-of-{tasks}.jsonl, which\n\
         # `beltsim-rapier analyze {out}/results.shard-*.jsonl` reads together. A task that is\n\
         # killed resumes where it stopped when resubmitted.\n\
         #SBATCH --job-name=beltsim-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={out}/slurm-%A_%a.out\n\
         set -euo pipefail\n\
         exec {exe} sweep {sweep_file} --engine {engine} --shard \"${{SLURM_ARRAY_TASK_ID}}/{tasks}\" --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" --out {out}\n",
        name = sweep.name,
        points = sweep.points.len(),
        script = out.join("sweep.slurm").display(),
        last = tasks - 1,
        out = absolute(out).display(),
        exe = exe.display(),
        sweep_file = absolute(&sweep.path).display(),
        engine = engine.name(),
    );
    let path = out.join("sweep.slurm");
    crate::output::write_atomic(&path, script.as_bytes())?;
    println!(
        "wrote {} ({tasks} array tasks); submit with: sbatch {}",
        path.display(),
        path.display()
    );
    Ok(())
}

pub fn execute(args: SweepArgs) -> anyhow::Result<()> {
    let sweep = Sweep::load(&args.sweep)?;
    let engine = args.engine.or(sweep.engine).unwrap_or(EngineKind::Rapier);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sweeps").join(&sweep.name));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create --out directory {}", out.display()))?;
    if args.emit_slurm {
        return emit_slurm(&sweep, &args, &out, engine);
    }
    let shard = args.shard.unwrap_or(Shard::ALL);
    let results_path = out.join(shard.results_name());
    let resume = results::resume(&results_path, &sweep.id)?;
    if let Some(msg) = &resume.repaired {
        eprintln!("warning: {msg}");
    }
    let mine: Vec<&Point> = sweep
        .points
        .iter()
        .filter(|p| shard.contains(p.index))
        .collect();
    let todo: Vec<&Point> = mine
        .iter()
        .copied()
        .filter(|p| !resume.done.contains(&p.index))
        .collect();
    eprintln!(
        "sweep `{}` ({}): {} points in this shard, {} already done, {} to run on the {} engine",
        sweep.name,
        sweep.id,
        mine.len(),
        mine.len() - todo.len(),
        todo.len(),
        engine.name()
    );
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    if jobs == 0 {
        anyhow::bail!("--jobs = 0: out of range, allowed [1, ...]");
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let appender = Mutex::new(Appender::open(&results_path)?);
    let failures = Mutex::new(Vec::<String>::new());
    let cache = PackCache::new(Some(out.join("packs")));
    let reused = AtomicUsize::new(0);
    // What the cache saved, in particle-steps (machine-independent; a pack read from disk has no
    // settling time measured here, but its step count is recorded).
    let saved_particle_steps = AtomicU64::new(0);
    let running = AtomicUsize::new(0);
    let bar = ProgressBar::new(mine.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} points  {msg}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position((mine.len() - todo.len()) as u64);
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|point| {
            let now = running.fetch_add(1, Ordering::SeqCst) + 1;
            bar.set_message(format!("{now} running"));
            let outcome = run_point(&sweep, point, engine, &cache);
            match outcome {
                Ok((line, source, settle_steps)) => {
                    if source == Source::Reused {
                        reused.fetch_add(1, Ordering::SeqCst);
                        let disks = point.scenario.disks.count as u64;
                        saved_particle_steps.fetch_add(settle_steps * disks, Ordering::SeqCst);
                    }
                    if let Err(e) = appender.lock().unwrap().append(&line) {
                        failures.lock().unwrap().push(format!(
                            "point {} ({}): {e}",
                            point.index,
                            point.label()
                        ));
                    }
                }
                Err(e) => failures.lock().unwrap().push(format!(
                    "point {} ({}): {e}",
                    point.index,
                    point.label()
                )),
            }
            let left = running.fetch_sub(1, Ordering::SeqCst) - 1;
            bar.set_message(format!("{left} running"));
            bar.inc(1);
        })
    });
    bar.finish_and_clear();
    let (settled, settle_seconds) = cache.settled();
    let reused = reused.load(Ordering::SeqCst);
    let saved = saved_particle_steps.load(Ordering::SeqCst) as f64;
    let time_saved = if settled > 0 {
        format!(
            ", about {:.0} s at this run's settling rate",
            reused as f64 * settle_seconds / settled as f64
        )
    } else {
        String::new()
    };
    eprintln!(
        "packs: {settled} settled here in {settle_seconds:.1} s; {reused} points reused a cached pack, saving {saved:.3e} particle-steps of settling{time_saved}"
    );
    let failures = failures.into_inner().unwrap();
    if !failures.is_empty() {
        for f in &failures {
            eprintln!("failed: {f}");
        }
        anyhow::bail!(
            "{} of {} points failed (not recorded; a rerun retries them)",
            failures.len(),
            todo.len()
        );
    }
    println!(
        "{} points done; results in {}",
        mine.len(),
        results_path.display()
    );
    Ok(())
}

/// Runs one point: its pack from the cache, then the discharge; returns the results line.
fn run_point(
    sweep: &Sweep,
    point: &Point,
    engine: EngineKind,
    cache: &PackCache,
) -> anyhow::Result<(serde_json::Value, Source, u64)> {
    let s = &point.scenario;
    let (pack, source) = cache.get(s, engine).map_err(anyhow::Error::msg)?;
    let record = protocol::discharge(s, engine, &pack, &mut |_| {})?;
    let summary = Summary::new(s, &record);
    let line = serde_json::json!({
        "sweep": sweep.id,
        "index": point.index,
        "point": point.values,
        "pack": {
            "key": protocol::pack_key(s, engine),
            "source": if source == Source::Settled { "settled" } else { "reused" },
            "settle_time": pack.settle_time,
            "settle_steps": pack.settle_steps,
        },
        "summary": summary,
    });
    Ok((line, source, pack.settle_steps))
}
