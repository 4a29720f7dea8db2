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
//! The mood is towards the team: the rule is read against this robot and each teammate
//! (their poses and sizes, as a team shares them), and holds when it holds for any one of
//! them — the original reads it from one ceiling camera for both its robots, after a move
//! of either. Everyone starts suspicious. A person once confident stays so until they walk
//! away from every robot of the team (more than the small displacement, at more than 90°
//! from each, and beyond [`PERSONAL_GAP`] of all): a person who has just come up to a
//! robot, or stands beside it, or walks among the robots as they lead, has not stopped
//! trusting them. It reads only the trail of the person's track and the team's poses.

use std::collections::BTreeMap;
use std::sync::Arc;

use rhai::Map;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use crate::motion::kit::MotionKit;
use crate::motion::values::{rounded, PersonKey};
use crate::robot::{self, MoodNote, TeamChannel};
use stdx::angle::wrap;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// The intimate region, between the body edges, metres: the original's 30 cm.
pub const INTIMATE_GAP: f64 = 0.30;
/// Moving less than this is standing still, metres (the original's 10 px at 75 px per
/// 30 cm).
pub const SMALL_DISPLACEMENT: f64 = 0.04;
/// A confident person further than this from every robot of the team (between the
/// bodies, metres: the outer edge of Hall's personal zone), and walking away from all of
/// them, has left the robots; nearer, they are moving among them.
pub const PERSONAL_GAP: f64 = 1.2;
/// A teammate's note of a mood is about this person when it was read this near where they
/// are now, metres.
pub const TOLD_WITHIN: f64 = 0.8;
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
    description: "Reads a person's body mood towards the robots after a move: confident when a robot of the team (this one or a teammate) is within their intimate region (30 cm between the bodies), they moved more than 4 cm over `over` and their angle of curiosity (between where they went and straight at that robot) is below 45°; else suspicious. Everyone starts suspicious; once confident, a person stays so until they walk away from every robot.\n\
        - SUCCESS in the same tick, binding the mood\n\
        - FAILURE when the person is not tracked",
    example: "wait_for_person() -> visitor\ndetect_mood(person: visitor) -> mood\nif mood.label == \"confident\" { say(text: \"Come with me\") }",
    ..NodeSpec::skill("detect_mood")
};

/// The fields of a mood record, bound by `detect_mood(…) -> mood`.
pub const MOOD_FIELDS: &[Field] = &[
    ("label", PortType::String, "confident or suspicious"),
    ("curiosity", PortType::Angle, "the angle of curiosity: between where the person went over the move and straight at the robot read (the one that made them confident, else the nearest; 180° when they stood still)"),
    ("displacement", PortType::Distance, "how far the person moved over the move"),
    ("gap", PortType::Distance, "between the edges of the person's body and the robot read, now"),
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

/// The rule for one robot, from where the person was when the move began (`then`) and is
/// now, and the robot's position now; `radii` are the two bodies' radii summed.
pub fn read_one(then: (f64, f64), now: (f64, f64), robot: (f64, f64), radii: f64) -> Reading {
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
    let confident = gap <= INTIMATE_GAP && displacement > SMALL_DISPLACEMENT && curiosity < CURIOSITY_ANGLE;
    Reading { confident, curiosity, displacement, gap }
}

/// The rule against a team of robots (`(position, radii)` each, this robot first);
/// `was_confident` is the mood last read. The reading reported is of the robot that made
/// the person confident, else of the nearest one.
pub fn read(then: (f64, f64), now: (f64, f64), team: &[((f64, f64), f64)], was_confident: bool) -> Reading {
    let readings: Vec<Reading> = team.iter().map(|(robot, radii)| read_one(then, now, *robot, *radii)).collect();
    let nearest = readings.iter().copied().min_by(|a, b| a.gap.total_cmp(&b.gap));
    let Some(nearest) = nearest else {
        return Reading { confident: false, curiosity: std::f64::consts::PI, displacement: 0.0, gap: f64::INFINITY };
    };
    if let Some(made) = readings.iter().find(|r| r.confident) {
        return *made;
    }
    let moving = nearest.displacement > SMALL_DISPLACEMENT;
    let walked_away =
        moving && nearest.gap > PERSONAL_GAP && readings.iter().all(|r| r.curiosity > std::f64::consts::FRAC_PI_2);
    Reading { confident: was_confident && !walked_away, ..nearest }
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
        let (team, channel, time) = {
            let robot = robot::lock(self.kit.robot());
            let pose = robot.pose();
            let team: Vec<((f64, f64), f64)> =
                std::iter::once(((pose.x, pose.y), robot.limits().radius + person.radius))
                    .chain(robot.teammates().iter().map(|m| ((m.position.x, m.position.y), m.radius + person.radius)))
                    .collect();
            (team, robot.team(), robot.time())
        };
        // the mood last read of them, by this robot or, more lately, by a teammate
        let told = channel.as_ref().and_then(|c| c.latest_mood_near(now, TOLD_WITHIN, time - TeamChannel::KEPT));
        let was = match told {
            Some(note) => note.confident,
            None => self.moods.get(&person.id).copied().unwrap_or(false),
        };
        let reading = read((then.x, then.y), (now.x, now.y), &team, was);
        if let Some(channel) = &channel {
            channel.tell_mood(MoodNote { time, position: now, confident: reading.confident });
        }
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
        assert!(read((0.0, 0.0), close, &[((1.0, 0.0), RADII)], false).confident);
        // too far: the same walk with the robot a metre further
        assert!(!read((0.0, 0.0), close, &[((2.0, 0.0), RADII)], false).confident);
        // close, but standing still (3 cm)
        let still = read((close.0 - 0.03, 0.0), close, &[((1.0, 0.0), RADII)], false);
        assert!(!still.confident && still.curiosity == std::f64::consts::PI);
        // close, but passing by: coming up from the side, about 68° off the robot
        let by = (close.0, -0.3);
        let passing = read(by, close, &[((1.0, 0.0), RADII)], false);
        assert!(!passing.confident && passing.curiosity > CURIOSITY_ANGLE, "{passing:?}");
    }

    #[test]
    fn a_confident_person_stays_so_until_they_walk_away() {
        let beside = (0.3, 0.0);
        let alone = [((1.0, 0.0), RADII)];
        assert!(read(beside, beside, &alone, true).confident, "standing beside it");
        assert!(read(beside, (-0.2, 0.0), &alone, true).confident, "stepping back, still beside it");
        assert!(!read(beside, (-1.4, 0.0), &alone, true).confident, "walking off");
    }

    #[test]
    fn the_mood_is_towards_the_team() {
        // this robot far off at (5, 5); its teammate at (1, 0), walked up to
        let close = (1.0 - RADII - 0.2, 0.0);
        let team = [((5.0, 5.0), RADII), ((1.0, 0.0), RADII)];
        let reading = read((0.0, 0.0), close, &team, false);
        assert!(reading.confident && reading.gap < 0.3, "{reading:?}");
        // once confident, walking from the teammate towards this robot is not walking away
        let towards_me = read(close, (close.0 + 0.3, close.1 + 0.5), &team, true);
        assert!(towards_me.confident, "{towards_me:?}");
        // walking away from both is
        let off = read(close, (close.0 - 1.5, close.1 - 0.3), &team, true);
        assert!(!off.confident, "{off:?}");
    }
}
