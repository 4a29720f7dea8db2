//! What the proxemics networks read: the robot's distance on the study's grid, the approach
//! direction, and the person's profile with unknown attributes as their own values.

use std::f64::consts::FRAC_PI_2;

use crate::faces::profile::{Gender, Hand, Profile};

/// The study's approaches start this far from the person (m, centre to centre)...
pub const START: f64 = 3.0;
/// ...and a sample is taken every this many metres (0.2 m/s at 10 Hz).
pub const STEP: f64 = 0.02;
/// Samples from [`START`] to 0.3 m: the grid every curve is read on.
pub const POINTS: usize = 136;

/// The grid's `i`-th distance, far to near.
pub fn grid_distance(i: usize) -> f64 {
    START - STEP * i as f64
}

/// The categorical attributes, each a small vocabulary whose 0 is "unknown".
pub const CATEGORIES: [(&str, usize); 4] =
    [("gender", 3), ("robot_experience", 6), ("writing_hand", 3), ("has_pets", 3)];
/// The numbers read besides the embeddings: distance, angle, age and whether age is known.
pub const NUMBERS: usize = 4;

/// One approach's inputs apart from the distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoded {
    pub categories: [u32; 4],
    /// The approach angle folded onto the front quarter, as a share of 90°.
    pub angle: f32,
    /// (age − 30) / 10, and 1 when age is known (both 0 when not).
    pub age: [f32; 2],
}

/// The approach direction folded onto [0, π/2], and whether it comes from the person's left.
/// Behind is the mirror of the front (the study, like the original, only approached from
/// the front half); the left side is the mirror of the right with the writing hand swapped.
pub fn fold(angle: f64) -> (f64, bool) {
    let a = stdx::angle::wrap(angle);
    let side = a.abs();
    let folded = if side > FRAC_PI_2 { std::f64::consts::PI - side } else { side };
    (folded, a > 0.0)
}

/// The inputs for `profile` approached from `angle` (radians, relative to where the person
/// faces, positive from their left). The study approached from the right.
pub fn encode(profile: &Profile, angle: f64) -> Encoded {
    let (folded, from_left) = fold(angle);
    let gender = match profile.gender {
        Some(Gender::Female) => 1,
        Some(Gender::Male) => 2,
        Some(Gender::Other) | None => 0,
    };
    let hand = match (profile.writing_hand, from_left) {
        (None, _) => 0,
        (Some(Hand::Left), false) | (Some(Hand::Right), true) => 1,
        (Some(Hand::Right), false) | (Some(Hand::Left), true) => 2,
    };
    let pets = match profile.has_pets {
        None => 0,
        Some(false) => 1,
        Some(true) => 2,
    };
    let experience = profile.robot_experience.map_or(0, u32::from);
    let age = profile.age.map_or([0.0, 0.0], |a| [(a as f32 - 30.0) / 10.0, 1.0]);
    Encoded { categories: [gender, experience, hand, pets], angle: (folded / FRAC_PI_2) as f32, age }
}

/// The numbers of one step.
pub fn numbers(encoded: &Encoded, distance: f64) -> [f32; NUMBERS] {
    [((distance - 1.5) / 0.3) as f32, encoded.angle, encoded.age[0], encoded.age[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_left_side_is_the_right_with_the_hand_swapped_and_behind_mirrors_the_front() {
        let right_handed = Profile { writing_hand: Some(Hand::Right), ..Profile::default() };
        let left_handed = Profile { writing_hand: Some(Hand::Left), ..Profile::default() };
        assert_eq!(encode(&right_handed, 0.7), encode(&left_handed, -0.7));
        assert_eq!(encode(&right_handed, -0.7).categories[2], 2);
        let behind = encode(&right_handed, -(std::f64::consts::PI - 0.3));
        let front = encode(&right_handed, -0.3);
        assert!((behind.angle - front.angle).abs() < 1e-6);
        assert!((grid_distance(POINTS - 1) - 0.3).abs() < 1e-9);
    }
}
