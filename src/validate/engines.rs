//! The engine cross-check behind `validate`: every analytic case on every engine, and the same
//! discharges on both engines compared within their statistical errors.

use super::cases;
use crate::engine::EngineKind;
use crate::protocol;
use crate::scenario::Scenario;
use std::fmt::Write as _;

/// The engines compared, in table order.
pub const ENGINES: [EngineKind; 2] = [EngineKind::Reference, EngineKind::Rapier];

/// One row of the validation table.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: String,
    /// The analytic value, where there is one.
    pub analytic: Option<f64>,
    /// Per engine (in [`ENGINES`] order): the measured value and its error where statistical.
    pub measured: Vec<(f64, Option<f64>)>,
    pub tolerance: String,
    pub pass: bool,
}

/// The analytic cases ([`super::cases`]) on every engine: one row per case.
pub fn analytic_rows() -> Vec<Row> {
    let per_engine: Vec<Vec<cases::Checked>> = ENGINES.iter().map(|&k| cases::all(k)).collect();
    (0..per_engine[0].len())
        .map(|i| {
            let first = &per_engine[0][i];
            Row {
                case: first.case.clone(),
                analytic: Some(first.analytic),
                measured: per_engine.iter().map(|c| (c[i].measured, None)).collect(),
                tolerance: first.tolerance.to_string(),
                pass: per_engine.iter().all(|c| c[i].pass()),
            }
        })
        .collect()
}

/// The statistical cross-check: the same discharge on each engine with `seeds` seeds (run in
/// parallel); Q and P averaged over seeds and compared within three combined standard errors.
pub fn discharge_rows(disks: u32, seeds: u64, velocities: &[f64]) -> Vec<Row> {
    use rayon::prelude::*;
    let jobs: Vec<(f64, EngineKind, u64)> = velocities
        .iter()
        .flat_map(|&v| {
            ENGINES
                .iter()
                .flat_map(move |&k| (1..=seeds).map(move |seed| (v, k, seed)))
        })
        .collect();
    let results: Vec<((f64, EngineKind, u64), (f64, f64), (f64, f64))> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(v, kind, seed)| {
            let r = protocol::run(
                &discharge_scenario(disks, v, seed).settled_by(kind),
                kind,
                Default::default(),
            )
            .expect("the cross-check discharge runs");
            let m = r
                .measurement
                .expect("a discharge's record has its steady window");
            // The binomial error of P over the window's crossings.
            let p_err =
                (m.p_belt_velocity * (1.0 - m.p_belt_velocity) / m.window_crossings as f64).sqrt();
            (
                (v, kind, seed),
                (m.flow_rate, m.flow_rate_err),
                (m.p_belt_velocity, p_err),
            )
        })
        .collect();
    let mut rows = Vec::new();
    for &v in velocities {
        let per_engine = |pick: fn(
            &((f64, EngineKind, u64), (f64, f64), (f64, f64)),
        ) -> (f64, f64)|
         -> Vec<(f64, f64)> {
            ENGINES
                .iter()
                .map(|&k| {
                    crate::stats::mean_over_runs(
                        &results
                            .iter()
                            .filter(|r| r.0 .0 == v && r.0 .1 == k)
                            .map(pick)
                            .collect::<Vec<_>>(),
                    )
                })
                .collect()
        };
        for (what, m) in [
            ("Q [disks/sqrt(d/g)]", per_engine(|r| r.1)),
            ("P", per_engine(|r| r.2)),
        ] {
            let diff = m[0].0 - m[1].0;
            let sigma = (m[0].1.powi(2) + m[1].1.powi(2)).sqrt();
            // A floor of 0.01 absolute keeps a P that is exactly 0 on both engines comparable.
            let tol = 3.0 * sigma.max(0.01 / 3.0);
            rows.push(Row {
                case: format!(
                    "discharge N = {disks}, A = 8, mu = 0.5, v = {v}: {what}, {seeds} seeds"
                ),
                analytic: None,
                measured: m.iter().map(|&(a, e)| (a, Some(e))).collect(),
                tolerance: format!("3 sigma = {tol:.3}"),
                pass: diff.abs() <= tol,
            });
        }
    }
    rows
}

/// The cross-check discharge: the paper's system with `disks` disks. The window opens after
/// disks/20 crossings and closes at 400 crossings or when 100 disks remain, whichever is first
/// (100 is far above the dead zones of a 300-disk pile, which hold about 50 at L = 25, A = 8).
pub fn discharge_scenario(disks: u32, v: f64, seed: u64) -> Scenario {
    let sets = [
        format!("disks.count={disks}"),
        format!("belt.velocity={v}"),
        format!("seed={seed}"),
        "run.max_crossings=400".into(),
        format!("measure.transient_crossings={}", (disks / 20).max(10)),
        "measure.min_pile=100".into(),
        "measure.batches=8".into(),
    ];
    Scenario::from_json_str("{}", "validate", &sets).expect("the cross-check scenario is valid")
}

/// The table as Markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut o = String::from("| case | analytic | reference | rapier | tolerance | pass |\n| --- | --- | --- | --- | --- | --- |\n");
    for r in rows {
        let cell = |(v, e): (f64, Option<f64>)| match e {
            Some(e) => format!("{v:.4} ± {e:.4}"),
            None => format!("{v:.5}"),
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} |",
            r.case,
            r.analytic
                .map(|a| format!("{a:.5}"))
                .unwrap_or_else(|| "–".into()),
            cell(r.measured[0]),
            cell(r.measured[1]),
            r.tolerance,
            if r.pass { "yes" } else { "**NO**" }
        );
    }
    o
}

/// `validation/engines.md`: the command, its wall time [s], the table and the tally.
pub fn document(command: &str, seconds: f64, table: &str, passed: usize, total: usize) -> String {
    format!(
        "# Engine validation\n\nCommand: `{command}` ({seconds:.0} s wall on this machine).\n\
         Analytic values from docs/model.md; the discharge rows compare the means over seeds of the two \
         engines within three combined standard errors (the spread between seeds, floored by the \
         runs' own batch-means errors).\n\n{table}\n{passed} of {total} cases pass.\n"
    )
}
