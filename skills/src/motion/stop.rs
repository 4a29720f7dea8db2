//! `stop()`: brakes to a standstill within the drive's acceleration limits.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::kit::{stop_robot, MotionKit};
use crate::robot;

use lang::catalog::NodeSpec;

/// Brakes to a standstill.
pub const STOP: NodeSpec = NodeSpec {
    description: "Brakes to a standstill within the robot's acceleration limits.\n\
        - RUNNING while slowing down\n\
        - SUCCESS once the robot stands still (at once if it already does)",
    example: "stop()",
    ..NodeSpec::skill("stop")
};

/// Below these speeds the robot stands still (m/s, rad/s).
const STILL_SPEED: f64 = 0.02;
const STILL_TURN_RATE: f64 = 0.05;

pub struct Stop {
    kit: Arc<MotionKit>,
}

impl Stop {
    pub fn new(kit: Arc<MotionKit>) -> Stop {
        Stop { kit }
    }

    fn step(&mut self) -> Status {
        let mut robot = robot::lock(self.kit.robot());
        robot.stop();
        let (v, w) = robot.velocity();
        if v.abs() < STILL_SPEED && w.abs() < STILL_TURN_RATE {
            Status::Success
        } else {
            Status::Running
        }
    }
}

impl Skill for Stop {
    fn on_start(&mut self, _inputs: &Inputs, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(self.step())
    }

    fn on_running(&mut self, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(self.step())
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        stop_robot(&self.kit);
    }
}
