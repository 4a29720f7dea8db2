//! `arbor eval tracking`: the people tracker measured with the CLEAR-MOT metrics against
//! the simulator's truth.
//!
//! A world is filled with `people` wanderers (as `arbor eval nav` draws them) and the robot
//! patrols it: it drives between random free points with the navigator, which reads the
//! tracker's people, so the tracker is measured as it is used, from a moving robot whose
//! own motion it must undo. At every control step the tracker takes the frame (camera and
//! laser), and its confirmed tracks are scored against the people a sensor could see then
//! (`visible`): this evaluator is the only place that reads who is where.

use nalgebra::{Point2, Point3};
use sim::map::GridError;
use sim::rng::{SimRng, Stream};
use sim::scenario::Scenario;
use sim::state::PersonState;
use sim::World;
use skills::motion::navigator::{Goal, NavConfig, NavStatus, Navigator};
use skills::perception::clear_mot::{ClearMot, MotError, MotFrame, MotSummary};
use skills::perception::tracker::TrackerConfig;
use skills::perception::Perception;
use skills::robot::Robot;

use crate::nav_eval::{Arena, EvalOptions, NavEvalError, GOAL_TOLERANCE};
use crate::robot::WorldRobot;

/// The height of the camera's sight line to a person's torso, metres.
const TORSO_HEIGHT: f64 = 1.0;

/// How the evaluation runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingOptions {
    pub seconds: f64,
    pub people: usize,
    pub seed: u64,
    /// Frames per second: the tracker's update rate and the control rate.
    pub hz: f64,
    /// A track within this distance of a person can be theirs, metres.
    pub threshold: f64,
    /// Whether the robot patrols (else it stands at its start).
    pub patrol: bool,
}

impl Default for TrackingOptions {
    fn default() -> TrackingOptions {
        TrackingOptions { seconds: 300.0, people: 10, seed: 1, hz: 10.0, threshold: 0.5, patrol: true }
    }
}

/// What the evaluation measured.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingReport {
    pub summary: MotSummary,
    /// Seconds per frame.
    pub period: f64,
    /// Goals the patrol reached.
    pub goals_reached: usize,
    /// Id switches on a person who came back after more than `reentry_gap` seconds out of
    /// every sensor's view: longer than a track outlives its person, so a new id is what
    /// any tracker without re-identification gives.
    pub reentries: usize,
    pub reentry_gap: f64,
}

impl TrackingReport {
    /// Id switches per minute of a person being in view.
    pub fn switches_per_person_minute(&self) -> Option<f64> {
        self.summary.id_switches_per_person_minute(self.period)
    }

    /// The report as `arbor eval tracking` prints it, ending with the summary line.
    pub fn render(&self) -> String {
        let s = &self.summary;
        let frames = s.frames.max(1) as f64;
        let per_minute = self.switches_per_person_minute().map_or("-".to_owned(), |r| format!("{r:.3}"));
        format!(
            "frames: {} ({:.0} s), people in view per frame: {:.2}, distinct people seen: {}\n\
             matches: {}  misses: {} ({:.3} per frame)  false positives: {} ({:.3} per frame)\n\
             id switches: {} ({per_minute} per person-minute), {} of them on people back after more than {:.1} s out of view  fragmentations: {}\n\
             {}\n",
            s.frames,
            s.frames as f64 * self.period,
            s.truth_count as f64 / frames,
            s.distinct_truth,
            s.matches,
            s.misses,
            s.misses as f64 / frames,
            s.false_positives,
            s.false_positives as f64 / frames,
            s.id_switches,
            self.reentries,
            self.reentry_gap,
            s.fragmentations,
            s.line()
        )
    }
}

/// Why a tracking evaluation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackingEvalError {
    #[error("the frame rate must be from 1 to 100 per second, found {0}")]
    Rate(f64),
    #[error("the run must last more than 0 s, found {0}")]
    Duration(f64),
    #[error(transparent)]
    Arena(#[from] NavEvalError),
    #[error("the world has no two free points 5 m apart to patrol between")]
    NoPatrol,
    #[error(transparent)]
    Map(GridError),
    #[error(transparent)]
    Scoring(#[from] MotError),
}

/// Runs the evaluation on `base`'s map (its own people replaced by wanderers).
pub fn evaluate(base: Scenario, options: &TrackingOptions) -> Result<TrackingReport, TrackingEvalError> {
    if !(options.hz.is_finite() && options.hz >= 1.0 && options.hz <= 100.0) {
        return Err(TrackingEvalError::Rate(options.hz));
    }
    if !(options.seconds.is_finite() && options.seconds > 0.0) {
        return Err(TrackingEvalError::Duration(options.seconds));
    }
    let arena = Arena::new(base)?;
    let nav = EvalOptions {
        episodes: 1,
        seed: options.seed,
        people: options.people,
        hz: options.hz,
        people_ignore_robot: false,
    };
    let setup = arena.setup(&nav, 0).ok_or(TrackingEvalError::NoPatrol)?;
    let mut world = World::new(setup.scenario.clone());
    world.admit_people();
    let mut robot = WorldRobot::new(world).map_err(TrackingEvalError::Map)?;
    let perception = Perception::new();
    let mut rng = SimRng::new(options.seed, Stream::Setup, u64::MAX);
    let mut navigator = options.patrol.then(|| {
        let goal = Goal { at: setup.goal, heading: None, tolerance: GOAL_TOLERANCE };
        Navigator::new(arena.costmap(), robot.limits(), NavConfig::default(), goal)
    });
    let period = 1.0 / options.hz;
    let mut mot = ClearMot::new(options.threshold);
    let mut goals_reached = 0;
    // switches on people who come back after longer out of view than a track coasts
    let reentry_gap = TrackerConfig::default().occluded_max_unseen;
    let mut last_visible: std::collections::BTreeMap<u64, f64> = std::collections::BTreeMap::new();
    let mut reentries = 0;
    let frames = (options.seconds * options.hz).round() as u64;
    for frame in 0..frames {
        let until = (frame + 1) as f64 * period - robot.world().dt() * 0.5;
        while robot.world().time() < until {
            robot.world_mut().step();
        }
        perception.update(&robot);
        let people = perception.people();
        let truth = visible(robot.world());
        let hidden = hidden_people(robot.world(), &truth);
        // a track that coasts on someone no sensor can see now is neither right nor wrong
        // (MOTChallenge's "don't care"): it is left out unless a visible person is near it
        let near = |p: &Point2<f64>, people: &[(u64, Point2<f64>)]| {
            people.iter().any(|(_, q)| (p - q).norm() <= options.threshold)
        };
        let hypotheses = perception
            .tracks()
            .iter()
            .filter(|t| t.confirmed)
            .filter(|t| near(&t.position, &truth) || !near(&t.position, &hidden))
            .map(|t| (t.id, t.position))
            .collect();
        let scored = MotFrame { truth, hypotheses };
        let outcome = mot.add_frame(&scored)?;
        let now = robot.world().time();
        for id in &outcome.id_switches {
            // how long the person had been out of every sensor's view before this frame
            let gap = last_visible.get(id).map_or(f64::INFINITY, |seen| now - seen);
            if gap > reentry_gap {
                reentries += 1;
            }
        }
        for (id, _) in &scored.truth {
            last_visible.insert(*id, now);
        }
        if let Some(active) = navigator.as_mut() {
            let status = active.step(&mut robot, &people, period);
            if status == NavStatus::Arrived {
                goals_reached += 1;
            }
            match status {
                NavStatus::Running => {}
                NavStatus::Arrived | NavStatus::Failed(_) => {
                    let goal = Goal { at: arena.pick_free(&mut rng), heading: None, tolerance: GOAL_TOLERANCE };
                    *active = Navigator::new(arena.costmap(), robot.limits(), NavConfig::default(), goal);
                }
            }
        }
    }
    robot.stop();
    Ok(TrackingReport { summary: mot.summary(), period, goals_reached, reentries, reentry_gap })
}

/// The people a sensor could pick up now, with their true positions: present, within the
/// laser's range and field of view with a clear line at its height, or within the
/// camera's with a clear sight line to the torso; and not wholly behind other people.
pub fn visible(world: &World) -> Vec<(u64, Point2<f64>)> {
    let robot = world.robot().pose;
    let spec = &world.scenario().robot;
    let present: Vec<&PersonState> = world.people().iter().filter(|p| p.present()).collect();
    present
        .iter()
        .filter(|person| {
            let local = robot.to_local(person.position);
            let (distance, bearing) = (local.norm(), local.y.atan2(local.x));
            let laser = distance <= spec.scan.range
                && bearing.abs() <= 0.5 * spec.scan.fov
                && world.map().segment_clear(robot.position, person.position, 0.0);
            let eye = Point3::new(robot.position.x, robot.position.y, spec.camera.height);
            let torso = Point3::new(person.position.x, person.position.y, TORSO_HEIGHT);
            let camera = distance <= spec.camera.range
                && bearing.abs() <= 0.5 * spec.camera.fov
                && world.map().sight_clear(eye, torso);
            (laser || camera) && !hidden_by_others(robot.position, person, &present)
        })
        .map(|person| (person.id as u64, person.position))
        .collect()
}

/// The people present whom no sensor can see now, with their true positions.
fn hidden_people(world: &World, visible: &[(u64, Point2<f64>)]) -> Vec<(u64, Point2<f64>)> {
    world
        .people()
        .iter()
        .filter(|p| p.present() && !visible.iter().any(|(id, _)| *id == p.id as u64))
        .map(|p| (p.id as u64, p.position))
        .collect()
}

/// Whether every line from `from` to the middle and the two sides of `person` crosses
/// another person's body.
fn hidden_by_others(from: Point2<f64>, person: &PersonState, present: &[&PersonState]) -> bool {
    let towards = person.position - from;
    let Some(direction) = towards.try_normalize(1e-9) else { return false };
    let side = nalgebra::Vector2::new(-direction.y, direction.x) * (0.7 * person.radius);
    [person.position, person.position + side, person.position - side]
        .iter()
        .all(|target| present.iter().filter(|other| other.id != person.id).any(|other| crosses(from, *target, other)))
}

/// Whether the segment `a`–`b` passes through `other`'s body circle.
fn crosses(a: Point2<f64>, b: Point2<f64>, other: &PersonState) -> bool {
    let ab = b - a;
    let length2 = ab.norm_squared();
    if length2 <= f64::EPSILON {
        return false;
    }
    let t = ((other.position - a).dot(&ab) / length2).clamp(0.0, 1.0);
    (a + ab * t - other.position).norm() < other.radius
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(id: usize, x: f64, y: f64) -> PersonState {
        PersonState {
            id,
            name: String::new(),
            activity: sim::state::Activity::Standing,
            position: Point2::new(x, y),
            velocity: nalgebra::Vector2::zeros(),
            body_heading: 0.0,
            face_heading: 0.0,
            height: 1.7,
            radius: 0.25,
            gait_phase: 0.0,
            reach: 0.0,
            interaction: None,
            identity: std::sync::Arc::new([0.0; sim::state::FACE_DIM]),
        }
    }

    #[test]
    fn a_person_right_behind_another_is_hidden_and_one_beside_is_not() {
        let front = person(0, 2.0, 0.0);
        let behind = person(1, 4.0, 0.0);
        let beside = person(2, 4.0, 0.6);
        let all = [&front, &behind, &beside];
        assert!(hidden_by_others(Point2::origin(), &behind, &all));
        assert!(!hidden_by_others(Point2::origin(), &beside, &all));
        assert!(!hidden_by_others(Point2::origin(), &front, &all));
    }
}
