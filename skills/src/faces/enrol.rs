//! `enrol(name, frames, countdown, gender, age, robot_experience, writing_hand, has_pets)`:
//! remembers the face in front of the robot, and what the person said about themselves.
//!
//! - counts down aloud, one number a second (`3`, `2`, `1`), RUNNING
//! - then captures one frame a tick of the nearest face, and of that person only, RUNNING
//! - once `frames` frames are captured, averages them and writes the face database
//!   through [`FaceDb::enrol_with_profile`] (atomically, under its lock), with the profile
//!   the ports give: SUCCESS
//! - FAILURE, with the reason in the trace, when the face is already known (as the original
//!   station master did, it is not stored twice), when the name is taken, or when no face
//!   (or the captured person's face) has been seen for [`LOST_AFTER`] seconds
//! - a fault (`Err`) when the robot has no face database, the database is corrupt (it is
//!   left as it is), locked or cannot be written, or the inputs are invalid: a profile
//!   value `Profile::set` refuses (`age: "300"`) is never clamped
//!
//! The profile ports are text, the words `arbor faces set` takes (`age: "34"`,
//! `has_pets: "yes"`), so that each can default to `"unknown"`: an Int port has no value
//! that means unknown, and `has_pets` would need three.

use std::sync::Arc;

use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::db::{FaceDb, FaceDbError};
use super::profile::{Profile, ATTRIBUTES};
use super::UNKNOWN_BELOW;
use crate::motion::kit::MotionKit;
use crate::robot;

use lang::catalog::{NodeSpec, PortSpec, PortType, Range};

/// Remembers the face in front of the robot under a name.
pub const ENROL: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("name", PortType::String, "the name to store the face under"),
        PortSpec::optional("frames", PortType::Int, "5", "how many frames to capture and average")
            .within(Range::AtLeastOne),
        PortSpec::optional(
            "countdown",
            PortType::Int,
            "3",
            "count down aloud from this number before capturing; 0 = no countdown",
        )
        .within(Range::NonNegative),
        PortSpec::optional("gender", PortType::String, "\"unknown\"", "female, male, other or unknown"),
        PortSpec::optional("age", PortType::String, "\"unknown\"", "whole years, 0 to 120, or unknown: `age: \"34\"`"),
        PortSpec::optional(
            "robot_experience",
            PortType::String,
            "\"unknown\"",
            "experience with robots, 1 (none) to 5 (works with them), or unknown",
        ),
        PortSpec::optional("writing_hand", PortType::String, "\"unknown\"", "left, right or unknown"),
        PortSpec::optional("has_pets", PortType::String, "\"unknown\"", "yes, no or unknown"),
    ],
    description: "Remembers the face in front of the robot: counts down aloud, captures `frames` frames, averages their embeddings and writes the face database atomically, with the person's profile from the other ports (a value they do not take is a fault, never clamped; `arbor faces` shows and edits profiles).\n\
        - RUNNING while counting down and capturing\n\
        - SUCCESS once the face is stored under `name`\n\
        - FAILURE when the face is already known (it is not stored twice) or was lost before enough frames were captured",
    example: r#"enrol(name: "Alice", age: "34", has_pets: "yes")"#,
    ..NodeSpec::skill("enrol")
};

/// Seconds without the face before the capture fails.
pub const LOST_AFTER: f64 = 2.0;

/// The most frames one enrolment captures.
pub const MAX_FRAMES: i64 = 100;

/// Where an enrolment is.
enum Phase {
    /// Counting down: the number said last, and when it was said (seconds).
    Countdown { said: i64, at: f64 },
    /// Capturing: whose face, the frames so far, and when a frame was last captured (or
    /// capturing began).
    Capture { person: Option<String>, frames: Vec<Vec<f32>>, last_seen: f64 },
}

pub struct Enrol {
    kit: Arc<MotionKit>,
    name: String,
    wanted: usize,
    profile: Profile,
    db: Option<FaceDb>,
    phase: Phase,
}

impl Enrol {
    pub fn new(kit: Arc<MotionKit>) -> Enrol {
        Enrol {
            kit,
            name: String::new(),
            wanted: 0,
            profile: Profile::default(),
            db: None,
            phase: Phase::Capture { person: None, frames: Vec::new(), last_seen: 0.0 },
        }
    }

    fn step(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let now = ctx.now().as_secs_f64();
        if let Phase::Countdown { said, at } = self.phase {
            if now - at < 1.0 - 1e-9 {
                return Ok(Status::Running);
            }
            if said > 1 {
                ctx.say((said - 1).to_string());
                self.phase = Phase::Countdown { said: said - 1, at: now };
                return Ok(Status::Running);
            }
            self.phase = Phase::Capture { person: None, frames: Vec::new(), last_seen: now };
        }
        let Phase::Capture { person, frames, last_seen } = &mut self.phase else {
            return Ok(Status::Running);
        };
        let faces = self.kit.faces();
        let (time_of_day, clock) = {
            let robot = robot::lock(self.kit.robot());
            (robot.time_of_day(), robot.time())
        };
        // a face is followed from frame to frame by its track; one no track holds cannot be
        let face = match person {
            None => faces.iter().filter(|f| !f.track.is_empty()).min_by(|a, b| a.distance.total_cmp(&b.distance)),
            Some(id) => faces.iter().find(|f| f.track == *id),
        };
        if let Some(face) = face {
            *person = Some(face.track.clone());
            frames.push(face.embedding.clone());
            *last_seen = now;
        } else if now - *last_seen >= LOST_AFTER {
            ctx.explain_failure(match person {
                None => format!("no face in view for {LOST_AFTER:.0} s"),
                Some(id) => {
                    format!("lost the face of {id} after {} of {} frames", frames.len(), self.wanted)
                }
            });
            return Ok(Status::Failure);
        }
        if frames.len() < self.wanted {
            return Ok(Status::Running);
        }
        let db = self.db.as_mut().ok_or_else(|| SkillError::new("enrol was ticked before it started"))?;
        match db.enrol_with_profile(&self.name, frames, &clock_time(time_of_day), self.profile, UNKNOWN_BELOW) {
            Ok(enrolled) => {
                let nearest = match &enrolled.nearest {
                    Some((name, similarity)) => format!("; nearest known face {name:?} at {similarity:.3}"),
                    None => String::new(),
                };
                ctx.log(format!("enrolled {:?} from {} frames{nearest}", enrolled.name, enrolled.samples));
                // the person in front of the robot is now known by the name they gave
                if let Some(track) = person.as_deref() {
                    // how alike the last frame and the stored face are, as a match would say
                    let similarity =
                        frames.last().and_then(|last| db.best_match(last)).map_or(1.0, |m| f64::from(m.similarity));
                    self.kit.perception().recognise(track, &enrolled.name, similarity, clock);
                }
                Ok(Status::Success)
            }
            Err(err @ (FaceDbError::AlreadyKnown { .. } | FaceDbError::NameTaken { .. })) => {
                ctx.explain_failure(err.to_string());
                Ok(Status::Failure)
            }
            Err(
                err @ (FaceDbError::Corrupt { .. }
                | FaceDbError::InvalidName { .. }
                | FaceDbError::InvalidEmbedding { .. }
                | FaceDbError::InvalidProfile(_)
                | FaceDbError::UnknownName { .. }
                | FaceDbError::Locked { .. }
                | FaceDbError::Io { .. }),
            ) => Err(SkillError::new(err.to_string())),
        }
    }
}

/// Seconds after midnight as `HH:MM:SS`.
pub fn clock_time(seconds: f64) -> String {
    let s = if seconds.is_finite() { seconds.rem_euclid(86_400.0).floor() as u64 } else { 0 };
    format!("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

impl Skill for Enrol {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let name = inputs.string("name")?;
        let frames = inputs.int("frames")?;
        let countdown = inputs.int("countdown")?;
        if name.trim().is_empty() {
            return Err(SkillError::new("`name` should not be blank"));
        }
        if !(1..=MAX_FRAMES).contains(&frames) {
            return Err(SkillError::new(format!("`frames` should be from 1 to {MAX_FRAMES}, found {frames}")));
        }
        if countdown < 0 {
            return Err(SkillError::new(format!("`countdown` should be 0 or more, found {countdown}")));
        }
        let mut profile = Profile::default();
        for attribute in ATTRIBUTES {
            profile.set(attribute, &inputs.string(attribute)?).map_err(|err| SkillError::new(err.to_string()))?;
        }
        let path = robot::lock(self.kit.robot()).face_database().ok_or_else(|| {
            SkillError::new("this robot has no face database to enrol into (a world names one with `faces: FILE`)")
        })?;
        // a corrupt database is found before anyone is asked to pose
        let db = FaceDb::open(&path).map_err(|err| SkillError::new(err.to_string()))?;
        self.db = Some(db);
        self.name = name;
        self.wanted = frames as usize;
        self.profile = profile;
        let now = ctx.now().as_secs_f64();
        self.phase = if countdown > 0 {
            ctx.say(countdown.to_string());
            Phase::Countdown { said: countdown, at: now }
        } else {
            Phase::Capture { person: None, frames: Vec::new(), last_seen: now }
        };
        if countdown > 0 {
            return Ok(Status::Running);
        }
        self.step(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.step(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.db = None;
        self.phase = Phase::Capture { person: None, frames: Vec::new(), last_seen: 0.0 };
    }
}
