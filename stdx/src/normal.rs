//! The standard normal distribution's CDF and its inverse.

/// Φ(x): the probability that a standard normal draw is at most `x`.
pub fn cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Φ⁻¹(p) for `p` in (0, 1), by bisection on [`cdf`] to 1e-12; ±∞ at 0 and 1, NaN outside.
pub fn quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (-40.0, 40.0);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert!((cdf(0.0) - 0.5).abs() < 1e-15);
        assert!((cdf(1.959_963_985) - 0.975).abs() < 1e-9);
        assert!((quantile(0.8) - 0.841_621_234).abs() < 1e-8);
        assert!((quantile(0.2) + quantile(0.8)).abs() < 1e-10);
        assert!(quantile(1.5).is_nan());
    }
}
