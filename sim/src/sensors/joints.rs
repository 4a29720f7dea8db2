//! The arm's own sensors: each joint's encoder (angle), its velocity estimate and its
//! torque sensor, each with its noise.

use crate::rng::{SimRng, Stream};
use crate::scenario::JointNoise;
use crate::state::JointState;

/// The joints as their sensors read them, from the shoulder out.
#[derive(Clone, Debug, PartialEq)]
pub struct JointReading {
    /// Radians.
    pub angles: Vec<f64>,
    /// Rad/s.
    pub velocities: Vec<f64>,
    /// N·m.
    pub torques: Vec<f64>,
}

/// Reads `joints` with `noise` (Gaussian, seeded by the world's seed and the step).
pub fn read(joints: &[JointState], noise: &JointNoise, seed: u64, step: u64) -> JointReading {
    let mut rng = SimRng::new(seed, Stream::Joints, step);
    let mut noisy = |value: f64, sd: f64| if sd > 0.0 { value + rng.normal(0.0, sd) } else { value };
    let angles = joints.iter().map(|j| noisy(j.angle, noise.angle)).collect();
    let velocities = joints.iter().map(|j| noisy(j.velocity, noise.velocity)).collect();
    let torques = joints.iter().map(|j| noisy(j.torque, noise.torque)).collect();
    JointReading { angles, velocities, torques }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_has_its_spread_and_none_is_exact() {
        let joints = [JointState { angle: 0.5, velocity: -0.2, acceleration: 0.0, torque: 3.0 }];
        let exact = read(&joints, &JointNoise { angle: 0.0, velocity: 0.0, torque: 0.0 }, 1, 0);
        assert_eq!((exact.angles[0], exact.velocities[0], exact.torques[0]), (0.5, -0.2, 3.0));
        let noise = JointNoise::default();
        let torques: Vec<f64> = (0..4000).map(|step| read(&joints, &noise, 1, step).torques[0] - 3.0).collect();
        let sd = (torques.iter().map(|t| t * t).sum::<f64>() / torques.len() as f64).sqrt();
        assert!((sd - noise.torque).abs() < 0.1 * noise.torque, "{sd}");
        assert_eq!(read(&joints, &noise, 1, 7), read(&joints, &noise, 1, 7), "a reading is a function of the step");
    }
}
