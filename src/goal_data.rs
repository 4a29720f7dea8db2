//! Trajectories for `estimate_goal`: people in the living room walking to the coffee
//! table, the bookshelf or the work table, or wandering about the room ("discovering"),
//! followed by the robot's tracker.
//!
//! One episode is one person, drawn afresh (stature, build, walking speed), in the living
//! room of `examples/living_room` with its people and commands taken out. A person with a
//! goal starts at a random free spot at least [`FAR_FROM_GOAL`] from it — or at the door,
//! entering, one time in four — walks there round the furniture and stands; a discovering
//! person wanders from free point to free point with pauses. The robot stands at its home
//! in the corner; ten times a second its tracker takes the camera frame and the laser
//! sweep, and the trail of the track that follows the person gives their position and
//! velocity five times a second —
//! with the sensors' noise, occlusion by furniture and the tracker's lag — exactly as the
//! skill reads them.
//!
//! This module is on the evaluators' side of the seam: it reads the simulator's truth to
//! know which track is the person, what they are heading for and when they arrive, to
//! label and to measure; the observations are only ever the track's. Episode `e` has goal
//! `e mod 4` and its own person; [`split_of`] puts one episode in five in validation.
//! Test episodes come from another seed: other people, other walks.

use std::path::Path;

use sim::geometry::{Point2, Pose};
use sim::map::GridError;
use sim::rng::{hash_name, SimRng, Stream};
use sim::scenario::{Behaviour, PersonSpec};
use sim::state::Activity;
use sim::{Scenario, World};
use skills::perception::Perception;

use crate::robot::WorldRobot;

/// The living room the trajectories are walked in: the example mission's world.
const LIVING_ROOM: &str = include_str!("../examples/living_room/world.yaml");

/// The intentions, in the model's state order: the three places, then wandering.
pub const GOALS: [&str; 4] = ["coffee table", "bookshelf", "work table", "discovering"];
/// The index of "discovering" in [`GOALS`].
pub const DISCOVERING: usize = 3;

/// Observations a second: a track's trail's rate (`skills::perception::TRAIL_PERIOD`).
pub const HZ: f64 = 1.0 / skills::perception::TRAIL_PERIOD;
/// Tracker updates a second: a mission's tick rate.
const UPDATES: f64 = 10.0;
/// The ranges people are drawn from: stature, body radius (build), walking speed.
const HEIGHT: (f64, f64) = (1.55, 1.95);
const RADIUS: (f64, f64) = (0.22, 0.3);
const SPEED: (f64, f64) = (0.7, 1.3);
/// A goal-directed walk starts at least this far from its goal, metres.
pub const FAR_FROM_GOAL: f64 = 2.5;
/// How long a wanderer is watched, seconds (drawn from this range).
const WANDERING: (f64, f64) = (20.0, 30.0);
/// How long someone is watched standing at their goal after arriving, seconds: stopping
/// there is part of what a goal looks like.
const STANDING_AT_GOAL: f64 = 2.0;
/// A walk that has not arrived by then is given up (none should be), seconds.
const LONGEST: f64 = 45.0;
/// A track within this distance of the person is theirs, metres.
const MATCH: f64 = 0.7;

/// Why the trajectories could not be made.
#[derive(Debug, thiserror::Error)]
pub enum GoalDataError {
    #[error("the living room's map cannot be rasterised: {0}")]
    Map(GridError),
    #[error("there must be at least one episode")]
    NoEpisodes,
}

/// Which side of the split an episode is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    Train,
    Validation,
}

/// Episode `episode`'s side: one in five — a whole trajectory and its person — is
/// validation. (Episode 4 of every five, so that each goal is in both sides.)
pub fn split_of(episode: usize) -> Split {
    if (episode / GOALS.len()) % 5 == 4 {
        Split::Validation
    } else {
        Split::Train
    }
}

/// What the tracker said of the person at one sampling instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub time: f64,
    /// World frame, metres and m/s: the track's estimate.
    pub position: Point2<f64>,
    pub velocity: (f64, f64),
}

/// One person's trajectory as the robot's tracker followed it.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    pub index: usize,
    /// Into [`GOALS`].
    pub goal: usize,
    pub samples: Vec<Sample>,
    /// How many samples make the trajectory proper: up to the person's arrival at their
    /// goal (the standing after it follows), all of them for a wanderer.
    pub walk: usize,
    /// Whether the person arrived (a goal-directed walk that did not is worth knowing of).
    pub arrived: bool,
    /// How many times the person's track changed (the tracker lost them and started anew).
    pub track_changes: usize,
}

/// The living room without its people and scripted commands.
pub fn living_room() -> Scenario {
    match sim::load::parse_world(LIVING_ROOM, Path::new("living_room.yaml")) {
        Ok(mut scenario) => {
            scenario.people.clear();
            scenario.commands.clear();
            scenario
        }
        // the text is the example's world, and `the_living_room_loads` checks it
        Err(err) => unreachable!("the living room does not load: {err}"),
    }
}

/// Generates `episodes` episodes of `seed` on every core, in episode order.
pub fn generate(episodes: usize, seed: u64, done: impl Fn(usize) + Sync) -> Result<Vec<Episode>, GoalDataError> {
    generate_these(&(0..episodes).collect::<Vec<_>>(), seed, done)
}

/// Generates the episodes `indices` of `seed` (each as [`generate`] makes it), in order.
pub fn generate_these(
    indices: &[usize],
    seed: u64,
    done: impl Fn(usize) + Sync,
) -> Result<Vec<Episode>, GoalDataError> {
    if indices.is_empty() {
        return Err(GoalDataError::NoEpisodes);
    }
    let base = living_room();
    crate::parallel::in_order(indices.len(), |i| {
        let episode = run_episode(&base, seed, indices[i]);
        done(i);
        episode
    })
    .into_iter()
    .collect()
}

/// Where a person starts: a free spot (clear of furniture and walls by their radius and
/// a margin, away from the robot), far enough from `goal`, or the door one time in four.
fn start_of(base: &Scenario, world: &World, goal: Option<Point2<f64>>, radius: f64, rng: &mut SimRng) -> Pose {
    let door = base.places.iter().find(|p| p.name == "door");
    if let (Some(door), Some(_)) = (door, goal) {
        if rng.range(0.0, 1.0) < 0.25 {
            return Pose::new(door.at.x, door.at.y, door.heading.unwrap_or(0.0));
        }
    }
    let size = world.map().size();
    loop {
        let at = Point2::new(rng.range(0.4, size.x - 0.4), rng.range(0.4, size.y - 0.4));
        let clear = !world.map().blocked(at, radius + 0.15);
        let off_robot = (at - base.robot.start.position).norm() > 1.2;
        let far = goal.is_none_or(|g| (at - g).norm() >= FAR_FROM_GOAL);
        if clear && off_robot && far {
            return Pose::new(at.x, at.y, rng.range(-std::f64::consts::PI, std::f64::consts::PI));
        }
    }
}

fn run_episode(base: &Scenario, seed: u64, index: usize) -> Result<Episode, GoalDataError> {
    let goal = index % GOALS.len();
    let mut rng = SimRng::new(seed, Stream::Setup, (3 << 32) + index as u64);
    let mut scenario = base.clone();
    scenario.seed = seed.wrapping_mul(1_000_003).wrapping_add(index as u64);
    let place = base.places.iter().find(|p| p.name == GOALS[goal]);
    let radius = rng.range(RADIUS.0, RADIUS.1);
    let name = format!("person_{index}");
    let (behaviour, seconds) = match place {
        Some(place) if goal != DISCOVERING => (Behaviour::GoTo { place: place.name.clone(), at: place.at }, LONGEST),
        _ => (Behaviour::Wander { area: None, pause: rng.range(0.5, 3.0) }, rng.range(WANDERING.0, WANDERING.1)),
    };
    let probe = World::new(scenario.clone());
    let start = start_of(base, &probe, place.filter(|_| goal != DISCOVERING).map(|p| p.at), radius, &mut rng);
    scenario.people = vec![PersonSpec {
        face_seed: hash_name(&name),
        name,
        height: rng.range(HEIGHT.0, HEIGHT.1),
        radius,
        start,
        appear: 0.0,
        leave: None,
        speed: rng.range(SPEED.0, SPEED.1),
        behaviour,
        speech: Vec::new(),
        touch: None,
        follows: None,
    }];
    let mut world = World::new(scenario);
    world.admit_people();
    let mut robot = WorldRobot::new(world).map_err(GoalDataError::Map)?;
    let perception = Perception::new();
    let period = 1.0 / UPDATES;
    let mut samples: Vec<Sample> = Vec::new();
    let mut walk = None;
    let mut walked = false;
    let mut track: Option<u64> = None;
    let mut track_changes = 0;
    let updates = (seconds * UPDATES).round() as u64;
    for update in 0..updates {
        let until = (update + 1) as f64 * period - robot.world().dt() * 0.5;
        while robot.world().time() < until {
            robot.world_mut().step();
        }
        perception.update(&robot);
        let person = &robot.world().people()[0];
        let walking = person.activity == Activity::Walking;
        walked |= walking;
        if goal != DISCOVERING && walk.is_none() && walked && !walking {
            walk = Some(samples.len());
        }
        if let Some(arrived_at) = walk {
            if samples.len() >= arrived_at + (STANDING_AT_GOAL * HZ) as usize {
                break;
            }
        }
        let truth = person.position;
        let tracks = perception.tracks();
        let theirs = tracks
            .iter()
            .filter(|t| t.confirmed && (t.position - truth).norm() <= MATCH)
            .min_by(|a, b| (a.position - truth).norm().total_cmp(&(b.position - truth).norm()));
        let Some(seen) = theirs else { continue };
        if track.is_some_and(|id| id != seen.id) {
            track_changes += 1;
        }
        track = Some(seen.id);
        // the trail's newest point, as the skill reads it
        let Some(point) = perception.trail(&seen.label()).last().copied() else { continue };
        if samples.last().is_none_or(|last| point.time > last.time) {
            samples.push(Sample {
                time: point.time,
                position: point.position,
                velocity: (point.velocity.x, point.velocity.y),
            });
        }
    }
    let arrived = goal == DISCOVERING || walk.is_some();
    let walk = walk.unwrap_or(samples.len());
    Ok(Episode { index, goal, samples, walk, arrived, track_changes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_living_room_loads_with_every_goal_a_place() {
        let room = living_room();
        assert!(room.people.is_empty() && room.commands.is_empty());
        for goal in &GOALS[..DISCOVERING] {
            assert!(room.places.iter().any(|p| p.name == *goal), "{goal} is not a place");
        }
    }

    #[test]
    fn one_trajectory_of_each_goal_in_five_is_validation() {
        let validation: Vec<usize> = (0..40).filter(|&e| split_of(e) == Split::Validation).collect();
        assert_eq!(validation, (16..20).chain(36..40).collect::<Vec<_>>());
    }

    #[test]
    fn walkers_are_tracked_to_their_goal_and_generating_again_gives_the_same() {
        let episodes = generate(4, 5, |_| ()).unwrap();
        let room = living_room();
        for episode in &episodes {
            assert!(episode.arrived, "episode {} did not arrive", episode.index);
            assert!(episode.walk > 10, "episode {}: {} samples walked", episode.index, episode.walk);
            if episode.goal != DISCOVERING {
                let place = room.places.iter().find(|p| p.name == GOALS[episode.goal]).unwrap();
                let last = episode.samples[episode.walk - 1].position;
                assert!((last - place.at).norm() < 0.8, "episode {} ends at {last:?}", episode.index);
            }
        }
        assert_eq!(generate(4, 5, |_| ()).unwrap(), episodes);
    }
}
