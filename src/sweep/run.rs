//! Running a sweep: the points of one shard on a pool of threads, each finished point appended
//! to the results file as one line, points already there skipped (resume).

use super::results::{self, crossings_path, Appender, PackInfo, ResultLine};
use super::{Point, Shard, Sweep};
use crate::checkpoint::{Control, Phase, Store};
use crate::compute::fields::{self, FieldSampler, FieldSettings, Fields};
use crate::engine::EngineKind;
use crate::output::summary::Summary;
use crate::protocol::pack_cache::PackCache;
use crate::protocol::pack_cache::Source;
use crate::protocol::{self, PackSource};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;

/// How a sweep is run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub engine: EngineKind,
    pub shard: Shard,
    /// Points run at once.
    pub jobs: usize,
    /// The results directory (results file, packs/, checkpoints/).
    pub out: PathBuf,
    /// Simulated time between two checkpoints of a running point [sqrt(d/g)] (None: none);
    /// they go to `out/checkpoints/point-INDEX/`, and a point interrupted mid-run continues
    /// from there.
    pub checkpoint_every: Option<f64>,
    /// Also write each point's crossings to `out/crossings/point-INDEX.csv` (what `remeasure`
    /// reads), before its results line.
    pub keep_crossings: bool,
    /// Coarse-grain each point's discharge, as `run --fields` does, into `DIR/point-INDEX/`.
    pub fields: Option<(FieldSettings, PathBuf)>,
}

impl RunOptions {
    /// The checkpoint directory of a point, when checkpoints are written.
    fn checkpoints(&self, point: &Point) -> Option<Store> {
        self.checkpoint_every.map(|_| {
            Store::new(
                self.out
                    .join("checkpoints")
                    .join(format!("point-{}", point.index)),
            )
        })
    }
}

/// What one run of a shard did.
#[derive(Clone, Debug)]
pub struct Done {
    pub results: PathBuf,
    /// Points of the shard, and how many were run now (the others were already done).
    pub points: usize,
    pub ran: usize,
    pub failures: Vec<String>,
}

/// Counters shared by the workers: the pack cache's savings and the points running.
#[derive(Default)]
struct Tally {
    reused: AtomicUsize,
    /// What the cache saved, in particle-steps (machine-independent; a pack read from disk has
    /// no settling time measured here, but its step count is recorded).
    saved_particle_steps: AtomicU64,
    running: AtomicUsize,
}

fn progress_bar(len: usize, done: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} points  {msg}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(done as u64);
    bar
}

/// A sweep's id leaves out the engine given on the command line and `settle.engine` (an older
/// sweep of the rapier engine settled there; the default is now the reference engine), so a
/// resume checks each finished point's engine and pack: one results file, one way of running
/// its points.
fn refuse_another_way_of_running(
    resume: &results::Resume,
    sweep: &Sweep,
    opts: &RunOptions,
    results_path: &Path,
) -> anyhow::Result<()> {
    for (&index, (pack, engine)) in &resume.ran_as {
        let Some(point) = sweep.points.get(index) else {
            continue;
        };
        let now = protocol::pack_key(&point.scenario);
        let why = if engine != opts.engine.name() {
            format!(
                "was run on the {engine} engine, not the {} engine",
                opts.engine.name()
            )
        } else if *pack != now {
            format!(
                "was run from the pack `{pack}`, but this sweep's point settles the pack `{now}` \
                 (a changed `settle.engine`, whose default is the reference engine, or another \
                 setting the pack depends on)"
            )
        } else {
            continue;
        };
        anyhow::bail!(
            "results file {}: point {index} {why}: give another --out directory, or run the \
             sweep as it was run",
            results_path.display()
        );
    }
    Ok(())
}

/// Runs the points of `opts.shard` not yet in its results file.
pub fn run(sweep: &Sweep, opts: &RunOptions) -> anyhow::Result<Done> {
    if opts.jobs == 0 {
        anyhow::bail!("--jobs = 0: out of range, allowed [1, ...]");
    }
    let results_path = opts.out.join(opts.shard.results_name());
    let resume = results::resume(&results_path, &sweep.id)?;
    if let Some(msg) = &resume.repaired {
        eprintln!("warning: {msg}");
    }
    refuse_another_way_of_running(&resume, sweep, opts, &results_path)?;
    let mine: Vec<&Point> = sweep
        .points
        .iter()
        .filter(|p| opts.shard.contains(p.index))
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
        opts.engine.name()
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .start_handler(|_| crate::engine::reference::threads::run_points_here())
        .build()?;
    let appender = Mutex::new(Appender::open(&results_path)?);
    let failures = Mutex::new(Vec::<Failure>::new());
    let cache = PackCache::new(Some(opts.out.join("packs")));
    let tally = Tally::default();
    let bar = progress_bar(mine.len(), mine.len() - todo.len());
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|point| {
            let now = tally.running.fetch_add(1, Ordering::SeqCst) + 1;
            bar.set_message(format!("{now} running"));
            let store = opts.checkpoints(point);
            let ctl = Control {
                store: store.as_ref(),
                every: opts.checkpoint_every,
                interrupt: None,
            };
            let recorded =
                run_point(sweep, point, opts, &cache, &ctl).and_then(|(line, crossings)| {
                    if opts.keep_crossings {
                        let path = crossings_path(&opts.out, point.index);
                        std::fs::create_dir_all(path.parent().unwrap())?;
                        let csv = crate::output::summary::crossings_csv(&crossings);
                        crate::files::write_atomic(&path, csv.as_bytes())?;
                    }
                    if line.pack.source == Source::Reused {
                        tally.reused.fetch_add(1, Ordering::SeqCst);
                        let disks = point.scenario.disks.count as u64;
                        tally
                            .saved_particle_steps
                            .fetch_add(line.pack.settle_steps * disks, Ordering::SeqCst);
                    }
                    appender.lock().unwrap().append(&line)?;
                    // Recorded: the point's checkpoints are of no more use.
                    Ok(store.as_ref().map_or(Ok(()), Store::remove)?)
                });
            if let Err(e) = recorded {
                failures.lock().unwrap().push(Failure {
                    index: point.index,
                    point: point.label(),
                    error: e.to_string(),
                });
            }
            let left = tally.running.fetch_sub(1, Ordering::SeqCst) - 1;
            bar.set_message(format!("{left} running"));
            bar.inc(1);
        })
    });
    bar.finish_and_clear();
    report_packs(&cache, &tally);
    let mut failures = failures.into_inner().unwrap();
    failures.sort_by_key(|f| f.index);
    write_failures(&results_path, &failures)?;
    Ok(Done {
        results: results_path,
        points: mine.len(),
        ran: todo.len(),
        failures: failures
            .iter()
            .map(|f| format!("point {} ({}): {}", f.index, f.point, f.error))
            .collect(),
    })
}

/// A point this run could not record (a clogged outlet, a blow-up): a rerun retries it.
#[derive(Clone, Debug, Serialize)]
struct Failure {
    index: usize,
    point: String,
    error: String,
}

/// The points of the last run that failed, one JSON line each, beside the results (`failed.jsonl`,
/// or `failed.shard-K-of-N.jsonl`); removed when the last run had none. Written atomically.
fn write_failures(results_path: &Path, failures: &[Failure]) -> anyhow::Result<()> {
    let name = results_path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("results.jsonl")
        .replacen("results", "failed", 1);
    let path = results_path.with_file_name(name);
    if failures.is_empty() {
        match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e.into()),
            _ => return Ok(()),
        }
    }
    let mut text = String::new();
    for f in failures {
        text.push_str(&serde_json::to_string(f)?);
        text.push('\n');
    }
    crate::files::write_atomic(&path, text.as_bytes())?;
    Ok(())
}

/// What the pack cache saved, on stderr.
fn report_packs(cache: &PackCache, tally: &Tally) {
    let (settled, settle_seconds) = cache.settled();
    let reused = tally.reused.load(Ordering::SeqCst);
    let saved = tally.saved_particle_steps.load(Ordering::SeqCst) as f64;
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
}

/// Runs one point: its pack from the cache, then the discharge (continued from the point's
/// checkpoint under `ctl` when one of this scenario and engine is there), watched by the fields'
/// sampler when `opts.fields` asks; returns the results line and the run's crossings.
pub fn run_point<'a>(
    sweep: &'a Sweep,
    point: &'a Point,
    opts: &RunOptions,
    cache: &PackCache,
    ctl: &Control,
) -> anyhow::Result<(ResultLine<'a>, Vec<crate::compute::sensor::Crossing>)> {
    let (s, engine) = (&point.scenario, opts.engine);
    let (pack, source) = cache.get(s, engine, &mut |_| {}, ctl.interrupt)?;
    let resumed = ctl
        .store
        .and_then(|st| st.load_for(s, engine).ok())
        .filter(|(c, _)| c.phase == Phase::Discharging)
        .map(|(c, _)| c);
    let g = s.geometry();
    let mut sampler = opts
        .fields
        .as_ref()
        .map(|(settings, _)| FieldSampler::new(settings.clone(), s, &g));
    let mut observe = |m: &protocol::Moment, e: &mut dyn crate::engine::Engine| {
        if let Some(f) = sampler.as_mut() {
            f.observe(m, e);
        }
        Ok(())
    };
    let run = protocol::RunOptions {
        observer: Some(&mut observe),
        control: Some(ctl),
        pack: PackSource::Pack(&pack, resumed.as_ref()),
        ..Default::default()
    };
    let record = protocol::run(s, engine, run)?;
    if let (Some(sampler), Some((_, dir))) = (sampler, &opts.fields) {
        let dir = dir.join(format!("point-{}", point.index));
        fields::output::prepare(&dir)?;
        let batches = s.measure.batches as usize;
        let f = Fields::from_sampler(sampler, &g, batches, record.discharge_time)?;
        fields::output::write(
            &dir,
            &f,
            s,
            record.engine.name(),
            record.measurement.as_ref(),
        )?;
    }
    if let Some(list) = &record.avalanches {
        // Before the results line: a point whose line is there has its avalanches.
        let path = results::avalanches_path(&opts.out, point.index);
        std::fs::create_dir_all(path.parent().unwrap())?;
        let csv = crate::compute::avalanches::csv(list);
        crate::files::write_atomic(&path, csv.as_bytes())?;
    }
    let line = ResultLine {
        sweep: &sweep.id,
        index: point.index,
        point: &point.values,
        pack: PackInfo {
            key: protocol::pack_key(s),
            source,
            settle_time: pack.settle_time,
            settle_steps: pack.settle_steps,
        },
        summary: Summary::new(s, &record),
        remeasured_from: None,
    };
    Ok((line, record.crossings))
}

/// The default results directory of a sweep.
pub fn default_out(sweep: &Sweep) -> PathBuf {
    Path::new("sweeps").join(&sweep.name)
}
