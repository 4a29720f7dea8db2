//! How uncomfortable a simulated person is with a robot at a given distance and direction:
//! the simulator's truth about proxemics, which only evaluators and the study's generator
//! read. A robot never sees it; it learns an estimate from a study (issue 20,
//! `docs/SKILLS.md` "Comfortable approach").
//!
//! Discomfort rises as the robot comes closer, as a normal CDF in distance:
//! D(d, θ) = Φ((m(θ) − d) / s), where m(θ) is the distance at which the person is half
//! uncomfortable and s how gradually discomfort rises. m depends on who the person is
//! (their traits, plus an individual part no trait explains) and on the approach
//! direction θ (0 = from the front). The effects and their sizes, and the studies they rest
//! on, are in `docs/SKILLS.md`; the sizes are this simulator's choices within what those
//! studies report, not measurements.

use crate::rng::SimRng;

/// Who a person is, as far as their comfort with robots goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Traits {
    pub female: bool,
    /// Years.
    pub age: f64,
    /// 1 (none) to 5 (works with robots).
    pub robot_experience: u8,
    pub left_handed: bool,
    pub has_pets: bool,
}

/// The middle distance, metres, from the front, of a man of 30 with no robot experience and
/// no pets, before his individual part (centre to centre: Hall's personal-zone edge).
pub const REFERENCE_MIDDLE: f64 = 1.2;
/// Women keep this much more distance (m).
pub const FEMALE_EXTRA: f64 = 0.10;
/// Pet owners let a robot this much closer (m).
pub const PET_OWNER_CLOSER: f64 = 0.12;
/// Each step of robot experience above 1 lets a robot this much closer (m).
pub const EXPERIENCE_CLOSER: f64 = 0.05;
/// Each year of age above 30 adds this much (m); below 30 takes it away.
pub const AGE_EXTRA_PER_YEAR: f64 = 0.004;
/// From the side, the middle is this share closer than from the front (the population's
/// mean; each person's own share varies with [`SIDE_SPREAD`]).
pub const SIDE_CLOSER: f64 = 0.22;
/// The standard deviation of a person's own side share.
pub const SIDE_SPREAD: f64 = 0.04;
/// From the side of the writing hand, a robot may come this much closer at 90° (m).
pub const HAND_SIDE_CLOSER: f64 = 0.06;
/// The standard deviation of the individual part of the middle distance (m).
pub const INDIVIDUAL_SD: f64 = 0.05;
/// The range of how gradually discomfort rises, s (m).
pub const RISE: (f64, f64) = (0.10, 0.20);

/// One person's comfort with a robot near them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comfort {
    /// The middle distance from the front (m).
    pub front: f64,
    /// The share by which the middle shrinks from the front to the side.
    pub side_closer: f64,
    /// How much closer a robot may come from the writing hand's side at 90° (m).
    pub hand_side_closer: f64,
    pub left_handed: bool,
    /// How gradually discomfort rises: the standard deviation of the CDF (m).
    pub rise: f64,
}

impl Comfort {
    /// A person of `traits`, with their individual parts drawn from `rng`.
    pub fn draw(traits: &Traits, rng: &mut SimRng) -> Comfort {
        let front = REFERENCE_MIDDLE + if traits.female { FEMALE_EXTRA } else { 0.0 }
            - if traits.has_pets { PET_OWNER_CLOSER } else { 0.0 }
            - EXPERIENCE_CLOSER * f64::from(traits.robot_experience.clamp(1, 5) - 1)
            + AGE_EXTRA_PER_YEAR * (traits.age - 30.0)
            + rng.normal(0.0, INDIVIDUAL_SD);
        Comfort {
            front,
            side_closer: rng.normal(SIDE_CLOSER, SIDE_SPREAD).clamp(0.0, 0.5),
            hand_side_closer: HAND_SIDE_CLOSER,
            left_handed: traits.left_handed,
            rise: rng.range(RISE.0, RISE.1),
        }
    }

    /// The distance at which the person is half uncomfortable, approached from `angle`
    /// (radians, relative to where they face; positive = from their left). Behind them is
    /// taken as the mirror of the front half (θ and π − θ alike): the study the model
    /// learns from, like the original, approaches only from the front half.
    pub fn middle(&self, angle: f64) -> f64 {
        let wrapped = stdx::angle::wrap(angle);
        let side = wrapped.sin().abs(); // 0 front or back, 1 at the side
        let from_left = wrapped > 0.0;
        let writing_side = from_left == self.left_handed;
        let hand = if writing_side { self.hand_side_closer * side } else { 0.0 };
        self.front * (1.0 - self.side_closer * side * side) - hand
    }

    /// How uncomfortable, 0 to 1, with the robot at `distance` (m, centre to centre) from
    /// `angle`.
    pub fn discomfort(&self, distance: f64, angle: f64) -> f64 {
        stdx::normal::cdf((self.middle(angle) - distance) / self.rise)
    }

    /// The distance at which discomfort is `level` (0 < level < 1) from `angle`.
    pub fn contour(&self, level: f64, angle: f64) -> f64 {
        self.middle(angle) - self.rise * stdx::normal::quantile(level)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn reference() -> Comfort {
        Comfort { front: 1.2, side_closer: 0.2, hand_side_closer: 0.06, left_handed: false, rise: 0.15 }
    }

    #[test]
    fn discomfort_rises_as_the_robot_comes_closer_and_is_half_at_the_middle() {
        let c = reference();
        assert!((c.discomfort(1.2, 0.0) - 0.5).abs() < 1e-12);
        assert!(c.discomfort(2.0, 0.0) < 0.001 && c.discomfort(0.6, 0.0) > 0.999);
        let (far, near) = (c.contour(0.2, 0.0), c.contour(0.8, 0.0));
        assert!(far > 1.2 && near < 1.2 && (far - 1.2 - (1.2 - near)).abs() < 1e-9);
        assert!((c.discomfort(far, 0.0) - 0.2).abs() < 1e-9);
    }

    #[test]
    fn the_side_is_closer_and_the_writing_hand_side_closer_still() {
        let c = reference();
        let right = c.middle(-FRAC_PI_2);
        let left = c.middle(FRAC_PI_2);
        assert!((left - 1.2 * 0.8).abs() < 1e-12, "{left}");
        assert!((right - (1.2 * 0.8 - 0.06)).abs() < 1e-12, "a right-handed person from the right: {right}");
        assert!((c.middle(2.5) - c.middle(std::f64::consts::PI - 2.5)).abs() < 1e-12);
    }
}
