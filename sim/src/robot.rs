//! The robot's actuators: a differential drive and a one-joint arm, each with its limits.
//!
//! Commands set targets; every physics step moves the actual velocities towards them no
//! faster than the acceleration limits allow, as motor controllers do. The arm is driven
//! kinematically (its controller tracks perfectly within its limits) and reports the
//! torque it needs, including what it takes to hold against a person's push.

use crate::scenario::{ArmSpec, ArmSweep, RobotSpec};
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmMode {
    /// Go to this angle and hold it.
    Position(f64),
    /// Turn at this rate until a limit.
    Velocity(f64),
    /// Sweep between two angles, starting at `since` seconds.
    Sweep { sweep: ArmSweep, since: f64 },
}

/// The arm joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    pub mode: ArmMode,
    pub joint: JointState,
}

impl Arm {
    pub fn new(spec: &ArmSpec) -> Arm {
        let mode = match spec.motion {
            Some(sweep) => ArmMode::Sweep { sweep, since: 0.0 },
            None => ArmMode::Position(spec.start_angle),
        };
        Arm { mode, joint: JointState { angle: spec.start_angle, ..JointState::default() } }
    }

    /// The link's moment of inertia about the joint (a uniform rod), kg·m².
    fn inertia(spec: &ArmSpec) -> f64 {
        spec.mass * spec.length * spec.length / 3.0
    }

    /// Advances the joint one step of `dt` at time `now`; `external` is the torque others
    /// apply to the link (N·m), which the motor must cancel to keep its course.
    pub fn update(&mut self, spec: &ArmSpec, now: f64, dt: f64, external: f64) {
        let angle = self.joint.angle;
        let wanted_velocity = match self.mode {
            ArmMode::Position(target) => toward(target.clamp(spec.min_angle, spec.max_angle) - angle, spec),
            ArmMode::Velocity(rate) => rate.clamp(-spec.max_velocity, spec.max_velocity),
            ArmMode::Sweep { sweep, since } => {
                // A smooth back-and-forth: the cosine profile, followed within the limits.
                let mid = (sweep.from + sweep.to) / 2.0;
                let amplitude = (sweep.to - sweep.from) / 2.0;
                let phase = std::f64::consts::TAU * (now - since) / sweep.period.max(1e-3);
                let target = mid - amplitude * phase.cos();
                let feed = amplitude * std::f64::consts::TAU / sweep.period.max(1e-3) * phase.sin();
                (feed + toward(target - angle, spec)).clamp(-spec.max_velocity, spec.max_velocity)
            }
        };
        let previous = self.joint.velocity;
        let mut velocity = approach(previous, wanted_velocity, spec.max_accel * dt);
        let mut next = angle + velocity * dt;
        if next > spec.max_angle || next < spec.min_angle {
            next = next.clamp(spec.min_angle, spec.max_angle);
            velocity = 0.0;
        }
        let acceleration = (velocity - previous) / dt;
        self.joint =
            JointState { angle: next, velocity, acceleration, torque: Self::inertia(spec) * acceleration - external };
    }
}

/// The velocity that reaches an angle error `error` fastest without overshooting at the
/// acceleration limit (v = √(2·a·|e|)), capped at the speed limit.
fn toward(error: f64, spec: &ArmSpec) -> f64 {
    // The 0.8 leaves room for the step-wise braking, which lags the continuous law.
    let v = (2.0 * 0.8 * spec.max_accel * error.abs()).sqrt().min(spec.max_velocity);
    // Near the target, a proportional term stops the √ law from chattering.
    v.min(error.abs() * 20.0) * error.signum()
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn arm_reaches_a_position_without_overshoot_and_stops_at_limits() {
        let spec = ArmSpec::default();
        let mut arm = Arm::new(&spec);
        arm.mode = ArmMode::Position(0.8);
        let mut max = f64::MIN;
        for _ in 0..150 {
            arm.update(&spec, 0.0, 0.02, 0.0);
            max = max.max(arm.joint.angle);
            assert!(arm.joint.velocity.abs() <= spec.max_velocity + 1e-9);
            assert!(arm.joint.acceleration.abs() <= spec.max_accel + 1e-6);
        }
        assert!((arm.joint.angle - 0.8).abs() < 1e-3, "{}", arm.joint.angle);
        assert!(max < 0.8 + 0.01, "overshoot to {max}");
        arm.mode = ArmMode::Velocity(10.0);
        for _ in 0..200 {
            arm.update(&spec, 0.0, 0.02, 0.0);
        }
        assert_eq!(arm.joint.angle, spec.max_angle);
        assert_eq!(arm.joint.velocity, 0.0);
    }

    #[test]
    fn arm_torque_reflects_acceleration_and_pushes() {
        let spec = ArmSpec::default();
        let mut arm = Arm::new(&spec);
        arm.mode = ArmMode::Velocity(1.0);
        arm.update(&spec, 0.0, 0.02, 0.0);
        let inertia = spec.mass * spec.length * spec.length / 3.0;
        assert!((arm.joint.torque - inertia * spec.max_accel).abs() < 1e-9);
        arm.mode = ArmMode::Position(arm.joint.angle);
        for _ in 0..50 {
            arm.update(&spec, 0.0, 0.02, 0.0);
        }
        arm.update(&spec, 0.0, 0.02, 5.0);
        assert!((arm.joint.torque + 5.0).abs() < 0.5, "holding against a push: {}", arm.joint.torque);
    }

    #[test]
    fn sweep_goes_back_and_forth_between_its_angles() {
        let spec = ArmSpec {
            motion: Some(ArmSweep { from: -0.5, to: 0.5, period: 4.0 }),
            start_angle: -0.5,
            ..ArmSpec::default()
        };
        let mut arm = Arm::new(&spec);
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for i in 0..400 {
            arm.update(&spec, f64::from(i) * 0.02, 0.02, 0.0);
            lo = lo.min(arm.joint.angle);
            hi = hi.max(arm.joint.angle);
        }
        assert!(lo < -0.45 && hi > 0.45, "{lo}..{hi}");
        assert!(lo > -0.55 && hi < 0.55);
    }
}
