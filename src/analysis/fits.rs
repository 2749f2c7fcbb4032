//! Least squares, written with nalgebra: a weighted mean, a line through the origin, a linear
//! least-squares solve, and a weighted Levenberg-Marquardt fit with parameter covariances.
//!
//! One error policy everywhere:
//! - **weighted** when every point has a finite, positive error sigma_i (weights 1/sigma_i^2):
//!   the covariance is (J^T W J)^-1, multiplied by the reduced chi^2 when that exceeds 1 (the
//!   scatter is then larger than the error bars say, and the error bars are scaled up to match;
//!   never scaled down);
//! - **unweighted** otherwise: the covariance is s^2 (J^T J)^-1 with s^2 = RSS / (n - p), and no
//!   error at all (`None`) when n = p.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// A fitted value and its 1-sigma error (`None` when the data cannot give one).
#[derive(Clone, Copy, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub err: Option<f64>,
}

impl Estimate {
    pub fn fmt(&self, digits: usize) -> String {
        match self.err {
            Some(e) => format!("{:.*} ± {:.*}", digits, self.value, digits, e),
            None => format!("{:.*}", digits, self.value),
        }
    }
}

/// The result of a fit: parameters, their covariance, and the goodness of fit.
#[derive(Clone, Debug)]
pub struct Fit {
    pub params: Vec<f64>,
    /// Covariance of the parameters; `None` when n = p for an unweighted fit.
    pub cov: Option<DMatrix<f64>>,
    /// chi^2 (weighted) or the residual sum of squares (unweighted).
    pub chi2: f64,
    pub dof: usize,
    pub weighted: bool,
}

impl Fit {
    pub fn estimate(&self, j: usize) -> Estimate {
        Estimate {
            value: self.params[j],
            err: self.cov.as_ref().map(|c| c[(j, j)].max(0.0).sqrt()),
        }
    }
    /// chi^2 per degree of freedom (weighted fits with dof > 0 only).
    pub fn chi2_red(&self) -> Option<f64> {
        (self.weighted && self.dof > 0).then(|| self.chi2 / self.dof as f64)
    }
}

/// Whether the errors allow a weighted fit.
pub fn usable_errors(sigma: &[f64]) -> bool {
    !sigma.is_empty() && sigma.iter().all(|s| s.is_finite() && *s > 0.0)
}

/// Scales (J^T W J)^-1 by the policy above. `jtj` is already weighted when `weighted`.
fn covariance(jtj: &DMatrix<f64>, chi2: f64, n: usize, weighted: bool) -> Option<DMatrix<f64>> {
    let p = jtj.ncols();
    let inv = jtj.clone().try_inverse()?;
    if !inv.iter().all(|x| x.is_finite()) {
        return None;
    }
    if weighted {
        let scale = if n > p {
            (chi2 / (n - p) as f64).max(1.0)
        } else {
            1.0
        };
        Some(inv * scale)
    } else if n > p {
        Some(inv * (chi2 / (n - p) as f64))
    } else {
        None
    }
}

/// Linear least squares y ≈ X b (rows of X are the points), weighted by 1/sigma^2 if `sigma`
/// allows. `None` if X^T W X is singular or there are fewer points than parameters.
pub fn linear(x: &DMatrix<f64>, y: &[f64], sigma: &[f64]) -> Option<Fit> {
    let n = y.len();
    let p = x.ncols();
    if n < p || x.nrows() != n {
        return None;
    }
    let weighted = usable_errors(sigma) && sigma.len() == n;
    let w: Vec<f64> = (0..n)
        .map(|i| if weighted { 1.0 / sigma[i] } else { 1.0 })
        .collect();
    let xw = DMatrix::from_fn(n, p, |i, j| x[(i, j)] * w[i]);
    let yw = DVector::from_fn(n, |i, _| y[i] * w[i]);
    let jtj = xw.transpose() * &xw;
    // Reject (near-)singular designs: a parameter the data does not determine.
    let svd = jtj.clone().svd(false, false);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smax.is_nan() || smax <= 0.0 || smin <= smax * 1e-12 {
        return None;
    }
    let b = jtj.clone().lu().solve(&(xw.transpose() * &yw))?;
    let r = &yw - &xw * &b;
    let chi2 = r.norm_squared();
    Some(Fit {
        params: b.iter().copied().collect(),
        cov: covariance(&jtj, chi2, n, weighted),
        chi2,
        dof: n - p,
        weighted,
    })
}

/// The weighted mean of y (the policy above; one parameter).
pub fn weighted_mean(y: &[f64], sigma: &[f64]) -> Option<Fit> {
    linear(&DMatrix::from_element(y.len(), 1, 1.0), y, sigma)
}

/// The least-squares line through the origin y = s x.
pub fn line_through_origin(x: &[f64], y: &[f64], sigma: &[f64]) -> Option<Fit> {
    linear(&DMatrix::from_column_slice(x.len(), 1, x), y, sigma)
}

/// A nonlinear model y = f(params, x) for the Levenberg-Marquardt fit; `x` is a point's
/// independent variables.
pub trait Model {
    fn eval(&self, p: &[f64], x: &[f64]) -> f64;
    /// Whether the parameters are admissible (e.g. A - k > 0 at every point).
    fn admissible(&self, _p: &[f64], _xs: &[Vec<f64>]) -> bool {
        true
    }
}

/// Weighted (per the policy above) Levenberg-Marquardt fit of `model` to (xs, y, sigma) from
/// `p0`, with a central-difference Jacobian. `None` if there are fewer points than parameters,
/// the start is not admissible, or the final J^T W J is singular (a parameter the data does not
/// determine).
pub fn levenberg_marquardt<M: Model>(
    model: &M,
    xs: &[Vec<f64>],
    y: &[f64],
    sigma: &[f64],
    p0: &[f64],
) -> Option<Fit> {
    let n = y.len();
    let np = p0.len();
    if n < np || xs.len() != n || !model.admissible(p0, xs) {
        return None;
    }
    let weighted = usable_errors(sigma) && sigma.len() == n;
    let w: Vec<f64> = (0..n)
        .map(|i| if weighted { 1.0 / sigma[i] } else { 1.0 })
        .collect();
    let residuals = |p: &[f64]| -> Option<DVector<f64>> {
        let r = DVector::from_fn(n, |i, _| (y[i] - model.eval(p, &xs[i])) * w[i]);
        r.iter().all(|x| x.is_finite()).then_some(r)
    };
    let jacobian = |p: &[f64]| -> Option<DMatrix<f64>> {
        let mut j = DMatrix::zeros(n, np);
        for k in 0..np {
            let h = 1e-6 * p[k].abs().max(1e-3);
            let mut pp = p.to_vec();
            let mut pm = p.to_vec();
            pp[k] += h;
            pm[k] -= h;
            for i in 0..n {
                j[(i, k)] = (model.eval(&pp, &xs[i]) - model.eval(&pm, &xs[i])) / (2.0 * h) * w[i];
            }
        }
        j.iter().all(|x| x.is_finite()).then_some(j)
    };
    let mut p = p0.to_vec();
    let mut r = residuals(&p)?;
    let mut chi2 = r.norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..1000 {
        let j = jacobian(&p)?;
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        while lambda < 1e12 {
            let mut a = jtj.clone();
            for k in 0..np {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&g) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = p.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
            if model.admissible(&trial, xs) {
                if let Some(rt) = residuals(&trial) {
                    let c = rt.norm_squared();
                    if c <= chi2 {
                        let rel = (chi2 - c) / chi2.max(1e-300);
                        let small_step = step
                            .iter()
                            .zip(p.iter())
                            .all(|(s, x)| s.abs() <= 1e-12 * x.abs().max(1e-9));
                        p = trial;
                        r = rt;
                        chi2 = c;
                        lambda = (lambda / 10.0).max(1e-12);
                        improved = !(rel < 1e-14 || small_step);
                        break;
                    }
                }
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let j = jacobian(&p)?;
    let jtj = j.transpose() * &j;
    let svd = jtj.clone().svd(false, false);
    if svd.singular_values.min() <= svd.singular_values.max() * 1e-14 {
        return None;
    }
    Some(Fit {
        params: p,
        cov: covariance(&jtj, chi2, n, weighted),
        chi2,
        dof: n - np,
        weighted,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_through_origin_weighted_and_unweighted() {
        let x = [1.0, 2.0, 3.0];
        let y = [2.0, 4.0, 6.0];
        let f = line_through_origin(&x, &y, &[0.1, 0.1, 0.1]).unwrap();
        assert!((f.params[0] - 2.0).abs() < 1e-12);
        // sigma_s = 1 / sqrt(sum x^2 / sigma^2) = 0.1 / sqrt(14)
        assert!((f.estimate(0).err.unwrap() - 0.1 / 14f64.sqrt()).abs() < 1e-12);
        let f = line_through_origin(&x, &y, &[0.0, 0.1, 0.1]).unwrap();
        assert!(!f.weighted);
        assert_eq!(f.estimate(0).err, Some(0.0));
        let f = line_through_origin(&[1.0], &[2.0], &[0.0]).unwrap();
        assert_eq!(f.estimate(0).err, None);
    }

    #[test]
    fn weighted_mean_scales_errors_by_the_scatter_only_upwards() {
        let f = weighted_mean(&[1.0, 1.0], &[1.0, 1.0]).unwrap();
        assert!((f.estimate(0).err.unwrap() - 1.0 / 2f64.sqrt()).abs() < 1e-12);
        // chi2 = 50 per dof = 50: error scaled by sqrt(50)
        let f = weighted_mean(&[0.0, 10.0], &[1.0, 1.0]).unwrap();
        assert!((f.params[0] - 5.0).abs() < 1e-12);
        assert!((f.estimate(0).err.unwrap() - (50f64 / 2.0).sqrt()).abs() < 1e-9);
    }

    struct Exp;
    impl Model for Exp {
        fn eval(&self, p: &[f64], x: &[f64]) -> f64 {
            p[0] * (p[1] * x[0]).exp()
        }
    }

    #[test]
    fn lm_recovers_an_exponential_and_refuses_an_undetermined_parameter() {
        let xs: Vec<Vec<f64>> = (0..10).map(|i| vec![i as f64 * 0.2]).collect();
        let y: Vec<f64> = xs.iter().map(|x| 3.0 * (-0.7 * x[0]).exp()).collect();
        let f = levenberg_marquardt(&Exp, &xs, &y, &[0.01; 10], &[1.0, 0.0]).unwrap();
        assert!((f.params[0] - 3.0).abs() < 1e-8 && (f.params[1] + 0.7).abs() < 1e-8);
        // all x = 0: the rate is not determined
        let xs0 = vec![vec![0.0]; 5];
        assert!(levenberg_marquardt(&Exp, &xs0, &[1.0; 5], &[0.1; 5], &[1.0, 0.5]).is_none());
    }
}
