//! Grouping results into series Q(v), P(v), one per (A, mu), with the seeds of a point averaged.
//!
//! Points with the same (A, mu, v) (parameters compared rounded to 1e-6) and different seeds are
//! averaged:
//! the mean, and the standard error of the mean from the spread over the seeds,
//! s / sqrt(n); with one seed the run's own error (`flow_rate_err` for Q; for P the binomial
//! sqrt(P (1 - P) / window_exits)). The spread of a few seeds is itself uncertain (with two
//! seeds it can come out near zero by chance, and such a point would then outweigh every other in
//! a weighted fit), so the error is never taken below the propagated run errors
//! sqrt(sum err_i^2) / n: err = max(s / sqrt(n), sqrt(sum err_i^2) / n).
//! The same run twice (same A, mu, v, seed, engine and N, e.g. two sweeps that share a point)
//! counts once.

use super::results::Record;
use serde::Serialize;
use std::collections::BTreeMap;

/// One belt velocity of a series: the seeds averaged.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Belt velocity, sqrt(d g).
    pub v: f64,
    /// Flow rate, disks per sqrt(d/g), and its standard error.
    pub q: f64,
    pub q_err: f64,
    /// Fraction of crossings at the belt velocity, and its standard error.
    pub p: f64,
    pub p_err: f64,
    pub p_slower: f64,
    pub p_at: f64,
    pub p_faster: f64,
    /// Number of seeds averaged.
    pub seeds: usize,
}

/// All the belt velocities of one (A, mu), sorted by v.
#[derive(Clone, Debug, Serialize)]
pub struct Series {
    /// Aperture width, d.
    pub aperture: f64,
    /// Belt friction coefficient.
    pub friction: f64,
    pub points: Vec<Point>,
    /// Engines and disk counts seen in this series (more than one of either is worth a warning).
    pub engines: Vec<crate::engine::Simulator>,
    pub disks: Vec<u32>,
}

/// Whether two parameters are the same value (to 1e-6, as the grouping compares them).
pub fn same(a: f64, b: f64) -> bool {
    key(a) == key(b)
}

/// A key that orders parameters and merges those equal to 1e-6.
fn key(x: f64) -> i64 {
    (x * 1e6).round() as i64
}

fn mean_over_runs_split(values: &[f64], errs: &[f64]) -> (f64, f64) {
    let runs: Vec<(f64, f64)> = values.iter().copied().zip(errs.iter().copied()).collect();
    crate::stats::mean_over_runs(&runs)
}

/// The point of one (A, mu, v): the runs' seeds averaged.
fn point_of(runs: &[&Record]) -> Point {
    let q: Vec<f64> = runs.iter().map(|r| r.result.flow.flow_rate).collect();
    let qe: Vec<f64> = runs.iter().map(|r| r.result.flow.flow_rate_err).collect();
    let p: Vec<f64> = runs.iter().map(|r| r.result.flow.p_belt_velocity).collect();
    let pe: Vec<f64> = runs
        .iter()
        .map(|r| {
            let s = &r.result.flow;
            match s.window_crossings {
                0 => 0.0,
                n => (s.p_belt_velocity * (1.0 - s.p_belt_velocity) / n as f64).sqrt(),
            }
        })
        .collect();
    let avg = |f: fn(&Record) -> f64| runs.iter().map(|r| f(r)).sum::<f64>() / q.len() as f64;
    let (qm, qerr) = mean_over_runs_split(&q, &qe);
    let (pm, perr) = mean_over_runs_split(&p, &pe);
    Point {
        v: runs[0].result.system.belt_velocity,
        q: qm,
        q_err: qerr,
        p: pm,
        p_err: perr,
        p_slower: avg(|r| r.result.flow.p_slower),
        p_at: avg(|r| r.result.flow.p_at),
        p_faster: avg(|r| r.result.flow.p_faster),
        seeds: runs.len(),
    }
}

/// Groups records into series per (A, mu), each sorted by v. Series are ordered by mu, then A.
/// Returns the series and warnings (duplicated runs, mixed engines or disk counts).
pub fn group(records: &[Record]) -> (Vec<Series>, Vec<String>) {
    let mut warnings = Vec::new();
    // (mu, A) -> v -> runs
    type Runs<'a> = Vec<&'a Record>;
    let mut map: BTreeMap<(i64, i64), BTreeMap<i64, Runs>> = BTreeMap::new();
    for r in records {
        let s = &r.result.system;
        let runs = map
            .entry((key(s.belt_friction), key(s.aperture)))
            .or_default()
            .entry(key(s.belt_velocity))
            .or_default();
        let dup = runs.iter().find(|o| {
            let (o, engine) = (&o.result.system, o.result.engine);
            o.seed == s.seed && engine == r.result.engine && o.disks == s.disks
        });
        if let Some(o) = dup {
            warnings.push(format!(
                "{}:{} repeats the run at {}:{} (A = {}, mu = {}, v = {}, seed {}): counted once",
                r.file.display(),
                r.line,
                o.file.display(),
                o.line,
                s.aperture,
                s.belt_friction,
                s.belt_velocity,
                s.seed
            ));
            continue;
        }
        runs.push(r);
    }
    let mut out = Vec::new();
    for by_v in map.values() {
        let first = &by_v.values().next().expect("non-empty")[0].result.system;
        let mut series = Series {
            aperture: first.aperture,
            friction: first.belt_friction,
            points: Vec::new(),
            engines: Vec::new(),
            disks: Vec::new(),
        };
        for runs in by_v.values() {
            series.points.push(point_of(runs));
            for r in runs {
                if !series.engines.contains(&r.result.engine) {
                    series.engines.push(r.result.engine);
                }
                if !series.disks.contains(&r.result.system.disks) {
                    series.disks.push(r.result.system.disks);
                }
            }
        }
        if series.engines.len() > 1 {
            warnings.push(format!(
                "A = {}, mu = {}: results of several engines ({}) averaged together",
                series.aperture,
                series.friction,
                series
                    .engines
                    .iter()
                    .map(|e| e.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if series.disks.len() > 1 {
            warnings.push(format!(
                "A = {}, mu = {}: several disk counts N ({:?}) in one series (Q depends on the pile depth)",
                series.aperture, series.friction, series.disks
            ));
        }
        out.push(series);
    }
    (out, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::results::{Record, RunResult};
    use crate::compute::sensor::FlowMeasurement;
    use crate::engine::Simulator;
    use crate::output::summary::System;

    fn rec(a: f64, mu: f64, v: f64, q: f64, seed: u64) -> Record {
        Record {
            file: "t.jsonl".into(),
            line: 1,
            result: RunResult {
                engine: Simulator::Reference,
                flow: FlowMeasurement {
                    flow_rate: q,
                    flow_rate_err: 0.1,
                    p_belt_velocity: 0.5,
                    p_slower: 0.5,
                    p_at: 0.5,
                    p_faster: 0.0,
                    crossings: 150,
                    window_crossings: 100,
                    steady_window: [10.0, 60.0],
                    pile_window: [950, 850],
                    per_outlet: Vec::new(),
                },
                system: System {
                    aperture: a,
                    belt_friction: mu,
                    belt_velocity: v,
                    disks: 1000,
                    seed,
                },
            },
        }
    }

    #[test]
    fn averages_seeds_and_groups() {
        let recs = vec![
            rec(8.0, 0.5, 1.0, 2.0, 1),
            rec(8.0, 0.5, 1.0, 4.0, 2),
            rec(8.0, 0.5, 1.0, 4.0, 2), // duplicate
            rec(8.0, 0.5, 0.5, 1.0, 1),
            rec(6.0, 0.5, 0.5, 1.0, 1),
            rec(8.0, 0.1, 0.5, 1.0, 1),
        ];
        let (s, w) = group(&recs);
        assert_eq!(w.len(), 1);
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].aperture, s[0].friction), (8.0, 0.1));
        assert_eq!((s[1].aperture, s[1].friction), (6.0, 0.5));
        let g = &s[2];
        assert_eq!(g.points.len(), 2);
        assert_eq!(g.points[0].v, 0.5);
        assert_eq!(g.points[0].q_err, 0.1);
        let p = &g.points[1];
        assert_eq!((p.q, p.seeds), (3.0, 2));
        // sample sd of {2, 4} is sqrt(2); over sqrt(2): 1
        assert!((p.q_err - 1.0).abs() < 1e-12);
        assert!((g.points[0].p_err - 0.05).abs() < 1e-12);
    }
}
