//! Piecewise-constant discrete distributions, sampled by inverting their CDF (Pharr, Jakob &
//! Humphreys, *Physically Based Rendering*, 4th ed., §A.4.2), with the sample reused inside the
//! chosen bin so that stratification carries over to the next decision.

/// A discrete distribution over `n` bins with probabilities proportional to given weights.
#[derive(Clone, Debug)]
pub struct Distribution1d {
    /// CDF at the bins' upper edges; the last entry is 1.
    cdf: Vec<f32>,
    /// Sum of the weights it was built from.
    total: f64,
}

impl Distribution1d {
    /// From non-negative weights (negative and non-finite weights count as 0). All zero (or
    /// empty): `total()` is 0 and every bin is equally likely.
    #[must_use]
    pub fn new(weights: impl IntoIterator<Item = f32>) -> Self {
        let clean = |w: f32| {
            if w.is_finite() && w > 0.0 {
                f64::from(w)
            } else {
                0.0
            }
        };
        let weights: Vec<f64> = weights.into_iter().map(clean).collect();
        let total: f64 = weights.iter().sum();
        let n = weights.len();
        let mut acc = 0.0f64;
        let cdf = weights
            .iter()
            .enumerate()
            .map(|(i, w)| {
                acc += if total > 0.0 {
                    w / total
                } else {
                    1.0 / n as f64
                };
                if i + 1 == n {
                    1.0
                } else {
                    acc as f32
                }
            })
            .collect();
        Self { cdf, total }
    }

    /// Number of bins.
    #[must_use]
    pub fn len(&self) -> usize {
        self.cdf.len()
    }

    /// True without bins.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.cdf.is_empty()
    }

    /// Sum of the weights.
    #[must_use]
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Probability of bin `i`.
    #[inline]
    #[must_use]
    pub fn pmf(&self, i: usize) -> f32 {
        self.cdf[i] - if i == 0 { 0.0 } else { self.cdf[i - 1] }
    }

    /// Chooses a bin for u ∈ [0, 1): returns it, its probability and u rescaled to [0, 1)
    /// within the bin. Bins of probability 0 are never chosen. Panics when empty.
    #[inline]
    #[must_use]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        let i = self
            .cdf
            .partition_point(|&c| c <= u)
            .min(self.cdf.len() - 1);
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        let pmf = self.cdf[i] - lo;
        let remapped = if pmf > 0.0 {
            ((u - lo) / pmf).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.0
        };
        (i, pmf, remapped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_chosen_in_proportion_to_their_weights() {
        let weights = [1.0f32, 0.0, 3.0, 4.0, 0.5, 1.5];
        let total: f32 = weights.iter().sum();
        let d = Distribution1d::new(weights);
        assert_eq!(d.len(), weights.len());
        let n = 100_000;
        let mut counts = [0usize; 6];
        let mut remapped_sum = [0.0f64; 6];
        for k in 0..n {
            let u = (k as f32 + 0.5) / n as f32;
            let (i, pmf, r) = d.sample(u);
            assert!((pmf - weights[i] / total).abs() < 1e-6);
            assert!((0.0..1.0).contains(&r));
            counts[i] += 1;
            remapped_sum[i] += f64::from(r);
        }
        for i in 0..6 {
            let expected = f64::from(weights[i] / total);
            assert!(
                (counts[i] as f64 / n as f64 - expected).abs() < 1e-4,
                "bin {i}"
            );
            if counts[i] > 0 {
                // The rescaled sample is uniform within the bin: mean ½.
                assert!((remapped_sum[i] / counts[i] as f64 - 0.5).abs() < 1e-3);
            }
        }
        assert_eq!(counts[1], 0, "a zero-weight bin is never chosen");
        assert!((d.total() - f64::from(total)).abs() < 1e-9);
    }

    #[test]
    fn all_zero_weights_are_uniform() {
        let d = Distribution1d::new([0.0f32, f32::NAN, -1.0, 0.0]);
        assert_eq!(d.total(), 0.0);
        for i in 0..4 {
            assert!((d.pmf(i) - 0.25).abs() < 1e-7);
        }
        assert_eq!(d.sample(0.99).0, 3);
    }
}
