//! `trait Robot`: all a skill may sense and do.
//!
//! This is the one seam between the skills and whatever carries them out. The root crate
//! implements it over the simulator (`src/robot.rs`); a real robot would implement it over
//! its drivers. Everything is in the world frame: metres, seconds, radians counter-clockwise
//! with 0 along +x, points `[x, y]` from the map's origin.
//!
//! It gives what a real robot's drivers give, and nothing more: sensor readings with their
//! noise (camera detections without identities, the laser's sweep, what the microphone
//! heard and from where), the static map, and the robot's own state. Who the people are,
//! where they are going and how fast they walk is for the skills to estimate
//! (`crate::perception`); the simulator's truth never crosses this seam.
//!
//! A robot is shared by every skill node of a tree, so skills hold a [`SharedRobot`] and
//! lock it for the few microseconds of a tick.

use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::Point2;

use crate::motion::costmap::StaticGrid;

/// Where the robot is: position and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    /// Radians, counter-clockwise from +x.
    pub heading: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, heading: f64) -> Pose {
        Pose { x, y, heading }
    }

    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }
}

/// The drive's limits, which planners must respect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLimits {
    /// Body radius, metres.
    pub radius: f64,
    /// Forward speed limit, m/s.
    pub max_speed: f64,
    /// Reverse speed limit, m/s (positive).
    pub max_reverse: f64,
    /// rad/s.
    pub max_turn_rate: f64,
    /// m/s².
    pub max_accel: f64,
    /// rad/s².
    pub max_turn_accel: f64,
}

/// A named place of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Place {
    pub name: String,
    pub at: Point2<f64>,
    /// The heading to arrive with, when the place has one.
    pub heading: Option<f64>,
    /// How close counts as there, metres.
    pub radius: f64,
}

/// The number of body keypoints a detection carries: COCO-18, as OpenPose writes them.
pub const KEYPOINTS: usize = 18;

/// One person found in a camera frame by the robot's detectors (a pose network, a face
/// detector and the depth image). It carries no identity: which person this is, from one
/// frame to the next, is the people tracker's to work out.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// From the robot's centre to the person's centre, metres, as the depth image gives it
    /// (noisy: a centimetre or two close by, about 10 cm at 5 m).
    pub range: f64,
    /// From the robot's heading, radians, positive to its left, as the pinhole gives it.
    pub bearing: f64,
    /// The pose network's confidence in the whole body, 0 to 1: the mean over the keypoints
    /// it found.
    pub confidence: f64,
    /// `(u, v, confidence)` in pixels, COCO-18 order; a keypoint not found is `[0, 0, 0]`.
    pub keypoints: [[f32; 3]; KEYPOINTS],
    /// The face, when a face detector finds it.
    pub face: Option<FaceObservation>,
}

/// A face found in a camera frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceObservation {
    /// The face's box in the image: x, y, width, height in pixels.
    pub bbox: [f32; 4],
    /// Detection confidence, 0 to 1.
    pub confidence: f64,
    /// The face's embedding from the camera's face model (unit length, noisy).
    pub embedding: Vec<f32>,
}

/// The camera's pinhole: what turns pixels into directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal lengths and principal point, pixels.
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// Image size, pixels.
    pub width: f64,
    pub height: f64,
    /// Horizontal field of view, radians.
    pub fov: f64,
    /// The farthest a person is reported, metres.
    pub range: f64,
}

impl Default for Intrinsics {
    /// A 640 × 480 camera with a 60° field of view that reports people up to 5 m.
    fn default() -> Intrinsics {
        let fov = 60f64.to_radians();
        let f = 320.0 / (0.5 * fov).tan();
        Intrinsics { fx: f, fy: f, cx: 320.0, cy: 240.0, width: 640.0, height: 480.0, fov, range: 5.0 }
    }
}

/// One camera frame: everyone the detectors found, nearest first.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFrame {
    /// When it was taken, seconds on the robot's clock.
    pub time: f64,
    pub intrinsics: Intrinsics,
    pub detections: Vec<Detection>,
}

impl CameraFrame {
    /// A frame with nobody in it, for a robot without a camera.
    pub fn empty(time: f64) -> CameraFrame {
        CameraFrame { time, intrinsics: Intrinsics::default(), detections: Vec::new() }
    }
}

/// One sweep of the planar laser scanner, as ROS's `sensor_msgs/LaserScan` has it.
#[derive(Debug, Clone, PartialEq)]
pub struct LaserScan {
    /// When it was taken, seconds on the robot's clock.
    pub time: f64,
    /// Bearing of the first ray from the robot's heading, radians (+ = left), and the step
    /// between rays.
    pub angle_min: f64,
    pub angle_increment: f64,
    /// Metres per ray; `f32::INFINITY` for no return within `range_max`.
    pub ranges: Vec<f32>,
    pub range_max: f64,
}

impl LaserScan {
    /// A scan with no rays, for a robot without a scanner.
    pub fn empty(time: f64) -> LaserScan {
        LaserScan { time, angle_min: 0.0, angle_increment: 0.0, ranges: Vec::new(), range_max: 0.0 }
    }

    /// The bearing of ray `i`.
    pub fn angle(&self, i: usize) -> f64 {
        self.angle_min + self.angle_increment * i as f64
    }
}

/// The arm's joints as the robot senses them, from the shoulder out, with what it
/// commanded them and their limits: all a robot knows of its own arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSensing {
    /// When, seconds on the robot's clock.
    pub time: f64,
    /// Encoder angles, radians, each relative to the link before (the first to the
    /// robot's heading), + = left.
    pub angles: Vec<f64>,
    /// Rad/s.
    pub velocities: Vec<f64>,
    /// The joints' torque sensors, N·m.
    pub torques: Vec<f64>,
    /// The velocities last commanded, rad/s.
    pub commands: Vec<f64>,
    pub joints: Vec<JointLimits>,
}

/// One joint's stops and speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Radians.
    pub min: f64,
    pub max: f64,
    /// Rad/s.
    pub max_velocity: f64,
    /// The link it turns, metres.
    pub length: f64,
}

/// What the arm is told to do.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmCommand {
    /// Turn each joint at this rate, rad/s (within its limit), until told otherwise.
    Velocities(Vec<f64>),
    /// Go to these joint angles, radians, at `pace` (0 to 1) of each joint's top speed,
    /// and hold them.
    Angles { angles: Vec<f64>, pace: f64 },
    /// Hold every joint where it is.
    Hold,
}

/// The egocentric depth grid ahead of the robot: the height of what stands in each cell
/// (0 for free floor), as a depth camera looking down sees it, with its noise.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthGrid {
    pub time: f64,
    /// Cells along each side: row 0 is nearest, column 0 on the robot's right.
    pub cells: usize,
    /// Metres per cell.
    pub resolution: f64,
    /// Metres, row-major.
    pub heights: Vec<f32>,
}

/// A conversational voice at 1 m, dB SPL.
pub const VOICE_AT_1M: f64 = 60.0;

/// Something the robot's microphone array picked up: the words and where they came from,
/// not who said them.
#[derive(Debug, Clone, PartialEq)]
pub struct Heard {
    /// When, on the robot's clock, seconds.
    pub time: f64,
    pub text: String,
    /// Direction of arrival from the robot's heading, radians (+ = left), with a few
    /// degrees of noise.
    pub bearing: f64,
    /// Sound pressure level at the microphone, dB SPL (a conversational voice is about 60 dB
    /// at 1 m and falls 6 dB per doubling of the distance).
    pub loudness: f64,
}

/// Another robot of the same team, as it reports itself over the team's network: where it
/// is by its own localisation, and how big it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Teammate {
    pub position: Point2<f64>,
    pub radius: f64,
}

/// A body mood one robot of a team read, as it tells the others over the team's network:
/// where the person stood (the robots' trackers number people each their own way, so a
/// person is known by where they are), when, and whether they were confident.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoodNote {
    pub time: f64,
    pub position: Point2<f64>,
    pub confident: bool,
}

/// What the robots of one team tell each other: the moods they read (`detect_mood`), so
/// that the robots moving for one person act on one mood, as the original system's single
/// ceiling camera gave both its robots.
#[derive(Debug, Default)]
pub struct TeamChannel {
    moods: Mutex<Vec<MoodNote>>,
}

impl TeamChannel {
    /// How long a note is kept, seconds.
    pub const KEPT: f64 = 60.0;

    pub fn tell_mood(&self, note: MoodNote) {
        let mut moods = self.moods.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        moods.retain(|n| note.time - n.time <= Self::KEPT);
        moods.push(note);
    }

    /// The latest note about someone within `within` metres of `at`, told at `since` or
    /// later.
    pub fn latest_mood_near(&self, at: Point2<f64>, within: f64, since: f64) -> Option<MoodNote> {
        let moods = self.moods.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        moods.iter().rev().find(|n| n.time >= since && (n.position - at).norm() <= within).copied()
    }
}

/// All a skill may sense and do.
pub trait Robot {
    /// Seconds since the run started, on the robot's own clock.
    fn time(&self) -> f64;

    fn pose(&self) -> Pose;

    /// Measured forward speed (m/s) and turn rate (rad/s).
    fn velocity(&self) -> (f64, f64);

    /// The last velocity commanded, which the drive moves towards within its limits.
    fn commanded(&self) -> (f64, f64);

    fn limits(&self) -> DriveLimits;

    /// Drives at `v` m/s and `w` rad/s (clamped to the limits) until the next command.
    fn drive(&mut self, v: f64, w: f64);

    /// Commands a standstill: the drive brakes at once, within its acceleration limit.
    fn stop(&mut self) {
        self.drive(0.0, 0.0);
    }

    /// The map's named places.
    fn places(&self) -> &[Place];

    /// The other robots of the team, as they report themselves (none for a robot alone),
    /// so that the people tracker does not take a teammate for a person.
    fn teammates(&self) -> Vec<Teammate> {
        Vec::new()
    }

    /// The team's channel, when the robot has teammates.
    fn team(&self) -> Option<Arc<TeamChannel>> {
        None
    }

    /// The static map: walls and furniture, as an occupancy grid. It does not change during
    /// a run, so implementations build it once.
    fn static_map(&self) -> Arc<StaticGrid>;

    /// The camera's latest frame.
    fn camera(&self) -> CameraFrame {
        CameraFrame::empty(self.time())
    }

    /// The laser scanner's latest sweep.
    fn scan(&self) -> LaserScan {
        LaserScan::empty(self.time())
    }

    /// How far the microphone hears a person speaking, metres.
    fn earshot(&self) -> f64 {
        5.0
    }

    /// What the microphone picked up after `since` (seconds on the robot's clock), in order.
    fn heard_since(&self, since: f64) -> Vec<Heard> {
        let _ = since;
        Vec::new()
    }

    /// The local time of day, seconds after midnight.
    fn time_of_day(&self) -> f64 {
        self.time().rem_euclid(86_400.0)
    }

    /// The arm's joints now; `None` for a robot without an arm.
    fn arm(&self) -> Option<ArmSensing> {
        None
    }

    /// The arm's joint states after `since` (seconds on the robot's clock), one per step
    /// of its controller, oldest first, as a driver buffers them (the last few seconds);
    /// each one's `commands` are those it ran under. A robot without an arm has none.
    fn arm_since(&self, since: f64) -> Vec<ArmSensing> {
        self.arm().filter(|arm| arm.time > since).into_iter().collect()
    }

    /// Tells the arm what to do; a robot without an arm ignores it.
    fn command_arm(&mut self, command: ArmCommand) {
        let _ = command;
    }

    /// The depth grid's latest frame; `None` for a robot without one.
    fn depth_grid(&self) -> Option<DepthGrid> {
        None
    }

    /// Where the face database is, if the robot has one.
    fn face_database(&self) -> Option<std::path::PathBuf> {
        None
    }
}

/// A robot shared by every skill of a run.
pub type SharedRobot = Arc<Mutex<dyn Robot + Send>>;

/// Locks a shared robot. A skill that panicked while holding the lock cannot have left the
/// robot half-changed (every method is one assignment), so a poisoned lock is still used.
pub fn lock(robot: &SharedRobot) -> MutexGuard<'_, dyn Robot + Send + 'static> {
    robot.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
