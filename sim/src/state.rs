//! What the world looks like at one instant: the robot, the people and what happened.
//!
//! These are the read-only views the sensors, the renderer and (through `trait Robot`)
//! the skills get; the world keeps its own working state elsewhere.

use crate::geometry::{Point2, Pose, Vector2};
use crate::scenario::Interaction;
use std::sync::Arc;

/// Length of a face identity embedding.
pub const FACE_DIM: usize = 128;

/// A face identity: a unit vector in 128 dimensions.
pub type FaceIdentity = Arc<[f32; FACE_DIM]>;

/// The robot as the world moves it.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotState {
    pub pose: Pose,
    /// Forward speed, m/s, and turn rate, rad/s, as driven this step.
    pub speed: f64,
    pub turn_rate: f64,
    pub radius: f64,
    /// The arm's joints, from the shoulder out.
    pub arm: Vec<JointState>,
    /// The arm's shoulder, each joint after it, and its tip, world frame: one point more
    /// than joints.
    pub arm_points: Vec<Point2<f64>>,
}

impl RobotState {
    /// The arm's shoulder, world frame.
    pub fn arm_base(&self) -> Point2<f64> {
        self.arm_points.first().copied().unwrap_or(self.pose.position)
    }

    /// The arm's tip, world frame.
    pub fn arm_tip(&self) -> Point2<f64> {
        self.arm_points.last().copied().unwrap_or(self.pose.position)
    }
}

/// One arm joint's state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointState {
    /// Radians from the link before (the first joint: from the robot's heading), positive
    /// to the robot's left.
    pub angle: f64,
    pub velocity: f64,
    pub acceleration: f64,
    /// Newton-metres the motor applies: what moving the arm takes, and what holding its
    /// course against a push takes.
    pub torque: f64,
}

/// What a person is doing now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activity {
    /// Not in the world (before they appear, after they leave).
    Absent,
    Standing,
    Walking,
    /// Hand on the robot's arm.
    Touching,
}

/// A person at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct PersonState {
    /// Index in the world file's `people` list; stable for the run.
    pub id: usize,
    pub name: String,
    pub activity: Activity,
    pub position: Point2<f64>,
    pub velocity: Vector2<f64>,
    /// Where the body faces, and where the face looks, radians (world frame).
    pub body_heading: f64,
    pub face_heading: f64,
    pub height: f64,
    pub radius: f64,
    /// Gait phase in `[0, 1)`: 0 = right heel contact. Stays put while standing.
    pub gait_phase: f64,
    /// How far the right hand reaches out in front (0 = at the side, 1 = arm stretched out).
    pub reach: f64,
    /// The scenario the person is acting out, for labelled data.
    pub interaction: Option<Interaction>,
    pub identity: FaceIdentity,
}

impl PersonState {
    pub fn present(&self) -> bool {
        self.activity != Activity::Absent
    }
}

/// The robot's body parts that can be touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyPart {
    Body,
    Arm,
}

/// Something that happened in the world.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    Appeared {
        person: usize,
    },
    Left {
        person: usize,
    },
    /// A person said something (heard by the microphone if within earshot).
    Said {
        person: usize,
        text: String,
    },
    /// The robot said something.
    RobotSaid {
        text: String,
    },
    /// A person started touching a part of the robot.
    Touched {
        person: usize,
        part: BodyPart,
    },
    /// A person stopped touching it.
    Released {
        person: usize,
        part: BodyPart,
    },
    /// A person reached for the arm and turned back short of it.
    Feinted {
        person: usize,
    },
    /// The robot ran into a wall or obstacle.
    Bumped,
    /// A `reshapable` person's mood or intention changed, or they reached their goal.
    Reshaped {
        person: usize,
        change: ReshapeChange,
    },
}

/// What changed for a `reshapable` person (`Event::Reshaped`).
#[derive(Clone, Debug, PartialEq)]
pub enum ReshapeChange {
    /// `ada becomes curious`.
    Mood(Mood),
    /// `ada now heads for work table`: the robots led them to a place they now mean to go to.
    HeadsFor(String),
    /// `ada arrives at work table`: they reached the place they mean to go to.
    Arrives(String),
}

/// How a `reshapable` person stands towards the robots (`human::reshape`).
///
/// This is the simulator's truth, for evaluators scoring a skill that reads people only
/// through sensors; no skill may see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mood {
    /// Keeps their goal; robots are only obstacles.
    Suspicious,
    /// Slows down and turns towards a robot moving near them.
    Curious,
    /// Goes where the robots lead.
    Confident,
}

impl Mood {
    /// The word events and traces use.
    pub fn name(self) -> &'static str {
        match self {
            Mood::Suspicious => "suspicious",
            Mood::Curious => "curious",
            Mood::Confident => "confident",
        }
    }
}

/// A `reshapable` person's state as the simulator knows it: the truth an evaluator
/// scores against (`World::reshaping`). Skills never see it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReshapeTruth {
    pub mood: Mood,
    /// From 0; 1 or more makes a suspicious person curious.
    pub curiosity: f64,
    /// The place they mean to go to now (their `goal`, or where the robots led them).
    pub goal: String,
    /// When they arrived at `goal` (seconds since the start), if they are there.
    pub arrived_at: Option<f64>,
}

/// An event and the physics step it happened on.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedEvent {
    pub step: u64,
    /// Seconds since the start.
    pub time: f64,
    pub event: Event,
    /// The robot a robot's event is about (it spoke, bumped, was touched or let go of),
    /// as an index into the world's robots; 0, the first, for the events of people alone.
    pub robot: usize,
}
