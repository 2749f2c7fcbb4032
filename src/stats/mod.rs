//! Statistics over repeated runs (seeds) of one point.

/// The mean of runs given as (value, error) pairs, and its standard error: the spread between
/// the runs over sqrt(n), never less than the runs' own errors combined, sqrt(sum err_i^2) / n.
/// One run: its own error. The floor matters: a few seeds can agree by chance far better than
/// their statistics allow, and a single run's batch-means error misses the seed-to-seed
/// variation of the pack, which the spread captures.
pub fn mean_over_runs(runs: &[(f64, f64)]) -> (f64, f64) {
    assert!(!runs.is_empty(), "a mean needs at least one run");
    let n = runs.len() as f64;
    let mean = runs.iter().map(|r| r.0).sum::<f64>() / n;
    let own = runs.iter().map(|r| r.1 * r.1).sum::<f64>().sqrt() / n;
    if runs.len() == 1 {
        return (mean, own);
    }
    let var = runs.iter().map(|r| (r.0 - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt().max(own))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_or_own_errors_whichever_is_larger() {
        // Sample sd of {2, 4} is sqrt(2); over sqrt(2) runs: 1.
        assert_eq!(mean_over_runs(&[(2.0, 0.1), (4.0, 0.1)]), (3.0, 1.0));
        // Identical values: the own errors, sqrt(0.3^2 + 0.4^2) / 2 = 0.25.
        assert_eq!(mean_over_runs(&[(5.0, 0.3), (5.0, 0.4)]), (5.0, 0.25));
        assert_eq!(mean_over_runs(&[(7.0, 0.5)]), (7.0, 0.5));
    }
}

#[cfg(test)]
pub(crate) mod samples;
