//! Smoothing a person's hand raises into a discomfort curve: a weighted Gaussian kernel
//! density estimate of where discomfort grew, and its CDF taken from far to near.
//!
//! Each rise of the hand is a sample at the distance where it happened, weighted by how
//! much the hand rose. Discomfort at distance d is the share of the rises that had
//! happened by the time the robot reached d, that is at distances of d or more:
//! T(d) = Σᵢ wᵢ·Φ((dᵢ − d)/h) / Σᵢ wᵢ, which falls from 1 near the person to 0 far away.
//! The bandwidth h is Silverman's rule of thumb, h = 0.9·min(σ̂, IQR/1.34)·n^(−1/5), with the
//! weighted standard deviation and quartiles, and n the effective sample size (Σw)²/Σw².

/// The bandwidth never goes below this (m): a single rise would otherwise make a step.
pub const MIN_BANDWIDTH: f64 = 0.01;

/// A smoothed discomfort curve over distance.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscomfortCdf {
    samples: Vec<(f64, f64)>,
    total: f64,
    pub bandwidth: f64,
}

impl DiscomfortCdf {
    /// The curve of rises `(distance, weight)`; `None` when no weight is positive.
    pub fn fit(rises: &[(f64, f64)]) -> Option<DiscomfortCdf> {
        let samples: Vec<(f64, f64)> =
            rises.iter().copied().filter(|(d, w)| d.is_finite() && w.is_finite() && *w > 0.0).collect();
        let total: f64 = samples.iter().map(|(_, w)| w).sum();
        if total <= 0.0 {
            return None;
        }
        let bandwidth = silverman(&samples, total).max(MIN_BANDWIDTH);
        Some(DiscomfortCdf { samples, total, bandwidth })
    }

    /// Discomfort at `distance`, 0 to 1.
    pub fn at(&self, distance: f64) -> f64 {
        let h = self.bandwidth;
        self.samples.iter().map(|(d, w)| w * stdx::normal::cdf((d - distance) / h)).sum::<f64>() / self.total
    }
}

/// Silverman's rule with weights.
fn silverman(samples: &[(f64, f64)], total: f64) -> f64 {
    let mean = samples.iter().map(|(d, w)| d * w).sum::<f64>() / total;
    let variance = samples.iter().map(|(d, w)| w * (d - mean).powi(2)).sum::<f64>() / total;
    let squares: f64 = samples.iter().map(|(_, w)| w * w).sum();
    let effective = total * total / squares;
    let iqr = weighted_quantile(samples, total, 0.75) - weighted_quantile(samples, total, 0.25);
    let spread = if iqr > 0.0 { variance.sqrt().min(iqr / 1.34) } else { variance.sqrt() };
    0.9 * spread * effective.powf(-0.2)
}

/// The smallest sample distance at which the cumulative weight reaches `q` of the total.
fn weighted_quantile(samples: &[(f64, f64)], total: f64, q: f64) -> f64 {
    let mut sorted = samples.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut seen = 0.0;
    for (d, w) in &sorted {
        seen += w;
        if seen >= q * total {
            return *d;
        }
    }
    sorted.last().map_or(0.0, |(d, _)| *d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_falls_from_one_near_to_zero_far_and_is_half_at_the_weighted_median() {
        let rises: Vec<(f64, f64)> = (0..40).map(|i| (1.0 + 0.01 * f64::from(i - 20), 1.0)).collect();
        let cdf = DiscomfortCdf::fit(&rises).unwrap();
        assert!(cdf.at(0.3) > 0.999 && cdf.at(2.0) < 0.001);
        assert!((cdf.at(0.995) - 0.5).abs() < 0.05, "{}", cdf.at(0.995));
        let mut previous = 1.0;
        for i in 0..100 {
            let v = cdf.at(0.5 + 0.01 * f64::from(i));
            assert!(v <= previous + 1e-12);
            previous = v;
        }
        // Silverman on 40 points spread ±0.2 m uniformly: σ ≈ 0.116, IQR/1.34 ≈ 0.149
        assert!((cdf.bandwidth - 0.9 * 0.1155 * 40f64.powf(-0.2)).abs() < 0.005, "{}", cdf.bandwidth);
    }

    #[test]
    fn weights_count_and_nothing_to_fit_is_none() {
        let even = DiscomfortCdf::fit(&[(2.0, 1.0), (1.0, 1.0)]).unwrap();
        assert!((even.at(1.5) - 0.5).abs() < 1e-9, "{}", even.at(1.5));
        let weighted = DiscomfortCdf::fit(&[(2.0, 3.0), (1.0, 1.0)]).unwrap();
        assert!(weighted.at(1.5) > 0.65 && weighted.at(0.0) > 0.99, "{}", weighted.at(1.5));
        assert!(DiscomfortCdf::fit(&[(1.0, 0.0), (f64::NAN, 1.0)]).is_none());
    }
}
