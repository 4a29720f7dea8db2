//! `wait_for_person(timeout, within) -> person`: waits until someone comes up to the robot.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use super::kit::MotionKit;
use super::values::person_record;
use crate::robot;

use lang::catalog::{NodeSpec, PortSpec, PortType};

use super::values::PERSON_FIELDS;

/// Waits until a person comes up to the robot.
pub const WAIT_FOR_PERSON: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("timeout", PortType::Duration, "30s", "how long to wait"),
        PortSpec::optional("within", PortType::Distance, "2.0m", "how close the person must come"),
    ],
    output: Some(PortType::Person),
    output_fields: PERSON_FIELDS,
    description: "Waits until a person comes within `within` of the robot, and binds them.\n\
        - RUNNING while nobody is near\n\
        - SUCCESS when someone is (the nearest, when several are), binding the person\n\
        - FAILURE after `timeout`",
    example: "wait_for_person(timeout: 30s) -> visitor",
    ..NodeSpec::skill("wait_for_person")
};

pub struct WaitForPerson {
    kit: Arc<MotionKit>,
    until: Time,
    within: f64,
}

impl WaitForPerson {
    pub fn new(kit: Arc<MotionKit>) -> WaitForPerson {
        WaitForPerson { kit, until: Time(0), within: 0.0 }
    }

    fn step(&mut self, ctx: &mut SkillContext) -> Status {
        let people = self.kit.people();
        let pose = robot::lock(self.kit.robot()).pose();
        // people come nearest first
        if let Some(person) = people.into_iter().find(|p| (p.position - pose.position()).norm() <= self.within) {
            ctx.set_output(person_record(&person, &pose));
            return Status::Success;
        }
        if ctx.now() >= self.until {
            ctx.explain_failure(format!("nobody came within {:.1} m", self.within));
            return Status::Failure;
        }
        Status::Running
    }
}

impl Skill for WaitForPerson {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let timeout = inputs.float("timeout")?;
        self.within = inputs.float("within")?;
        if !(self.within.is_finite() && self.within > 0.0) {
            return Err(SkillError::new(format!("`within` should be a distance above 0, found {}", self.within)));
        }
        self.until = Time(ctx.now().0.saturating_add(Time::from_secs_f64(timeout.max(0.0)).0));
        Ok(self.step(ctx))
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(self.step(ctx))
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
