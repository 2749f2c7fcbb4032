//! The geometry cross-check behind `validate`: a non-flat geometry (two outlets, `double`) on
//! both engines, Q of each outlet compared within three combined standard errors.

use super::engines::{Row, ENGINES};
use crate::protocol;
use crate::scenario::Scenario;

/// The cross-check scenario: `double` with two 5 d apertures 6 d apart, `disks` disks at belt
/// velocity `v`; the window opens after disks/20 crossings and closes when a third remain.
pub fn double_scenario(disks: u32, v: f64, seed: u64) -> Scenario {
    let sets = [
        "barrier.kind=double".to_string(),
        "barrier.aperture=5".into(),
        "barrier.gap=6".into(),
        format!("disks.count={disks}"),
        format!("belt.velocity={v}"),
        format!("seed={seed}"),
        "run.max_crossings=null".into(),
        format!("measure.transient_crossings={}", (disks / 20).max(10)),
        format!("measure.min_pile={}", disks / 3),
        "measure.batches=8".into(),
    ];
    Scenario::from_json_str("{}", "validate", &sets).expect("the double-outlet scenario is valid")
}

/// One row per outlet: Q through it on each engine (mean over `seeds` seeds), compared within
/// three combined standard errors.
pub fn outlet_rows(disks: u32, seeds: u64, v: f64) -> Vec<Row> {
    use rayon::prelude::*;
    let jobs: Vec<_> = ENGINES
        .iter()
        .flat_map(|&k| (1..=seeds).map(move |seed| (k, seed)))
        .collect();
    let results: Vec<_> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(kind, seed)| {
            let s = double_scenario(disks, v, seed).settled_by(kind);
            let r = protocol::run(&s, kind, Default::default())
                .expect("the double-outlet discharge runs");
            (
                kind,
                r.measurement
                    .expect("a discharge's record has its steady window")
                    .per_outlet,
            )
        })
        .collect();
    let names = double_scenario(disks, v, 1).geometry().outlets;
    names
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let m: Vec<(f64, f64)> = ENGINES
                .iter()
                .map(|&kind| {
                    let x: Vec<(f64, f64)> = results
                        .iter()
                        .filter(|r| r.0 == kind)
                        .map(|r| {
                            r.1.get(k)
                                .map_or((0.0, 0.0), |f| (f.flow_rate, f.flow_rate_err))
                        })
                        .collect();
                    crate::stats::mean_over_runs(&x)
                })
                .collect();
            let sigma = (m[0].1.powi(2) + m[1].1.powi(2)).sqrt();
            let tol = 3.0 * sigma;
            Row {
                case: format!(
                    "double outlet (A = 5, gap 6), N = {disks}, v = {v}: Q through \"{}\" [disks/sqrt(d/g)], {seeds} seeds",
                    e.name
                ),
                analytic: None,
                measured: m.iter().map(|&(a, e)| (a, Some(e))).collect(),
                tolerance: format!("3 sigma = {tol:.3}"),
                pass: (m[0].0 - m[1].0).abs() <= tol,
            }
        })
        .collect()
}
