//! Angles in radians.

use std::f64::consts::{PI, TAU};

/// The angle `a` wrapped onto `(-π, π]`: the signed turn from one heading to another.
///
/// The interval is half-open at `-π` so that every direction has exactly one value and a
/// turn of a half circle reads as `π` (turn left), whatever side it came from; callers that
/// only need the size of a turn take `abs()`, which is the same on either end. `%` keeps
/// an angle already in range bit for bit (where `rem_euclid` would add and take away `2π`
/// and round), so wrapping twice changes nothing.
pub fn wrap(a: f64) -> f64 {
    let a = a % TAU;
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::wrap;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};

    #[test]
    fn wraps_onto_minus_pi_exclusive_to_pi_inclusive() {
        assert_eq!(wrap(0.0), 0.0);
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap(TAU + FRAC_PI_2) - FRAC_PI_2).abs() < 1e-12);
        assert!((wrap(-TAU - FRAC_PI_2) + FRAC_PI_2).abs() < 1e-12);
        for i in -100..100 {
            let a = f64::from(i) * 0.37;
            let w = wrap(a);
            assert!(-PI < w && w <= PI, "{a} -> {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9, "{a} -> {w}");
            assert_eq!(wrap(w), w, "wrapping twice changes nothing");
        }
    }
}
