//! A run of the world kept for pictures and replays: sampled poses and every event.

use crate::geometry::{Point2, Pose};
use crate::state::TimedEvent;

/// Poses sampled at a fixed rate, and every event.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// Seconds between samples.
    pub interval: f64,
    pub samples: Vec<Sample>,
    pub events: Vec<TimedEvent>,
}

/// The world at one sample time.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub time: f64,
    pub robot: Pose,
    /// The arm's shoulder, joints and tip, world frame.
    pub arm: Vec<Point2<f64>>,
    /// One entry per person in the world file; `None` while absent.
    pub people: Vec<Option<Pose>>,
    /// The robots after the first, in the world's order (empty in a world of one robot).
    pub other_robots: Vec<RobotSample>,
}

/// A robot other than the first at one sample time.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSample {
    pub pose: Pose,
    /// The arm's shoulder, joints and tip, world frame.
    pub arm: Vec<Point2<f64>>,
}
