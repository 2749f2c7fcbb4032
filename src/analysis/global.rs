//! Fits across the (A, mu) groups, each beside the paper's value:
//! - Beverloo, Q_sat = C sqrt(mu g) (A - k d)^(3/2): C, k from a weighted Levenberg-Marquardt
//!   fit (weights 1/sigma_Qsat^2); needs 3 groups with Q_sat at 2 or more apertures. Start: the
//!   straight line (Q_sat/sqrt(mu))^(2/3) = C^(2/3) (A - k).
//! - Free exponents, Q_sat = C mu^a (A - k)^b: a is fitted when the groups span 2 or more mu,
//!   k and b when they span 3 or more A, with more groups than parameters (else that part is
//!   "not determined"). Start: the Beverloo fit, a = 1/2, b = 3/2.
//! - v_c = C_c sqrt(g mu A): one-parameter unweighted least squares over the groups with a
//!   measured v_c (C_c = sum v_c s / sum s^2, s = sqrt(mu A); error from the residuals, 2 groups
//!   or more). And the power law v_c = C mu^alpha A^beta, linear least squares in logs, alpha
//!   with 2 or more mu, beta with 2 or more A; and v_c = C (mu A)^gamma, one exponent in logs
//!   (3 or more groups at 2 or more values of mu A).
//! - The low-v slope: its spread over mu at each A with 2 or more mu, (max - min)/mean, and its
//!   dependence on A at the reference mu, slope = c (A - k_low) (the paper: Q = A_eff v, so
//!   c = 1 and k_low = k).
//! - P at low v over all groups: mean, min, max (the paper: about 0.8 for every A).
//!
//! The reference mu is the friction with the most apertures (ties: 0.5, the paper's, then the
//! smaller); the reference A the aperture with the most frictions (ties: 8, then the smaller).

use super::fits::{self, Estimate, Model};
use super::paper::{PAPER_A, PAPER_B, PAPER_C, PAPER_CC, PAPER_K, PAPER_P_LOW};
use super::regimes::{GroupAnalysis, Outcome};
use super::series::same;
use nalgebra::DMatrix;
use serde::Serialize;

/// One fitted constant beside the paper's.
#[derive(Clone, Debug, Serialize)]
pub struct Compared {
    pub ours: Estimate,
    pub paper: f64,
    /// ours - paper
    pub difference: f64,
    /// (ours - paper) / paper, in percent
    pub relative_difference_percent: f64,
    /// (ours - paper) / err, when there is an error
    pub sigmas: Option<f64>,
}

pub fn compare(ours: Estimate, paper: f64) -> Compared {
    let d = ours.value - paper;
    Compared {
        ours,
        paper,
        difference: d,
        relative_difference_percent: 100.0 * d / paper,
        sigmas: ours.err.filter(|e| *e > 0.0).map(|e| d / e),
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct FitQuality {
    pub groups: usize,
    pub dof: usize,
    /// chi^2 per degree of freedom (weighted fits), or `None`.
    pub chi2_red: Option<f64>,
    pub weighted: bool,
}

fn quality(f: &fits::Fit, groups: usize) -> FitQuality {
    FitQuality {
        groups,
        dof: f.dof,
        chi2_red: f.chi2_red(),
        weighted: f.weighted,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Beverloo {
    pub c: Compared,
    pub k: Compared,
    pub correlation_c_k: Option<f64>,
    pub quality: FitQuality,
}

#[derive(Clone, Debug, Serialize)]
pub struct FreeExponents {
    pub c: Estimate,
    /// exponent of mu (paper: 1/2), or why not
    pub a: Outcome<Compared>,
    /// k and the exponent of A - k (paper: 3/2), or why not
    pub k: Outcome<Estimate>,
    pub b: Outcome<Compared>,
    pub quality: FitQuality,
}

#[derive(Clone, Debug, Serialize)]
pub struct CriticalFit {
    pub c_c: Compared,
    pub quality: FitQuality,
}

#[derive(Clone, Debug, Serialize)]
pub struct CriticalPowerLaw {
    pub c: Estimate,
    /// exponent of mu (paper: 1/2)
    pub alpha: Outcome<Compared>,
    /// exponent of A (paper: 1/2)
    pub beta: Outcome<Compared>,
    pub quality: FitQuality,
}

/// v_c = C (mu A)^gamma: the paper's square root as one free exponent.
#[derive(Clone, Debug, Serialize)]
pub struct CriticalExponent {
    pub c: Estimate,
    /// The exponent of mu A (paper: 1/2). Named `exponent` here because gamma is a damping
    /// everywhere else; fits.json keeps its first key, `gamma`, so that it reads as before.
    #[serde(rename = "gamma")]
    pub exponent: Compared,
    pub quality: FitQuality,
}

#[derive(Clone, Debug, Serialize)]
pub struct SlopeSpread {
    pub aperture: f64,
    pub frictions: Vec<f64>,
    pub slopes: Vec<f64>,
    pub mean: f64,
    /// (max - min) / mean, percent
    pub spread_percent: f64,
    /// sample standard deviation / mean, percent
    pub relative_sd_percent: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct SlopeVsAperture {
    pub friction: f64,
    /// slope = c (A - k_low); the paper: Q = A_eff v, c = 1, k_low = k = 3.23
    pub c: Compared,
    pub k_low: Compared,
    pub quality: FitQuality,
}

#[derive(Clone, Debug, Serialize)]
pub struct PLowSummary {
    pub groups: usize,
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    pub paper: f64,
    pub difference_of_mean: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct GlobalFits {
    pub reference_friction: Option<f64>,
    pub reference_aperture: Option<f64>,
    pub beverloo: Outcome<Beverloo>,
    pub free_exponents: Outcome<FreeExponents>,
    pub critical_velocity: Outcome<CriticalFit>,
    pub critical_power_law: Outcome<CriticalPowerLaw>,
    pub critical_exponent: Outcome<CriticalExponent>,
    /// At the reference aperture (the paper: A = 8), or why not.
    pub slope_spread_over_mu: Outcome<SlopeSpread>,
    /// At every aperture with 2 or more frictions.
    pub slope_spread_by_aperture: Vec<SlopeSpread>,
    pub slope_vs_aperture: Outcome<SlopeVsAperture>,
    pub p_low: Outcome<PLowSummary>,
}

fn distinct(xs: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for x in xs {
        if !v.iter().any(|y| same(*y, x)) {
            v.push(x);
        }
    }
    v.sort_by(f64::total_cmp);
    v
}

fn most_common(
    groups: &[GroupAnalysis],
    by: impl Fn(&GroupAnalysis) -> f64,
    other: impl Fn(&GroupAnalysis) -> f64,
    prefer: f64,
) -> Option<f64> {
    let keys = distinct(groups.iter().map(&by));
    let count = |k: f64| distinct(groups.iter().filter(|g| same(by(g), k)).map(&other)).len();
    keys.into_iter().max_by(|a, b| {
        count(*a)
            .cmp(&count(*b))
            .then_with(|| same(*a, prefer).cmp(&same(*b, prefer)))
            .then_with(|| b.total_cmp(a))
    })
}

/// The friction with the most apertures (ties: 0.5, then the smaller).
pub fn reference_friction(groups: &[GroupAnalysis]) -> Option<f64> {
    most_common(groups, |g| g.friction, |g| g.aperture, 0.5)
}

/// The aperture with the most frictions (ties: 8, then the smaller).
pub fn reference_aperture(groups: &[GroupAnalysis]) -> Option<f64> {
    most_common(groups, |g| g.aperture, |g| g.friction, 8.0)
}

struct BeverlooModel;
impl Model for BeverlooModel {
    fn eval(&self, p: &[f64], x: &[f64]) -> f64 {
        p[0] * x[1].sqrt() * (x[0] - p[1]).powf(1.5)
    }
    fn admissible(&self, p: &[f64], xs: &[Vec<f64>]) -> bool {
        p[0] > 0.0 && xs.iter().all(|x| x[0] - p[1] > 0.0)
    }
}

/// [C, (a), (k, b)]
struct FreeModel {
    fit_a: bool,
    fit_kb: bool,
    a: f64,
    k: f64,
    b: f64,
}
impl FreeModel {
    fn unpack(&self, p: &[f64]) -> (f64, f64, f64, f64) {
        let mut i = 1;
        let a = if self.fit_a {
            i += 1;
            p[1]
        } else {
            self.a
        };
        let (k, b) = if self.fit_kb {
            (p[i], p[i + 1])
        } else {
            (self.k, self.b)
        };
        (p[0], a, k, b)
    }
}
impl Model for FreeModel {
    fn eval(&self, p: &[f64], x: &[f64]) -> f64 {
        let (c, a, k, b) = self.unpack(p);
        c * x[1].powf(a) * (x[0] - k).powf(b)
    }
    fn admissible(&self, p: &[f64], xs: &[Vec<f64>]) -> bool {
        let (c, _, k, b) = self.unpack(p);
        c > 0.0 && b > 0.0 && xs.iter().all(|x| x[0] - k > 0.0)
    }
}

struct SlopeModel;
impl Model for SlopeModel {
    fn eval(&self, p: &[f64], x: &[f64]) -> f64 {
        p[0] * (x[0] - p[1])
    }
}

fn correlation(f: &fits::Fit, i: usize, j: usize) -> Option<f64> {
    let c = f.cov.as_ref()?;
    let d = (c[(i, i)] * c[(j, j)]).sqrt();
    (d > 0.0).then(|| c[(i, j)] / d)
}

fn beverloo(groups: &[GroupAnalysis]) -> Outcome<Beverloo> {
    let with: Vec<(&GroupAnalysis, Estimate)> = groups
        .iter()
        .filter_map(|g| g.q_sat.ok().map(|q| (g, q.fit.value)))
        .collect();
    let apertures = distinct(with.iter().map(|(g, _)| g.aperture));
    if with.len() < 3 || apertures.len() < 2 {
        return Outcome::na(format!(
            "needs Q_sat at 3 or more groups spanning 2 or more apertures; have {} groups at {} apertures",
            with.len(),
            apertures.len()
        ));
    }
    let xs: Vec<Vec<f64>> = with
        .iter()
        .map(|(g, _)| vec![g.aperture, g.friction])
        .collect();
    let y: Vec<f64> = with.iter().map(|(_, q)| q.value).collect();
    let s: Vec<f64> = with.iter().map(|(_, q)| q.err.unwrap_or(0.0)).collect();
    // Start: (Q/sqrt(mu))^(2/3) = C^(2/3) (A - k), a straight line in A.
    let lin_y: Vec<f64> = xs
        .iter()
        .zip(&y)
        .map(|(x, q)| (q.max(1e-12) / x[1].sqrt()).powf(2.0 / 3.0))
        .collect();
    let design = DMatrix::from_fn(xs.len(), 2, |i, j| if j == 0 { 1.0 } else { xs[i][0] });
    let a_min = apertures[0];
    let mut p0 = vec![PAPER_C, PAPER_K.min(0.5 * a_min)];
    if let Some(l) = fits::linear(&design, &lin_y, &[]) {
        let (b0, b1) = (l.params[0], l.params[1]);
        if b1 > 0.0 && -b0 / b1 < a_min {
            p0 = vec![b1.powf(1.5), -b0 / b1];
        }
    }
    match fits::levenberg_marquardt(&BeverlooModel, &xs, &y, &s, &p0) {
        Some(f) => Outcome::Ok(Beverloo {
            c: compare(f.estimate(0), PAPER_C),
            k: compare(f.estimate(1), PAPER_K),
            correlation_c_k: correlation(&f, 0, 1),
            quality: quality(&f, with.len()),
        }),
        None => Outcome::na("the fit did not converge to determined parameters"),
    }
}

fn free_exponents(groups: &[GroupAnalysis], start: Option<&Beverloo>) -> Outcome<FreeExponents> {
    let with: Vec<(&GroupAnalysis, Estimate)> = groups
        .iter()
        .filter_map(|g| g.q_sat.ok().map(|q| (g, q.fit.value)))
        .collect();
    let n_mu = distinct(with.iter().map(|(g, _)| g.friction)).len();
    let n_a = distinct(with.iter().map(|(g, _)| g.aperture)).len();
    let fit_a = n_mu >= 2;
    let fit_kb = n_a >= 3;
    let np = 1 + fit_a as usize + 2 * fit_kb as usize;
    if !(fit_a || fit_kb) || with.len() <= np {
        return Outcome::na(format!(
            "needs Q_sat at 2 or more frictions (for a) or 3 or more apertures (for k, b), and more groups than parameters; have {} groups, {} frictions, {} apertures",
            with.len(),
            n_mu,
            n_a
        ));
    }
    let (c0, k0) = start
        .map(|b| (b.c.ours.value, b.k.ours.value))
        .unwrap_or((PAPER_C, PAPER_K));
    let model = FreeModel {
        fit_a,
        fit_kb,
        a: PAPER_A,
        k: k0,
        b: PAPER_B,
    };
    let xs: Vec<Vec<f64>> = with
        .iter()
        .map(|(g, _)| vec![g.aperture, g.friction])
        .collect();
    let y: Vec<f64> = with.iter().map(|(_, q)| q.value).collect();
    let s: Vec<f64> = with.iter().map(|(_, q)| q.err.unwrap_or(0.0)).collect();
    let a_min = xs.iter().map(|x| x[0]).fold(f64::INFINITY, f64::min);
    let mut p0 = vec![c0];
    if fit_a {
        p0.push(PAPER_A);
    }
    if fit_kb {
        p0.push(k0.min(a_min - 0.5));
        p0.push(PAPER_B);
    }
    if !fit_kb && k0 >= a_min {
        return Outcome::na("k from the Beverloo fit is not below the smallest aperture");
    }
    let Some(f) = fits::levenberg_marquardt(&model, &xs, &y, &s, &p0) else {
        return Outcome::na("the fit did not converge to determined parameters");
    };
    let mut i = 1;
    let a = if fit_a {
        i += 1;
        Outcome::Ok(compare(f.estimate(1), PAPER_A))
    } else {
        Outcome::na(format!(
            "all groups at one friction: a is not determined (fixed at {PAPER_A})"
        ))
    };
    let (k, b) = if fit_kb {
        (
            Outcome::Ok(f.estimate(i)),
            Outcome::Ok(compare(f.estimate(i + 1), PAPER_B)),
        )
    } else {
        let r = format!("fewer than 3 apertures: k and b not determined (fixed at the Beverloo fit's k and {PAPER_B})");
        (Outcome::na(r.clone()), Outcome::na(r))
    };
    Outcome::Ok(FreeExponents {
        c: f.estimate(0),
        a,
        k,
        b,
        quality: quality(&f, with.len()),
    })
}

/// ln v_c = ln C + gamma ln(mu A), unweighted over the groups with a measured v_c.
fn critical_exponent(groups: &[GroupAnalysis]) -> Outcome<CriticalExponent> {
    let with: Vec<(f64, f64)> = groups
        .iter()
        .filter_map(|g| g.v_c.value().map(|v| (g.friction * g.aperture, v)))
        .collect();
    let n_s = distinct(with.iter().map(|(s, _)| *s)).len();
    if n_s < 2 || with.len() < 3 {
        return Outcome::na(format!(
            "needs v_c at 3 or more groups with 2 or more values of mu A; have {} groups, {} values",
            with.len(),
            n_s
        ));
    }
    let x = DMatrix::from_fn(
        with.len(),
        2,
        |i, j| if j == 0 { 1.0 } else { with[i].0.ln() },
    );
    let y: Vec<f64> = with.iter().map(|(_, v)| v.ln()).collect();
    match fits::linear(&x, &y, &[]) {
        Some(f) => {
            let lc = f.estimate(0);
            Outcome::Ok(CriticalExponent {
                c: Estimate {
                    value: lc.value.exp(),
                    err: lc.err.map(|e| e * lc.value.exp()),
                },
                exponent: compare(f.estimate(1), 0.5),
                quality: quality(&f, with.len()),
            })
        }
        None => Outcome::na("fit undetermined"),
    }
}

fn critical(groups: &[GroupAnalysis]) -> (Outcome<CriticalFit>, Outcome<CriticalPowerLaw>) {
    let with: Vec<(&GroupAnalysis, f64)> = groups
        .iter()
        .filter_map(|g| g.v_c.value().map(|v| (g, v)))
        .collect();
    if with.is_empty() {
        let r = "no group has a measured v_c (P never reached zero inside a sweep)";
        return (Outcome::na(r), Outcome::na(r));
    }
    let s: Vec<f64> = with
        .iter()
        .map(|(g, _)| (g.friction * g.aperture).sqrt())
        .collect();
    let v: Vec<f64> = with.iter().map(|(_, v)| *v).collect();
    let fit = match fits::line_through_origin(&s, &v, &[]) {
        Some(f) => Outcome::Ok(CriticalFit {
            c_c: compare(f.estimate(0), PAPER_CC),
            quality: quality(&f, with.len()),
        }),
        None => Outcome::na("fit undetermined"),
    };
    let n_mu = distinct(with.iter().map(|(g, _)| g.friction)).len();
    let n_a = distinct(with.iter().map(|(g, _)| g.aperture)).len();
    let (fa, fb) = (n_mu >= 2, n_a >= 2);
    let np = 1 + fa as usize + fb as usize;
    let power = if !(fa || fb) || with.len() <= np {
        Outcome::na(format!(
            "needs v_c at 2 or more frictions or apertures and more groups than parameters; have {} groups, {} frictions, {} apertures",
            with.len(),
            n_mu,
            n_a
        ))
    } else {
        type Column = Box<dyn Fn(&GroupAnalysis) -> f64>;
        let mut cols: Vec<Column> = vec![Box::new(|_| 1.0)];
        if fa {
            cols.push(Box::new(|g| g.friction.ln()));
        }
        if fb {
            cols.push(Box::new(|g| g.aperture.ln()));
        }
        let x = DMatrix::from_fn(with.len(), np, |i, j| cols[j](with[i].0));
        let y: Vec<f64> = v.iter().map(|v| v.ln()).collect();
        match fits::linear(&x, &y, &[]) {
            Some(f) => {
                let lc = f.estimate(0);
                let c = Estimate {
                    value: lc.value.exp(),
                    err: lc.err.map(|e| e * lc.value.exp()),
                };
                let mut i = 1;
                let alpha = if fa {
                    i += 1;
                    Outcome::Ok(compare(f.estimate(1), 0.5))
                } else {
                    Outcome::na("one friction only")
                };
                let beta = if fb {
                    Outcome::Ok(compare(f.estimate(i), 0.5))
                } else {
                    Outcome::na("one aperture only")
                };
                Outcome::Ok(CriticalPowerLaw {
                    c,
                    alpha,
                    beta,
                    quality: quality(&f, with.len()),
                })
            }
            None => Outcome::na("fit undetermined"),
        }
    };
    (fit, power)
}

fn slope_spreads(groups: &[GroupAnalysis]) -> Vec<SlopeSpread> {
    let mut out = Vec::new();
    for a in distinct(groups.iter().map(|g| g.aperture)) {
        let mut fr = Vec::new();
        let mut sl = Vec::new();
        for g in groups.iter().filter(|g| same(g.aperture, a)) {
            if let Some(s) = g.slope.ok() {
                fr.push(g.friction);
                sl.push(s.value.value);
            }
        }
        if sl.len() < 2 {
            continue;
        }
        let n = sl.len() as f64;
        let mean = sl.iter().sum::<f64>() / n;
        let max = sl.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = sl.iter().cloned().fold(f64::INFINITY, f64::min);
        let sd = (sl.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        out.push(SlopeSpread {
            aperture: a,
            frictions: fr,
            slopes: sl,
            mean,
            spread_percent: 100.0 * (max - min) / mean,
            relative_sd_percent: 100.0 * sd / mean,
        });
    }
    out
}

fn slope_vs_aperture(groups: &[GroupAnalysis], mu: Option<f64>) -> Outcome<SlopeVsAperture> {
    let Some(mu) = mu else {
        return Outcome::na("no groups");
    };
    let with: Vec<(&GroupAnalysis, Estimate)> = groups
        .iter()
        .filter(|g| same(g.friction, mu))
        .filter_map(|g| g.slope.ok().map(|s| (g, s.value)))
        .collect();
    if with.len() < 3 {
        return Outcome::na(format!(
            "needs low-v slopes at 3 or more apertures at mu = {mu}; have {}",
            with.len()
        ));
    }
    let xs: Vec<Vec<f64>> = with.iter().map(|(g, _)| vec![g.aperture]).collect();
    let y: Vec<f64> = with.iter().map(|(_, s)| s.value).collect();
    let s: Vec<f64> = with.iter().map(|(_, s)| s.err.unwrap_or(0.0)).collect();
    match fits::levenberg_marquardt(&SlopeModel, &xs, &y, &s, &[1.0, PAPER_K]) {
        Some(f) => Outcome::Ok(SlopeVsAperture {
            friction: mu,
            c: compare(f.estimate(0), 1.0),
            k_low: compare(f.estimate(1), PAPER_K),
            quality: quality(&f, with.len()),
        }),
        None => Outcome::na("fit undetermined"),
    }
}

fn p_low(groups: &[GroupAnalysis]) -> Outcome<PLowSummary> {
    let p: Vec<f64> = groups
        .iter()
        .filter_map(|g| g.p_low.ok().map(|p| p.value.value))
        .collect();
    if p.is_empty() {
        return Outcome::na("no group has low-v points");
    }
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    Outcome::Ok(PLowSummary {
        groups: p.len(),
        mean,
        min: p.iter().cloned().fold(f64::INFINITY, f64::min),
        max: p.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        paper: PAPER_P_LOW,
        difference_of_mean: mean - PAPER_P_LOW,
    })
}

/// All the fits across groups.
pub fn global_fits(groups: &[GroupAnalysis]) -> GlobalFits {
    let mu_ref = reference_friction(groups);
    let a_ref = reference_aperture(groups);
    let bev = beverloo(groups);
    let free = free_exponents(groups, bev.ok());
    let (vc, vc_power) = critical(groups);
    let spreads = slope_spreads(groups);
    let spread_ref = match a_ref.and_then(|a| spreads.iter().find(|s| same(s.aperture, a))) {
        Some(s) => Outcome::Ok(s.clone()),
        None => Outcome::na("no aperture has low-v slopes at 2 or more frictions"),
    };
    GlobalFits {
        reference_friction: mu_ref,
        reference_aperture: a_ref,
        beverloo: bev,
        free_exponents: free,
        critical_velocity: vc,
        critical_power_law: vc_power,
        critical_exponent: critical_exponent(groups),
        slope_spread_over_mu: spread_ref,
        slope_spread_by_aperture: spreads,
        slope_vs_aperture: slope_vs_aperture(groups, mu_ref),
        p_low: p_low(groups),
    }
}
