//! `approach(person, distance)` and `follow(person, distance, lost_after)`: drive to a
//! person who may be moving, and stop facing them at a distance.
//!
//! Both aim at the point at `distance` from the person on the robot's side of them, facing
//! the person, and move that goal as the person moves (the navigator replans when it moved
//! more than 0.25 m). `approach` succeeds there; `follow` stays there until halted.

use std::sync::Arc;

use nalgebra::Point2;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use super::comfort_distance::comfortable_distance;
use super::kit::{step_navigator, stop_robot, MotionKit, Period};
use super::navigator::{Goal, NavConfig, NavStatus, Navigator};
use super::values::PersonKey;
use crate::perception::TrackedPerson;
use crate::robot::{self, Pose};
use stdx::angle::wrap;

use lang::catalog::{NodeSpec, PortSpec, PortType};

/// Drives up to a person and stops at a comfortable distance, facing them.
pub const APPROACH: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "whom to approach: a person record or a name"),
        PortSpec::optional(
            "distance",
            PortType::Distance,
            "0m",
            "where to stop; 0m = the person's comfortable distance (see comfort_distance)",
        ),
    ],
    description: "Drives up to a person, following them if they move, and stops at a comfortable distance facing them; by default Hall's personal-zone edge (1.2 m) adjusted by the approach angle.\n\
        - RUNNING while approaching\n\
        - SUCCESS at `distance` from the person, facing them\n\
        - FAILURE when the person is not in view or is lost, or cannot be reached\n\
        - halted: the robot stops",
    example: r#"approach(person: "Alice", distance: 1.2m)"#,
    ..NodeSpec::skill("approach")
};

/// Follows a person at a distance until halted or until they are lost.
pub const FOLLOW: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "whom to follow: a person record or a name"),
        PortSpec::optional("distance", PortType::Distance, "1.0m", "how far behind to keep"),
        PortSpec::optional(
            "lost_after",
            PortType::Duration,
            "3s",
            "how long the person may be out of view before giving up",
        ),
    ],
    description: "Follows a person, keeping `distance` behind them; it never succeeds on its own (put it under timeout or a parallel).\n\
        - RUNNING while following\n\
        - FAILURE when the person has been out of view for `lost_after`\n\
        - halted: the robot stops",
    example: r#"timeout(30s) { follow(person: "Alice", distance: 1.5m) }"#,
    ..NodeSpec::skill("follow")
};

/// How long `approach` tolerates losing sight of the person, seconds.
const APPROACH_LOST_AFTER: f64 = 2.0;
/// How close to the stopping point counts as there, metres.
const STOP_TOLERANCE: f64 = 0.15;

/// Whether the skill stops at the person or stays with them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Approach,
    Follow,
}

/// The shared state machine of `approach` and `follow`.
struct Pursuit {
    kit: Arc<MotionKit>,
    mode: Mode,
    key: PersonKey,
    /// 0 = the comfortable distance for the angle of approach.
    distance: f64,
    lost_after: f64,
    last_seen: Time,
    navigator: Option<Navigator>,
    period: Period,
}

impl Pursuit {
    fn new(kit: Arc<MotionKit>, mode: Mode) -> Pursuit {
        Pursuit {
            kit,
            mode,
            key: PersonKey(String::new()),
            distance: 0.0,
            lost_after: APPROACH_LOST_AFTER,
            last_seen: Time(0),
            navigator: None,
            period: Period::new(),
        }
    }

    fn start(
        &mut self,
        key: PersonKey,
        distance: f64,
        lost_after: f64,
        ctx: &mut SkillContext,
    ) -> Result<Status, SkillError> {
        if !(distance.is_finite() && distance >= 0.0) {
            return Err(SkillError::new(format!("`distance` should be 0 or more metres, found {distance}")));
        }
        self.key = key;
        self.distance = distance;
        self.lost_after = lost_after;
        self.last_seen = ctx.now();
        self.navigator = None;
        self.period.reset();
        self.step(ctx)
    }

    /// The stopping point and heading for `person` seen from `pose`.
    fn goal_for(&self, person: &TrackedPerson, pose: &Pose) -> Goal {
        let away = pose.position() - person.position;
        let bearing_from_person = if away.norm() > 1e-6 { away.y.atan2(away.x) } else { person.heading };
        let distance = if self.distance > 0.0 {
            self.distance
        } else {
            comfortable_distance(wrap(bearing_from_person - person.heading))
        };
        let at =
            person.position + nalgebra::Vector2::new(bearing_from_person.cos(), bearing_from_person.sin()) * distance;
        let facing = wrap(bearing_from_person + std::f64::consts::PI);
        Goal { at: Point2::new(at.x, at.y), heading: Some(facing), tolerance: STOP_TOLERANCE }
    }

    fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let period = self.period.next(ctx.now());
        let people = self.kit.people();
        let (pose, limits) = {
            let robot = robot::lock(self.kit.robot());
            (robot.pose(), robot.limits())
        };
        let Some(person) = self.key.find(&people).cloned() else {
            let unseen = ctx.now().as_secs_f64() - self.last_seen.as_secs_f64();
            if self.navigator.is_none() || unseen >= self.lost_after {
                stop_robot(&self.kit);
                let what = if self.navigator.is_none() { "is not in view" } else { "was lost from view" };
                ctx.explain_failure(format!("{} {what}", self.key.label()));
                self.navigator = None;
                return Ok(Status::Failure);
            }
            // keep going to where they were last seen
            return Ok(self.drive(period, ctx));
        };
        self.last_seen = ctx.now();
        let goal = self.goal_for(&person, &pose);
        match self.navigator.as_mut() {
            Some(navigator) => navigator.set_goal(goal),
            None => {
                let mut navigator = Navigator::new(self.kit.costmap()?, limits, NavConfig::default(), goal);
                navigator.set_target(Some(person.id.clone()));
                self.navigator = Some(navigator);
            }
        }
        Ok(self.drive(period, ctx))
    }

    fn drive(&mut self, period: f64, ctx: &mut SkillContext) -> Status {
        let Some(navigator) = self.navigator.as_mut() else { return Status::Failure };
        match step_navigator(&self.kit, navigator, period, ctx) {
            NavStatus::Running => Status::Running,
            NavStatus::Arrived => match self.mode {
                Mode::Approach => {
                    self.navigator = None;
                    Status::Success
                }
                // at the right distance: stand, and go on watching them
                Mode::Follow => Status::Running,
            },
            NavStatus::Failed(why) => {
                ctx.explain_failure(format!("cannot reach {}: {why}", self.key.label()));
                self.navigator = None;
                Status::Failure
            }
        }
    }

    fn halt(&mut self) {
        self.navigator = None;
        stop_robot(&self.kit);
    }
}

fn person_key(inputs: &Inputs) -> Result<PersonKey, SkillError> {
    PersonKey::from_value(&inputs.get("person").cloned().unwrap_or_default()).map_err(SkillError::new)
}

pub struct Approach {
    pursuit: Pursuit,
}

impl Approach {
    pub fn new(kit: Arc<MotionKit>) -> Approach {
        Approach { pursuit: Pursuit::new(kit, Mode::Approach) }
    }
}

impl Skill for Approach {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let key = person_key(inputs)?;
        self.pursuit.start(key, inputs.float("distance")?, APPROACH_LOST_AFTER, ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.pursuit.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.pursuit.halt();
    }
}

pub struct Follow {
    pursuit: Pursuit,
}

impl Follow {
    pub fn new(kit: Arc<MotionKit>) -> Follow {
        Follow { pursuit: Pursuit::new(kit, Mode::Follow) }
    }
}

impl Skill for Follow {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let key = person_key(inputs)?;
        let distance = inputs.float("distance")?;
        if distance <= 0.0 {
            return Err(SkillError::new(format!("`distance` should be above 0 m, found {distance}")));
        }
        self.pursuit.start(key, distance, inputs.float("lost_after")?, ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.pursuit.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.pursuit.halt();
    }
}
