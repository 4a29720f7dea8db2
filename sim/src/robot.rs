//! The robot's actuators: a differential drive and an arm, each with its limits.
//!
//! Commands set targets; every physics step moves the actual velocities towards them no
//! faster than the limits allow, as motor controllers do. The arm is a chain of links with
//! real dynamics (`chain`): its joints' servos turn position and sweep targets into
//! velocity commands, their motors give the torques within their limits, and a person's
//! push moves it off its course, which the joints' state and torques show.

use crate::chain::babble::Babble;
use crate::chain::servo::{Joints, Limits, Servo};
use crate::chain::{Chain, Push};
use crate::scenario::{ArmMotion, ArmSpec, ArmSweep, RobotSpec};
use crate::state::JointState;

/// The drive: commanded and actual wheel-level velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    target_speed: f64,
    target_turn: f64,
    pub speed: f64,
    pub turn_rate: f64,
}

impl Drive {
    pub fn new() -> Drive {
        Drive { target_speed: 0.0, target_turn: 0.0, speed: 0.0, turn_rate: 0.0 }
    }

    /// Sets the velocity to reach, clamped to the robot's limits (reverse at half speed).
    pub fn command(&mut self, spec: &RobotSpec, speed: f64, turn_rate: f64) {
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        self.target_speed = finite(speed).clamp(-spec.max_speed / 2.0, spec.max_speed);
        self.target_turn = finite(turn_rate).clamp(-spec.max_turn_rate, spec.max_turn_rate);
    }

    /// The velocities being driven to.
    pub fn target(&self) -> (f64, f64) {
        (self.target_speed, self.target_turn)
    }

    /// Moves the actual velocities towards the targets for one step of `dt`.
    pub fn update(&mut self, spec: &RobotSpec, dt: f64) {
        self.speed = approach(self.speed, self.target_speed, spec.max_accel * dt);
        self.turn_rate = approach(self.turn_rate, self.target_turn, spec.max_turn_accel * dt);
    }
}

impl Default for Drive {
    fn default() -> Drive {
        Drive::new()
    }
}

fn approach(current: f64, target: f64, max_change: f64) -> f64 {
    current + (target - current).clamp(-max_change, max_change)
}

/// What the arm has been told to do.
#[derive(Clone, Debug, PartialEq)]
pub enum ArmMode {
    /// Go to these joint angles and hold them.
    Position(Vec<f64>),
    /// Turn each joint at this rate until a stop.
    Velocity(Vec<f64>),
    /// The first joint sweeps between two angles, starting at `since` seconds; the others
    /// go to and hold `hold`.
    Sweep { sweep: ArmSweep, since: f64, hold: Vec<f64> },
    /// Motor babbling: the random commands of `chain::babble`.
    Babble,
}

/// The arm: its joints moved by their servos (`chain::servo`) under what it has been
/// told, and under the pushes of people's hands.
#[derive(Clone, Debug)]
pub struct Arm {
    pub mode: ArmMode,
    chain: Chain,
    limits: Limits,
    brake: Vec<f64>,
    servo: Servo,
    joints: Joints,
    accelerations: Vec<f64>,
    babble: Babble,
    /// The velocities last commanded, one per joint.
    commands: Vec<f64>,
    /// The share of each joint's top speed a position move runs at.
    pace: f64,
}

impl Arm {
    /// The arm at its start, doing its `motion`; `seed` seeds its babbling.
    pub fn new(spec: &ArmSpec, seed: u64) -> Arm {
        let links = &spec.links;
        let start = spec.start_angles();
        let mode = match spec.motion {
            Some(ArmMotion::Sweep(sweep)) => ArmMode::Sweep { sweep, since: 0.0, hold: start.clone() },
            Some(ArmMotion::Babble) => ArmMode::Babble,
            None => ArmMode::Position(start.clone()),
        };
        Arm {
            mode,
            chain: spec.chain(),
            limits: Limits {
                angles: links.iter().map(|l| (l.min_angle, l.max_angle)).collect(),
                velocity: links.iter().map(|l| l.max_velocity).collect(),
                torque: links.iter().map(|l| l.max_torque).collect(),
            },
            brake: links.iter().map(|l| l.max_accel).collect(),
            servo: Servo::default(),
            joints: Joints::at(&start),
            accelerations: vec![0.0; links.len()],
            babble: Babble::new(links.len(), seed, 0),
            commands: vec![0.0; links.len()],
            pace: 1.0,
        }
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The joints now, from the shoulder out.
    pub fn joints(&self) -> Vec<JointState> {
        (0..self.chain.joints())
            .map(|i| JointState {
                angle: self.joints.angles[i],
                velocity: self.joints.velocities[i],
                acceleration: self.accelerations[i],
                torque: self.joints.torques[i],
            })
            .collect()
    }

    /// The joint angles now.
    pub fn angles(&self) -> &[f64] {
        &self.joints.angles
    }

    /// The velocities the servos were last told, rad/s, one per joint.
    pub fn commands(&self) -> &[f64] {
        &self.commands
    }

    /// Sets the first joints' targets (`ArmMode::Position`), reached at `pace` (0 to 1) of
    /// each joint's top speed; the joints beyond hold where they are. Targets outside a
    /// joint's stops go to the stop.
    pub fn go_to(&mut self, angles: &[f64], pace: f64) {
        self.pace = pace;
        let mut targets = self.joints.angles.clone();
        for (target, angle) in targets.iter_mut().zip(angles) {
            *target = *angle;
        }
        self.mode = ArmMode::Position(targets);
    }

    /// Sets the first joints' velocities (`ArmMode::Velocity`); the joints beyond hold still.
    pub fn turn_at(&mut self, rates: &[f64]) {
        let mut velocities = vec![0.0; self.chain.joints()];
        for (velocity, rate) in velocities.iter_mut().zip(rates) {
            *velocity = *rate;
        }
        self.mode = ArmMode::Velocity(velocities);
    }

    /// Holds every joint where it is.
    pub fn hold(&mut self) {
        self.pace = 1.0;
        self.mode = ArmMode::Position(self.joints.angles.clone());
    }

    /// Advances the arm one step of `dt` at time `now` while `pushes` act on its links.
    pub fn update(&mut self, now: f64, dt: f64, pushes: &[Push]) {
        let n = self.chain.joints();
        let angles = self.joints.angles.clone();
        let commands: Vec<f64> = match &self.mode {
            ArmMode::Position(targets) => (0..n)
                .map(|i| {
                    let (low, high) = self.limits.angles[i];
                    self.toward(i, targets[i].clamp(low, high) - angles[i])
                })
                .collect(),
            ArmMode::Velocity(rates) => rates.clone(),
            ArmMode::Sweep { sweep, since, hold } => (0..n)
                .map(|i| {
                    if i > 0 {
                        return self.toward(i, hold[i] - angles[i]);
                    }
                    // A smooth back-and-forth: the cosine profile, followed within the limits.
                    let mid = (sweep.from + sweep.to) / 2.0;
                    let amplitude = (sweep.to - sweep.from) / 2.0;
                    let period = sweep.period.max(1e-3);
                    let phase = std::f64::consts::TAU * (now - since) / period;
                    let target = mid - amplitude * phase.cos();
                    let feed = amplitude * std::f64::consts::TAU / period * phase.sin();
                    feed + self.toward(0, target - angles[0])
                })
                .collect(),
            ArmMode::Babble => self.babble.next(&self.limits.velocity, &angles, &self.limits.angles),
        };
        let commands: Vec<f64> =
            commands.iter().zip(&self.limits.velocity).map(|(c, limit)| c.clamp(-limit, *limit)).collect();
        let before = self.joints.velocities.clone();
        self.joints = self.servo.step(&self.chain, &self.limits, &self.joints, &commands, pushes, dt);
        self.accelerations = self.joints.velocities.iter().zip(&before).map(|(v, b)| (v - b) / dt).collect();
        self.commands = commands;
    }

    /// The velocity that closes joint `joint`'s angle error `error` fastest without
    /// overshooting when braking at its `max_accel` (v = √(2·a·|e|)), capped at its speed.
    fn toward(&self, joint: usize, error: f64) -> f64 {
        // The 0.8 leaves room for the step-wise braking, which lags the continuous law.
        let v = (2.0 * 0.8 * self.brake[joint] * error.abs()).sqrt().min(self.limits.velocity[joint] * self.pace);
        // Near the target a proportional term takes over, its gain a quarter of the servo's
        // rate: the two in series are critically damped, so the joint settles without
        // overshoot.
        v.min(error.abs() * self.servo.rate / 4.0) * error.signum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::LinkSpec;

    #[test]
    fn drive_respects_acceleration_and_speed_limits() {
        let spec = RobotSpec::default();
        let mut drive = Drive::new();
        drive.command(&spec, 5.0, -9.0);
        assert_eq!(drive.target(), (spec.max_speed, -spec.max_turn_rate));
        drive.update(&spec, 0.02);
        assert!((drive.speed - spec.max_accel * 0.02).abs() < 1e-12);
        for _ in 0..200 {
            drive.update(&spec, 0.02);
        }
        assert!((drive.speed - spec.max_speed).abs() < 1e-12);
        assert!((drive.turn_rate + spec.max_turn_rate).abs() < 1e-12);
        drive.command(&spec, -5.0, f64::NAN);
        assert_eq!(drive.target(), (-spec.max_speed / 2.0, 0.0));
    }

    fn one_link() -> ArmSpec {
        ArmSpec::default()
    }

    #[test]
    fn arm_reaches_a_position_without_overshoot_and_stops_at_limits() {
        let spec = one_link();
        let link = spec.links[0];
        let mut arm = Arm::new(&spec, 1);
        arm.go_to(&[0.8], 1.0);
        let mut max = f64::MIN;
        for _ in 0..150 {
            arm.update(0.0, 0.02, &[]);
            let joint = arm.joints()[0];
            max = max.max(joint.angle);
            assert!(joint.velocity.abs() <= link.max_velocity + 1e-9);
            assert!(joint.torque.abs() <= link.max_torque + 1e-9);
        }
        assert!((arm.angles()[0] - 0.8).abs() < 1e-3, "{}", arm.angles()[0]);
        assert!(max < 0.8 + 0.01, "overshoot to {max}");
        arm.turn_at(&[10.0]);
        for _ in 0..200 {
            arm.update(0.0, 0.02, &[]);
        }
        assert!((arm.angles()[0] - link.max_angle).abs() < 1e-3 && arm.angles()[0] <= link.max_angle);
        assert!(arm.joints()[0].velocity.abs() < 1e-3);
    }

    #[test]
    fn a_push_moves_a_holding_arm_off_its_angle_and_its_motor_works_against_it() {
        let mut arm = Arm::new(&one_link(), 1);
        for _ in 0..50 {
            arm.update(0.0, 0.02, &[]);
        }
        assert!(arm.joints()[0].torque.abs() < 1e-6, "holding still takes nothing");
        // 12 N across the link near its tip, to the left
        let push = Push { link: 0, along: 0.5, force: nalgebra::Vector2::new(0.0, 12.0) };
        for _ in 0..25 {
            arm.update(0.0, 0.02, &[push]);
        }
        let joint = arm.joints()[0];
        assert!(joint.angle > 0.005 && joint.angle < 0.2, "yields a little: {}", joint.angle);
        assert!((joint.torque + 6.0).abs() < 1.0, "the motor holds against 6 N·m: {}", joint.torque);
        for _ in 0..100 {
            arm.update(0.0, 0.02, &[]);
        }
        assert!(arm.angles()[0].abs() < 1e-3, "and goes back: {}", arm.angles()[0]);
    }

    #[test]
    fn go_to_moves_the_first_joints_and_holds_the_rest() {
        let spec = ArmSpec {
            links: vec![LinkSpec { length: 0.3, start_angle: 0.2, ..LinkSpec::default() }; 3],
            ..ArmSpec::default()
        };
        let mut arm = Arm::new(&spec, 1);
        arm.go_to(&[-0.4], 1.0);
        for _ in 0..200 {
            arm.update(0.0, 0.02, &[]);
        }
        let angles = arm.angles();
        assert!((angles[0] + 0.4).abs() < 1e-2 && (angles[1] - 0.2).abs() < 1e-2 && (angles[2] - 0.2).abs() < 1e-2);
        assert_eq!(arm.joints().len(), 3);
    }

    #[test]
    fn babbling_moves_every_joint() {
        let spec = ArmSpec {
            links: vec![LinkSpec { length: 0.3, ..LinkSpec::default() }; 3],
            motion: Some(ArmMotion::Babble),
            ..ArmSpec::default()
        };
        let mut arm = Arm::new(&spec, 4);
        let mut moved = [0.0f64; 3];
        for _ in 0..500 {
            arm.update(0.0, 0.02, &[]);
            for (m, j) in moved.iter_mut().zip(arm.joints()) {
                *m = m.max(j.velocity.abs());
            }
        }
        assert!(moved.iter().all(|m| *m > 0.05), "{moved:?}");
    }

    #[test]
    fn sweep_goes_back_and_forth_between_its_angles() {
        let spec = ArmSpec {
            links: vec![LinkSpec { start_angle: -0.5, ..LinkSpec::default() }],
            motion: Some(ArmMotion::Sweep(ArmSweep { from: -0.5, to: 0.5, period: 4.0 })),
            ..ArmSpec::default()
        };
        let mut arm = Arm::new(&spec, 1);
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for i in 0..400 {
            arm.update(f64::from(i) * 0.02, 0.02, &[]);
            lo = lo.min(arm.angles()[0]);
            hi = hi.max(arm.angles()[0]);
        }
        assert!(lo < -0.45 && hi > 0.45, "{lo}..{hi}");
        assert!(lo > -0.55 && hi < 0.55);
    }
}
