//! Janda et al.'s self-similar profile across an outlet of width A (PRL 2012):
//! y(x) = y_0 (1 - (2x/A)^2)^a, fitted by weighted least squares with y_0 and a free.

use serde::Serialize;

/// A fitted profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JandaFit {
    /// The centre value y_0.
    pub y0: f64,
    /// The exponent a.
    pub a: f64,
}

/// The exponents searched: wide enough for a flat (a = 0) or a peaked profile either way.
const A_RANGE: (f64, f64) = (-3.0, 6.0);

/// Fits (x, y, sigma) points with |2x/A| < 1 (sigma <= 0: unit weight). None with fewer than
/// three such points.
pub fn fit(points: &[(f64, f64, f64)], aperture: f64) -> Option<JandaFit> {
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .filter_map(|&(x, y, s)| {
            let u = 1.0 - (2.0 * x / aperture).powi(2);
            let w = if s > 0.0 { 1.0 / (s * s) } else { 1.0 };
            (u > 0.0 && y.is_finite()).then_some((u.ln(), y, w))
        })
        .collect();
    if pts.len() < 3 {
        return None;
    }
    // For a given a, y_0 is linear: the weighted least-squares value in closed form.
    let cost = |a: f64| {
        let (mut sgy, mut sgg) = (0.0, 0.0);
        for &(lu, y, w) in &pts {
            let g = (a * lu).exp();
            sgy += w * g * y;
            sgg += w * g * g;
        }
        let y0 = sgy / sgg;
        let c: f64 = pts
            .iter()
            .map(|&(lu, y, w)| w * (y - y0 * (a * lu).exp()).powi(2))
            .sum();
        (c, y0)
    };
    let n = 900;
    let step = (A_RANGE.1 - A_RANGE.0) / n as f64;
    let best = (0..=n)
        .map(|k| A_RANGE.0 + k as f64 * step)
        .min_by(|a, b| cost(*a).0.total_cmp(&cost(*b).0))?;
    // Golden-section refinement inside the bracketing grid cells.
    let (mut lo, mut hi) = (best - step, best + step);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if cost(m1).0 < cost(m2).0 {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let a = 0.5 * (lo + hi);
    Some(JandaFit { y0: cost(a).1, a })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_the_parameters_of_an_exact_profile() {
        let pts: Vec<_> = (-15..=15)
            .map(|k| {
                let x = k as f64 * 0.25;
                (x, 2.5 * (1.0 - (x / 4.0).powi(2)).powf(0.37), 0.0)
            })
            .collect();
        let f = fit(&pts, 8.0).unwrap();
        assert!(
            (f.a - 0.37).abs() < 1e-6 && (f.y0 - 2.5).abs() < 1e-6,
            "{f:?}"
        );
    }
}
