//! The engine cross-check behind `validate`: every analytic case on every engine, and the same
//! discharges on both engines compared within their statistical errors.

use super::analytic;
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

fn analytic_row(case: &str, expected: f64, rel: f64, measure: impl Fn(EngineKind) -> f64) -> Row {
    let measured: Vec<(f64, Option<f64>)> = ENGINES.iter().map(|&k| (measure(k), None)).collect();
    let pass = measured
        .iter()
        .all(|(m, _)| ((m - expected) / expected).abs() <= rel);
    Row {
        case: case.into(),
        analytic: Some(expected),
        measured,
        tolerance: format!("{} %", rel * 100.0),
        pass,
    }
}

/// The analytic cases of the reference engine's tests, on every engine.
pub fn analytic_rows() -> Vec<Row> {
    let law = protocol::engine_params(&Scenario::default(), 0.0).contact;
    let (e_dd, t_dd) = law
        .head_on(0.5)
        .expect("the paper's contact is underdamped");
    let (e_dw, t_dw) = law
        .head_on(1.0)
        .expect("the paper's contact is underdamped");
    let mut rows = Vec::new();
    for (dt, rel) in [(1e-5, 0.01), (1e-4, 0.06)] {
        let dd: Vec<_> = ENGINES
            .iter()
            .map(|&k| (k, analytic::head_on_disk_disk(k, dt)))
            .collect();
        let dw: Vec<_> = ENGINES
            .iter()
            .map(|&k| (k, analytic::head_on_disk_wall(k, dt)))
            .collect();
        let pick = |v: &Vec<(EngineKind, analytic::Collision)>, k: EngineKind| {
            *v.iter().find(|(e, _)| *e == k).map(|(_, c)| c).unwrap()
        };
        rows.push(analytic_row(
            &format!("disk–disk restitution, dt = {dt:e}"),
            e_dd,
            rel,
            |k| pick(&dd, k).restitution,
        ));
        rows.push(analytic_row(
            &format!("disk–disk contact time [sqrt(d/g)], dt = {dt:e}"),
            t_dd,
            rel,
            |k| pick(&dd, k).contact_time,
        ));
        rows.push(analytic_row(
            &format!("disk–wall restitution, dt = {dt:e}"),
            e_dw,
            rel,
            |k| pick(&dw, k).restitution,
        ));
        rows.push(analytic_row(
            &format!("disk–wall contact time [sqrt(d/g)], dt = {dt:e}"),
            t_dw,
            rel,
            |k| pick(&dw, k).contact_time,
        ));
    }
    for (v, mu) in [(1.0, 0.5), (2.0, 0.2)] {
        let runs: Vec<_> = ENGINES
            .iter()
            .map(|&k| (k, analytic::belt_start(k, v, mu, 1e-4)))
            .collect();
        let pick = |k: EngineKind| *runs.iter().find(|(e, _)| *e == k).map(|(_, r)| r).unwrap();
        rows.push(analytic_row(
            &format!("belt: time to v = {v}, mu = {mu} [sqrt(d/g)]"),
            v / mu,
            0.01,
            |k| pick(k).reach_time,
        ));
        rows.push(analytic_row(
            &format!("belt: stop distance v²/(2 mu g), v = {v}, mu = {mu} [d]"),
            v * v / (2.0 * mu),
            0.01,
            |k| pick(k).distance,
        ));
        let measured: Vec<_> = ENGINES
            .iter()
            .map(|&k| (pick(k).max_slip_after, None))
            .collect();
        let pass = measured.iter().all(|(m, _)| *m < 1e-6);
        rows.push(Row {
            case: format!("belt: slip once at belt speed, v = {v}, mu = {mu}"),
            analytic: Some(0.0),
            measured,
            tolerance: "< 1e-6".into(),
            pass,
        });
    }
    let omega0 = 6.0;
    let spins: Vec<_> = ENGINES
        .iter()
        .map(|&k| (k, analytic::spinning_disk_on_wall(k, omega0, 1e-4)))
        .collect();
    let pick = |k: EngineKind| *spins.iter().find(|(e, _)| *e == k).map(|(_, r)| r).unwrap();
    let measured: Vec<_> = ENGINES
        .iter()
        .map(|&k| (pick(k).max_friction_ratio, None))
        .collect();
    let pass = measured.iter().all(|(m, _)| *m <= 1.0 + 1e-6 && *m >= 0.98);
    rows.push(Row {
        case: "Coulomb cap: max |F_t| / (mu_p F_n) while sliding".into(),
        analytic: Some(1.0),
        measured,
        tolerance: "[0.98, 1]".into(),
        pass,
    });
    rows.push(analytic_row(
        "Coulomb cap: sliding acceleration mu_p mu g [g]",
        law.friction * 0.5,
        0.02,
        |k| pick(k).sliding_acceleration,
    ));
    rows.push(analytic_row(
        "Coulomb cap: rolling speed omega0 r / 3 [sqrt(d g)]",
        omega0 * 0.5 / 3.0,
        0.01,
        |k| pick(k).rolling_speed,
    ));
    rows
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
            let r = protocol::run(&discharge_scenario(disks, v, seed), kind, &mut |_| {})
                .expect("the cross-check discharge runs");
            let m = r.measurement;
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
        "run.max_exits=400".into(),
        format!("measure.transient_exits={}", (disks / 20).max(10)),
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
