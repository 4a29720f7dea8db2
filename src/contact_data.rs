//! Episodes of the contact study (issue 19): people walking up to the robot's working arm
//! to touch it, or reaching for it and turning back, as the robot's own sensors record it.
//!
//! As the original's study: 13 participants, 9 to train on, 1 for validation and 3 held out
//! ([`split_of`]), 40–50 % of each one's approaches feints, the arm sweeping back and
//! forth while they come — half the approaches as the world sweeps it, half as a tree
//! moves it from one pose to another (`move_arm`). Each participant is drawn once
//! ([`Participant::draw`]) with their own height (and with it their reach), build,
//! walking speed and habits: where they come from, which link they go for, how long they
//! wait, how often they feint. One episode is one approach.
//!
//! What is recorded is what the robot senses through the `Robot` seam — the joints'
//! encoders, velocities and torque sensors with their noise, the velocities it commanded,
//! and the depth grid ahead of it — plus, on the evaluators' side, the simulator's truth of
//! when a hand was on the arm, only ever used to score. The arm's state is kept at the
//! physics rate (the dynamics model's), the depth grid at [`FRAME_HZ`] (the anticipation
//! model's).

use sim::geometry::Pose;
use sim::map::GridError;
use sim::rng::{hash_name, SimRng, Stream};
use sim::scenario::{ArmMotion, ArmSweep, Behaviour, Facing, PersonSpec, Touch, TouchKind};
use sim::state::BodyPart;
use sim::{Scenario, World};
use skills::contact::anticipation::{grid_cells, Sequence};
use skills::contact::dynamics::DynamicsError;
use skills::contact::labels::{Labeller, Step};
use skills::contact::move_arm;
use skills::robot::{ArmCommand, Robot};

use crate::robot::WorldRobot;

/// The lab: 8 × 8 m, the robot near one wall facing into the room, its arm of three
/// links sweeping; a depth camera's noise on the grid.
const LAB: &str = "\
name: contact lab
size: [8, 8]
seed: 1
walls:
  - points: [[0, 0], [8, 0], [8, 8], [0, 8]]
    closed: true
    thickness: 0.15
places:
  - {name: home, at: [4, 2.5], heading: 90}
robot:
  start: home
  grid: {cells: 64, resolution: 0.05, noise: 0.03}
  arm:
    links:
      - {length: 0.3, mass: 1.5, min: -90, max: 90, max_torque: 12}
      - {length: 0.25, mass: 1.0, min: -90, max: 90, max_torque: 8}
      - {length: 0.2, mass: 0.5, min: -90, max: 90, max_torque: 4}
";

/// Participants in the study, and the split: the original's 9, 1 and 3.
pub const PARTICIPANTS: usize = 13;
const TRAIN: usize = 9;
const VALIDATION: usize = 1;

/// Depth frames a second: the anticipation model's rate (the original's was 5).
pub const FRAME_HZ: f64 = 10.0;
/// Seconds an episode lasts: the approach, the touch or feint, and the way back.
const EPISODE: f64 = 10.0;
/// The numbers of the arm's state: angles, velocities and torques of three joints.
pub const STATE: usize = 9;
/// The numbers of its action: the three commanded velocities.
pub const ACTION: usize = 3;

/// Which part of the study a participant is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    Train,
    Validation,
    Test,
}

/// Participant `participant`'s part: the first 9 train, the 10th validates, the last 3 are
/// held out.
pub fn split_of(participant: usize) -> Split {
    if participant < TRAIN {
        Split::Train
    } else if participant < TRAIN + VALIDATION {
        Split::Validation
    } else {
        Split::Test
    }
}

/// The participants of a split.
pub fn participants_of(split: Split) -> Vec<usize> {
    (0..PARTICIPANTS).filter(|&p| split_of(p) == split).collect()
}

/// One simulated participant: their body and their habits, the same in every approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Participant {
    /// Metres; their reach is about a quarter of it.
    pub height: f64,
    pub radius: f64,
    /// Walking speed, m/s.
    pub speed: f64,
    /// The share of their approaches that are feints.
    pub feints: f64,
    /// Where they come from: the mean bearing from the robot's heading, radians (+ = left).
    pub side: f64,
    /// The link they go for most (0 at the shoulder).
    pub favourite_link: usize,
    /// How long they wait before setting off, seconds: the shortest and longest.
    pub wait: (f64, f64),
}

impl Participant {
    /// Participant `participant` of the seed's study.
    pub fn draw(seed: u64, participant: usize) -> Participant {
        let mut rng = SimRng::new(seed, Stream::Setup, (3 << 32) + participant as u64);
        let shortest = rng.range(0.3, 1.5);
        Participant {
            height: rng.range(1.55, 1.95),
            radius: rng.range(0.22, 0.32),
            speed: rng.range(0.7, 1.4),
            feints: rng.range(0.4, 0.5),
            side: rng.range(-25f64.to_radians(), 25f64.to_radians()),
            favourite_link: (rng.uniform() * 3.0) as usize % 3,
            wait: (shortest, shortest + rng.range(0.5, 1.5)),
        }
    }
}

/// How the study is generated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyOptions {
    pub seed: u64,
    /// Approaches per participant.
    pub approaches: usize,
}

/// One physics step of the arm as the robot sensed and drove it, and the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmStep {
    /// The joints' sensed angles, velocities and torques before the step.
    pub sensed: [f32; STATE],
    /// The velocities commanded for the step.
    pub command: [f32; ACTION],
    /// Truth, for scoring only: whether a hand was on the arm during the step.
    pub touched: bool,
}

/// One depth frame: the grid's heights in centimetres (255 = 2.55 m or more), and the
/// physics step it was taken at.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub grid: Vec<u8>,
    pub step: usize,
}

/// One approach.
#[derive(Debug, Clone, PartialEq)]
pub struct Approach {
    pub participant: usize,
    /// Truth, for scoring only.
    pub feint: bool,
    pub steps: Vec<ArmStep>,
    pub frames: Vec<Frame>,
}

/// Why the study cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    #[error("at least one approach per participant is needed")]
    NoApproaches,
    #[error("the lab's map cannot be rasterised: {0}")]
    Map(GridError),
}

/// The lab, with nobody in it and the arm still.
pub fn lab() -> Scenario {
    match sim::load::parse_world(LAB, std::path::Path::new("contact_lab.yaml")) {
        Ok(scenario) => scenario,
        // the text is a constant, and `the_lab_loads` checks it
        Err(err) => unreachable!("the contact lab does not load: {err}"),
    }
}

/// Every approach of the `participants`, on every core, in order (participant by
/// participant).
pub fn approaches(
    options: &StudyOptions,
    participants: &[usize],
    done: impl Fn(usize) + Sync,
) -> Result<Vec<Approach>, StudyError> {
    if options.approaches == 0 {
        return Err(StudyError::NoApproaches);
    }
    let base = lab();
    let count = participants.len() * options.approaches;
    crate::parallel::in_order(count, |i| {
        let participant = participants[i / options.approaches];
        let approach = approach(&base, options, participant, i % options.approaches);
        done(i);
        approach
    })
    .into_iter()
    .collect()
}

fn approach(base: &Scenario, options: &StudyOptions, participant: usize, index: usize) -> Result<Approach, StudyError> {
    let who = Participant::draw(options.seed, participant);
    let mut rng = SimRng::new(options.seed, Stream::Setup, (4 << 32) + (participant as u64) * 10_000 + index as u64);
    let mut scenario = base.clone();
    scenario.seed = options.seed.wrapping_mul(1_000_003).wrapping_add((participant * 10_000 + index) as u64);
    let work = if rng.uniform() < 0.5 {
        sweep_from(&mut scenario, &mut rng);
        None
    } else {
        Some(moves_from(&mut scenario, &mut rng))
    };
    let feint = rng.uniform() < who.feints;
    let link = if rng.uniform() < 0.6 { who.favourite_link } else { (rng.uniform() * 3.0) as usize % 3 };
    let robot = scenario.robot.start;
    let bearing = robot.heading + who.side + rng.range(-12f64.to_radians(), 12f64.to_radians());
    let distance = rng.range(2.0, 2.8);
    let at = robot.position + nalgebra::Vector2::new(bearing.cos(), bearing.sin()) * distance;
    let name = format!("participant_{participant}");
    scenario.people = vec![PersonSpec {
        face_seed: hash_name(&name),
        name,
        height: who.height,
        radius: who.radius,
        start: Pose { position: at, heading: bearing + std::f64::consts::PI },
        appear: 0.0,
        leave: None,
        speed: who.speed,
        behaviour: Behaviour::Stand { facing: Facing::Robot },
        speech: Vec::new(),
        touch: Some(Touch {
            at: rng.range(who.wait.0, who.wait.1),
            kind: if feint { TouchKind::Feint } else { TouchKind::Touch },
            link: Some(link),
        }),
        follows: None,
    }];
    let mut world = World::new(scenario);
    world.admit_people();
    let mut robot = WorldRobot::new(world).map_err(StudyError::Map)?;
    let (steps, frames) = record(&mut robot, EPISODE, work.as_ref());
    Ok(Approach { participant, feint, steps, frames })
}

/// The arm's sweep for one episode: the shoulder between ±40–60° every 5–7 s, from a
/// random point of its cycle; the elbow and wrist held at angles of their own.
fn sweep_from(scenario: &mut Scenario, rng: &mut SimRng) {
    let amplitude = rng.range(40f64.to_radians(), 60f64.to_radians());
    let sweep = ArmSweep { from: -amplitude, to: amplitude, period: rng.range(5.0, 7.0) };
    let links = &mut scenario.robot.arm.links;
    links[0].start_angle = rng.range(-amplitude, amplitude);
    for link in links.iter_mut().skip(1) {
        link.start_angle = rng.range(-40f64.to_radians(), 40f64.to_radians());
    }
    scenario.robot.arm.motion = Some(ArmMotion::Sweep(sweep));
}

/// The arm working as a tree moves it (`move_arm` from one pose to the other and back):
/// the two poses, and the share of the joints' top speed it moves at.
#[derive(Debug, Clone, PartialEq)]
struct Moves {
    poses: [Vec<f64>; 2],
    pace: f64,
}

/// Point-to-point moves for one episode: the shoulder between ±40–60°, the elbow and wrist
/// at angles of their own, at 0.4 to 1 of the top speed.
fn moves_from(scenario: &mut Scenario, rng: &mut SimRng) -> Moves {
    let amplitude = rng.range(40f64.to_radians(), 60f64.to_radians());
    let rest: Vec<f64> =
        (1..scenario.robot.arm.links.len()).map(|_| rng.range(-40f64.to_radians(), 40f64.to_radians())).collect();
    let pose = |shoulder: f64| std::iter::once(shoulder).chain(rest.iter().copied()).collect::<Vec<f64>>();
    let links = &mut scenario.robot.arm.links;
    links[0].start_angle = rng.range(-amplitude, amplitude);
    for (link, angle) in links.iter_mut().skip(1).zip(&rest) {
        link.start_angle = *angle;
    }
    scenario.robot.arm.motion = None;
    Moves { poses: [pose(amplitude), pose(-amplitude)], pace: rng.range(0.4, 1.0) }
}

/// Joints within this of their pose (and still) have arrived, as `move_arm` sees it at its
/// default tolerance of 2°: radians.
const ARRIVED: f64 = 0.035;

/// Steps the world for `seconds`, recording the arm at every step and a depth frame at
/// [`FRAME_HZ`]; with `moves`, the arm goes from one pose to the other as a tree would
/// move it, else it does what its world says (a sweep).
fn record(robot: &mut WorldRobot, seconds: f64, moves: Option<&Moves>) -> (Vec<ArmStep>, Vec<Frame>) {
    let mut towards = 0;
    if let Some(moves) = moves {
        robot.command_arm(ArmCommand::Angles { angles: moves.poses[0].clone(), pace: moves.pace });
    }
    let dt = robot.world().dt();
    let count = (seconds / dt).round() as usize;
    let every = (1.0 / (FRAME_HZ * dt)).round().max(1.0) as usize;
    let mut steps = Vec::with_capacity(count);
    let mut frames = Vec::with_capacity(count / every + 1);
    for step in 0..count {
        let Some(arm) = robot.arm() else { break };
        if let Some(moves) = moves {
            let pose = &moves.poses[towards];
            if move_arm::arrived(&arm, pose, ARRIVED) {
                towards = 1 - towards;
                robot.command_arm(ArmCommand::Angles { angles: moves.poses[towards].clone(), pace: moves.pace });
            }
        }
        if step % every == 0 {
            if let Some(grid) = robot.depth_grid() {
                frames.push(Frame { grid: grid_cells(&grid.heights), step });
            }
        }
        let mut sensed = [0.0f32; STATE];
        for (i, value) in arm.angles.iter().chain(&arm.velocities).chain(&arm.torques).take(STATE).enumerate() {
            sensed[i] = *value as f32;
        }
        robot.world_mut().step();
        // the command the step ran under, which the robot knows as it gave it
        let mut command = [0.0f32; ACTION];
        for (i, value) in robot.world().arm_commands().iter().take(ACTION).enumerate() {
            command[i] = *value as f32;
        }
        let touched = robot.world().contacts().iter().any(|&(_, part)| part == BodyPart::Arm);
        steps.push(ArmStep { sensed, command, touched });
    }
    (steps, frames)
}

/// The arm babbling in the empty lab from a random pose, for the dynamics model:
/// `episodes` episodes of `seconds`.
pub fn babbling(seed: u64, episodes: usize, seconds: f64) -> Result<Vec<Vec<ArmStep>>, StudyError> {
    let base = lab();
    crate::parallel::in_order(episodes, |index| {
        let mut rng = SimRng::new(seed, Stream::Setup, (5 << 32) + index as u64);
        let mut scenario = base.clone();
        scenario.seed = seed.wrapping_mul(1_000_003).wrapping_add(index as u64);
        for link in &mut scenario.robot.arm.links {
            link.start_angle = rng.range(link.min_angle * 0.8, link.max_angle * 0.8);
        }
        scenario.robot.arm.motion = Some(ArmMotion::Babble);
        let mut robot = WorldRobot::new(World::new(scenario)).map_err(StudyError::Map)?;
        Ok(record(&mut robot, seconds, None).0)
    })
    .into_iter()
    .collect()
}

/// An approach's steps as the dynamics model reads them: each step's state and action,
/// and the state sensed after it (the last step has no after, and is left out).
pub fn step_rows(steps: &[ArmStep]) -> Vec<Step<'_>> {
    steps
        .windows(2)
        .map(|pair| Step { state: &pair[0].sensed, action: &pair[0].command, next: &pair[1].sensed })
        .collect()
}

/// The labeller's label of each step of `steps` (the last one: not labelled), seeded.
pub fn step_labels(labeller: &Labeller, steps: &[ArmStep], seed: u64) -> Result<Vec<bool>, DynamicsError> {
    let mut labels: Vec<bool> = labeller.label(&step_rows(steps), seed)?.into_iter().map(|(_, l)| l).collect();
    labels.push(false);
    Ok(labels)
}

/// An approach as the anticipation network reads it: each frame's grid, the arm's state
/// and action at the frame's step, and the frame's label — whether any step from it to
/// the next frame is labelled in `labels` (one per step).
pub fn sequence(approach: &Approach, labels: &[bool]) -> Sequence {
    let mut grids = Vec::with_capacity(approach.frames.len() * approach.frames.first().map_or(0, |f| f.grid.len()));
    let mut state_action = Vec::with_capacity(approach.frames.len() * (STATE + ACTION));
    let mut frame_labels = Vec::with_capacity(approach.frames.len());
    for (i, frame) in approach.frames.iter().enumerate() {
        grids.extend_from_slice(&frame.grid);
        if let Some(step) = approach.steps.get(frame.step) {
            state_action.extend_from_slice(&step.sensed);
            state_action.extend_from_slice(&step.command);
        }
        let end = approach.frames.get(i + 1).map_or(approach.steps.len(), |next| next.step);
        frame_labels.push(labels.get(frame.step..end.min(labels.len())).is_some_and(|span| span.iter().any(|l| *l)));
    }
    Sequence { grids, state_action, labels: frame_labels }
}

/// Each frame's truth: whether a hand was on the arm at any step from it to the next.
pub fn frame_truth(approach: &Approach) -> Vec<bool> {
    sequence(approach, &step_truth(approach)).labels
}

/// When a hand was on the arm, step by step: the simulator's truth, to score only.
pub fn step_truth(approach: &Approach) -> Vec<bool> {
    approach.steps.iter().map(|s| s.touched).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lab_loads_with_an_arm_of_three_links() {
        let lab = lab();
        assert_eq!(lab.robot.arm.links.len(), 3);
        assert_eq!(STATE, 3 * lab.robot.arm.links.len());
    }

    #[test]
    fn the_split_is_nine_one_and_three() {
        assert_eq!(participants_of(Split::Train).len(), 9);
        assert_eq!(participants_of(Split::Validation), vec![9]);
        assert_eq!(participants_of(Split::Test), vec![10, 11, 12]);
    }

    #[test]
    fn participants_differ_and_feint_about_half_the_time() {
        let all: Vec<Participant> = (0..PARTICIPANTS).map(|p| Participant::draw(1, p)).collect();
        assert!(all.iter().all(|p| (0.4..=0.5).contains(&p.feints)));
        assert!(all.windows(2).all(|w| w[0] != w[1]));
        assert_eq!(Participant::draw(1, 3), Participant::draw(1, 3));
    }

    #[test]
    fn an_approach_records_the_arm_and_the_grid_and_a_touch_touches() {
        let options = StudyOptions { seed: 1, approaches: 4 };
        let approaches = approaches(&options, &[0], |_| {}).expect("generates");
        assert_eq!(approaches.len(), 4);
        for approach in &approaches {
            assert_eq!(approach.steps.len(), 500);
            assert_eq!(approach.frames.len(), 100);
            assert_eq!(approach.frames[0].grid.len(), 64 * 64);
            let touched = approach.steps.iter().any(|s| s.touched);
            assert_eq!(touched, !approach.feint, "a touch touches and a feint does not");
            // someone stands in the grid
            assert!(approach.frames[0].grid.iter().any(|&h| h > 150));
        }
        let again = super::approaches(&options, &[0], |_| {}).expect("generates");
        assert_eq!(approaches, again, "seeded");
        // as the network reads it: a frame per 5 steps, labelled from its steps
        let first = &approaches[0];
        let truth = step_truth(first);
        let seq = sequence(first, &truth);
        assert_eq!((seq.len(), seq.state_action.len(), seq.grids.len()), (100, 1200, 100 * 64 * 64));
        assert_eq!(seq.labels.iter().any(|l| *l), !first.feint);
        assert_eq!(frame_truth(first), seq.labels);
        assert_eq!(step_rows(&first.steps).len(), 499);
    }
}
