//! The analysis of avalanche sweeps (`run.mode = "avalanches"`): per point the sizes and the
//! summary's `avalanches` object, per belt velocity the mean size against the aperture with the
//! two laws of the silo literature fitted:
//! - a divergence at a critical width, <s> = C (A_c - A)^-γ (Zuriguel et al., PRE 71, 051303,
//!   2005);
//! - an exponential growth in A^2, <s> = C exp(b A^2) (Janda et al., EPL 84, 44002, 2008; Thomas
//!   and Durian, PRL 114, 178001, 2015: no critical width).

use crate::compute::arch::Arch;
use crate::compute::avalanches::{self, AvalancheSummary, Cause};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One point of an avalanche sweep.
#[derive(Clone, Debug)]
pub struct AvalanchePoint {
    /// Aperture [d], belt velocity [sqrt(d g)], belt friction.
    pub aperture: f64,
    pub velocity: f64,
    pub friction: f64,
    pub engine: String,
    /// The sweep's point label (its grid values).
    pub label: String,
    /// Why the run stopped (`avalanches`, `arrested`, `max_time`).
    pub stop: String,
    /// The discharge's simulated time [sqrt(d/g)], openings, clogs and perturbations included.
    pub discharge_time: f64,
    pub summary: AvalancheSummary,
    /// The sizes of the avalanches after a perturbation [disks], from the point's
    /// `avalanches.csv` (empty when the file is missing).
    pub sizes: Vec<u64>,
    /// Its `avalanches.csv`, as read.
    pub csv: Option<String>,
    /// The point's scenario, as its summary holds it.
    pub scenario: Option<crate::scenario::Scenario>,
}

/// The avalanches CSV of line `index` of the results file `file`: `avalanches/point-INDEX.csv`
/// beside it.
fn csv_path(file: &Path, index: u64) -> PathBuf {
    let dir = file.parent().unwrap_or(Path::new("."));
    crate::sweep::results::avalanches_path(dir, index as usize)
}

/// The sizes after a perturbation in an `avalanches.csv` text.
pub fn sizes_of_csv(text: &str) -> Result<Vec<u64>, String> {
    Ok(avalanches::parse_csv(text)?
        .into_iter()
        .filter(|a| a.cause != Cause::Opening)
        .map(|a| a.size)
        .collect())
}

/// The arches of an `avalanches.csv` text, with the size of the avalanche each ended (rows
/// without an arch are left out).
pub fn arches_of_csv(text: &str) -> Result<Vec<(u64, Arch)>, String> {
    Ok(avalanches::parse_csv(text)?
        .into_iter()
        .filter_map(|a| Some((a.size, a.arch?)))
        .collect())
}

/// `analyze --avalanches`: the report on stdout and as DIR/avalanches.md.
pub fn write_report(points: &[AvalanchePoint], dir: &Path) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join("avalanches.md");
    crate::files::write_atomic(&path, report(points).as_bytes())?;
    Ok(path)
}

/// The avalanche points of the results files `files` (lines without an `avalanches` object are
/// left out).
pub fn read_points(files: &[PathBuf]) -> anyhow::Result<Vec<AvalanchePoint>> {
    let mut points = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(file)
            .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", file.display()))?;
        for (n, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let v: Value = serde_json::from_str(line)
                .map_err(|e| anyhow::anyhow!("{} line {}: {e}", file.display(), n + 1))?;
            let s = &v["summary"];
            let Some(av) = s.get("avalanches") else {
                continue;
            };
            let summary: AvalancheSummary = serde_json::from_value(av.clone()).map_err(|e| {
                anyhow::anyhow!("{} line {}: avalanches: {e}", file.display(), n + 1)
            })?;
            let index = v["index"].as_u64().unwrap_or(0);
            let csv = std::fs::read_to_string(csv_path(file, index)).ok();
            let sizes = match &csv {
                Some(t) => sizes_of_csv(t)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", csv_path(file, index).display()))?,
                None => Vec::new(),
            };
            points.push(AvalanchePoint {
                aperture: s["aperture"].as_f64().unwrap_or(f64::NAN),
                velocity: s["belt_velocity"].as_f64().unwrap_or(f64::NAN),
                friction: s["belt_friction"].as_f64().unwrap_or(f64::NAN),
                engine: s["engine"].as_str().unwrap_or("?").to_string(),
                label: v["point"].to_string(),
                stop: s["stop"].as_str().unwrap_or("?").to_string(),
                discharge_time: s["discharge_time"].as_f64().unwrap_or(f64::NAN),
                summary,
                sizes,
                csv,
                scenario: serde_json::from_value(s["scenario"].clone()).ok(),
            });
        }
    }
    Ok(points)
}

/// (A [d], <s> [disks], its error [disks]) of the points of one belt velocity.
pub type MeanSizes = Vec<(f64, f64, f64)>;

/// A fitted law of <s>(A).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawFit {
    /// Critical-width law: C, A_c [d], γ; exponential law: C, b [1/d^2] (A_c = NaN).
    pub c: f64,
    pub a_c: f64,
    pub exponent: f64,
    /// The exponent's standard error (at the best A_c for the critical-width law).
    pub exponent_err: f64,
    /// The critical-width law's A_c within chi2_min + 1 [d]: (lowest, highest), the highest
    /// None when that range reaches the end of the scan (A_c not bounded above by the data).
    pub a_c_range: Option<(f64, Option<f64>)>,
    /// Weighted sum of squared residuals of ln <s>, and the points fitted.
    pub chi2: f64,
    pub n: usize,
}

/// Weighted least squares of y = p + q x with weights 1/σ²: (p, q, σ_q, chi2).
fn line_fit(x: &[f64], y: &[f64], w: &[f64]) -> Option<(f64, f64, f64, f64)> {
    let sw: f64 = w.iter().sum();
    let mx = x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let my = y.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let sxx: f64 = x.iter().zip(w).map(|(a, b)| b * (a - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x
        .iter()
        .zip(y)
        .zip(w)
        .map(|((a, c), b)| b * (a - mx) * (c - my))
        .sum();
    let q = sxy / sxx;
    let p = my - q * mx;
    let chi2 = x
        .iter()
        .zip(y)
        .zip(w)
        .map(|((a, c), b)| b * (c - p - q * a).powi(2))
        .sum();
    Some((p, q, sxx.sqrt().recip(), chi2))
}

/// (A, ln <s>, weight 1/σ²_ln) of the points with a mean and an error.
fn log_points(points: &[(f64, f64, f64)]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let ok: Vec<&(f64, f64, f64)> = points.iter().filter(|p| p.1 > 0.0 && p.2 > 0.0).collect();
    (
        ok.iter().map(|p| p.0).collect(),
        ok.iter().map(|p| p.1.ln()).collect(),
        ok.iter().map(|p| (p.1 / p.2).powi(2)).collect(),
    )
}

/// <s> = C exp(b A^2) fitted to (A, <s>, σ) by weighted least squares on ln <s>.
pub fn fit_exponential(points: &[(f64, f64, f64)]) -> Option<LawFit> {
    let (a, y, w) = log_points(points);
    let a2: Vec<f64> = a.iter().map(|x| x * x).collect();
    let (p, q, q_err, chi2) = line_fit(&a2, &y, &w)?;
    Some(LawFit {
        c: p.exp(),
        a_c: f64::NAN,
        exponent: q,
        exponent_err: q_err,
        a_c_range: None,
        chi2,
        n: a.len(),
    })
}

/// <s> = C (A_c - A)^-γ fitted to (A, <s>, σ): for each A_c on a grid above the widest aperture
/// a weighted line of ln <s> against ln(A_c - A), the A_c of least chi2 kept, and the range of
/// A_c within chi2_min + 1. Needs 3 points.
pub fn fit_critical(points: &[(f64, f64, f64)]) -> Option<LawFit> {
    let (a, y, w) = log_points(points);
    if a.len() < 3 {
        return None;
    }
    let a_max = a.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    // A_c from just above the widest point to 20 d beyond it, in steps of 1e-3 d.
    const STEPS: usize = 20_000;
    let scan: Vec<(f64, (f64, f64, f64, f64))> = (1..=STEPS)
        .filter_map(|k| {
            let a_c = a_max + 1e-3 * k as f64;
            let x: Vec<f64> = a.iter().map(|v| (a_c - v).ln()).collect();
            line_fit(&x, &y, &w).map(|f| (a_c, f))
        })
        .collect();
    let &(a_c, (p, q, q_err, chi2)) = scan.iter().min_by(|l, r| l.1 .3.total_cmp(&r.1 .3))?;
    // The profile of chi2 over A_c: the range within chi2_min + 1 is its 1-sigma interval.
    let within: Vec<f64> = scan
        .iter()
        .filter(|(_, f)| f.3 <= chi2 + 1.0)
        .map(|(x, _)| *x)
        .collect();
    let lo = within.first().copied().unwrap_or(a_c);
    let hi = within.last().copied().unwrap_or(a_c);
    let open = scan.last().is_some_and(|(x, _)| hi >= *x);
    Some(LawFit {
        c: p.exp(),
        a_c,
        exponent: -q,
        exponent_err: q_err,
        a_c_range: Some((lo, (!open).then_some(hi))),
        chi2,
        n: a.len(),
    })
}

/// The table of the points (A, v, engine, K, <s> ± err, λ, p, arch disks) and the fits per v,
/// as Markdown.
pub fn report(points: &[AvalanchePoint]) -> String {
    let mut o = String::from(
        "| A [d] | v [sqrt(d g)] | engine | stop | K | <s> [disks] | std s [disks] | λ [1/disk] | p [1/disk] | corr(s_k, s_k+1) | arch disks | T / K [sqrt(d/g)] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let f = |x: Option<f64>, d: usize| x.map_or("–".into(), |v| format!("{v:.d$}"));
    for p in points {
        let s = &p.summary;
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} ± {} | {} | {} ± {} | {} | {} | {} | {} |",
            p.aperture,
            p.velocity,
            p.engine,
            p.stop,
            s.count,
            f(s.mean_size, 1),
            f(s.mean_size_err, 1),
            f(s.std_size, 1),
            f(s.tail_rate, 4),
            f(s.tail_rate_err, 4),
            f(s.clog_probability, 4),
            f(s.size_correlation, 2),
            f(s.mean_arch_disks, 2),
            f((s.count > 0).then(|| p.discharge_time / s.count as f64), 0)
        );
    }
    o.push_str(&comparisons(points));
    for (v, series) in by_velocity(points) {
        let _ = writeln!(o, "\nv = {v} sqrt(d g):");
        match fit_critical(&series) {
            Some(c) => {
                let range = match c.a_c_range {
                    Some((lo, Some(hi))) => format!("{lo:.2} to {hi:.2} d"),
                    Some((lo, None)) => format!("above {lo:.2} d, not bounded by the points"),
                    None => "–".into(),
                };
                let _ = writeln!(
                    o,
                    "  <s> = C (A_c - A)^-γ: C = {:.3}, A_c = {:.3} d (chi2_min + 1: {range}), γ = {:.2} ± {:.2}, chi2 = {:.2} over {} points",
                    c.c, c.a_c, c.exponent, c.exponent_err, c.chi2, c.n
                );
            }
            None => o.push_str("  <s> = C (A_c - A)^-γ: fewer than 3 points\n"),
        }
        if let Some(e) = fit_exponential(&series) {
            let _ = writeln!(
                o,
                "  <s> = C exp(b A^2): C = {:.3}, b = {:.4} ± {:.4} per d^2, chi2 = {:.2} over {} points",
                e.c, e.exponent, e.exponent_err, e.chi2, e.n
            );
        }
    }
    o
}

/// How point `p` was run: its engine and its perturbation with the perturbation's strength.
fn setup(p: &AvalanchePoint) -> String {
    use crate::protocol::clogging::Perturbation;
    let how = p.scenario.as_ref().map(|s| match s.clogging.perturbation {
        Perturbation::Jet => format!("jet {} m sqrt(g d)", s.clogging.jet_impulse),
        Perturbation::Reversal => format!("reversal {} sqrt(d/g)", s.clogging.reversal_time),
    });
    format!("{}, {}", p.engine, how.unwrap_or_else(|| "?".into()))
}

/// The points run at one (A, v, μ) in several ways (engines, perturbations), each against the
/// first: the difference of the means over its error, and the two-sample Kolmogorov-Smirnov
/// test of the sizes, as Markdown (empty when no two points share an (A, v, μ)).
pub fn comparisons(points: &[AvalanchePoint]) -> String {
    let mut groups: Vec<Vec<&AvalanchePoint>> = Vec::new();
    for p in points.iter().filter(|p| !p.sizes.is_empty()) {
        let key = |q: &AvalanchePoint| (q.aperture, q.velocity, q.friction);
        match groups.iter_mut().find(|g| key(g[0]) == key(p)) {
            Some(g) => g.push(p),
            None => groups.push(vec![p]),
        }
    }
    let mut o = String::new();
    for g in groups.iter().filter(|g| g.len() > 1) {
        let first = g[0];
        for other in &g[1..] {
            let (a, b) = (&first.summary, &other.summary);
            let z = match (a.mean_size, a.mean_size_err, b.mean_size, b.mean_size_err) {
                (Some(m1), Some(e1), Some(m2), Some(e2)) if e1.hypot(e2) > 0.0 => {
                    format!("{:.2}", (m2 - m1) / e1.hypot(e2))
                }
                _ => "–".into(),
            };
            let as_f = |s: &[u64]| s.iter().map(|&x| x as f64).collect::<Vec<_>>();
            let ks = super::two_sample::ks(&as_f(&first.sizes), &as_f(&other.sizes));
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {} | {} |",
                first.aperture,
                first.velocity,
                setup(first),
                setup(other),
                z,
                ks.map_or("–".into(), |k| format!("{:.3}", k.d)),
                ks.map_or("–".into(), |k| format!("{:.3}", k.p)),
            );
        }
    }
    if o.is_empty() {
        return o;
    }
    format!(
        "\nPoints at one (A, v) run in two ways: the difference of the means over its combined error, and the two-sample Kolmogorov-Smirnov test of the sizes (p: the chance of a D this large from one distribution).\n\n| A [d] | v [sqrt(d g)] | against | run | (<s>_2 - <s>_1) / σ | KS D | KS p |\n|---|---|---|---|---|---|---|\n{o}"
    )
}

/// The series of <s>(A), (A, <s>, σ) per belt velocity, sorted by A: at each (A, v) the first
/// point given (the files' order), so the ways of running it that `comparisons` shows later do
/// not count twice.
pub fn by_velocity(points: &[AvalanchePoint]) -> Vec<(f64, MeanSizes)> {
    let mut out: Vec<(f64, MeanSizes)> = Vec::new();
    for p in points {
        let (Some(m), Some(e)) = (p.summary.mean_size, p.summary.mean_size_err) else {
            continue;
        };
        match out.iter_mut().find(|(v, _)| *v == p.velocity) {
            // The other ways of running a point (`comparisons`) are not more points of the law.
            Some((_, s)) if s.iter().any(|q| q.0 == p.aperture) => {}
            Some((_, s)) => s.push((p.aperture, m, e)),
            None => out.push((p.velocity, vec![(p.aperture, m, e)])),
        }
    }
    for (_, s) in &mut out {
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::samples::{geometric, jet_avalanches, normals};

    #[test]
    fn both_laws_are_recovered_from_exact_points() {
        let a = [3.0, 3.5, 4.0, 4.5, 5.0, 5.5];
        // 5 % errors on exact values of each law.
        let crit: Vec<(f64, f64, f64)> = a
            .iter()
            .map(|&x| {
                let s = 2.0 * (7.0f64 - x).powf(-3.5) * 1e3;
                (x, s, 0.05 * s)
            })
            .collect();
        let c = fit_critical(&crit).unwrap();
        assert!(
            (c.a_c - 7.0).abs() < 2e-3 && (c.exponent - 3.5).abs() < 1e-2,
            "{c:?}"
        );
        let expo: Vec<(f64, f64, f64)> = a
            .iter()
            .map(|&x| {
                let s = 0.7 * (0.25 * x * x).exp();
                (x, s, 0.05 * s)
            })
            .collect();
        let e = fit_exponential(&expo).unwrap();
        assert!(
            (e.exponent - 0.25).abs() < 1e-9 && (e.c - 0.7).abs() < 1e-9,
            "{e:?}"
        );
    }

    /// The errors the fits state are the scatter of their estimates: over many draws of 5 %
    /// noise on exact points, b's spread is the stated σ_b (to the 5 % a spread of 400 draws
    /// carries, within 3 of them), and the chi2_min + 1 range holds the true A_c in about 68 % of
    /// the draws (the binomial spread of 300 draws is 2.7 %; 4 of them allowed).
    #[test]
    fn the_fits_errors_match_the_scatter_of_noisy_points() {
        let a = [3.0, 3.5, 4.0, 4.5, 5.0, 5.5];
        let mut z = normals(11);
        let draw = |law: &dyn Fn(f64) -> f64, z: &mut dyn FnMut() -> f64| -> Vec<(f64, f64, f64)> {
            a.iter()
                .map(|&x| {
                    let s = law(x);
                    (x, s * (0.05 * z()).exp(), 0.05 * s)
                })
                .collect()
        };
        let expo = |x: f64| 0.7 * (0.25 * x * x).exp();
        let fits: Vec<LawFit> = (0..400)
            .map(|_| fit_exponential(&draw(&expo, &mut z)).unwrap())
            .collect();
        let mean = fits.iter().map(|f| f.exponent).sum::<f64>() / fits.len() as f64;
        let spread = (fits
            .iter()
            .map(|f| (f.exponent - mean).powi(2))
            .sum::<f64>()
            / (fits.len() - 1) as f64)
            .sqrt();
        let stated = fits[0].exponent_err;
        assert!(
            (spread / stated - 1.0).abs() < 0.15,
            "spread {spread}, stated {stated}"
        );
        let crit = |x: f64| 2e3 * (7.0f64 - x).powf(-3.5);
        let draws = 300;
        let covered = (0..draws)
            .filter(|_| {
                let c = fit_critical(&draw(&crit, &mut z)).unwrap();
                let (lo, hi) = c.a_c_range.unwrap();
                lo <= 7.0 && hi.is_none_or(|hi| 7.0 <= hi)
            })
            .count() as f64
            / draws as f64;
        assert!(
            (covered - 0.683).abs() < 4.0 * 0.027,
            "A_c covered in {covered} of the draws"
        );
    }

    /// A point at A = 4 d, v = 1 sqrt(d g) on `engine` with the given sizes after a jet.
    fn point(engine: &str, sizes: &[u64]) -> AvalanchePoint {
        AvalanchePoint {
            aperture: 4.0,
            velocity: 1.0,
            friction: 0.5,
            engine: engine.into(),
            label: String::new(),
            stop: "avalanches".into(),
            discharge_time: 100.0,
            summary: avalanches::summarize(&jet_avalanches(sizes)),
            sizes: sizes.to_vec(),
            csv: None,
            scenario: None,
        }
    }

    /// A second way of running a point is compared with the first, not fitted as one more
    /// point: the same sizes are no distance apart, sizes of twice the mean are told apart.
    #[test]
    fn two_ways_of_running_one_point_are_compared_not_fitted_twice() {
        let base = geometric(1.0 / 20.0, 200, 7);
        let points = [
            point("reference", &base),
            point("rapier", &base),
            point("reference", &geometric(1.0 / 40.0, 200, 8)),
        ];
        let series = by_velocity(&points);
        assert_eq!(series.len(), 1);
        assert_eq!(series[0].1.len(), 1, "one point per (A, v): {series:?}");
        let table = comparisons(&points);
        let rows: Vec<Vec<&str>> = table
            .lines()
            .filter(|l| l.starts_with("| 4 |"))
            .map(|l| l.split('|').map(str::trim).collect())
            .collect();
        assert_eq!(rows.len(), 2, "{table}");
        // Columns: "", A, v, against, run, z, D, p.
        assert_eq!(
            (rows[0][5], rows[0][6], rows[0][7]),
            ("0.00", "0.000", "1.000")
        );
        let z: f64 = rows[1][5].parse().unwrap();
        let p: f64 = rows[1][7].parse().unwrap();
        assert!(z > 3.0 && p < 0.01, "{table}");
    }

    #[test]
    fn the_sizes_of_an_avalanches_csv_leave_out_the_opening() {
        use crate::compute::avalanches::{csv, Avalanche};
        let a = |cause, size| Avalanche {
            cause,
            size,
            t_start: 1.0,
            t_clog: 2.0,
            retries: 0,
            arch: None,
        };
        let text = csv(&[a(Cause::Opening, 40), a(Cause::Jet, 3), a(Cause::Jet, 7)]);
        assert_eq!(sizes_of_csv(&text).unwrap(), vec![3, 7]);
        assert!(sizes_of_csv("index,cause\n0,jet\n").is_err());
    }

    #[test]
    fn the_arches_of_a_written_csv_read_back() {
        use crate::compute::arch::ArchDisk;
        use crate::compute::avalanches::{csv, Avalanche};
        let arch = Arch {
            disks: vec![
                ArchDisk {
                    id: 3,
                    x: -1.5,
                    y: 0.5,
                    r: 0.5,
                },
                ArchDisk {
                    id: 9,
                    x: 0.1,
                    y: 1.25,
                    r: 0.5,
                },
            ],
            span: 3.0,
            height: 1.25,
        };
        let a = |arch| Avalanche {
            cause: Cause::Jet,
            size: 4,
            t_start: 1.0,
            t_clog: 2.0,
            retries: 0,
            arch,
        };
        let text = csv(&[a(Some(arch.clone())), a(None)]);
        assert_eq!(arches_of_csv(&text).unwrap(), vec![(4, arch)]);
    }
}
