//! The size distribution of the disks (`disks.size`) and the diameters it draws from the seed.
//!
//! Lengths are in d, the diameter of the mono disk and, for `bidisperse`, of the small disks
//! (the large ones are `ratio` d); `uniform` and `lognormal` give their diameters in d directly.
//! One material density: a disk of diameter d_i has the mass m (d_i / d)^2 and the moment of
//! inertia m_i d_i^2 / 8 ([`crate::physics::units::mass_of`]).

use crate::files::number;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Smallest and largest diameter a distribution may give [d], and the largest ratio between
/// them: the reference engine's cells are as wide as the largest pair's reach, so a cell holds
/// about (ratio)^2 small disks; past 10 the neighbour search degrades to hundreds of candidates
/// per disk. (The time step is checked against the smallest pair's contact time separately.)
pub const MIN_DIAMETER: f64 = 0.1;
pub const MAX_DIAMETER: f64 = 10.0;
pub const MAX_RATIO: f64 = 10.0;

/// `disks.size`: `{"kind": "mono"}` (every disk d, the default), `{"kind": "bidisperse", "ratio":
/// R, "large_fraction": F}` (diameters d and R d, a number fraction F of large ones), `{"kind":
/// "uniform", "min": a, "max": b}` (diameters uniform in [a, b] d) or `{"kind": "lognormal",
/// "mean": m, "sigma": s, "min": a, "max": b}` (ln d_i normal with standard deviation s, the
/// untruncated mean diameter m d, truncated to [a, b] d by redrawing).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SizeDistribution {
    #[default]
    Mono,
    Bidisperse {
        ratio: f64,
        large_fraction: f64,
    },
    Uniform {
        min: f64,
        max: f64,
    },
    Lognormal {
        mean: f64,
        sigma: f64,
        min: f64,
        max: f64,
    },
}

/// A bad `disks.size`: the key, its value and what is allowed.
#[derive(Debug, PartialEq)]
pub struct SizeError {
    pub key: String,
    pub value: f64,
    pub allowed: String,
}

fn within(key: &str, value: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), SizeError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(SizeError {
            key: format!("disks.size.{key}"),
            value,
            allowed: allowed.into(),
        })
    }
}

impl SizeDistribution {
    pub fn is_mono(&self) -> bool {
        *self == SizeDistribution::Mono
    }

    /// Checks the parameters; the error names the key and the allowed range.
    pub fn validate(&self) -> Result<(), SizeError> {
        let (lo, hi) = (MIN_DIAMETER, MAX_DIAMETER);
        let diameter = format!("[{}, {}] d", number(lo), number(hi));
        let upper = |min: f64| {
            format!(
                "[disks.size.min = {}, {}] d (at most {} times the smallest diameter)",
                number(min),
                number((MAX_RATIO * min).min(hi)),
                number(MAX_RATIO)
            )
        };
        match *self {
            SizeDistribution::Mono => Ok(()),
            SizeDistribution::Bidisperse {
                ratio,
                large_fraction,
            } => {
                let r = format!("[1, {}] (large over small diameter)", number(MAX_RATIO));
                within("ratio", ratio, 1.0, MAX_RATIO, &r)?;
                within("large_fraction", large_fraction, 0.0, 1.0, "[0, 1]")
            }
            SizeDistribution::Uniform { min, max }
            | SizeDistribution::Lognormal { min, max, .. } => {
                within("min", min, lo, hi, &diameter)?;
                within("max", max, min, (MAX_RATIO * min).min(hi), &upper(min))?;
                if let SizeDistribution::Lognormal { mean, sigma, .. } = *self {
                    within("mean", mean, min, max, "[disks.size.min, disks.size.max] d")?;
                    within("sigma", sigma, 0.0, 2.0, "[0, 2] (of ln d)")?;
                }
                Ok(())
            }
        }
    }

    /// The smallest and largest diameter the distribution can give [d].
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            SizeDistribution::Mono => (1.0, 1.0),
            SizeDistribution::Bidisperse {
                ratio,
                large_fraction,
            } => {
                if large_fraction >= 1.0 {
                    (ratio, ratio)
                } else if large_fraction <= 0.0 {
                    (1.0, 1.0)
                } else {
                    (1.0, ratio)
                }
            }
            SizeDistribution::Uniform { min, max }
            | SizeDistribution::Lognormal { min, max, .. } => (min, max),
        }
    }

    /// The diameters of `count` disks [d], drawn from `seed` (their own stream: the placement's
    /// positions are drawn from the seed as before). Bidisperse takes exactly round(F N) large.
    pub fn diameters(&self, count: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5121_e5d1_a3e7_e12a);
        match *self {
            SizeDistribution::Mono => vec![1.0; count],
            SizeDistribution::Bidisperse {
                ratio,
                large_fraction,
            } => {
                let large = (large_fraction * count as f64).round() as usize;
                let mut d = vec![ratio; large];
                d.resize(count, 1.0);
                d
            }
            SizeDistribution::Uniform { min, max } => (0..count)
                .map(|_| {
                    if max > min {
                        rng.random_range(min..=max)
                    } else {
                        min
                    }
                })
                .collect(),
            SizeDistribution::Lognormal {
                mean,
                sigma,
                min,
                max,
            } => {
                // ln d ~ N(mu, sigma^2) with mean diameter exp(mu + sigma^2 / 2) = m.
                let mu = mean.ln() - 0.5 * sigma * sigma;
                (0..count)
                    .map(|_| loop {
                        let d = (mu + sigma * standard_normal(&mut rng)).exp();
                        if (min..=max).contains(&d) {
                            break d;
                        }
                    })
                    .collect()
            }
        }
    }

    /// Which size class a diameter belongs to, for the per-class flow of a bidisperse run.
    pub fn class_of(&self, diameter: f64) -> Option<&'static str> {
        match *self {
            SizeDistribution::Bidisperse { ratio, .. } if ratio > 1.0 => {
                Some(if diameter > 0.5 * (1.0 + ratio) {
                    "large"
                } else {
                    "small"
                })
            }
            _ => None,
        }
    }
}

/// A standard normal deviate (Box–Muller; the generator is ours, so the stream is fixed).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bidisperse_takes_exactly_the_fraction_of_large_disks() {
        let d = SizeDistribution::Bidisperse {
            ratio: 1.4,
            large_fraction: 0.5,
        }
        .diameters(1001, 3);
        assert_eq!(d.iter().filter(|&&x| x == 1.4).count(), 501);
        assert_eq!(d.iter().filter(|&&x| x == 1.0).count(), 500);
    }

    #[test]
    fn lognormal_has_its_mean_and_stays_in_bounds() {
        // Untruncated mean 1.2 d, sigma 0.2: the bounds 0.5..3 are more than 4 sigma of ln d
        // away, so the sample mean of 20000 is 1.2 within 4 standard errors, the standard
        // deviation of a lognormal being mean sqrt(exp(sigma^2) - 1).
        let s = SizeDistribution::Lognormal {
            mean: 1.2,
            sigma: 0.2,
            min: 0.5,
            max: 3.0,
        };
        let d = s.diameters(20000, 1);
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let sd = 1.2 * ((0.2f64 * 0.2).exp() - 1.0).sqrt();
        assert!((mean - 1.2).abs() < 4.0 * sd / (20000f64).sqrt(), "{mean}");
        assert!(d.iter().all(|x| (0.5..=3.0).contains(x)));
        assert_eq!(d, s.diameters(20000, 1), "same seed, same sizes");
    }
}
