//! `go_home(tolerance)`: back to the place named `home`, facing its heading.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::kit::MotionKit;
use super::navigate::Drive;
use super::values::{find_place, Destination};
use crate::robot;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Drives back to the place named `home` (the robot's dock).
pub const GO_HOME: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "tolerance",
        PortType::Distance,
        "0.1m",
        "how close to home counts as arrived",
    )],
    description: "Drives back to the place named `home`, the robot's dock, and faces its heading; navigate(to: \"home\") with a tighter tolerance.\n\
        - RUNNING while driving\n\
        - SUCCESS at home\n\
        - FAILURE when the world has no `home` or it cannot be reached\n\
        - halted: the robot stops",
    example: "go_home()",
    ..NodeSpec::skill("go_home")
};

pub struct GoHome {
    drive: Drive,
    kit: Arc<MotionKit>,
}

impl GoHome {
    pub fn new(kit: Arc<MotionKit>) -> GoHome {
        GoHome { drive: Drive::new(kit.clone()), kit }
    }
}

impl Skill for GoHome {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let home = {
            let robot = robot::lock(self.kit.robot());
            find_place("home", robot.places()).map(|home| Destination {
                at: home.at,
                heading: home.heading,
                label: "\"home\"".to_owned(),
            })
        };
        match home {
            Some(home) => self.drive.start(home, inputs.float("tolerance")?, ctx),
            None => {
                ctx.explain_failure("this world has no place named \"home\" (add one under `places:`)");
                Ok(Status::Failure)
            }
        }
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.drive.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.drive.halt();
    }
}
