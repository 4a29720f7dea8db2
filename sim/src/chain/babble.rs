//! Motor babbling: the random, smooth commands an arm explores its own dynamics with.
//!
//! The original's scheme, per step: a coin `π ~ Bernoulli(0.5)` picks one of two Gaussian
//! modes, `u ~ π·N(μ, σ²I) + (1 − π)·N(−μ, σ²I)`, and the action is smoothed with the last,
//! `aₜ = (u + aₜ₋₁) / 2`. With μ = 0.1 and σ = 0.05 every joint drifts one way or the other
//! for a few steps at a time. The original does not say its actions' unit; here an action
//! of 2μ is a joint's velocity limit ([`Babble::next`] gives `aₜ / 2μ × limit`), so that a
//! babbling arm turns about as fast as a working one — a model of its dynamics must know
//! the speeds it will be used at.

use crate::rng::{SimRng, Stream};

/// The original's μ and σ.
pub const MEAN: f64 = 0.1;
pub const SPREAD: f64 = 0.05;

/// The share of a joint's range near each stop that babbling turns away from.
pub const STOP_MARGIN: f64 = 0.1;

/// A seeded babbler for an arm of `joints()` joints.
#[derive(Clone, Debug)]
pub struct Babble {
    rng: SimRng,
    action: Vec<f64>,
    mean: f64,
    spread: f64,
}

impl Babble {
    /// A babbler from `seed` (episode `episode` of it) with the original's μ and σ.
    pub fn new(joints: usize, seed: u64, episode: u64) -> Babble {
        Babble {
            rng: SimRng::new(seed, Stream::Babble, episode),
            action: vec![0.0; joints],
            mean: MEAN,
            spread: SPREAD,
        }
    }

    pub fn joints(&self) -> usize {
        self.action.len()
    }

    /// The next action, smoothed with the last, in units of the velocity limits.
    pub fn next_action(&mut self) -> &[f64] {
        let sign = if self.rng.uniform() < 0.5 { 1.0 } else { -1.0 };
        for a in &mut self.action {
            let u = self.rng.normal(sign * self.mean, self.spread);
            *a = (u + *a) / 2.0;
        }
        &self.action
    }

    /// The next velocity commands, rad/s, for joints at `angles` between their `stops`: an
    /// action of 2μ is each joint's limit in `limits` (a larger one is clamped to it, as
    /// the servo would). Within [`STOP_MARGIN`] of a stop a joint's action turns away from
    /// it, so that the babbling explores the workspace and not the stops, as an arm's
    /// exploration is kept off its end stops.
    pub fn next(&mut self, limits: &[f64], angles: &[f64], stops: &[(f64, f64)]) -> Vec<f64> {
        let unit = 2.0 * self.mean;
        self.next_action();
        for ((a, angle), (low, high)) in self.action.iter_mut().zip(angles).zip(stops) {
            let margin = STOP_MARGIN * (high - low);
            if *angle > high - margin {
                *a = -a.abs();
            } else if *angle < low + margin {
                *a = a.abs();
            }
        }
        self.action.iter().zip(limits).map(|(a, limit)| (a / unit * limit).clamp(-limit, *limit)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_follow_the_two_modes_smoothed() {
        let mut babble = Babble::new(3, 7, 0);
        let actions: Vec<Vec<f64>> = (0..20_000).map(|_| babble.next_action().to_vec()).collect();
        // the steady spread of a = (u + a')/2 with u from ±μ, σ: E a = 0, E a² = E u² / 3
        let squares: f64 = actions.iter().map(|a| a[0] * a[0]).sum::<f64>() / actions.len() as f64;
        let mean: f64 = actions.iter().map(|a| a[0]).sum::<f64>() / actions.len() as f64;
        let expected = (MEAN * MEAN + SPREAD * SPREAD) / 3.0;
        assert!(mean.abs() < 0.003, "{mean}");
        assert!((squares - expected).abs() < 0.1 * expected, "{squares} against {expected}");
        // one coin for all joints: they lean the same way more often than not
        let together =
            actions.windows(2).filter(|w| (w[1][0] - w[0][0]).signum() == (w[1][1] - w[0][1]).signum()).count();
        assert!(together as f64 > 0.6 * actions.len() as f64, "{together}");
        let again: Vec<Vec<f64>> = {
            let mut babble = Babble::new(3, 7, 0);
            (0..20_000).map(|_| babble.next_action().to_vec()).collect()
        };
        assert_eq!(actions, again, "seeded");
        let other = Babble::new(3, 7, 1).next_action().to_vec();
        assert_ne!(other, actions[0], "episodes differ");
    }

    #[test]
    fn commands_scale_with_each_joints_limit() {
        let (mut a, mut b) = (Babble::new(2, 3, 0), Babble::new(2, 3, 0));
        let action = a.next_action().to_vec();
        let unit = 2.0 * MEAN;
        let stops = [(-1.0, 1.0); 2];
        assert_eq!(b.next(&[1.5, 3.0], &[0.0, 0.0], &stops), vec![action[0] / unit * 1.5, action[1] / unit * 3.0]);
    }

    #[test]
    fn near_a_stop_babbling_turns_away_from_it() {
        let mut babble = Babble::new(2, 5, 0);
        for _ in 0..200 {
            let commands = babble.next(&[1.0, 1.0], &[0.95, -0.95], &[(-1.0, 1.0); 2]);
            assert!(commands[0] <= 0.0 && commands[1] >= 0.0, "{commands:?}");
        }
    }
}
