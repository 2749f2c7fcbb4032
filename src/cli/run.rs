//! `beltsim-rapier run`: one discharge, a summary on stdout, the records under `--out`.

use crate::checkpoint::{Control, StopError, Store};
use crate::draw::snapshots::{write_frames_under, Snapshots};
use crate::engine::EngineKind;
use crate::output::{recorders::Recorders, summary, xyz::Dump};
use crate::protocol::pack_cache::{self as packs, PackCache};
use crate::protocol::preflight::Preflight;
use crate::protocol::{self, RunError};
use crate::protocol::{PackSource, RunOptions};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Scenario JSON (keys it omits keep the paper's defaults); none: the embedded paper system.
    pub config: Option<PathBuf>,
    /// Override a key by its dotted path, e.g. --set belt.velocity=6 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// The DEM engine (default: rapier; with --resume, the checkpoint's).
    #[arg(long, value_enum)]
    pub engine: Option<EngineKind>,
    /// Write summary.json, crossings.csv and flow.csv into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write N snapshots of the discharge (PNG, disks coloured by speed relative to the belt)
    /// into DIR/frames (DIR from --out, else the current directory).
    #[arg(long, value_name = "N", conflicts_with_all = ["checkpoint", "resume"])]
    pub frames: Option<usize>,
    /// With --frames: also write the snapshots as one animation, DIR/frames/animation.gif.
    #[arg(long, requires = "frames")]
    pub gif: bool,
    /// Write the discharge's trajectories to FILE as extended XYZ (OVITO, ParaView).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["checkpoint", "resume"])]
    pub dump: Option<PathBuf>,
    /// Steps between two --dump frames.
    #[arg(long, value_name = "K", default_value_t = 1000)]
    pub dump_every: u64,
    /// Keep the run's complete state in DIR (at the end of settling, every --checkpoint-every,
    /// and on SIGINT/SIGTERM), so that `run --resume DIR` continues it.
    #[arg(long, value_name = "DIR")]
    pub checkpoint: Option<PathBuf>,
    /// Simulated time between two checkpoints [sqrt(d/g)].
    #[arg(long, value_name = "T")]
    pub checkpoint_every: Option<f64>,
    /// Continue the run checkpointed in DIR (its scenario and engine; checkpoints go on into DIR).
    #[arg(long, value_name = "DIR", conflicts_with = "checkpoint")]
    pub resume: Option<PathBuf>,
    /// Keep the settled pack in DIR and reuse it (runs that differ only in belt velocity,
    /// aperture, run or measure keys share a pack); default: the user's cache directory.
    #[arg(long, value_name = "DIR")]
    pub packs: Option<PathBuf>,
    /// Settle afresh, neither reading nor keeping the pack in a cache.
    #[arg(long, conflicts_with = "packs")]
    pub no_pack_cache: bool,
    /// Run even if the run may take longer than a week (the estimate: every step of every disk
    /// to run.max_time at the bench's rate; refused without this flag).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub threads: super::threads::ThreadsArgs,
    #[command(flatten)]
    pub fields: super::fields::FieldsArgs,
}

impl RunArgs {
    fn checkpoint_dir(&self) -> Option<&PathBuf> {
        self.checkpoint.as_ref().or(self.resume.as_ref())
    }

    /// Where the pack is kept: --packs, else the user's cache (unless the run is checkpointed:
    /// then its settling is, and not cached).
    fn pack_dir(&self) -> Option<PathBuf> {
        let cache = || self.checkpoint_dir().is_none().then(packs::user_cache)?;
        (!self.no_pack_cache)
            .then(|| self.packs.clone().or_else(cache))
            .flatten()
    }
}

pub fn execute(args: RunArgs) -> anyhow::Result<()> {
    args.threads.apply()?;
    let store = args.checkpoint_dir().map(Store::new);
    let (config, resume) = (args.config.as_deref(), args.resume.is_some());
    let (from, scenario, engine, warning) =
        crate::checkpoint::run_to_do(store.as_ref(), resume, config, &args.sets, args.engine)?;
    warning.inspect(|w| eprintln!("warning: {w}"));
    let interrupt = crate::checkpoint::signals::stop_request()?;
    // A resumed run goes on checkpointing at the interval its checkpoint recorded.
    let kept_every = from.as_ref().and_then(|c| c.checkpoint_every);
    let checkpoint_every = args.checkpoint_every.or(kept_every);
    let ctl = Control::for_run(store.as_ref(), checkpoint_every, &interrupt)
        .map_err(anyhow::Error::msg)?;
    let frames = args.out.clone().unwrap_or_default().join("frames");
    let mut outputs: Vec<_> = args.out.iter().map(|o| ("--out", o.clone())).collect();
    outputs.extend(args.frames.map(|_| ("--frames into", frames)));
    let (force, resumed) = (args.force, from.is_some());
    let pre = Preflight {
        force,
        resumed,
        outputs,
    };
    crate::protocol::preflight::check(&scenario, engine, &pre)?;
    let bar = super::progress::progress_bar(&scenario);
    let plan = scenario.geometry_plan();
    let (every, dump) = (args.dump_every, args.dump.as_ref());
    let mut rec = Recorders {
        fields: args.fields.sampler(&scenario)?,
        snapshots: args.frames.map(Snapshots::new),
        dump: dump.map(|p| Dump::create(p, every, &plan)).transpose()?,
    };
    let mut observe = |m: &protocol::Moment, e: &mut dyn crate::engine::Engine| rec.observe(m, e);
    let mut progress = |p| super::progress::report(&bar, p);
    let (s, from) = (&scenario, from.as_ref());
    let cache = args
        .pack_dir()
        .map(|dir| (PackCache::new(Some(dir.clone())), dir));
    let pack = PackSource::of_run(from, cache.as_ref().map(|c| &c.0));
    let opts = RunOptions {
        progress: Some(&mut progress),
        observer: Some(&mut observe),
        control: Some(&ctl),
        pack,
    };
    let record = protocol::run(s, engine, opts);
    if let (Ok(_), Some((cache, dir))) = (&record, &cache) {
        bar.suspend(|| eprintln!("{}", cache.source().said(dir)));
    }
    bar.finish_and_clear();
    let record = match record {
        Err(RunError::Stopped(StopError::Interrupted(i))) => {
            i.exit(checkpoint_every, args.out.as_deref())
        }
        r => r?,
    };
    args.fields.finish(rec.fields, &scenario, &record)?;
    if let Some(d) = rec.dump {
        d.finish()?;
    }
    if let Some(s) = &rec.snapshots {
        let said = write_frames_under(args.out.as_deref(), &scenario, &plan, s, args.gif)?;
        eprintln!("{said}");
    }
    summary::report(&scenario, &record, args.out.as_deref(), args.json)
}
