//! `move_arm(to)` and `retract_arm()`: the arm to a pose, through `Robot::command_arm`,
//! RUNNING until its encoders say it is there.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use super::watch::ArmWatch;
use crate::robot::{self, ArmCommand, ArmSensing};

use lang::catalog::{NodeSpec, PortSpec, PortType, Range};

pub const MOVE_ARM: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("to", PortType::List, "the joints' angles from the shoulder out (`[30deg, -20deg, 10deg]`); joints left out hold where they are"),
        PortSpec::optional("pace", PortType::Float, "1.0", "the share of each joint's top speed to move at, above 0 and at most 1")
            .within(Range::Fraction),
        PortSpec::optional("tolerance", PortType::Angle, "2deg", "how near each joint must come").within(Range::Positive),
        PortSpec::optional("timeout", PortType::Duration, "5s", "how long the move may take").within(Range::Positive),
    ],
    output: None,
    output_fields: &[],
    description: "Moves the arm's joints to angles, each within its stops, at the joints' own speeds.\n\
        - RUNNING while the arm moves\n\
        - SUCCESS when every joint is within `tolerance` of its angle and still\n\
        - FAILURE when an angle is outside its joint's stops, the list is longer than the arm, the robot has no arm, or the arm is not there after `timeout` (something holds it)\n\
        - halted: the arm holds where it is",
    example: "move_arm(to: [40deg, 20deg, -20deg])",
    ..NodeSpec::skill("move_arm")
};

pub const RETRACT_ARM: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("timeout", PortType::Duration, "5s", "how long the move may take").within(Range::Positive)],
    output: None,
    output_fields: &[],
    description: "Folds the arm in, out of people's way: the shoulder turned to its lowest stop and every joint after it to its highest, so that the links fold back on each other.\n\
        - RUNNING while the arm folds\n\
        - SUCCESS when it is folded\n\
        - FAILURE when the robot has no arm, or the arm is not folded after `timeout`\n\
        - halted: the arm holds where it is",
    example: "retract_arm()",
    ..NodeSpec::skill("retract_arm")
};

/// Joints slower than this count as still, rad/s.
pub const STILL: f64 = 0.05;

/// Whether the arm is at `pose`: every joint within `tolerance` of its angle and still.
pub fn arrived(arm: &ArmSensing, pose: &[f64], tolerance: f64) -> bool {
    arm.angles.iter().zip(pose).zip(&arm.velocities).all(|((a, p), v)| (a - p).abs() <= tolerance && v.abs() <= STILL)
}

/// Where a move goes: the angles, or the folded pose of `retract_arm`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Goal {
    Angles,
    Folded,
}

pub struct MoveArm {
    watch: Arc<ArmWatch>,
    /// The number of this move's command to the arm.
    command: u64,
    goal: Goal,
    target: Vec<f64>,
    tolerance: f64,
    pace: f64,
    until: Time,
}

impl MoveArm {
    pub fn new(watch: Arc<ArmWatch>) -> MoveArm {
        MoveArm {
            watch,
            command: 0,
            goal: Goal::Angles,
            target: Vec::new(),
            tolerance: 0.0,
            pace: 1.0,
            until: Time::ZERO,
        }
    }

    pub fn retract(watch: Arc<ArmWatch>) -> MoveArm {
        MoveArm { goal: Goal::Folded, ..MoveArm::new(watch) }
    }

    fn arm(&self, ctx: &mut SkillContext) -> Option<ArmSensing> {
        let arm = robot::lock(self.watch.robot()).arm();
        if arm.is_none() {
            ctx.explain_failure("the robot has no arm");
        }
        arm
    }

    /// The full pose to go to, or why there is none.
    fn target(&self, arm: &ArmSensing, angles: &[f64]) -> Result<Vec<f64>, String> {
        match self.goal {
            Goal::Folded => {
                Ok(arm.joints.iter().enumerate().map(|(i, joint)| if i == 0 { joint.min } else { joint.max }).collect())
            }
            Goal::Angles => {
                if angles.len() > arm.joints.len() {
                    return Err(format!("{} angles for an arm of {} joints", angles.len(), arm.joints.len()));
                }
                let mut target = arm.angles.clone();
                for (i, (angle, joint)) in angles.iter().zip(&arm.joints).enumerate() {
                    if !(joint.min..=joint.max).contains(angle) {
                        return Err(format!(
                            "joint {i}'s {:.1}° is outside its stops, {:.1}° to {:.1}°",
                            angle.to_degrees(),
                            joint.min.to_degrees(),
                            joint.max.to_degrees()
                        ));
                    }
                    target[i] = *angle;
                }
                Ok(target)
            }
        }
    }

    fn attempt(&mut self, ctx: &mut SkillContext) -> Status {
        let Some(arm) = self.arm(ctx) else { return Status::Failure };
        if arrived(&arm, &self.target, self.tolerance) {
            return Status::Success;
        }
        if ctx.now() >= self.until {
            let worst = arm.angles.iter().zip(&self.target).map(|(a, t)| (a - t).abs()).fold(0.0, f64::max);
            ctx.explain_failure(format!(
                "the arm is still {:.1}° off after the timeout: something holds it",
                worst.to_degrees()
            ));
            self.watch.hold_unless_newer(self.command);
            return Status::Failure;
        }
        Status::Running
    }
}

impl Skill for MoveArm {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let timeout = inputs.float("timeout")?;
        self.until = Time::from_secs_f64(ctx.now().as_secs_f64() + timeout);
        let mut angles = Vec::new();
        if self.goal == Goal::Angles {
            self.tolerance = inputs.float("tolerance")?;
            self.pace = inputs.float("pace")?;
            if self.pace <= 0.0 {
                ctx.explain_failure("`pace` must be above 0: a move at no speed never arrives");
                return Ok(Status::Failure);
            }
            let list = inputs.get("to").and_then(|v| v.clone().into_typed_array::<f64>().ok());
            let list = list.or_else(|| {
                // whole numbers of radians come as ints
                inputs
                    .get("to")
                    .and_then(|v| v.clone().into_typed_array::<i64>().ok())
                    .map(|l| l.iter().map(|i| *i as f64).collect())
            });
            match list {
                Some(list) => angles = list,
                None => {
                    ctx.explain_failure("`to` should be a list of angles, such as [30deg, -20deg, 10deg]");
                    return Ok(Status::Failure);
                }
            }
        } else {
            self.tolerance = 2f64.to_radians();
            self.pace = 1.0;
        }
        let Some(arm) = self.arm(ctx) else { return Ok(Status::Failure) };
        match self.target(&arm, &angles) {
            Ok(target) => self.target = target,
            Err(why) => {
                ctx.explain_failure(why);
                return Ok(Status::Failure);
            }
        }
        self.command = self.watch.command(ArmCommand::Angles { angles: self.target.clone(), pace: self.pace });
        Ok(self.attempt(ctx))
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(self.attempt(ctx))
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.watch.hold_unless_newer(self.command);
    }
}
