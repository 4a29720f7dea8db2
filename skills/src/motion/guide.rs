//! `guide(to, who, max_gap, lost_after, tolerance)`: leads a person to a place.
//!
//! It navigates at walking pace (0.7 m/s, slower than a person walks, so that they keep
//! up), and whenever the person falls more than `max_gap` behind it stops, turns to them
//! and waits. It succeeds at the place with the person close; it fails when the person has
//! been out of view for `lost_after`.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use super::kit::{drive_to_goal, stop_robot, MotionKit, Period};
use super::navigator::{Goal, NavConfig, Navigator};
use super::turn_to::turn_rate;
use super::values::{destination, PersonKey};
use crate::robot;
use stdx::angle::wrap;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Leads a person to a place, waiting for them when they fall behind.
pub const GUIDE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("to", PortType::Place, "where to lead them: a named place, a point or a pose"),
        PortSpec::required("who", PortType::Person, "whom to lead: a person or face record, or a name"),
        PortSpec::optional(
            "max_gap",
            PortType::Distance,
            "2.0m",
            "how far behind the person may fall before the robot waits for them",
        ),
        PortSpec::optional(
            "lost_after",
            PortType::Duration,
            "20s",
            "how long the person may be out of view before giving up",
        ),
        PortSpec::optional("tolerance", PortType::Distance, "0.5m", "how close to the goal counts as arrived"),
    ],
    description: "Leads a person to a place: navigates there at walking pace, looks back, and waits when they fall more than `max_gap` behind.\n\
        - RUNNING while leading or waiting\n\
        - SUCCESS when the robot is at the place and the person within `max_gap`\n\
        - FAILURE when the place is unreachable or the person was lost for `lost_after`\n\
        - halted: the robot stops",
    example: r#"guide(to: "toilets", who: "Alice")"#,
    ..NodeSpec::skill("guide")
};

/// Leading pace, m/s: people walk at 1.2–1.4 m/s, and a guide they must chase is no guide.
const GUIDING_SPEED: f64 = 0.7;
/// After waiting, the robot leads on once the person is within this fraction of `max_gap`.
const RESUME_FRACTION: f64 = 0.8;

pub struct Guide {
    kit: Arc<MotionKit>,
    navigator: Option<Navigator>,
    who: PersonKey,
    /// The person as the trace names them: their name once seen, else the key.
    who_label: String,
    label: String,
    max_gap: f64,
    lost_after: f64,
    last_seen: Time,
    waiting: bool,
    period: Period,
}

impl Guide {
    pub fn new(kit: Arc<MotionKit>) -> Guide {
        Guide {
            kit,
            navigator: None,
            who: PersonKey(String::new()),
            who_label: String::new(),
            label: String::new(),
            max_gap: 0.0,
            lost_after: 0.0,
            last_seen: Time(0),
            waiting: false,
            period: Period::new(),
        }
    }

    fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let period = self.period.next(ctx.now());
        let people = self.kit.people();
        let pose = robot::lock(self.kit.robot()).pose();
        let gap = match self.who.find(&people) {
            Some(person) => {
                self.last_seen = ctx.now();
                if !person.name.is_empty() {
                    self.who_label = person.name.clone();
                }
                if let Some(navigator) = self.navigator.as_mut() {
                    // the person walks after the robot: not an obstacle on its path
                    navigator.set_target(Some(person.id.clone()));
                }
                Some((person.position - pose.position(), person.position))
            }
            None => None,
        };
        let unseen = ctx.now().as_secs_f64() - self.last_seen.as_secs_f64();
        if gap.is_none() && unseen >= self.lost_after {
            stop_robot(&self.kit);
            ctx.explain_failure(format!("lost {} for {:.0} s", self.who_label, self.lost_after));
            self.navigator = None;
            return Ok(Status::Failure);
        }
        // Wait when they fall more than `max_gap` behind, and lead on once they are well
        // within it again, so that a visitor walking at the edge does not make the robot
        // stop and go.
        let resume_gap = self.max_gap * RESUME_FRACTION;
        let behind = match gap {
            None => true,
            Some((offset, _)) if self.waiting => offset.norm() > resume_gap,
            Some((offset, _)) => offset.norm() > self.max_gap,
        };
        if behind {
            if !self.waiting {
                ctx.log(format!("waiting for {}", self.who_label));
                self.waiting = true;
            }
            let mut robot = robot::lock(self.kit.robot());
            match gap {
                // face them while waiting, so they see where the robot is
                Some((offset, _)) => {
                    let error = wrap(offset.y.atan2(offset.x) - pose.heading);
                    let w = if error.abs() > 0.2 { turn_rate(error, &robot.limits()) } else { 0.0 };
                    robot.drive(0.0, w);
                }
                None => robot.stop(),
            }
            return Ok(Status::Running);
        }
        self.waiting = false;
        drive_to_goal(&self.kit, &mut self.navigator, period, &self.label, ctx)
    }
}

impl Skill for Guide {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let to = inputs.get("to").cloned().unwrap_or_default();
        self.who = PersonKey::from_value(&inputs.get("who").cloned().unwrap_or_default()).map_err(SkillError::new)?;
        self.max_gap = inputs.float("max_gap")?;
        self.lost_after = inputs.float("lost_after")?;
        let tolerance = inputs.float("tolerance")?;
        if !(self.max_gap.is_finite() && self.max_gap > 0.0 && tolerance.is_finite() && tolerance > 0.0) {
            return Err(SkillError::new("`max_gap` and `tolerance` should be distances above 0"));
        }
        let (destination, limits) = {
            let robot = robot::lock(self.kit.robot());
            (destination(&to, robot.places()), robot.limits())
        };
        let destination = match destination {
            Ok(d) => d,
            Err(why) => {
                ctx.explain_failure(why);
                return Ok(Status::Failure);
            }
        };
        let config = NavConfig { max_speed: Some(GUIDING_SPEED), ..NavConfig::default() };
        let goal = Goal { at: destination.at, heading: destination.heading, tolerance };
        self.navigator = Some(Navigator::new(self.kit.costmap()?, limits, config, goal));
        self.label = destination.label;
        self.who_label = self.who.label();
        self.last_seen = ctx.now();
        self.waiting = false;
        self.period.reset();
        self.step(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.navigator = None;
        stop_robot(&self.kit);
    }
}
