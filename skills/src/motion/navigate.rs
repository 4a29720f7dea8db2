//! `navigate(to, tolerance)`: drives to a place among people (Nav2 `NavigateToPose`).
//!
//! The work is the [`Navigator`]'s; this file turns the skill's inputs into a goal and the
//! navigator's answers into statuses, with the reason in the trace when it gives up.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::kit::{drive_to_goal, stop_robot, MotionKit, Period};
use super::navigator::{Goal, NavConfig, Navigator};
use super::values::{destination, Destination};
use crate::robot;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Drives to a place among people (Nav2 `NavigateToPose`).
pub const NAVIGATE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required(
            "to",
            PortType::Place,
            "where to go: a named place, a point [x, y] or a pose {x, y, heading}",
        ),
        PortSpec::optional(
            "tolerance",
            PortType::Distance,
            "0.25m",
            "how close to the goal counts as arrived",
        ),
    ],
    description: "Drives to a place among people: A* on a costmap with social costs, then a dynamic-window local planner; replans when the path is blocked or the goal moves, and recovers when stuck (rotate, back up, wait).\n\
        - RUNNING while driving\n\
        - SUCCESS within `tolerance` of the goal (and facing its heading, when it has one)\n\
        - FAILURE when the place is unknown or unreachable, or recovery did not help; the trace says why\n\
        - halted: the robot stops",
    example: r#"navigate(to: "cafe", tolerance: 0.5m)"#,
    ..NodeSpec::skill("navigate")
};

/// A drive to one goal, shared by `navigate` and `go_home`.
pub struct Drive {
    kit: Arc<MotionKit>,
    navigator: Option<Navigator>,
    label: String,
    period: Period,
}

impl Drive {
    pub fn new(kit: Arc<MotionKit>) -> Drive {
        Drive { kit, navigator: None, label: String::new(), period: Period::new() }
    }

    /// Starts driving to `to` and takes the first step.
    pub fn start(&mut self, to: Destination, tolerance: f64, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(SkillError::new(format!("`tolerance` should be a distance above 0, found {tolerance}")));
        }
        let costmap = self.kit.costmap()?;
        let limits = robot::lock(self.kit.robot()).limits();
        let goal = Goal { at: to.at, heading: to.heading, tolerance };
        self.navigator = Some(Navigator::new(costmap, limits, NavConfig::default(), goal));
        self.label = to.label;
        self.period.reset();
        self.step(ctx)
    }

    pub fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let period = self.period.next(ctx.now());
        drive_to_goal(&self.kit, &mut self.navigator, period, &self.label, ctx)
    }

    pub fn halt(&mut self) {
        self.navigator = None;
        stop_robot(&self.kit);
    }
}

pub struct Navigate {
    drive: Drive,
}

impl Navigate {
    pub fn new(kit: Arc<MotionKit>) -> Navigate {
        Navigate { drive: Drive::new(kit) }
    }
}

impl Skill for Navigate {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let to = inputs.get("to").cloned().unwrap_or_default();
        let destination = {
            let robot = robot::lock(self.drive.kit.robot());
            destination(&to, robot.places())
        };
        match destination {
            Ok(to) => self.drive.start(to, inputs.float("tolerance")?, ctx),
            Err(why) => {
                ctx.explain_failure(why);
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
