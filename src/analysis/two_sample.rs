//! Whether two samples come from one distribution: the two-sample Kolmogorov-Smirnov test, as
//! the clogging validation compares the avalanche sizes after two perturbations, or on two
//! engines. On integer sizes (ties) the asymptotic p-value is conservative: it rejects less often
//! than its level says.

/// The test's statistic and p-value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KsTest {
    /// The largest distance between the two empirical distribution functions.
    pub d: f64,
    /// The probability of a D at least this large if both samples came from one continuous
    /// distribution (Kolmogorov's limit with Stephens' small-sample correction).
    pub p: f64,
}

/// The test of samples `a` and `b`; None when either is empty.
pub fn ks(a: &[f64], b: &[f64]) -> Option<KsTest> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let sorted = |x: &[f64]| {
        let mut v = x.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    let (a, b) = (sorted(a), sorted(b));
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    // Walk both in order; at a tie step past every equal value on both sides before comparing.
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    let n = na * nb / (na + nb);
    let lambda = (n.sqrt() + 0.12 + 0.11 / n.sqrt()) * d;
    Some(KsTest {
        d,
        p: kolmogorov_q(lambda),
    })
}

/// Q(λ) = 2 Σ_k (-1)^(k-1) exp(-2 k² λ²), the tail of Kolmogorov's distribution.
fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=100 {
        let term = (-2.0 * (k * k) as f64 * lambda * lambda).exp();
        sum += if k % 2 == 1 { term } else { -term };
        if term < 1e-12 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::samples::exponential;

    /// Under the null (both samples exponential of one mean) p is uniform: it falls below 0.05
    /// in 5 % of 1000 pairs (binomial spread 0.7 %; 4 of them allowed). Means 20 and 40 have
    /// distribution functions at most 1/4 apart (at e^(-x/40) = 1/2), nearly twice the 0.136
    /// that D must pass at p = 0.05 with 200 sizes each (1.36 / sqrt(100)): told apart in
    /// nearly every pair.
    #[test]
    fn the_p_value_is_uniform_under_the_null_and_small_for_different_means() {
        let pairs = 1000;
        let below = (0..pairs)
            .filter(|&k| {
                let a = exponential(20.0, 100, 2 * k + 1);
                let b = exponential(20.0, 80, 2 * k + 2);
                ks(&a, &b).unwrap().p < 0.05
            })
            .count() as f64
            / pairs as f64;
        assert!(
            (below - 0.05).abs() < 4.0 * 0.0069,
            "rejected {below} under the null"
        );
        let told = (0..200)
            .filter(|&k| {
                let a = exponential(20.0, 200, 5000 + 2 * k);
                let b = exponential(40.0, 200, 5001 + 2 * k);
                ks(&a, &b).unwrap().p < 0.05
            })
            .count() as f64
            / 200.0;
        assert!(told > 0.9, "told apart in {told} of the pairs");
    }

    #[test]
    fn identical_samples_have_no_distance_and_disjoint_ones_the_largest() {
        let a = [1.0, 2.0, 2.0, 3.0];
        assert_eq!(ks(&a, &a).unwrap().d, 0.0);
        assert_eq!(ks(&a, &a).unwrap().p, 1.0);
        let far = ks(&a, &[10.0, 11.0, 12.0, 13.0]).unwrap();
        assert_eq!(far.d, 1.0);
        assert!(far.p < 0.05, "{far:?}");
        assert!(ks(&a, &[]).is_none());
    }
}
