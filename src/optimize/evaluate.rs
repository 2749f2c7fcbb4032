//! Evaluating a batch of designs: each design's runs (one per seed) are the points of one sweep,
//! run by the sweep's own runner (`sweep::run::run`: parallel on --jobs, one synced results line
//! per run, resumed run by run, sharded by --shard) in `DIR/runs/batch-B/`; then each design's
//! runs are combined into its evaluation line. A design that cannot be built, whose run fails,
//! or that breaks a constraint is an `infeasible` line with the reason.

use super::evaluations::{Evaluation, Status};
use super::objective::quantity_of;
use super::study::Study;
use crate::sweep::{Point, Shard, Sweep};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How a study's runs are run.
#[derive(Clone, Debug)]
pub struct Options {
    pub jobs: usize,
    pub shard: Shard,
    /// The study's directory.
    pub out: PathBuf,
    /// How often a shard looks for the other shards' results.
    pub poll: Duration,
}

/// One run's outcome: its summary, or why it failed.
type Outcome = Result<Value, String>;

/// A design's runs (their positions in the batch's sweep), or why it cannot be built.
type Plan = Result<Vec<usize>, String>;

/// The designs of batch `batch` (all of them, also those already recorded: the batch's sweep is
/// the same sweep on a resume), evaluated; the lines from the design `from` on are returned,
/// their indices from `first`.
pub fn batch(
    study: &Study,
    designs: &[Map<String, Value>],
    (batch, from, first): (usize, usize, usize),
    earlier: &[Evaluation],
    opts: &Options,
) -> anyhow::Result<Vec<Evaluation>> {
    let (plan, repeats, points) = plan_batch(study, designs, (from, first), earlier);
    let outcomes = if let Some(s) = &study.synthetic {
        points
            .iter()
            .map(|p: &Point| Ok(s.summary(&p.values, p.scenario.seed)))
            .collect()
    } else {
        // A batch without its repeats is another sweep than the whole batch (its points are
        // other runs): its own id, so that a directory of the one is never read as the other.
        let skipped: Vec<String> = (0..designs.len())
            .filter(|&k| repeats[k].is_some())
            .map(|k| k.to_string())
            .collect();
        let name = match skipped.as_slice() {
            [] => format!("batch-{batch}"),
            s => format!("batch-{batch}-without-{}", s.join("-")),
        };
        run_sweep(study, &name, points, opts)?
    };
    let seconds = |i: &usize| {
        outcomes[*i]
            .as_ref()
            .ok()
            .and_then(|v| v["wall_seconds"].as_f64())
    };
    Ok(designs
        .iter()
        .zip(plan)
        .enumerate()
        .skip(from)
        .map(|(k, (values, plan))| {
            let mut line = Evaluation {
                study: study.id.clone(),
                index: first + k - from,
                batch,
                batch_size: designs.len(),
                parameters: values.clone(),
                seeds: study.seeds.clone(),
                status: Status::Infeasible,
                reason: None,
                summary: Map::new(),
                score: None,
                run_seconds: 0.0,
                repeat_of: repeats[k],
            };
            if let Some(e) = repeats[k].and_then(|i| earlier.iter().find(|l| l.index == i)) {
                (line.status, line.reason) = (e.status, e.reason.clone());
                (line.summary, line.score) = (e.summary.clone(), e.score);
                return line;
            }
            match plan {
                Err(reason) => line.reason = Some(reason),
                Ok(runs) => {
                    if line.repeat_of.is_none() {
                        line.run_seconds = runs.iter().filter_map(seconds).fold(0.0, |a, b| a + b);
                    }
                    let summaries: Result<Vec<&Value>, String> = runs
                        .iter()
                        .map(|&i| outcomes[i].as_ref().map_err(|e| e.clone()))
                        .collect();
                    match summaries.and_then(|s| combine(study, &s, &mut line.summary)) {
                        Ok(score) => {
                            line.status = Status::Ok;
                            line.score = Some(score);
                        }
                        Err(reason) => line.reason = Some(reason),
                    }
                }
            }
            line
        })
        .collect())
}

/// Per design of a batch: the reason it cannot be built, or its runs' sweep positions; and the
/// evaluation it repeats, if any. A design the study has already evaluated (the same values and
/// seeds give the same runs, to the bit) is not run again: its line repeats that evaluation's.
/// Returns the plans, the repeats and the runs to make.
fn plan_batch(
    study: &Study,
    designs: &[Map<String, Value>],
    (from, first): (usize, usize),
    earlier: &[Evaluation],
) -> (Vec<Plan>, Vec<Option<usize>>, Vec<Point>) {
    let mut plan: Vec<Plan> = Vec::new();
    let mut repeats: Vec<Option<usize>> = Vec::new();
    let mut points = Vec::new();
    for (k, values) in designs.iter().enumerate() {
        let before = earlier
            .iter()
            .find(|l| l.is_design(values, &study.seeds))
            .map(|l| l.index);
        let in_batch = designs[..k].iter().position(|v| v == values);
        match (before, in_batch) {
            (Some(i), _) => {
                repeats.push(Some(i));
                plan.push(Ok(Vec::new()));
            }
            (None, Some(j)) => {
                repeats.push(Some(first + j - from));
                plan.push(plan[j].clone());
            }
            (None, None) => {
                repeats.push(None);
                plan.push(runs_of(study, values, &mut points));
            }
        }
    }
    (plan, repeats, points)
}

/// The runs of one design, one per seed, appended to `points` (their positions returned); or
/// why the design cannot be built.
fn runs_of(
    study: &Study,
    values: &Map<String, Value>,
    points: &mut Vec<Point>,
) -> Result<Vec<usize>, String> {
    let mut runs = Vec::new();
    for &seed in &study.seeds {
        let scenario = study
            .scenario(values, Some(seed))
            .map_err(|e| e.to_string())?;
        if study.synthetic.is_none() {
            let pre = crate::protocol::preflight::Preflight::default();
            crate::protocol::preflight::check(&scenario, study.engine, &pre)
                .map_err(|e| e.to_string())?;
        }
        runs.push(scenario);
    }
    Ok(runs
        .into_iter()
        .map(|scenario| {
            let mut v = values.clone();
            v.insert("seed".into(), Value::from(scenario.seed));
            let index = points.len();
            points.push(Point {
                index,
                values: v,
                scenario,
            });
            index
        })
        .collect())
}

/// The mean over the seeds of the objective's and the constraints' quantities (into
/// `summary`), and the score; an error when a quantity is missing or a constraint is broken.
fn combine(
    study: &Study,
    runs: &[&Value],
    summary: &mut Map<String, Value>,
) -> Result<f64, String> {
    let mut mean_of = |path: &str| -> Result<f64, String> {
        let each: Result<Vec<(f64, f64)>, String> =
            runs.iter().map(|s| quantity_of(s, path)).collect();
        let (mean, err) = crate::stats::mean_over_runs(&each?);
        summary.insert(path.into(), Value::from(mean));
        summary.insert(format!("{path}_err"), Value::from(err));
        Ok(mean)
    };
    let q = mean_of(&study.objective.quantity)?;
    let mut broken = Vec::new();
    for c in &study.constraints {
        if let Some(why) = c.broken_by(mean_of(&c.quantity)?) {
            broken.push(why);
        }
    }
    if !broken.is_empty() {
        return Err(broken.join("; "));
    }
    Ok(study.objective.score(q))
}

/// Runs the batch's sweep (this shard's share), then waits for every shard's share; returns
/// each run's summary or failure, by position.
fn run_sweep(
    study: &Study,
    name: &str,
    points: Vec<Point>,
    opts: &Options,
) -> anyhow::Result<Vec<Outcome>> {
    let n = points.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let sweep = Sweep {
        name: format!("{}-{name}", study.name),
        path: study.path.clone(),
        engine: Some(study.engine),
        id: format!("{}-{name}", study.id),
        points,
    };
    let dir = opts.out.join("runs").join(name);
    std::fs::create_dir_all(&dir)?;
    let run = crate::sweep::run::RunOptions {
        engine: study.engine,
        shard: opts.shard,
        jobs: opts.jobs,
        out: dir.clone(),
        checkpoint_every: study.checkpoint_every,
        keep_crossings: false,
        fields: None,
    };
    crate::sweep::run::run(&sweep, &run)?;
    let (start, mut told) = (Instant::now(), Instant::now());
    loop {
        let found = read_outcomes(&dir)?;
        if (0..n).all(|i| found.contains_key(&i)) {
            return Ok((0..n).map(|i| found[&i].clone()).collect());
        }
        if told.elapsed() > Duration::from_secs(60) {
            eprintln!(
                "waiting for the other shards of {name}: {} of {n} runs in {} after {:.0} s",
                found.len(),
                dir.display(),
                start.elapsed().as_secs_f64()
            );
            told = Instant::now();
        }
        std::thread::sleep(opts.poll);
    }
}

/// Every shard's results and failures in a batch's directory, by run position.
fn read_outcomes(dir: &Path) -> anyhow::Result<BTreeMap<usize, Outcome>> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let failed = name.starts_with("failed");
        if !(name.ends_with(".jsonl") && (failed || name.starts_with("results"))) {
            continue;
        }
        // Another shard may be appending: only whole lines count.
        let text = std::fs::read_to_string(&path)?;
        for line in text.split_inclusive('\n').filter(|l| l.ends_with('\n')) {
            let Ok(v) = serde_json::from_str::<Value>(line) else {
                continue;
            };
            let Some(i) = v["index"].as_u64().map(|i| i as usize) else {
                continue;
            };
            let outcome = if failed {
                Err(format!(
                    "run failed: {}",
                    v["error"].as_str().unwrap_or("?")
                ))
            } else {
                Ok(v["summary"].clone())
            };
            // A result beats a failure left by an earlier try.
            if !failed || !out.contains_key(&i) {
                out.insert(i, outcome);
            }
        }
    }
    Ok(out)
}
