//! Analysis of sweep results: the paper's regimes per (A, mu) and its fits across them.
//!
//! - [`results`]: reading the JSON-lines results files;
//! - [`series`]: grouping into Q(v), P(v) per (A, mu), seeds averaged;
//! - [`regimes`]: per series, v_c, the low-v slope, the plateau Q_sat, P at low v (the criteria
//!   are documented there);
//! - [`fits`]: least squares and Levenberg-Marquardt with nalgebra;
//! - [`report`]: the analysis as a text table;
//! - [`avalanches`]: the avalanche sweeps' table, the silo laws fitted to <s>(A);
//! - [`two_sample`]: the two-sample Kolmogorov-Smirnov test of two size distributions;
//! - [`global`]: the Beverloo fit, the free-exponent fit, the v_c fit, the slope spread over mu,
//!   each beside the paper's value.
//!
//! Units: d = m = g = 1; Q in disks per sqrt(d/g), v in sqrt(d g), A in d.

pub mod avalanches;
pub mod fits;
pub mod global;
pub mod paper;
pub mod regimes;
pub mod report;
pub mod results;
pub mod series;
pub mod two_sample;

use serde::Serialize;

/// The criteria, in words, as written into fits.json.
#[derive(Clone, Debug, Serialize)]
pub struct Criteria {
    pub averaging: &'static str,
    pub v_c: &'static str,
    pub low_v: &'static str,
    pub plateau: &'static str,
    pub errors: &'static str,
}

pub const CRITERIA: Criteria = Criteria {
    averaging: "points with the same (A, mu, v) and different seeds: mean, and standard error s/sqrt(n) from the spread, but not below the propagated run errors sqrt(sum err_i^2)/n (one seed: the run's flow_rate_err; P's error binomial sqrt(P(1-P)/window_exits))",
    v_c: "the first v with P = 0 (v0); v_c = zero of the straight line through the last two points with P > 0, clamped to [last P > 0 point, v0]; one P > 0 point before it: v_c = v0; P = 0 everywhere or P > 0 everywhere: v_c unknown",
    low_v: "v <= 0.1 v_c; slope = weighted least-squares line through the origin; P_low = weighted mean of P there. Unmeasured v_c: 1.3 sqrt(mu A) (the paper's Eq. 3), at least the largest v if P > 0 everywhere",
    plateau: "v >= max(2 v_c, 4): Q_sat = weighted mean of Q; none there: the fastest point alone if v >= max(v_c, 3)",
    errors: "weighted fits (1/sigma^2) when every point has an error > 0; covariance (J^T W J)^-1 scaled up by chi2/dof when that exceeds 1; otherwise unweighted, covariance from the residuals",
};

/// Units of the quantities in fits.json.
#[derive(Clone, Debug, Serialize)]
pub struct Units {
    pub aperture: &'static str,
    pub velocity: &'static str,
    pub flow_rate: &'static str,
    pub slope: &'static str,
}

pub const UNITS: Units = Units {
    aperture: "d",
    velocity: "sqrt(d g)",
    flow_rate: "disks per sqrt(d/g)",
    slope: "disks per d (Q / v)",
};

/// The whole analysis (what fits.json holds).
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    pub units: Units,
    pub criteria: Criteria,
    pub inputs: Vec<String>,
    pub runs: usize,
    pub warnings: Vec<String>,
    pub groups: Vec<regimes::GroupAnalysis>,
    pub fits: global::GlobalFits,
}

/// Analyses the records of one or several results files.
pub fn analyze(records: &[results::Record], inputs: Vec<String>) -> Analysis {
    let (series, warnings) = series::group(records);
    let groups: Vec<regimes::GroupAnalysis> = series.iter().map(regimes::analyze_series).collect();
    let fits = global::global_fits(&groups);
    Analysis {
        units: UNITS,
        criteria: CRITERIA,
        inputs,
        runs: records.len(),
        warnings,
        groups,
        fits,
    }
}

/// Reads, groups and analyses results files (JSON lines of `sweep`, shards or several sweeps).
pub fn analyze_files(files: &[std::path::PathBuf]) -> anyhow::Result<Analysis> {
    let records = results::read_results(files)?;
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    if records.is_empty() {
        anyhow::bail!("no results in {}", names.join(", "));
    }
    Ok(analyze(&records, names))
}

/// Writes the analysis as `DIR/fits.json` (atomically); returns the path.
pub fn write_fits(a: &Analysis, dir: &std::path::Path) -> anyhow::Result<std::path::PathBuf> {
    use anyhow::Context;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create --out directory {}", dir.display()))?;
    let path = dir.join("fits.json");
    let mut json = serde_json::to_string_pretty(a)?;
    json.push('\n');
    crate::files::write_atomic(&path, json.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests;
