//! `turn_to(target, tolerance)`: turns on the spot to face a person, a place, a point or a
//! heading, braking so that it stops on the heading instead of swinging past it.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::kit::{stop_robot, MotionKit};
use super::values::{destination, PersonKey};
use crate::robot::{self, DriveLimits};
use stdx::angle::wrap;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Turns on the spot to face a person, a place or a heading.
pub const TURN_TO: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required(
            "target",
            PortType::Any,
            "what to face: a person record, a name (people first, then places), a point [x, y], a pose, or a heading angle in the world frame",
        ),
        PortSpec::optional("tolerance", PortType::Angle, "5deg", "how close counts as facing it"),
    ],
    description: "Turns on the spot to face a person, a place or a heading.\n\
        - RUNNING while turning\n\
        - SUCCESS within `tolerance` of the target's direction\n\
        - FAILURE when the target is unknown or the person is not in view\n\
        - halted: the robot stops turning",
    example: r#"turn_to(target: "entrance")"#,
    ..NodeSpec::skill("turn_to")
};

/// Below this turn rate the robot counts as still, rad/s.
const STILL_TURN_RATE: f64 = 0.1;

/// What to face, resolved once; a person is looked up again on every tick.
#[derive(Debug, Clone, PartialEq)]
enum Facing {
    Heading(f64),
    Point(nalgebra::Point2<f64>),
    Person(PersonKey),
}

pub struct TurnTo {
    kit: Arc<MotionKit>,
    facing: Option<Facing>,
    tolerance: f64,
}

impl TurnTo {
    pub fn new(kit: Arc<MotionKit>) -> TurnTo {
        TurnTo { kit, facing: None, tolerance: 0.0 }
    }

    fn resolve(&self, target: &rhai::Dynamic) -> Result<Facing, String> {
        if let Ok(heading) = target.as_float().or_else(|_| target.as_int().map(|i| i as f64)) {
            return Ok(Facing::Heading(heading));
        }
        let people = self.kit.people();
        let robot = robot::lock(self.kit.robot());
        // a name is a person first, then a place
        if target.is_map() || target.is_string() {
            let key = PersonKey::from_value(target)?;
            if key.find(&people).is_some() && !key.0.is_empty() {
                return Ok(Facing::Person(key));
            }
            if target.is_map() && target.read_lock::<rhai::Map>().is_some_and(|m| m.contains_key("id")) {
                return Err(format!("{} is not in view", key.label()));
            }
        }
        match destination(target, robot.places()) {
            Ok(place) => Ok(Facing::Point(place.at)),
            // a name may have meant a person
            Err(why) if target.is_string() => {
                Err(format!("nobody called {:?} is in view, and {why}", target.to_string()))
            }
            Err(why) => Err(why),
        }
    }

    fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let Some(facing) = self.facing.clone() else {
            return Err(SkillError::new("turn_to was ticked before it started"));
        };
        let people = self.kit.people();
        let mut robot = robot::lock(self.kit.robot());
        let pose = robot.pose();
        let heading = match &facing {
            Facing::Heading(h) => *h,
            Facing::Point(p) => (p.y - pose.y).atan2(p.x - pose.x),
            Facing::Person(key) => match key.find(&people) {
                Some(person) => (person.position.y - pose.y).atan2(person.position.x - pose.x),
                None => {
                    robot.stop();
                    ctx.explain_failure(format!("{} was lost from view", key.label()));
                    return Ok(Status::Failure);
                }
            },
        };
        let error = wrap(heading - pose.heading);
        if error.abs() <= self.tolerance {
            robot.stop();
            let still = robot.velocity().1.abs() < STILL_TURN_RATE;
            return Ok(if still { Status::Success } else { Status::Running });
        }
        let rate = turn_rate(error, &robot.limits());
        robot.drive(0.0, rate);
        Ok(Status::Running)
    }
}

/// A turn rate towards `error` that can still brake to a stop at it.
pub fn turn_rate(error: f64, limits: &DriveLimits) -> f64 {
    let braking = (2.0 * limits.max_turn_accel * 0.8 * error.abs()).sqrt();
    (2.0 * error.abs()).min(braking).min(limits.max_turn_rate).max(0.15).copysign(error)
}

impl Skill for TurnTo {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let tolerance = inputs.float("tolerance")?;
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(SkillError::new(format!("`tolerance` should be an angle above 0, found {tolerance}")));
        }
        self.tolerance = tolerance;
        let target = inputs.get("target").cloned().unwrap_or_default();
        match self.resolve(&target) {
            Ok(facing) => {
                self.facing = Some(facing);
                self.step(ctx)
            }
            Err(why) => {
                ctx.explain_failure(why);
                Ok(Status::Failure)
            }
        }
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.facing = None;
        stop_robot(&self.kit);
    }
}
