//! `detect_mood(person, over) -> mood`: a person's "body mood" towards this robot after it
//! moved — confident or suspicious — by the rule of the reshaping-intention system.
//!
//! Confident when all three hold, else suspicious:
//! - the robot is within the person's intimate region: at most [`INTIMATE_GAP`] between
//!   the edges of their bodies (the original's 75 px in its ceiling camera, 30 cm);
//! - the person moved more than [`SMALL_DISPLACEMENT`] over the move (its 10 px);
//! - their "angle of curiosity" — between the way they actually went and the way straight
//!   at the robot — is below [`CURIOSITY_ANGLE`] (45°).
//!
//! Everyone starts suspicious. A person once confident stays so for this robot until they
//! walk away from it (more than the small displacement, at more than 90° from the robot):
//! the original re-reads the mood after each move, and a person who has just come up to a
//! robot and stands beside it has not stopped trusting it. It reads only the trail of the
//! person's track and the robot's own pose and size.

use std::collections::BTreeMap;
use std::sync::Arc;

use rhai::Map;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use crate::motion::kit::MotionKit;
use crate::motion::values::{rounded, PersonKey};
use crate::robot;
use stdx::angle::wrap;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// The intimate region, between the body edges, metres: the original's 30 cm.
pub const INTIMATE_GAP: f64 = 0.30;
/// Moving less than this is standing still, metres (the original's 10 px at 75 px per
/// 30 cm).
pub const SMALL_DISPLACEMENT: f64 = 0.04;
/// The angle of curiosity below which a person is going at the robot, radians.
pub const CURIOSITY_ANGLE: f64 = std::f64::consts::FRAC_PI_4;

/// Reads a person's body mood towards the robot.
pub const DETECT_MOOD: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "a person record, or a name or track id as text"),
        PortSpec::optional("over", PortType::Duration, "3s", "how far back the move began: the person's displacement is measured over it"),
    ],
    output: Some(PortType::Record("mood")),
    output_fields: MOOD_FIELDS,
    description: "Reads a person's body mood towards this robot after it moved: confident when the robot is within their intimate region (30 cm between the bodies), they moved more than 4 cm over `over` and their angle of curiosity (between where they went and straight at the robot) is below 45°; else suspicious. Everyone starts suspicious; once confident, a person stays so until they walk away from the robot.\n\
        - SUCCESS in the same tick, binding the mood\n\
        - FAILURE when the person is not tracked",
    example: "wait_for_person() -> visitor\ndetect_mood(person: visitor) -> mood\nif mood.label == \"confident\" { say(text: \"Come with me\") }",
    ..NodeSpec::skill("detect_mood")
};

/// The fields of a mood record, bound by `detect_mood(…) -> mood`.
pub const MOOD_FIELDS: &[Field] = &[
    ("label", PortType::String, "confident or suspicious"),
    ("curiosity", PortType::Angle, "the angle of curiosity: between where the person went over the move and straight at the robot (180° when they stood still)"),
    ("displacement", PortType::Distance, "how far the person moved over the move"),
    ("gap", PortType::Distance, "between the edges of the person's body and the robot's, now"),
    ("changed", PortType::Bool, "whether the mood differs from the one this skill last read for the person"),
];

/// What one reading found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    pub confident: bool,
    pub curiosity: f64,
    pub displacement: f64,
    pub gap: f64,
}

/// The rule, from where the person was when the move began (`then`) and is now, and the
/// robot's position now; `was_confident` is the mood last read.
pub fn read(then: (f64, f64), now: (f64, f64), robot: (f64, f64), radii: f64, was_confident: bool) -> Reading {
    let (dx, dy) = (now.0 - then.0, now.1 - then.1);
    let displacement = dx.hypot(dy);
    let gap = (robot.0 - now.0).hypot(robot.1 - now.1) - radii;
    let curiosity = if displacement > SMALL_DISPLACEMENT {
        let went = dy.atan2(dx);
        let at_robot = (robot.1 - then.1).atan2(robot.0 - then.0);
        wrap(went - at_robot).abs()
    } else {
        std::f64::consts::PI
    };
    let moving = displacement > SMALL_DISPLACEMENT;
    let rule = gap <= INTIMATE_GAP && moving && curiosity < CURIOSITY_ANGLE;
    let walked_away = moving && curiosity > std::f64::consts::FRAC_PI_2;
    Reading { confident: rule || (was_confident && !walked_away), curiosity, displacement, gap }
}

pub struct DetectMood {
    kit: Arc<MotionKit>,
    /// The last mood read for each track: whether confident.
    moods: BTreeMap<String, bool>,
}

impl DetectMood {
    pub fn new(kit: Arc<MotionKit>) -> DetectMood {
        DetectMood { kit, moods: BTreeMap::new() }
    }
}

impl Skill for DetectMood {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let key = PersonKey::from_input(inputs, "detect_mood")?;
        let over = inputs.float("over")?;
        if !(over.is_finite() && over > 0.0) {
            return Err(SkillError::new(format!("`over` should be a duration above 0, found {over} s")));
        }
        let Some(person) = key.find(&self.kit.people()).cloned() else {
            ctx.explain_failure(format!("{} is not tracked", key.label()));
            return Ok(Status::Failure);
        };
        let trail = self.kit.perception().trail(&person.id);
        let now = person.position;
        let since = trail.last().map_or(f64::NEG_INFINITY, |p| p.time) - over;
        // the trail's point nearest the move's start (the oldest, for a younger track)
        let then = trail.iter().find(|p| p.time >= since).map_or(now, |p| p.position);
        let (pose, radius) = {
            let robot = robot::lock(self.kit.robot());
            (robot.pose(), robot.limits().radius)
        };
        let was = self.moods.get(&person.id).copied().unwrap_or(false);
        let reading = read((then.x, then.y), (now.x, now.y), (pose.x, pose.y), person.radius + radius, was);
        self.moods.retain(|id, _| self.kit.perception().person(id).is_some());
        self.moods.insert(person.id.clone(), reading.confident);
        let label = if reading.confident { "confident" } else { "suspicious" };
        if reading.confident != was {
            ctx.log(format!(
                "{} is now {label}: {:.2} m from the robot, moved {:.2} m at {:.0}° from it",
                key.label(),
                reading.gap,
                reading.displacement,
                reading.curiosity.to_degrees()
            ));
        }
        let mut record = Map::new();
        record.insert("label".into(), label.into());
        record.insert("curiosity".into(), rounded(reading.curiosity));
        record.insert("displacement".into(), rounded(reading.displacement));
        record.insert("gap".into(), rounded(reading.gap));
        record.insert("changed".into(), (reading.confident != was).into());
        ctx.set_output(record.into());
        Ok(Status::Success)
    }

    fn on_running(&mut self, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Ok(Status::Success)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    const RADII: f64 = 0.55;

    #[test]
    fn coming_up_to_the_robot_is_confident_and_anything_less_is_suspicious() {
        // the robot at (1, 0); the person walks from (0, 0) to 0.2 m short of its body
        let close = (1.0 - RADII - 0.2, 0.0);
        assert!(read((0.0, 0.0), close, (1.0, 0.0), RADII, false).confident);
        // too far: the same walk with the robot a metre further
        assert!(!read((0.0, 0.0), close, (2.0, 0.0), RADII, false).confident);
        // close, but standing still (3 cm)
        let still = read((close.0 - 0.03, 0.0), close, (1.0, 0.0), RADII, false);
        assert!(!still.confident && still.curiosity == std::f64::consts::PI);
        // close, but passing by: coming up from the side, about 68° off the robot
        let by = (close.0, -0.3);
        let passing = read(by, close, (1.0, 0.0), RADII, false);
        assert!(!passing.confident && passing.curiosity > CURIOSITY_ANGLE, "{passing:?}");
    }

    #[test]
    fn a_confident_person_stays_so_until_they_walk_away() {
        let beside = (0.3, 0.0);
        assert!(read(beside, beside, (1.0, 0.0), RADII, true).confident, "standing beside it");
        assert!(!read(beside, (-0.2, 0.0), (1.0, 0.0), RADII, true).confident, "walking off");
    }
}
