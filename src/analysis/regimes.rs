//! The two regimes of one series Q(v), P(v) at fixed (A, mu): the critical velocity v_c, the
//! low-v slope, the plateau Q_sat, and P at low v.
//!
//! Criteria (all velocities in sqrt(d g)):
//! - **v_c**, the smallest belt velocity at which P reaches zero: take the first point (in v) with
//!   P = 0 exactly (the mean over its seeds, so every seed had P = 0), v_0, and the points before
//!   it, which all have P > 0. With at least two of them, v_c is the zero of the straight line
//!   through the last two, (v_1, P_1) and (v_2, P_2), v_1 < v_2 < v_0, clamped to [v_2, v_0] (a
//!   line that does not fall, or falls to zero beyond v_0, gives v_0); with one, v_c = v_0 (the
//!   line through it and (v_0, 0) meets zero at v_0). The bracket [v_2, v_0] is reported with it
//!   (the figures draw it as v_c's error bar). P = 0 already at the smallest v: v_c is below the
//!   range (unknown); P > 0 at every v: v_c is above the range (unknown).
//! - The **reference v_c** for the criteria below is the measured v_c; unmeasured, it is Eq. 3
//!   with the paper's C_c = 1.3, 1.3 sqrt(mu A), raised to the largest v when P never reached
//!   zero, or the smallest v when P was zero everywhere (an upper bound).
//! - **low v**: v <= 0.1 v_c (the paper: the flow leaves the low-v line soon after 0.1 v_c). The
//!   slope is the least-squares line through the origin Q = s v over those points (weighted by
//!   1/sigma_Q^2); it needs at least one point. **P at low v** is the weighted mean of P over the
//!   same points.
//! - **plateau**: v >= max(2 v_c, 4) (the paper: full plateau after v ~ 3 to 4); Q_sat is the
//!   weighted mean of Q over those points. If no point qualifies but the fastest point has
//!   v >= max(v_c, 3), Q_sat is that point alone, marked as such. With two or more plateau
//!   velocities the relative drift (1/Q_sat) dQ/dv over the plateau, from a weighted straight
//!   line, is reported: the paper's plateau has none.

use super::fits::{self, Estimate};
use super::series::{Point, Series};
use nalgebra::DMatrix;
use serde::Serialize;

// The paper's C_c of Eq. 3 places the low-v and plateau criteria when a series did not measure
// its own v_c.
use super::paper::PAPER_CC;
/// Low v: v <= LOW_V_FRACTION v_c.
pub const LOW_V_FRACTION: f64 = 0.1;
/// Plateau: v >= max(PLATEAU_VC_FACTOR v_c, PLATEAU_MIN_V).
pub const PLATEAU_VC_FACTOR: f64 = 2.0;
pub const PLATEAU_MIN_V: f64 = 4.0;
/// Fallback plateau: the fastest point alone if v >= max(v_c, FALLBACK_MIN_V).
pub const FALLBACK_MIN_V: f64 = 3.0;

/// Either a value or why there is none.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome<T> {
    Ok(T),
    NotAvailable { reason: String },
}

impl<T> Outcome<T> {
    pub fn ok(&self) -> Option<&T> {
        match self {
            Outcome::Ok(t) => Some(t),
            Outcome::NotAvailable { .. } => None,
        }
    }
    pub fn na(reason: impl Into<String>) -> Self {
        Outcome::NotAvailable {
            reason: reason.into(),
        }
    }
}

/// How v_c was found (see the module documentation).
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum CriticalVelocity {
    /// Zero of the line through the last two points with P > 0, clamped to the bracket.
    Interpolated { value: f64, bracket: [f64; 2] },
    /// Only one point with P > 0 before the first P = 0 point: v_c = that first zero point.
    FirstZero { value: f64, bracket: [f64; 2] },
    /// P = 0 at every belt velocity: v_c < the smallest v.
    BelowRange { smallest_v: f64 },
    /// P > 0 at every belt velocity: v_c > the largest v.
    AboveRange { largest_v: f64 },
}

impl CriticalVelocity {
    pub fn value(&self) -> Option<f64> {
        match self {
            CriticalVelocity::Interpolated { value, .. }
            | CriticalVelocity::FirstZero { value, .. } => Some(*value),
            _ => None,
        }
    }
    pub fn bracket(&self) -> Option<[f64; 2]> {
        match self {
            CriticalVelocity::Interpolated { bracket, .. }
            | CriticalVelocity::FirstZero { bracket, .. } => Some(*bracket),
            _ => None,
        }
    }
}

/// A fit over a subset of a series' points.
#[derive(Clone, Debug, Serialize)]
pub struct RegimeFit {
    pub value: Estimate,
    /// Points used, and their velocity range.
    pub points: usize,
    pub v_range: [f64; 2],
    /// chi^2 per degree of freedom (weighted fits with more than one point).
    pub chi2_red: Option<f64>,
    /// Which criterion selected the points.
    pub criterion: String,
}

/// The plateau: Q_sat and its drift.
#[derive(Clone, Debug, Serialize)]
pub struct Plateau {
    #[serde(flatten)]
    pub fit: RegimeFit,
    /// (1/Q_sat) dQ/dv over the plateau points, per sqrt(d g); needs two plateau velocities.
    pub relative_drift: Option<Estimate>,
}

/// Everything measured on one series.
#[derive(Clone, Debug, Serialize)]
pub struct GroupAnalysis {
    pub aperture: f64,
    pub friction: f64,
    pub points: Vec<Point>,
    pub v_c: CriticalVelocity,
    /// The v_c the criteria used, and where it came from.
    pub v_c_reference: f64,
    pub v_c_reference_source: String,
    pub slope: Outcome<RegimeFit>,
    pub q_sat: Outcome<Plateau>,
    pub p_low: Outcome<RegimeFit>,
    pub engines: Vec<crate::engine::Simulator>,
    pub disks: Vec<u32>,
}

/// v_c from P(v) (see the module documentation). `points` sorted by v, non-empty.
pub fn critical_velocity(points: &[Point]) -> CriticalVelocity {
    let Some(z) = points.iter().position(|p| p.p <= 0.0) else {
        return CriticalVelocity::AboveRange {
            largest_v: points.last().map(|p| p.v).unwrap_or(0.0),
        };
    };
    let v0 = points[z].v;
    match z {
        0 => CriticalVelocity::BelowRange { smallest_v: v0 },
        1 => CriticalVelocity::FirstZero {
            value: v0,
            bracket: [points[0].v, v0],
        },
        _ => {
            let (a, b) = (&points[z - 2], &points[z - 1]);
            let slope = (b.p - a.p) / (b.v - a.v);
            let value = if slope < 0.0 {
                (b.v - b.p / slope).clamp(b.v, v0)
            } else {
                v0
            };
            CriticalVelocity::Interpolated {
                value,
                bracket: [b.v, v0],
            }
        }
    }
}

fn subset(
    points: &[&Point],
    f: impl Fn(&Point) -> f64,
    e: impl Fn(&Point) -> f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        points.iter().map(|p| p.v).collect(),
        points.iter().map(|p| f(p)).collect(),
        points.iter().map(|p| e(p)).collect(),
    )
}

fn regime_fit(fit: &fits::Fit, pts: &[&Point], criterion: String) -> RegimeFit {
    RegimeFit {
        value: fit.estimate(0),
        points: pts.len(),
        v_range: [pts[0].v, pts[pts.len() - 1].v],
        chi2_red: fit.chi2_red(),
        criterion,
    }
}

/// The v_c the criteria use, and where it came from: the measured one, or a stand-in when P does
/// not change sign over the velocities run.
fn reference_velocity(s: &Series, v_c: &CriticalVelocity) -> (f64, String) {
    let estimate = PAPER_CC * (s.friction * s.aperture).sqrt();
    match v_c {
        CriticalVelocity::Interpolated { value, .. }
        | CriticalVelocity::FirstZero { value, .. } => (*value, "measured".to_string()),
        CriticalVelocity::AboveRange { largest_v } => {
            if estimate >= *largest_v {
                (
                    estimate,
                    "P > 0 at every v: Eq. 3 with C_c = 1.3, 1.3 sqrt(mu A)".to_string(),
                )
            } else {
                (
                    *largest_v,
                    "P > 0 at every v: the largest v (a lower bound; 1.3 sqrt(mu A) is below it)"
                        .to_string(),
                )
            }
        }
        CriticalVelocity::BelowRange { smallest_v } => (
            *smallest_v,
            "P = 0 at every v: the smallest v (an upper bound)".to_string(),
        ),
    }
}

/// The low-v regime (v <= LOW_V_FRACTION v_c): the slope of Q = s v, and P there.
fn low_v_regime(pts: &[Point], v_ref: f64) -> (Outcome<RegimeFit>, Outcome<RegimeFit>) {
    let low_max = LOW_V_FRACTION * v_ref;
    let low: Vec<&Point> = pts.iter().filter(|p| p.v <= low_max).collect();
    let low_criterion = format!("v <= {LOW_V_FRACTION} v_c = {low_max:.4}");
    if low.is_empty() {
        let r = format!("no point at {low_criterion}");
        (Outcome::na(r.clone()), Outcome::na(r))
    } else {
        let (v, q, qe) = subset(&low, |p| p.q, |p| p.q_err);
        let slope = match fits::line_through_origin(&v, &q, &qe) {
            Some(f) => Outcome::Ok(regime_fit(&f, &low, low_criterion.clone())),
            None => Outcome::na("line through the origin undetermined"),
        };
        let (_, p, pe) = subset(&low, |p| p.p, |p| p.p_err);
        let p_low = match fits::weighted_mean(&p, &pe) {
            Some(f) => Outcome::Ok(regime_fit(&f, &low, low_criterion)),
            None => Outcome::na("mean undetermined"),
        };
        (slope, p_low)
    }
}

/// The plateau (v >= max(PLATEAU_VC_FACTOR v_c, PLATEAU_MIN_V)): Q_sat and its drift with v.
fn plateau_regime(pts: &[Point], v_ref: f64) -> Outcome<Plateau> {
    let high_min = (PLATEAU_VC_FACTOR * v_ref).max(PLATEAU_MIN_V);
    let mut high: Vec<&Point> = pts.iter().filter(|p| p.v >= high_min).collect();
    let mut criterion =
        format!("v >= max({PLATEAU_VC_FACTOR} v_c, {PLATEAU_MIN_V}) = {high_min:.4}");
    if high.is_empty() {
        if let Some(last) = pts.last().filter(|p| p.v >= v_ref.max(FALLBACK_MIN_V)) {
            high.push(last);
            criterion = format!(
                "fallback: no point at {criterion}; the fastest point alone (v >= max(v_c, {FALLBACK_MIN_V}))"
            );
        }
    }
    if high.is_empty() {
        Outcome::na(format!(
            "no point at {criterion}, nor a fastest point at v >= max(v_c, {FALLBACK_MIN_V})"
        ))
    } else {
        let (v, q, qe) = subset(&high, |p| p.q, |p| p.q_err);
        match fits::weighted_mean(&q, &qe) {
            Some(f) => {
                let fit = regime_fit(&f, &high, criterion);
                let relative_drift = if high.len() >= 2 {
                    let x = DMatrix::from_fn(v.len(), 2, |i, j| if j == 0 { 1.0 } else { v[i] });
                    fits::linear(&x, &q, &qe).map(|l| {
                        let e = l.estimate(1);
                        Estimate {
                            value: e.value / fit.value.value,
                            err: e.err.map(|x| x / fit.value.value.abs()),
                        }
                    })
                } else {
                    None
                };
                Outcome::Ok(Plateau {
                    fit,
                    relative_drift,
                })
            }
            None => Outcome::na("mean undetermined"),
        }
    }
}

/// Analyses one series.
pub fn analyze_series(s: &Series) -> GroupAnalysis {
    let pts = &s.points;
    let v_c = critical_velocity(pts);
    let (v_ref, source) = reference_velocity(s, &v_c);
    let (slope, p_low) = low_v_regime(pts, v_ref);
    let q_sat = plateau_regime(pts, v_ref);
    GroupAnalysis {
        aperture: s.aperture,
        friction: s.friction,
        points: pts.clone(),
        v_c,
        v_c_reference: v_ref,
        v_c_reference_source: source,
        slope,
        q_sat,
        p_low,
        engines: s.engines.clone(),
        disks: s.disks.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(v: f64, q: f64, p: f64) -> Point {
        Point {
            v,
            q,
            q_err: 0.01 * q.max(0.01),
            p,
            p_err: 0.01,
            p_slower: 1.0 - p,
            p_at: p,
            p_faster: 0.0,
            seeds: 1,
        }
    }

    #[test]
    fn critical_velocity_cases() {
        let p = |ps: &[(f64, f64)]| ps.iter().map(|&(v, p)| pt(v, 1.0, p)).collect::<Vec<_>>();
        // line through (1, 0.6), (2, 0.2) hits zero at 2.5, inside [2, 3]
        let c = critical_velocity(&p(&[
            (0.5, 0.8),
            (1.0, 0.6),
            (2.0, 0.2),
            (3.0, 0.0),
            (4.0, 0.0),
        ]));
        assert_eq!(c.value(), Some(2.5));
        assert_eq!(c.bracket(), Some([2.0, 3.0]));
        // zero beyond the first P = 0 point: clamped to it
        let c = critical_velocity(&p(&[(1.0, 0.8), (2.0, 0.7), (3.0, 0.0)]));
        assert_eq!(c.value(), Some(3.0));
        // rising P: the first zero point
        let c = critical_velocity(&p(&[(1.0, 0.5), (2.0, 0.7), (3.0, 0.0)]));
        assert_eq!(c.value(), Some(3.0));
        let c = critical_velocity(&p(&[(1.0, 0.5), (3.0, 0.0)]));
        assert!(matches!(c, CriticalVelocity::FirstZero { value, .. } if value == 3.0));
        let c = critical_velocity(&p(&[(1.0, 0.0), (3.0, 0.0)]));
        assert!(matches!(c, CriticalVelocity::BelowRange { smallest_v } if smallest_v == 1.0));
        let c = critical_velocity(&p(&[(1.0, 0.3), (3.0, 0.1)]));
        assert!(matches!(c, CriticalVelocity::AboveRange { largest_v } if largest_v == 3.0));
    }

    #[test]
    fn regimes_of_a_paper_shaped_series() {
        // Q = min(5 v, 6), P = 0.8 falling linearly to 0 at v_c = 2.6 from 0.78.
        let vc: f64 = 2.6;
        let vs = [
            0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0, 8.0, 10.0,
        ];
        let points: Vec<Point> = vs
            .iter()
            .map(|&v| {
                pt(
                    v,
                    (5.0 * v).min(6.0),
                    (0.8 * (vc - v) / (0.7 * vc)).clamp(0.0, 0.8),
                )
            })
            .collect();
        let s = Series {
            aperture: 8.0,
            friction: 0.5,
            points,
            engines: vec![crate::engine::Simulator::Reference],
            disks: vec![1000],
        };
        let g = analyze_series(&s);
        assert!((g.v_c.value().unwrap() - vc).abs() < 1e-9);
        let slope = g.slope.ok().unwrap();
        assert_eq!(slope.points, 3); // 0.05, 0.1, 0.2 <= 0.26
        assert!((slope.value.value - 5.0).abs() < 1e-9);
        let q = g.q_sat.ok().unwrap();
        assert_eq!(q.fit.points, 3); // 6, 8, 10 >= 5.2
        assert!((q.fit.value.value - 6.0).abs() < 1e-9);
        assert!(q.relative_drift.unwrap().value.abs() < 1e-9);
        assert!((g.p_low.ok().unwrap().value.value - 0.8).abs() < 1e-9);
    }
}
