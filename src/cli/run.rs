//! `beltsim-rapier run`: one discharge, a summary on stdout, the records under `--out`.

use crate::draw::snapshots::{write_frames, Snapshots};
use crate::engine::EngineKind;
use crate::output::{summary, xyz::Dump};
use crate::protocol::{self, Progress};
use crate::scenario::Scenario;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Scenario JSON (keys it omits keep the paper's defaults); none: the embedded paper system.
    pub config: Option<PathBuf>,
    /// Override a key by its dotted path, e.g. --set belt.velocity=6 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// The DEM engine.
    #[arg(long, value_enum, default_value = "rapier")]
    pub engine: EngineKind,
    /// Write summary.json, crossings.csv and flow.csv into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write N snapshots of the discharge (PNG, disks coloured by speed relative to the belt)
    /// into DIR/frames (DIR from --out, else the current directory).
    #[arg(long, value_name = "N")]
    pub frames: Option<usize>,
    /// With --frames: also write the snapshots as one animation, DIR/frames/animation.gif.
    #[arg(long, requires = "frames")]
    pub gif: bool,
    /// Write the discharge's trajectories to FILE as extended XYZ (OVITO, ParaView).
    #[arg(long, value_name = "FILE")]
    pub dump: Option<PathBuf>,
    /// Steps between two --dump frames.
    #[arg(long, value_name = "K", default_value_t = 1000)]
    pub dump_every: u64,
    /// Keep the settled pack in DIR and reuse it (runs that differ only in belt velocity,
    /// aperture, run or measure keys share a pack).
    #[arg(long, value_name = "DIR")]
    pub packs: Option<PathBuf>,
    #[command(flatten)]
    pub fields: super::fields::FieldsArgs,
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(scenario: &Scenario) -> ProgressBar {
    let bar = ProgressBar::new(
        scenario
            .run
            .max_crossings
            .map(u64::from)
            .unwrap_or(scenario.disks.count as u64),
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} crossings  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

pub fn report(bar: &ProgressBar, p: Progress) {
    if !p.settling {
        bar.set_position(p.crossings as u64);
    }
    bar.set_message(p.message());
}

pub fn execute(args: RunArgs) -> anyhow::Result<()> {
    let scenario = Scenario::load(args.config.as_deref(), &args.sets)?;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create --out directory {}", dir.display()))?;
    }
    let bar = progress_bar(&scenario);
    let plan = scenario.geometry_plan();
    let mut snaps = args.frames.map(Snapshots::new);
    let mut dump = match &args.dump {
        Some(p) => Some(Dump::create(p, args.dump_every, &plan)?),
        None => None,
    };
    let mut sampler = args.fields.sampler(&scenario)?;
    let mut observe = |m: &protocol::Moment, e: &mut dyn crate::engine::Engine| {
        if let Some(f) = sampler.as_mut() {
            f.observe(m, e);
        }
        if let Some(s) = snaps.as_mut() {
            s.observe(m.t, e.bodies());
        }
        dump.as_mut().map_or(Ok(()), |d| d.observe(m.t, e.bodies()))
    };
    let mut progress = |p| report(&bar, p);
    let record = match &args.packs {
        None => protocol::run_observed(&scenario, args.engine, &mut progress, &mut observe)
            .map_err(Into::into),
        Some(dir) => crate::sweep::packs::PackCache::new(Some(dir.clone()))
            .get(&scenario, args.engine)
            .map_err(anyhow::Error::msg)
            .and_then(|(pack, _)| {
                protocol::discharge_observed(
                    &scenario,
                    args.engine,
                    &pack,
                    &mut progress,
                    &mut observe,
                )
                .map_err(Into::into)
            }),
    };
    bar.finish_and_clear();
    let record = record?;
    args.fields.finish(sampler, &scenario, &record)?;
    if let Some(d) = dump {
        d.finish()?;
    }
    if let Some(s) = &snaps {
        let dir = args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("."))
            .join("frames");
        let written = write_frames(&dir, &scenario, &plan, s, args.gif)?;
        eprintln!(
            "{} files (snapshots{}) in {}",
            written.len(),
            if args.gif { ", animation.gif" } else { "" },
            dir.display()
        );
    }
    let summary = summary::Summary::new(&scenario, &record);
    if let Some(dir) = &args.out {
        summary::write_run(dir, &record.crossings, &summary)?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("{}", summary.to_text());
    }
    Ok(())
}
