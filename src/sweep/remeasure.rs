//! Measuring a sweep again on another sweep's stored crossings, without running it.
//!
//! The measurement is a "compute" on the crossing record: the steady window, the P criterion and
//! the stops (`run.max_time`, `run.max_crossings`, the pile depth `measure.min_pile`) only choose
//! which prefix of the record is kept and how it is counted. A discharge stopped earlier is, step
//! for step, the start of the same discharge run longer (same scenario, seed and engine give the
//! same steps; a stop changes nothing before it), so a variant that differs from a recorded run
//! only in those keys, and stops no later than the record ends, is measured exactly on the
//! record's prefix: the same numbers a run would give, to the bit (tested against real runs).
//!
//! A crossing's speed class is computed again from its recorded velocity with the variant's
//! `measure.belt_velocity_tolerance`, as the sensor computes it (the same operations on the same
//! bits).
//!
//! The record's prefix is found as the protocol finds its stop: after step n the discharge has
//! C(n) crossings and a pile of N - C(n) disks (in discharge mode the pile only falls when a disk
//! crosses), and it stops at the first step where C(n) >= `run.max_crossings`, the pile is below
//! `measure.min_pile`, or n dt >= `run.max_time`, checked in that order. An avalanche run's
//! record is cut the same way at its avalanches' clogs (`avalanches.rs` here).

use super::results::{avalanches_path, crossings_path, Origin, PackInfo, ResultLine};
use super::{Point, Sweep};
use crate::compute::avalanches::Avalanche;
use crate::compute::sensor::{self, Crossing};
use crate::engine::Simulator;
use crate::output::summary::{parse_crossings_csv, Summary};
use crate::protocol::{RunRecord, StopReason};
use crate::scenario::{FeedMode, Scenario};

use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

mod avalanches;

/// The keys a variant of a discharge may change and still be measured on its record.
pub const MEASUREMENT_KEYS: [&str; 7] = [
    "measure.transient_crossings",
    "measure.belt_velocity_tolerance",
    "measure.min_pile",
    "measure.batches",
    "measure.p_criterion",
    "run.max_time",
    "run.max_crossings",
];

/// The keys a variant of an avalanche run may change: not `measure.min_pile`, which on the
/// continuous feed calls the refill (so it changes the steps), and `clogging.avalanches`, the
/// number of avalanches the run stops at.
pub const AVALANCHE_MEASUREMENT_KEYS: [&str; 7] = [
    "measure.transient_crossings",
    "measure.belt_velocity_tolerance",
    "measure.batches",
    "measure.p_criterion",
    "run.max_time",
    "run.max_crossings",
    "clogging.avalanches",
];

/// The keys a variant of a run in `mode` may change.
fn measurement_keys(mode: FeedMode) -> &'static [&'static str] {
    match mode {
        FeedMode::Avalanches => &AVALANCHE_MEASUREMENT_KEYS,
        _ => &MEASUREMENT_KEYS,
    }
}

/// One recorded run: its results line's parts and its crossings.
struct Recorded {
    index: usize,
    keys: Map<String, Value>,
    engine: Simulator,
    pack: PackInfo,
    settle_time: f64,
    psi_6: Option<f64>,
    /// Discharge steps the record covers.
    steps: u64,
}

/// The scenario as dotted keys (`belt.velocity`) to leaf values.
fn dotted(s: &Scenario) -> Map<String, Value> {
    fn walk(prefix: &str, v: &Value, out: &mut Map<String, Value>) {
        match v {
            Value::Object(o) => {
                for (k, x) in o {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, x, out);
                }
            }
            leaf => {
                out.insert(prefix.to_string(), leaf.clone());
            }
        }
    }
    let mut out = Map::new();
    walk(
        "",
        &serde_json::to_value(s).expect("a scenario serializes"),
        &mut out,
    );
    out
}

/// The keys outside `allowed` where `a` and `b` differ, with both values.
fn physics_differences(
    a: &Map<String, Value>,
    b: &Map<String, Value>,
    allowed: &[&str],
) -> Vec<String> {
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| !allowed.contains(&k.as_str()))
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            let show = |m: &Map<String, Value>| m.get(k).map_or("absent".into(), Value::to_string);
            format!("{k} = {} here, {} in the record", show(a), show(b))
        })
        .collect()
}

/// The results files of a recorded sweep's directory: `results.jsonl` and the shards'
/// `results.shard-I-of-N.jsonl`, in name order.
fn results_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("--from {}: cannot read the directory: {e}", dir.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            name.is_some_and(|n| {
                n == "results.jsonl" || (n.starts_with("results.shard-") && n.ends_with(".jsonl"))
            })
        })
        .collect();
    files.sort();
    if files.is_empty() {
        anyhow::bail!(
            "--from {}: no results.jsonl (nor shards) there: give a sweep's results directory",
            dir.display()
        );
    }
    Ok(files)
}

fn read_records(dir: &Path) -> anyhow::Result<(String, Vec<Recorded>)> {
    let mut id = None;
    let mut out = Vec::new();
    for path in results_files(dir)? {
        read_file(&path, &mut id, &mut out)?;
    }
    Ok((id.unwrap_or_default(), out))
}

/// The recorded runs of one results file, appended to `out`; `id` takes the first line's sweep.
fn read_file(path: &Path, id: &mut Option<String>, out: &mut Vec<Recorded>) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    for (n, line) in text.lines().enumerate() {
        let at = || format!("{} line {}", path.display(), n + 1);
        let v: Value = serde_json::from_str(line).map_err(|e| anyhow::anyhow!("{}: {e}", at()))?;
        let field = |key: &str| {
            v.get(key)
                .ok_or_else(|| anyhow::anyhow!("{}: no `{key}`", at()))
        };
        let summary = field("summary")?;
        let sum = |key: &str| {
            summary
                .get(key)
                .ok_or_else(|| anyhow::anyhow!("{}: no `summary.{key}`", at()))
        };
        if v.get("remeasured_from").is_some() {
            anyhow::bail!(
                "{}: a remeasured line, not a run: give the directory the runs were recorded in",
                at()
            );
        }
        id.get_or_insert(field("sweep")?.as_str().unwrap_or_default().to_string());
        let scenario = Scenario::from_json_str(&sum("scenario")?.to_string(), &at(), &[])
            .map_err(|e| anyhow::anyhow!("{}: its scenario: {e}", at()))?;
        out.push(Recorded {
            index: field("index")?.as_u64().unwrap_or_default() as usize,
            keys: dotted(&scenario),
            engine: serde_json::from_value(sum("engine")?.clone())?,
            pack: serde_json::from_value(field("pack")?.clone())?,
            settle_time: sum("settle_time")?.as_f64().unwrap_or_default(),
            psi_6: summary.get("psi_6").and_then(Value::as_f64),
            steps: sum("steps")?.as_u64().unwrap_or_default(),
        });
    }
    Ok(())
}

/// The first step n with n dt >= t (the step at which `run.max_time = t` stops a discharge).
fn first_step_at(t: f64, dt: f64) -> u64 {
    let mut n = ((t / dt).floor() as u64).saturating_sub(1).max(1);
    while (n as f64) * dt < t {
        n += 1;
    }
    n
}

/// The step of a crossing recorded at time `t` (t = step * dt, so the rounding is exact).
fn step_of(t: f64, dt: f64) -> u64 {
    (t / dt).round() as u64
}

/// Where the discharge of `s` stops on a record of crossings: the step and the reason.
pub fn stop_on_record(s: &Scenario, crossings: &[Crossing]) -> (u64, StopReason) {
    let dt = s.time.dt;
    let n_time = first_step_at(s.run.max_time, dt);
    // The pile after the first `count` crossings (each crossing records the pile after its step).
    let pile_after = |count: usize| match count {
        0 => s.disks.count,
        k => crossings[k - 1].pile,
    };
    let at = |n: u64, count: usize| -> Option<StopReason> {
        let pile = pile_after(count);
        if s.run.max_crossings.is_some_and(|m| count >= m as usize) {
            Some(StopReason::MaxExits)
        } else if pile < s.measure.min_pile {
            Some(StopReason::PileExhausted)
        } else if n >= n_time {
            Some(StopReason::MaxTime)
        } else {
            None
        }
    };
    // Step 1 (before any crossing, when the first one is later), then each step with crossings.
    let first = crossings.first().map_or(u64::MAX, |c| step_of(c.t, dt));
    if first > 1 {
        if let Some(r) = at(1, 0) {
            return (1, r);
        }
    }
    let mut k = 0;
    while k < crossings.len() {
        let n = step_of(crossings[k].t, dt);
        if n >= n_time {
            break;
        }
        while k < crossings.len() && step_of(crossings[k].t, dt) == n {
            k += 1;
        }
        if let Some(r) = at(n, k) {
            return (n, r);
        }
    }
    let count = crossings
        .iter()
        .take_while(|c| step_of(c.t, dt) <= n_time)
        .count();
    (n_time, at(n_time, count).unwrap_or(StopReason::MaxTime))
}

/// The results line of `point` measured on `rec`'s crossings (the pack is the record's), and
/// in avalanche mode on its `recorded` avalanches.
fn remeasure_point<'a>(
    variant: &'a Sweep,
    point: &'a Point,
    rec: &Recorded,
    crossings: &[Crossing],
    recorded: Option<&[Avalanche]>,
    origin: Origin,
) -> anyhow::Result<(ResultLine<'a>, Option<Vec<Avalanche>>)> {
    let s = &point.scenario;
    let too_long = |when: String| {
        anyhow::anyhow!(
            "point {} ({}): it would stop {when}, after the record of point {} ends (t = {} sqrt(d/g)); record a longer run",
            point.index,
            point.label(),
            rec.index,
            rec.steps as f64 * s.time.dt
        )
    };
    let (steps, stop, avalanche_list) = match (s.run.mode, recorded) {
        (FeedMode::Discharge, _) => {
            let (n, stop) = stop_on_record(s, crossings);
            if n > rec.steps {
                return Err(too_long(format!("at t = {} sqrt(d/g) ({stop})", n as f64 * s.time.dt)));
            }
            (n, stop, None)
        }
        (FeedMode::Avalanches, Some(list)) if s.run.clog_time.is_none() => {
            let (n, stop, list) = avalanches::stop_on_record(s, crossings, list, rec.steps)
                .ok_or_else(|| too_long(format!("at its avalanche {} or later", s.clogging.avalanches)))?;
            (n, stop, Some(list))
        }
        (mode, _) => anyhow::bail!(
            "point {} ({}): run.mode = {}: only a discharge's or an avalanche run's record can be cut at an earlier stop",
            point.index,
            point.label(),
            serde_json::to_string(&mode).unwrap_or_default()
        ),
    };
    let direction = s.geometry().belt_direction;
    let (belt, eps) = (s.belt.velocity, s.measure.belt_velocity_tolerance);
    let prefix: Vec<Crossing> = crossings
        .iter()
        .take_while(|c| step_of(c.t, s.time.dt) <= steps)
        .map(|c| Crossing {
            class: sensor::SpeedClass::of(
                crate::physics::Vec2::new(c.vx, c.vy).dot(&direction),
                belt,
                eps,
            ),
            ..c.clone()
        })
        .collect();
    // As in the run itself: an avalanche run keeps its avalanches without a steady window.
    let measurement = match sensor::measure_with(&prefix, &s.measure) {
        Err(_) if s.run.mode == FeedMode::Avalanches => None,
        m => {
            Some(m.map_err(|e| anyhow::anyhow!("point {} ({}): {e}", point.index, point.label()))?)
        }
    };
    let record = RunRecord {
        engine: rec.engine,
        measurement,
        crossings: prefix,
        stop,
        settle_time: rec.settle_time,
        discharge_time: steps as f64 * s.time.dt,
        steps,
        particle_steps: 0,
        wall_seconds: 0.0,
        timed_particle_steps: 0,
        psi_6: rec.psi_6,
        avalanches: avalanche_list,
    };
    let line = ResultLine {
        sweep: &variant.id,
        index: point.index,
        point: &point.values,
        pack: rec.pack.clone(),
        summary: Summary::new(s, &record),
        remeasured_from: Some(origin),
    };
    Ok((line, record.avalanches))
}

/// What `remeasure` wrote.
pub struct Remeasured {
    pub results: PathBuf,
    pub points: usize,
    pub from: String,
}

/// The recorded run with `point`'s physics (its scenario outside the measurement keys).
fn record_of<'r>(
    point: &Point,
    records: &'r [Recorded],
    from: &Path,
) -> anyhow::Result<&'r Recorded> {
    let keys = dotted(&point.scenario);
    let allowed = measurement_keys(point.scenario.run.mode);
    let matching: Vec<&Recorded> = records
        .iter()
        .filter(|r| physics_differences(&keys, &r.keys, allowed).is_empty())
        .collect();
    match matching.as_slice() {
        [one] => Ok(*one),
        [] => {
            let nearest = records
                .iter()
                .map(|r| physics_differences(&keys, &r.keys, allowed))
                .min_by_key(Vec::len)
                .unwrap_or_default();
            anyhow::bail!(
                "point {} ({}): no run in {} has its physics; the nearest differs in {}",
                point.index,
                point.label(),
                from.display(),
                nearest.join(", ")
            )
        }
        many => anyhow::bail!(
            "point {} ({}): {} runs in {} have its physics (points {:?}); a record must hold each once",
            point.index,
            point.label(),
            many.len(),
            from.display(),
            many.iter().map(|r| r.index).collect::<Vec<_>>()
        ),
    }
}

/// The recorded crossings of `rec`, and in avalanche mode its avalanches.
fn record_files(
    point: &Point,
    rec: &Recorded,
    from: &Path,
) -> anyhow::Result<(Vec<Crossing>, Option<Vec<Avalanche>>)> {
    let crossings = read_record(
        point,
        rec,
        &crossings_path(from, rec.index),
        "crossings",
        "; was it run with --keep-crossings?",
        parse_crossings_csv,
    )?;
    let recorded = match point.scenario.run.mode {
        FeedMode::Avalanches => Some(read_record(
            point,
            rec,
            &avalanches_path(from, rec.index),
            "avalanches",
            "",
            crate::compute::avalanches::parse_csv,
        )?),
        _ => None,
    };
    Ok((crossings, recorded))
}

/// One CSV file of a recorded point, parsed; an error names the point, the file and what it
/// holds (`hint` says how the file comes to be there).
fn read_record<T, E: std::fmt::Display>(
    point: &Point,
    rec: &Recorded,
    path: &Path,
    what: &str,
    hint: &str,
    parse: impl Fn(&str) -> Result<T, E>,
) -> anyhow::Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        anyhow::anyhow!(
            "point {} ({}): cannot read the {what} of recorded point {} at {} ({e}){hint}",
            point.index,
            point.label(),
            rec.index,
            path.display()
        )
    })?;
    parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// Measures every point of `variant` on the crossings recorded in `from` (a sweep run with
/// `--keep-crossings`), and writes `out/results.jsonl` whole, atomically. Each point is matched
/// to the recorded run whose scenario equals its own outside [`MEASUREMENT_KEYS`].
pub fn remeasure(variant: &Sweep, from: &Path, out: &Path) -> anyhow::Result<Remeasured> {
    let (from_id, records) = read_records(from)?;
    let results = out.join("results.jsonl");
    if let Ok(text) = std::fs::read_to_string(&results) {
        if text.lines().any(|l| !l.contains("\"remeasured_from\"")) {
            anyhow::bail!(
                "{} holds runs, not remeasured lines: give another --out directory",
                results.display()
            );
        }
    }
    let (mut lines, mut avalanche_lists) = (Vec::new(), Vec::new());
    for point in &variant.points {
        let rec = record_of(point, &records, from)?;
        let (crossings, recorded) = record_files(point, rec, from)?;
        let origin = Origin {
            sweep: from_id.clone(),
            index: rec.index,
            dir: from.display().to_string(),
        };
        let (line, list) =
            remeasure_point(variant, point, rec, &crossings, recorded.as_deref(), origin)?;
        lines.push(line);
        avalanche_lists.push(list);
    }
    // The avalanches of each point before the results file, as the sweep writes them.
    for (line, list) in lines.iter().zip(&avalanche_lists) {
        if let Some(list) = list {
            let path = avalanches_path(out, line.index);
            std::fs::create_dir_all(path.parent().unwrap())?;
            let csv = crate::compute::avalanches::csv(list);
            crate::files::write_atomic(&path, csv.as_bytes())?;
        }
    }
    let mut text = String::new();
    for line in &lines {
        text.push_str(&serde_json::to_string(line)?);
        text.push('\n');
    }
    std::fs::create_dir_all(out)?;
    crate::files::write_atomic(&results, text.as_bytes())?;
    Ok(Remeasured {
        results,
        points: lines.len(),
        from: from_id,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_stop_is_the_first_step_at_or_past_max_time() {
        // The protocol stops after the step n with n dt >= t; check against counting up, for
        // times on and between steps (t = k dt rounds either way in floating point).
        for (t, dt) in [
            (1500.0, 1e-4),
            (200.0, 1e-4),
            (15.0, 2e-5),
            (0.3, 1e-4),
            (1e-4, 1e-4),
        ] {
            let want = (1u64..).find(|&n| (n as f64) * dt >= t).unwrap();
            assert_eq!(first_step_at(t, dt), want, "t = {t}, dt = {dt}");
        }
        for k in 1..2000u64 {
            let (t, dt) = (k as f64 * 0.1, 1e-4);
            let want = (((t / dt) as u64).saturating_sub(2)..)
                .find(|&n| n >= 1 && (n as f64) * dt >= t)
                .unwrap();
            assert_eq!(first_step_at(t, dt), want, "t = {t}");
        }
    }

    #[test]
    fn a_pile_below_min_pile_from_the_start_stops_at_the_first_step() {
        let s = Scenario::from_json_str(
            "{}",
            "test",
            &["disks.count=100".into(), "measure.min_pile=150".into()],
        )
        .unwrap();
        assert_eq!(stop_on_record(&s, &[]), (1, StopReason::PileExhausted));
    }
}
