//! The arm's motors: each joint driven by a velocity command, as a real arm's joint
//! controllers are, with the torque its motor can give and the angles its stops allow.
//!
//! The controller knows the arm's own dynamics but not who touches it: it asks for the
//! torques that would bring each joint's velocity to its command at the servo's rate
//! (computed torque, `τ = M(q)·k·(v − q̇) + b(q, q̇)`), within the motors' limits. A push
//! then moves the arm away from that plan and makes the motors work against it on the
//! following steps — both show in the joints' state and their sensed torques, which is what
//! a model of the arm's dynamics can notice.

use super::{Chain, Push};

/// What the motors and the stops allow, per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Radians, each joint's lowest and highest angle.
    pub angles: Vec<(f64, f64)>,
    /// Rad/s.
    pub velocity: Vec<f64>,
    /// N·m, the most each motor gives either way.
    pub torque: Vec<f64>,
}

/// The joints now: angles, velocities and the torques the motors gave on the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct Joints {
    pub angles: Vec<f64>,
    pub velocities: Vec<f64>,
    pub torques: Vec<f64>,
}

impl Joints {
    /// Still at `angles`.
    pub fn at(angles: &[f64]) -> Joints {
        Joints { angles: angles.to_vec(), velocities: vec![0.0; angles.len()], torques: vec![0.0; angles.len()] }
    }
}

/// The velocity servo: how fast it closes a velocity error, per second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Servo {
    pub rate: f64,
    /// Integration steps per call of [`Servo::step`], for the stiff contact of a push.
    pub substeps: usize,
}

impl Default for Servo {
    fn default() -> Servo {
        Servo { rate: 25.0, substeps: 4 }
    }
}

impl Servo {
    /// Advances `joints` by `dt` seconds under the velocity `commands` (each within its
    /// limit: a faster command is a faster limit, as a motor controller saturates) while
    /// `pushes` act on the links.
    pub fn step(
        &self,
        chain: &Chain,
        limits: &Limits,
        joints: &Joints,
        commands: &[f64],
        pushes: &[Push],
        dt: f64,
    ) -> Joints {
        let n = chain.joints();
        let mut next = joints.clone();
        let h = dt / self.substeps.max(1) as f64;
        for _ in 0..self.substeps.max(1) {
            let wanted: Vec<f64> = (0..n)
                .map(|i| {
                    let command = if commands[i].is_finite() { commands[i] } else { 0.0 };
                    let command = command.clamp(-limits.velocity[i], limits.velocity[i]);
                    // soft stops: a command towards a stop slows as the joint nears it, so the
                    // arm settles against it rather than slamming into it (a gain of a
                    // quarter of the servo's rate: the two in series are critically damped)
                    let (low, high) = limits.angles[i];
                    let soft = self.rate / 4.0;
                    let command =
                        command.clamp(-soft * (next.angles[i] - low).max(0.0), soft * (high - next.angles[i]).max(0.0));
                    self.rate * (command - next.velocities[i])
                })
                .collect();
            let planned = chain.inverse(&next.angles, &next.velocities, &wanted);
            let torques: Vec<f64> = (0..n).map(|i| planned[i].clamp(-limits.torque[i], limits.torque[i])).collect();
            let Some(accelerations) = chain.accelerations(&next.angles, &next.velocities, &torques, pushes) else {
                // an arm of massless links does not move
                return Joints { torques, ..next };
            };
            for (i, acceleration) in accelerations.iter().enumerate() {
                // semi-implicit Euler: the new velocity moves the angle
                let mut velocity = next.velocities[i] + acceleration * h;
                let mut angle = next.angles[i] + velocity * h;
                let (low, high) = limits.angles[i];
                if angle < low || angle > high {
                    // the stop: the joint rests against it
                    angle = angle.clamp(low, high);
                    velocity = 0.0;
                }
                next.velocities[i] = velocity;
                next.angles[i] = angle;
            }
            next.torques = torques;
        }
        next
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use super::super::Link;
    use super::*;

    fn arm() -> (Chain, Limits) {
        let chain = Chain::new(vec![
            Link { length: 0.3, mass: 1.5 },
            Link { length: 0.25, mass: 1.0 },
            Link { length: 0.15, mass: 0.5 },
        ]);
        let limits = Limits { angles: vec![(-1.6, 1.6); 3], velocity: vec![1.5; 3], torque: vec![8.0, 5.0, 2.0] };
        (chain, limits)
    }

    fn run(chain: &Chain, limits: &Limits, commands: &[f64], pushes: &[Push], steps: usize) -> Vec<Joints> {
        let servo = Servo::default();
        let mut joints = Joints::at(&[0.0; 3]);
        let mut out = Vec::new();
        for _ in 0..steps {
            joints = servo.step(chain, limits, &joints, commands, pushes, 0.02);
            out.push(joints.clone());
        }
        out
    }

    #[test]
    fn each_joint_reaches_its_commanded_velocity_and_a_too_fast_one_its_limit() {
        let (chain, limits) = arm();
        let states = run(&chain, &limits, &[0.5, -0.8, 9.0], &[], 25);
        let last = states.last().expect("stepped");
        assert!((last.velocities[0] - 0.5).abs() < 1e-3, "{last:?}");
        assert!((last.velocities[1] + 0.8).abs() < 1e-3, "{last:?}");
        assert!((last.velocities[2] - 1.5).abs() < 1e-3, "{last:?}");
        for state in &states {
            for i in 0..3 {
                assert!(state.torques[i].abs() <= limits.torque[i] + 1e-12, "{state:?}");
            }
        }
        let again = run(&chain, &limits, &[0.5, -0.8, 9.0], &[], 25);
        assert_eq!(states, again, "deterministic");
    }

    #[test]
    fn a_joint_slows_onto_its_stop_and_rests_there() {
        let (chain, limits) = arm();
        let states = run(&chain, &limits, &[1.5, 0.0, 0.0], &[], 100);
        let last = states.last().expect("stepped");
        assert!((last.angles[0] - 1.6).abs() < 1e-3 && last.angles[0] <= 1.6, "{last:?}");
        assert!(last.velocities[0].abs() < 1e-3, "{last:?}");
        // it arrives slowing down, not at full speed
        let arriving = states.iter().find(|s| s.angles[0] > 1.5).expect("arrives");
        assert!(arriving.velocities[0] < 1.0, "{arriving:?}");
        // a push still holds it against the stop
        let push = Push { link: 0, along: 0.2, force: Vector2::new(0.0, 30.0) };
        let pushed = run(&chain, &limits, &[1.5, 0.0, 0.0], &[push], 100);
        assert!(pushed.iter().all(|s| s.angles[0] <= 1.6));
    }

    #[test]
    fn a_push_moves_the_arm_off_its_course_and_the_motors_push_back() {
        let (chain, limits) = arm();
        let free = run(&chain, &limits, &[0.3, 0.0, 0.0], &[], 40);
        let push = Push { link: 2, along: 0.1, force: Vector2::new(0.0, -20.0) };
        let pushed = run(&chain, &limits, &[0.3, 0.0, 0.0], &[push], 40);
        let (f, p) = (free.last().expect("stepped"), pushed.last().expect("stepped"));
        assert!(p.angles[0] < f.angles[0] - 0.01, "pushed to the right: {:?} against {:?}", p.angles, f.angles);
        // the push turns the arm clockwise; the first motor resists it anticlockwise
        assert!(p.torques[0] > f.torques[0] + 1.0, "{:?} against {:?}", p.torques, f.torques);
    }
}
