//! Seeded samples of known distributions for the statistical unit tests: an estimator is tested
//! on draws whose true parameter is known. ChaCha8, as the placement uses, so a seed is the same
//! stream on every machine.

use crate::compute::avalanches::{Avalanche, Cause};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` exponential deviates of mean `mean`.
pub fn exponential(mean: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| -mean * (1.0 - rng.random::<f64>()).ln())
        .collect()
}

/// `n` sizes s >= 0 with P(s) = (1 - p)^s p, p = 1 - exp(-rate): each disk clogs with p.
pub fn geometric(rate: f64, n: usize, seed: u64) -> Vec<u64> {
    exponential(1.0 / rate, n, seed)
        .into_iter()
        .map(|x| x.floor() as u64)
        .collect()
}

/// A stream of standard normal deviates (Box-Muller).
pub fn normals(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    move || {
        let (u, w): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * w).cos()
    }
}

/// Avalanches of these sizes after a jet, without arches.
pub fn jet_avalanches(sizes: &[u64]) -> Vec<Avalanche> {
    sizes
        .iter()
        .map(|&size| Avalanche {
            cause: Cause::Jet,
            size,
            t_start: 0.0,
            t_clog: 1.0,
            retries: 0,
            arch: None,
        })
        .collect()
}
