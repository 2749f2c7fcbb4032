//! `beltsim-rapier sweep`: a grid of runs in parallel, resumable, shardable across a cluster
//! (the runner is `crate::sweep::run`, the Slurm script `crate::sweep::slurm`).

use crate::engine::reference::threads::check_count;
use crate::engine::EngineKind;
use crate::sweep::run::{self, RunOptions};
use crate::sweep::{slurm, Shard, Sweep};
use anyhow::Context;
use std::path::PathBuf;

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
    /// (The array's tasks do not take --fields: coarse-grain a cluster's points with
    /// `run --fields` on their scenarios.)
    #[arg(long, conflicts_with = "fields")]
    pub emit_slurm: bool,
    /// Checkpoint each running point every T of simulated time [sqrt(d/g)] (in
    /// DIR/checkpoints/): a point interrupted mid-run continues from there on the next run.
    #[arg(long, value_name = "T")]
    pub checkpoint_every: Option<f64>,
    /// Also keep each point's crossings (DIR/crossings/point-INDEX.csv), so that `remeasure` can
    /// measure them again with other windows or P criteria without running again.
    #[arg(long)]
    pub keep_crossings: bool,
    /// Number of array tasks (shards) for --emit-slurm.
    #[arg(long, default_value_t = 8)]
    pub array: usize,
    /// Run even if a point may take longer than a week (see `run --force`).
    #[arg(long)]
    pub force: bool,
    /// With --fields DIR: each point's fields go to DIR/point-INDEX/.
    #[command(flatten)]
    pub fields: super::fields::FieldsArgs,
}

pub fn execute(args: SweepArgs) -> anyhow::Result<()> {
    let sweep = Sweep::load(&args.sweep)?;
    let engine = args.engine.or(sweep.engine).unwrap_or(EngineKind::Rapier);
    let out = args.out.unwrap_or_else(|| run::default_out(&sweep));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create --out directory {}", out.display()))?;
    if args.emit_slurm {
        let mut pass_on = Vec::new();
        if let Some(t) = args.checkpoint_every {
            pass_on.extend(["--checkpoint-every".to_string(), t.to_string()]);
        }
        if args.keep_crossings {
            pass_on.push("--keep-crossings".into());
        }
        let (path, tasks) = slurm::write_script(&sweep, args.array, &out, engine, &pass_on)?;
        let p = path.display();
        println!("wrote {p} ({tasks} array tasks); submit with: sbatch {p}");
        return Ok(());
    }
    let pre = crate::protocol::preflight::Preflight {
        force: args.force,
        ..Default::default()
    };
    for p in &sweep.points {
        crate::protocol::preflight::check(&p.scenario, engine, &pre)
            .map_err(|e| anyhow::anyhow!("point {} ({}): {e}", p.index, p.label()))?;
    }
    let jobs = match args.jobs {
        Some(j) => check_count("--jobs", j).map_err(anyhow::Error::msg)?,
        None => crate::engine::reference::threads::cores(),
    };
    let opts = RunOptions {
        engine,
        shard: args.shard.unwrap_or(Shard::ALL),
        jobs,
        out,
        checkpoint_every: args.checkpoint_every,
        keep_crossings: args.keep_crossings,
        fields: args.fields.for_sweep(&sweep)?,
    };
    crate::checkpoint::control::check_every(args.checkpoint_every).map_err(anyhow::Error::msg)?;
    let done = run::run(&sweep, &opts)?;
    if !done.failures.is_empty() {
        for f in &done.failures {
            eprintln!("failed: {f}");
        }
        anyhow::bail!(
            "{} of {} points failed (not recorded, listed in failed.jsonl beside the results; a rerun retries them)",
            done.failures.len(),
            done.ran
        );
    }
    let r = done.results.display();
    println!("{} points done; results in {r}", done.points);
    Ok(())
}
