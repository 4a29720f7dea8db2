//! `approach(person, distance)` and `follow(person, distance, lost_after)`: drive to a
//! person who may be moving, and stop facing them at a distance.
//!
//! Both aim at the point at `distance` from the person on the robot's side of them, facing
//! the person, and move that goal as the person moves (the navigator replans when it moved
//! more than 0.25 m). `approach` succeeds there; `follow` stays there until halted.

use std::sync::Arc;

use nalgebra::Point2;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status, Time};

use super::comfort_distance::{comfort_for, known_profile, ComfortModelChoice};
use super::costmap::is_lethal;
use super::kit::{step_navigator, stop_robot, MotionKit, Period};
use super::navigator::{Goal, NavConfig, NavStatus, Navigator};
use super::values::PersonKey;
use crate::faces::profile::Profile;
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
        PortSpec::optional(
            "comfort",
            PortType::String,
            r#""learned""#,
            "with distance 0m: \"learned\" = the proxemics model with the person's profile; \"formula\" = the fixed formula",
        ),
        PortSpec::optional(
            "from",
            PortType::String,
            r#""here""#,
            "\"here\" = stop on the robot's side of the person; \"front\" = within 45° of where they face, so that they see the robot come and it sees their face",
        ),
    ],
    description: "Drives up to a person, following them if they move, and stops facing them at a comfortable distance: by default where the learned proxemics model (comfort_distance) puts half of their discomfort for the side it arrives from, to within 5 cm. The trace says which model answered.\n\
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

/// With `from: "front"`, the stop is at most this far round from where the person faces:
/// people prefer a robot that comes from the front, a little to one side (Dautenhahn et
/// al. 2006), and a face is only seen from the front.
const FRONT_HALF_ANGLE: f64 = std::f64::consts::FRAC_PI_4;

/// A new track this near where a lost person was last seen (m), and this slow (m/s), is
/// taken for them.
const REACQUIRE_WITHIN: f64 = 0.5;
const REACQUIRE_SPEED: f64 = 0.5;

/// How long `approach` tolerates losing sight of the person, seconds.
const APPROACH_LOST_AFTER: f64 = 2.0;
/// ... and with `from: "front"`.
const FRONT_LOST_AFTER: f64 = 6.0;
/// How close to the stopping point counts as there for `approach`, metres: a person's
/// comfort band is about ±0.13 m wide, so a stop must land well inside it.
const APPROACH_TOLERANCE: f64 = 0.05;
/// How many times `approach` drives again after an arrival more than its tolerance
/// off the distance wanted.
const MAX_CORRECTIONS: u32 = 3;
/// ... and for `follow`, which only keeps its distance.
const FOLLOW_TOLERANCE: f64 = 0.15;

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
    /// Which model gives the comfortable distance, and what it knows of the person (by
    /// the name their profile was read for).
    comfort: ComfortModelChoice,
    /// Whether to come round to the person's front.
    front: bool,
    /// Where the person was last seen and the distance wanted from them.
    target: Option<(Point2<f64>, f64)>,
    /// How many times an arrival was found short or long and driven again.
    corrections: u32,
    profile: Option<(String, Profile)>,
    /// The last distance told to the trace, to tell it again only when it moves by 5 cm.
    told: Option<f64>,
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
            comfort: ComfortModelChoice::Learned,
            front: false,
            target: None,
            corrections: 0,
            profile: None,
            told: None,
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
        self.profile = None;
        self.told = None;
        self.target = None;
        self.corrections = 0;
        self.lost_after = lost_after;
        self.last_seen = ctx.now();
        self.navigator = None;
        self.period.reset();
        self.step(ctx)
    }

    /// The stopping point and heading for `person` seen from `pose`.
    fn goal_for(&mut self, person: &TrackedPerson, pose: &Pose, ctx: &mut SkillContext) -> Result<Goal, SkillError> {
        let away = pose.position() - person.position;
        let here = if away.norm() > 1e-6 { away.y.atan2(away.x) } else { person.heading };
        let mut bearing_from_person = if self.front {
            // the nearest bearing within the front 90°
            person.heading + wrap(here - person.heading).clamp(-FRONT_HALF_ANGLE, FRONT_HALF_ANGLE)
        } else {
            here
        };
        let distance = if self.distance > 0.0 {
            self.distance
        } else {
            if self.profile.as_ref().is_none_or(|(name, _)| *name != person.name) {
                self.profile = Some((person.name.clone(), known_profile(&self.kit, person)?));
            }
            let profile = self.profile.as_ref().map(|(_, p)| *p).unwrap_or_default();
            let angle = wrap(bearing_from_person - person.heading);
            let (distance, said) = comfort_for(self.comfort, &profile, angle, &self.key.label())?;
            // the trace hears the answer when it first comes and whenever it has moved by 5 cm
            if self.told.is_none_or(|told| (told - distance).abs() >= 0.05) {
                ctx.log(said);
                self.told = Some(distance);
            }
            distance
        };
        if self.front {
            bearing_from_person = self.free_bearing(person, bearing_from_person, distance);
        }
        self.target = Some((person.position, distance));
        let at =
            person.position + nalgebra::Vector2::new(bearing_from_person.cos(), bearing_from_person.sin()) * distance;
        let facing = wrap(bearing_from_person + std::f64::consts::PI);
        let tolerance = match self.mode {
            Mode::Approach => APPROACH_TOLERANCE,
            Mode::Follow => FOLLOW_TOLERANCE,
        };
        Ok(Goal { at: Point2::new(at.x, at.y), heading: Some(facing), tolerance })
    }

    /// The bearing nearest `wanted` whose stop at `distance` from `person` is free of
    /// walls and furniture: a person facing a table is approached from beside it.
    fn free_bearing(&self, person: &TrackedPerson, wanted: f64, distance: f64) -> f64 {
        let Ok(costmap) = self.kit.costmap() else { return wanted };
        let free = |bearing: f64| {
            let at = person.position + nalgebra::Vector2::new(bearing.cos(), bearing.sin()) * distance;
            costmap.cell_of(at).is_some_and(|(col, row)| !is_lethal(costmap.static_cost(col, row)))
        };
        let step = 5f64.to_radians();
        (0..=36)
            .flat_map(|k| [wanted + step * f64::from(k), wanted - step * f64::from(k)])
            .find(|b| free(*b))
            .unwrap_or(wanted)
    }

    /// A standing person whose track was lost while the robot drove round them is seen
    /// again as a new track where they stood: take it for them, with what was known.
    fn reacquire(&mut self, people: &[TrackedPerson], ctx: &mut SkillContext) -> Option<TrackedPerson> {
        let (last, _) = self.target?;
        let again = people
            .iter()
            .filter(|p| (p.position - last).norm() < REACQUIRE_WITHIN && p.velocity.norm() < REACQUIRE_SPEED)
            .min_by(|a, b| (a.position - last).norm().total_cmp(&(b.position - last).norm()))?
            .clone();
        ctx.log(format!("took {} for {}, standing where they were", again.id, self.key.label()));
        if let Some((name, _)) = self.profile.as_mut() {
            name.clone_from(&again.name);
        }
        self.key = PersonKey(again.id.clone());
        Some(again)
    }

    fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let period = self.period.next(ctx.now());
        let people = self.kit.people();
        let (pose, limits) = {
            let robot = robot::lock(self.kit.robot());
            (robot.pose(), robot.limits())
        };
        let found = self.key.find(&people).cloned().or_else(|| self.reacquire(&people, ctx));
        let Some(person) = found else {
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
        let goal = self.goal_for(&person, &pose, ctx)?;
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
                    // the person's estimate may have moved while the robot braked: arrive
                    // again if the gap is not yet the distance wanted
                    let off = self.target.map_or(0.0, |(person, distance)| {
                        let at = robot::lock(self.kit.robot()).pose().position();
                        ((at - person).norm() - distance).abs()
                    });
                    if off > APPROACH_TOLERANCE && self.corrections < MAX_CORRECTIONS {
                        self.corrections += 1;
                        return Status::Running;
                    }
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
        self.pursuit.comfort = ComfortModelChoice::parse(&inputs.string("comfort")?)?;
        self.pursuit.front = match inputs.string("from")?.as_str() {
            "here" => false,
            "front" => true,
            other => {
                return Err(SkillError::new(format!("`from` is \"here\" or \"front\", not \"{other}\"")));
            }
        };
        // coming round to someone's front, the robot drives with them behind it for a while
        let lost_after = if self.pursuit.front { FRONT_LOST_AFTER } else { APPROACH_LOST_AFTER };
        self.pursuit.start(key, inputs.float("distance")?, lost_after, ctx)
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
