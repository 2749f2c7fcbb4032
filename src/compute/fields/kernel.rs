//! The coarse-graining kernel phi(r): a normalised, radially symmetric weight of finite range
//! (Goldhirsch 2010; Weinhart et al. 2012). Its integral over the plane is 1, so the density
//! field of one disk integrates to its mass.

use serde::{Deserialize, Serialize};

/// The kernel's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// exp(-r^2 / 2 w^2), cut off at 3 w and renormalised.
    Gaussian,
    /// Lucy's polynomial (1 + 3 r/c)(1 - r/c)^3, smooth to zero at its range c; c is chosen so
    /// that its standard deviation per axis is w (c = w sqrt(56/5) = 3.35 w).
    Lucy,
}

/// A kernel of width `w` [d]: its standard deviation per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kernel {
    pub kind: KernelKind,
    pub width: f64,
    /// The range beyond which the kernel is zero [d].
    pub cutoff: f64,
    norm: f64,
    inv_2w2: f64,
}

/// The Gaussian kernel's range in widths.
pub const GAUSSIAN_CUTOFF: f64 = 3.0;

impl Kernel {
    pub fn new(kind: KernelKind, width: f64) -> Self {
        let pi = std::f64::consts::PI;
        let (cutoff, norm) = match kind {
            KernelKind::Gaussian => {
                let c = GAUSSIAN_CUTOFF * width;
                // The mass the cut-off drops: the integral of the full Gaussian beyond c.
                let kept = 1.0 - (-0.5 * GAUSSIAN_CUTOFF * GAUSSIAN_CUTOFF).exp();
                (c, 1.0 / (2.0 * pi * width * width * kept))
            }
            KernelKind::Lucy => {
                let c = width * (56.0f64 / 5.0).sqrt();
                (c, 5.0 / (pi * c * c))
            }
        };
        Kernel {
            kind,
            width,
            cutoff,
            norm,
            inv_2w2: 0.5 / (width * width),
        }
    }

    /// phi at squared distance `r2` [1/d^2].
    #[inline(always)]
    pub fn at(&self, r2: f64) -> f64 {
        if r2 >= self.cutoff * self.cutoff {
            return 0.0;
        }
        match self.kind {
            KernelKind::Gaussian => self.norm * (-r2 * self.inv_2w2).exp(),
            KernelKind::Lucy => {
                let s = r2.sqrt() / self.cutoff;
                let u = 1.0 - s;
                self.norm * (1.0 + 3.0 * s) * u * u * u
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel integrates to 1 over the plane (fine radial quadrature, independent of any grid).
    #[test]
    fn both_kernels_integrate_to_one() {
        for kind in [KernelKind::Gaussian, KernelKind::Lucy] {
            let k = Kernel::new(kind, 0.5);
            let n = 20_000;
            let dr = k.cutoff / n as f64;
            let sum: f64 = (0..n)
                .map(|i| {
                    let r = (i as f64 + 0.5) * dr;
                    2.0 * std::f64::consts::PI * r * k.at(r * r) * dr
                })
                .sum();
            assert!((sum - 1.0).abs() < 1e-6, "{kind:?}: {sum}");
            // Standard deviation per axis is w: <r^2> = 2 w^2 (the Gaussian's cut-off trims it).
            let var: f64 = (0..n)
                .map(|i| {
                    let r = (i as f64 + 0.5) * dr;
                    2.0 * std::f64::consts::PI * r.powi(3) * k.at(r * r) * dr
                })
                .sum();
            assert!((var / (2.0 * 0.25) - 1.0).abs() < 0.06, "{kind:?}: {var}");
        }
    }
}
