//! LAMMPS against our engines: the same scenario (spring-free belt, `belt.shear_spring = false`,
//! the one law all three can run) exported to a deck, run by the system's `lmp`, imported, and
//! compared with the reference and rapier engines within the statistical errors.

use crate::compute::sensor::FlowMeasurement;
use crate::engine::EngineKind;
use crate::lammps::{self, LammpsError};
use crate::protocol;
use crate::scenario::Scenario;
use std::fmt::Write as _;
use std::path::Path;

/// The engines of the comparison, in table order.
pub const COLUMNS: [&str; 3] = ["reference", "rapier", "lammps"];

/// The comparison scenario: [`super::engines::discharge_scenario`] with the spring-free belt.
pub fn scenario(disks: u32, v: f64, seed: u64) -> Scenario {
    let mut s = super::engines::discharge_scenario(disks, v, seed);
    s.belt.shear_spring = false;
    s.validate()
        .expect("the LAMMPS comparison scenario is valid");
    s
}

/// Exports `s` into `dir`, runs it with LAMMPS on `procs` processes and imports it.
pub fn run_lammps(
    s: &Scenario,
    dir: &Path,
    procs: usize,
) -> Result<lammps::import::Imported, LammpsError> {
    lammps::deck::export(s, dir)?;
    lammps::run_deck(dir, procs)?;
    lammps::import::import(dir)
}

/// Q ± err and P ± err (binomial over the window's crossings) of one run.
pub fn q_and_p(m: &FlowMeasurement) -> ((f64, f64), (f64, f64)) {
    let p = m.p_belt_velocity;
    let p_err = (p * (1.0 - p) / m.window_crossings.max(1) as f64).sqrt();
    ((m.flow_rate, m.flow_rate_err), (p, p_err))
}

/// One row: a quantity per engine (mean over seeds ± error) and the verdict.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: String,
    pub measured: Vec<(f64, f64)>,
    pub tolerance: String,
    pub pass: bool,
}

/// Runs every (v, seed) on the three engines (two at a time: the machine's cores) and compares
/// LAMMPS with each of ours within three combined standard errors of the means over seeds
/// ([`crate::stats::mean_over_runs`]: the seeds' spread, floored by the runs' own errors).
/// Returns an error if LAMMPS cannot be found or fails.
pub fn rows(
    disks: u32,
    seeds: u64,
    velocities: &[f64],
    work: &Path,
) -> Result<Vec<Row>, LammpsError> {
    use rayon::prelude::*;
    if lammps::find_lmp().is_none() {
        return Err(LammpsError::NotFound);
    }
    let jobs: Vec<(f64, usize, u64)> = velocities
        .iter()
        .flat_map(|&v| (0..3).flat_map(move |e| (1..=seeds).map(move |seed| (v, e, seed))))
        .collect();
    let results: Vec<Result<((f64, usize, u64), FlowMeasurement), LammpsError>> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(v, e, seed)| {
            let s = scenario(disks, v, seed);
            let m = match e {
                0 | 1 => {
                    let kind = if e == 0 {
                        EngineKind::Reference
                    } else {
                        EngineKind::Rapier
                    };
                    protocol::run(&s.settled_by(kind), kind, Default::default())
                        .map_err(|err| {
                            LammpsError::Import(format!("{} engine: {err}", kind.name()))
                        })?
                        .measurement
                }
                _ => {
                    run_lammps(&s, &work.join(format!("n{disks}-v{v}-s{seed}")), 1)?
                        .record
                        .measurement
                }
            };
            let m =
                m.ok_or_else(|| LammpsError::Import("a discharge without a steady window".into()))?;
            Ok(((v, e, seed), m))
        })
        .collect();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut out = Vec::new();
    for &v in velocities {
        for (what, pick) in [("Q [disks/sqrt(d/g)]", 0usize), ("P", 1usize)] {
            let m: Vec<(f64, f64)> = (0..3)
                .map(|e| {
                    let runs: Vec<(f64, f64)> = results
                        .iter()
                        .filter(|r| r.0 .0 == v && r.0 .1 == e)
                        .map(|r| {
                            let (q, p) = q_and_p(&r.1);
                            if pick == 0 {
                                q
                            } else {
                                p
                            }
                        })
                        .collect();
                    crate::stats::mean_over_runs(&runs)
                })
                .collect();
            let mut pass = true;
            let mut tols = Vec::new();
            for ours in 0..2 {
                let sigma = (m[ours].1.powi(2) + m[2].1.powi(2)).sqrt();
                // As in the engines' cross-check: a floor of 0.01 keeps a P of 0 comparable.
                let tol = 3.0 * sigma.max(0.01 / 3.0);
                pass &= (m[ours].0 - m[2].0).abs() <= tol;
                tols.push(format!("{tol:.3}"));
            }
            out.push(Row {
                case: format!(
                    "N = {disks}, A = 8, mu = 0.5, v = {v}, shear_spring = false: {what}, {seeds} seeds"
                ),
                measured: m,
                tolerance: format!("3 sigma = {} (ref, rapier vs LAMMPS)", tols.join(", ")),
                pass,
            });
        }
    }
    Ok(out)
}

/// The table as Markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut o = String::from(
        "| case | reference | rapier | LAMMPS | tolerance | pass |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for r in rows {
        let c = |k: usize| format!("{:.4} ± {:.4}", r.measured[k].0, r.measured[k].1);
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} |",
            r.case,
            c(0),
            c(1),
            c(2),
            r.tolerance,
            if r.pass { "yes" } else { "**NO**" }
        );
    }
    o
}

/// The LAMMPS comparison's size: small, because LAMMPS pays for the belt's atom-style variables
/// on every step (see validation/lammps/REPORT.md).
const LAMMPS_DISKS: u32 = 300;
const LAMMPS_SEEDS: u64 = 3;

/// The LAMMPS rows of `validate` as Markdown with (cases, failed), or why they were skipped.
pub fn section() -> anyhow::Result<(String, usize, usize)> {
    if crate::lammps::find_lmp().is_none() {
        let msg = "LAMMPS comparison skipped: no LAMMPS binary (set BELTSIM_LMP, or install lmp: apt-get install lammps)";
        eprintln!("{msg}");
        return Ok((format!("{msg}\n"), 0, 0));
    }
    eprintln!(
        "LAMMPS against both engines: N = {LAMMPS_DISKS}, {LAMMPS_SEEDS} seeds, v = 0.5 and 6 sqrt(d g), belt.shear_spring = false ..."
    );
    let work = std::env::temp_dir().join(format!("beltsim-validate-lammps-{}", std::process::id()));
    let rows = rows(LAMMPS_DISKS, LAMMPS_SEEDS, &[0.5, 6.0], &work)?;
    let _ = std::fs::remove_dir_all(&work);
    let failed = rows.iter().filter(|r| !r.pass).count();
    Ok((markdown(&rows), rows.len(), failed))
}

/// The restitution LAMMPS gives for the head-on collision of
/// [`crate::validate::analytic::head_on_disks_from`] (radii [d], start gap [d], `law`, `dt`),
/// run in `dir`: the same contact integrated by an established code, for the cases where the
/// discrete restitution at a finite step lies outside the analytic value's tolerance.
pub fn head_on_disks(
    law: &crate::physics::ContactLaw,
    radii: [f64; 2],
    gap: f64,
    dt: f64,
    dir: &Path,
) -> Result<f64, LammpsError> {
    std::fs::create_dir_all(dir).map_err(|e| LammpsError::Io {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    lammps::deck::export_head_on(law, radii, gap, dt, dir)?;
    lammps::run_deck(dir, 1)?;
    let log_path = dir.join(lammps::deck::LOG);
    let log = std::fs::read_to_string(&log_path).map_err(|e| LammpsError::Io {
        path: log_path.clone(),
        reason: e.to_string(),
    })?;
    let line = log
        .lines()
        .find_map(|l| l.strip_prefix("HEAD_ON "))
        .ok_or_else(|| LammpsError::Import(format!("{}: no HEAD_ON line", log_path.display())))?;
    let v: Vec<f64> = line
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .map_err(|e| {
            LammpsError::Import(format!(
                "{}: HEAD_ON line {line:?}: {e}",
                log_path.display()
            ))
        })?;
    match v[..] {
        // Closing speed 2 before; after, disk 2 moves away from disk 1 at v2 - v1.
        [v1, v2] => Ok((v2 - v1) / 2.0),
        _ => Err(LammpsError::Import(format!(
            "{}: HEAD_ON line {line:?} does not hold two velocities",
            log_path.display()
        ))),
    }
}
