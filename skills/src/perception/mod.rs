//! Perception: people as the robot's sensors give them.
//!
//! Camera detections and the laser's sweep go into the people tracker (`tracker`), whose
//! tracks are what every skill that reads people sees: anonymous, with estimated
//! positions, velocities and headings. A track gets a name only when a face skill
//! recognises its face ([`Perception::recognise`]); it keeps the name while it lives and
//! loses it with the track.
//!
//! [`Perception`] is shared by the skills of a run. It processes each sensor frame once,
//! whoever asks first: the run loop calls [`Perception::update`] after every world step so
//! that tracks live on while no skill looks, and skills call it again before they read
//! (a no-op when the frame has been seen).

pub mod clear_mot;
pub mod facing;
pub mod kalman;
pub mod laser;
pub mod tracker;

use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::{Point2, Vector2};

use crate::robot::{Heard, Intrinsics, Pose, Robot, Teammate};
use tracker::{Track, Tracker, TrackerConfig};

/// A person as the robot perceives them now: one confirmed track.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedPerson {
    /// The track's id, stable while the track lives: `track_3`.
    pub id: String,
    /// Their name once a face skill has recognised the track's face, else "".
    pub name: String,
    /// The recognition's cosine similarity, 0 while unknown.
    pub similarity: f64,
    /// When they were recognised, seconds on the robot's clock.
    pub identified_at: Option<f64>,
    /// Estimated position, world frame, metres.
    pub position: Point2<f64>,
    /// Estimated velocity, m/s, world frame.
    pub velocity: Vector2<f64>,
    /// The direction the body faces, as estimated.
    pub heading: f64,
    /// Body radius, metres, as estimated.
    pub radius: f64,
    /// When a sensor last saw them, seconds.
    pub last_seen: f64,
}

/// A face in the camera's current frame, with the track its detection went to.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenFace {
    /// The track of the body the face belongs to (`track_3`), or "" when the detection
    /// started no track.
    pub track: String,
    /// Detection confidence, 0 to 1.
    pub confidence: f64,
    /// From the camera, metres, and from the robot's heading, radians (+ = left).
    pub distance: f64,
    pub bearing: f64,
    /// The face's embedding (unit length, noisy).
    pub embedding: Vec<f32>,
    /// The face's box in the image: x, y, width, height in pixels.
    pub bbox: [f32; 4],
}

/// A line the microphone heard, with the track it was put down to.
#[derive(Debug, Clone, PartialEq)]
pub struct AttributedLine {
    pub heard: Heard,
    /// The track nearest the line's direction of arrival within earshot when it was heard
    /// (`track_3`), or "" when no track was there.
    pub speaker: String,
}

/// How far from a track's bearing a voice may come and still be theirs, radians, beyond
/// the body's own angular width: about four standard deviations of the array's direction
/// of arrival.
pub const SPEAKER_GATE: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// How long heard lines are kept for listeners, seconds.
const LINES_KEPT: f64 = 30.0;

/// A track's trail is sampled at most this often, seconds: 5 Hz, the rate the goal model
/// was trained at (`estimate_goal`).
pub const TRAIL_PERIOD: f64 = 0.2;
/// How much of a track's trail is kept, seconds.
const TRAIL_KEPT: f64 = 120.0;

/// Where a confirmed track was at one time: a point of its trail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrailPoint {
    pub time: f64,
    /// World frame, metres and m/s, as estimated then.
    pub position: Point2<f64>,
    pub velocity: Vector2<f64>,
}

/// A face skill's verdict on a track.
#[derive(Debug, Clone, PartialEq)]
struct Recognition {
    name: String,
    similarity: f64,
    time: f64,
}

struct State {
    tracker: Tracker,
    /// The time of the last frame processed.
    last_frame: Option<f64>,
    pose: Pose,
    /// The faces of the last camera frame.
    faces: Vec<SeenFace>,
    /// Recognised tracks, by track id.
    names: BTreeMap<u64, Recognition>,
    /// What the microphone heard lately, attributed when it was heard.
    lines: Vec<AttributedLine>,
    /// The camera of the last frame: what its keypoints' pixels mean.
    intrinsics: Intrinsics,
    /// Each confirmed track's trail, by track id, oldest first.
    trails: BTreeMap<u64, VecDeque<TrailPoint>>,
    /// The team's other robots at the last frame: tracks on them are not people.
    teammates: Vec<Teammate>,
}

/// A track whose centre is within a teammate's radius and this of its centre is the
/// teammate, metres: a robot's body seen by the laser, not a person.
const TEAMMATE_MARGIN: f64 = 0.35;

/// The people tracker and the names it has learnt, shared by the skills of a run.
pub struct Perception {
    state: Mutex<State>,
}

impl Perception {
    pub fn new() -> Arc<Perception> {
        Perception::with_config(TrackerConfig::default())
    }

    pub fn with_config(config: TrackerConfig) -> Arc<Perception> {
        Arc::new(Perception {
            state: Mutex::new(State {
                tracker: Tracker::new(config),
                last_frame: None,
                pose: Pose::new(0.0, 0.0, 0.0),
                faces: Vec::new(),
                names: BTreeMap::new(),
                lines: Vec::new(),
                intrinsics: Intrinsics::default(),
                trails: BTreeMap::new(),
                teammates: Vec::new(),
            }),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // every update leaves the state whole before it can panic
        self.state.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Processes the robot's current sensor frame, unless it has been processed already.
    pub fn update(&self, robot: &dyn Robot) {
        let time = robot.time();
        let mut state = self.lock();
        if state.last_frame.is_some_and(|last| time <= last) {
            return;
        }
        let pose = robot.pose();
        let camera = robot.camera();
        let scan = robot.scan();
        let map = robot.static_map();
        // a line can be said at the very time of the last frame, after it was processed
        // (a person typing for a visitor): look a second back, and skip what was taken
        let heard = robot.heard_since(state.last_frame.map_or(f64::NEG_INFINITY, |last| last - 1.0));
        let earshot = robot.earshot();
        state.tracker.update(time, &pose, &camera, &scan, &map);
        state.last_frame = Some(time);
        state.teammates = robot.teammates();
        // lines are put down to a speaker as they arrive, while the tracks are where the
        // speakers stood
        for line in heard {
            if state.lines.iter().any(|l| l.heard.time == line.time && l.heard.text == line.text) {
                continue;
            }
            let speaker = speaker_of(&line, state.tracker.tracks(), &pose, earshot).map(label).unwrap_or_default();
            state.lines.push(AttributedLine { heard: line, speaker });
        }
        state.lines.retain(|l| l.heard.time >= time - LINES_KEPT);
        state.pose = pose;
        state.intrinsics = camera.intrinsics;
        let faces = camera
            .detections
            .iter()
            .zip(state.tracker.assignment())
            .filter_map(|(detection, track)| {
                let face = detection.face.as_ref()?;
                Some(SeenFace {
                    track: track.map(label).unwrap_or_default(),
                    confidence: face.confidence,
                    distance: detection.range,
                    bearing: detection.bearing,
                    embedding: face.embedding.clone(),
                    bbox: face.bbox,
                })
            })
            .collect();
        state.faces = faces;
        // a lost track loses its name and its trail
        let State { tracker, names, trails, .. } = &mut *state;
        names.retain(|id, _| tracker.tracks().iter().any(|t| t.id == *id));
        trails.retain(|id, _| tracker.tracks().iter().any(|t| t.id == *id));
        for track in tracker.tracks().iter().filter(|t| t.confirmed) {
            let trail = trails.entry(track.id).or_default();
            // a little slack, so that 10 Hz updates give every other one, not every third
            if trail.back().is_none_or(|last| time - last.time >= TRAIL_PERIOD - 1e-6) {
                trail.push_back(TrailPoint { time, position: track.position, velocity: track.velocity });
            }
            while trail.front().is_some_and(|first| first.time < time - TRAIL_KEPT) {
                trail.pop_front();
            }
        }
    }

    /// Where track `id` (`track_3`) has been since it was confirmed (the last
    /// [`TRAIL_KEPT`] s), oldest first, a point at most every [`TRAIL_PERIOD`].
    pub fn trail(&self, id: &str) -> Vec<TrailPoint> {
        let Some(number) = parse_label(id) else { return Vec::new() };
        self.lock().trails.get(&number).map_or_else(Vec::new, |t| t.iter().copied().collect())
    }

    /// The people perceived now (confirmed tracks), nearest first.
    pub fn people(&self) -> Vec<TrackedPerson> {
        let state = self.lock();
        let me = state.pose.position();
        let mut people: Vec<(f64, TrackedPerson)> = state
            .tracker
            .tracks()
            .iter()
            .filter(|t| t.confirmed && !on_teammate(t, &state.teammates))
            .map(|t| ((t.position - me).norm(), person(t, state.names.get(&t.id))))
            .collect();
        people.sort_by(|a, b| a.0.total_cmp(&b.0));
        people.into_iter().map(|(_, p)| p).collect()
    }

    /// The person of track `id` (`track_3`), tentative or confirmed, if it lives (and is
    /// not a teammate).
    pub fn person(&self, id: &str) -> Option<TrackedPerson> {
        let number = parse_label(id)?;
        let state = self.lock();
        let track = state.tracker.tracks().iter().find(|t| t.id == number && !on_teammate(t, &state.teammates))?;
        Some(person(track, state.names.get(&number)))
    }

    /// The faces in the camera's last frame.
    pub fn faces(&self) -> Vec<SeenFace> {
        self.lock().faces.clone()
    }

    /// The camera the keypoints were seen with (its last frame's; the default before any).
    pub fn intrinsics(&self) -> Intrinsics {
        self.lock().intrinsics
    }

    /// The last `frames` keypoint frames of track `id`, oldest first.
    pub fn keypoints(&self, id: &str) -> Vec<tracker::KeypointFrame> {
        let Some(number) = parse_label(id) else { return Vec::new() };
        let state = self.lock();
        state
            .tracker
            .tracks()
            .iter()
            .find(|t| t.id == number)
            .map_or_else(Vec::new, |t| t.keypoints.iter().cloned().collect())
    }

    /// A face skill recognised the face of track `id` as `name` at `time`: the track keeps
    /// the name while it lives. `false` when the track is gone.
    pub fn recognise(&self, id: &str, name: &str, similarity: f64, time: f64) -> bool {
        let Some(number) = parse_label(id) else { return false };
        let mut state = self.lock();
        if !state.tracker.tracks().iter().any(|t| t.id == number) {
            return false;
        }
        state.names.insert(number, Recognition { name: name.to_owned(), similarity, time });
        true
    }

    /// The lines heard after `since` (seconds on the robot's clock), in order.
    pub fn heard_since(&self, since: f64) -> Vec<AttributedLine> {
        self.lock().lines.iter().filter(|l| l.heard.time > since).cloned().collect()
    }

    /// Every live track, for evaluators and the REPL.
    pub fn tracks(&self) -> Vec<Track> {
        self.lock().tracker.tracks().to_vec()
    }
}

/// Whether `track` is where a teammate is.
fn on_teammate(track: &Track, teammates: &[Teammate]) -> bool {
    teammates.iter().any(|m| (track.position - m.position).norm() <= m.radius + TEAMMATE_MARGIN)
}

/// The confirmed track a voice came from: the one whose bearing is nearest the line's
/// direction of arrival, within [`SPEAKER_GATE`] of the body's edge and within `earshot`.
fn speaker_of(line: &Heard, tracks: &[Track], pose: &Pose, earshot: f64) -> Option<u64> {
    tracks
        .iter()
        .filter(|t| t.confirmed)
        .filter_map(|t| {
            let offset = t.position - pose.position();
            let distance = offset.norm();
            if distance.is_nan() || distance > earshot {
                return None;
            }
            let bearing = offset.y.atan2(offset.x) - pose.heading;
            let off = stdx::angle::wrap(bearing - line.bearing).abs();
            let half_width = (t.radius / distance.max(t.radius)).asin();
            (off <= SPEAKER_GATE + half_width).then_some((off, distance, t.id))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
        .map(|(_, _, id)| id)
}

fn label(id: u64) -> String {
    format!("track_{id}")
}

fn parse_label(id: &str) -> Option<u64> {
    id.strip_prefix("track_")?.parse().ok()
}

fn person(track: &Track, name: Option<&Recognition>) -> TrackedPerson {
    TrackedPerson {
        id: track.label(),
        name: name.map(|n| n.name.clone()).unwrap_or_default(),
        similarity: name.map_or(0.0, |n| n.similarity),
        identified_at: name.map(|n| n.time),
        position: track.position,
        velocity: track.velocity,
        heading: track.heading,
        radius: track.radius,
        last_seen: track.last_seen,
    }
}

impl TrackedPerson {
    /// Someone a sensor picked up at `distance` and `bearing` from the robot whom no track
    /// holds (a voice from outside the camera's and the laser's view): standing there,
    /// facing the robot, with no id.
    pub fn sensed_at(robot: &Pose, distance: f64, bearing: f64) -> TrackedPerson {
        let direction = robot.heading + bearing;
        TrackedPerson {
            id: String::new(),
            name: String::new(),
            similarity: 0.0,
            identified_at: None,
            position: Point2::new(robot.x + distance * direction.cos(), robot.y + distance * direction.sin()),
            velocity: Vector2::zeros(),
            heading: stdx::angle::wrap(direction + std::f64::consts::PI),
            radius: 0.25,
            last_seen: f64::NEG_INFINITY,
        }
    }
}
