//! `arbor eval nav`: the navigator measured the way social-navigation papers measure.
//!
//! Each episode draws a start and a goal in free space at least 5 m apart (both with room
//! round them: static cost at most [`FREE_COST`]) and `people` wanderers walking about the
//! map, replacing the world's own scripted people (with `people_ignore_robot` they walk
//! as if the robot were not there, as CrowdNav's "invisible robot"). The robot then
//! drives with the same [`Navigator`] that `navigate` uses, at the control rate `hz`,
//! until it arrives, gives up or runs out of time. Every physics step is recorded, and
//! `skills::motion::metrics` turns the record into the metrics of ../shared/REFERENCE.md
//! (F).
//!
//! An episode is a pure function of the world, the seed and its index, so episodes run on
//! every core and the results do not depend on how many there are.

use nalgebra::Point2;
use sim::geometry::Pose;
use sim::map::GridError;
use sim::rng::{hash_name, SimRng, Stream};
use sim::scenario::{Behaviour, PersonSpec};
use sim::{Scenario, World};
use skills::motion::costmap::{Costmap, CostmapError};
use skills::motion::kit::build_costmap;
use skills::motion::metrics::{self, Episode, EpisodeMetrics, Outcome, PersonSample, Sample};
use skills::motion::navigator::{Goal, NavConfig, NavStatus, Navigator};
use skills::motion::planner::{Planner, PlannerConfig};
use skills::perception::Perception;
use skills::robot::Robot;

use crate::robot::WorldRobot;

/// The highest static cost a start or goal cell may have: clear of the walls' inflation
/// except its faint outer edge.
pub const FREE_COST: u8 = 40;
/// The least straight-line distance between start and goal, metres.
pub const MIN_SEPARATION: f64 = 5.0;
/// How close to the goal counts as arrived (navigate's default).
pub const GOAL_TOLERANCE: f64 = 0.25;

/// How the evaluation runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalOptions {
    pub episodes: usize,
    pub seed: u64,
    /// Wanderers per episode, replacing the world's own people.
    pub people: usize,
    /// Control steps per second.
    pub hz: f64,
    /// People walk as if the robot were not there (`Scenario::people_ignore_robot`), as
    /// CrowdNav evaluates an "invisible robot": avoiding them is the robot's job alone.
    pub people_ignore_robot: bool,
}

/// One episode's set-up, drawn from the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSetup {
    pub start: Pose,
    pub goal: Point2<f64>,
    /// The static optimum: the planner's path with no people, metres.
    pub optimal_length: f64,
    pub time_limit: f64,
    pub scenario: Scenario,
}

/// The static costmap and the map's free cells, shared by every episode.
pub struct Arena {
    base: Scenario,
    costmap: Costmap,
    free: Vec<Point2<f64>>,
}

/// Why an evaluation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavEvalError {
    #[error("the world's map is too large to plan on: {0}")]
    MapTooLarge(GridError),
    #[error(transparent)]
    Costmap(#[from] CostmapError),
    #[error("the world has no free space to draw starts and goals from")]
    NoFreeSpace,
    #[error("episode {0}: no reachable start and goal {MIN_SEPARATION} m apart")]
    NoStartAndGoal(usize),
    /// An episode's world has no map to plan on.
    #[error(transparent)]
    EpisodeMap(GridError),
}

impl Arena {
    pub fn new(base: Scenario) -> Result<Arena, NavEvalError> {
        let robot = WorldRobot::new(World::new(base.clone())).map_err(NavEvalError::MapTooLarge)?;
        let costmap = build_costmap(&robot.static_map(), &robot.limits())?;
        let mut free = Vec::new();
        // candidate points on a 0.5 m lattice, so drawing one is a pick from a list
        let (w, h) = (costmap.width(), costmap.height());
        let step = ((0.5 / costmap.resolution()).round() as usize).max(1);
        for row in (0..h).step_by(step) {
            for col in (0..w).step_by(step) {
                if costmap.static_cost(col, row) <= FREE_COST {
                    free.push(costmap.centre(col, row));
                }
            }
        }
        if free.len() < 2 {
            return Err(NavEvalError::NoFreeSpace);
        }
        Ok(Arena { base, costmap, free })
    }

    /// The static costmap every episode plans on.
    pub fn costmap(&self) -> &Costmap {
        &self.costmap
    }

    /// Draws episode `index`: start, goal, people; `None` if no reachable pair was found.
    pub fn setup(&self, options: &EvalOptions, index: usize) -> Option<EpisodeSetup> {
        let mut rng = SimRng::new(options.seed, Stream::Setup, index as u64);
        let mut planner = Planner::new(PlannerConfig::default());
        for _ in 0..200 {
            let (start, goal) = (self.pick_free(&mut rng), self.pick_free(&mut rng));
            if (goal - start).norm() < MIN_SEPARATION {
                continue;
            }
            let Ok(path) = planner.plan(&self.costmap, start, goal) else { continue };
            let optimal_length = path.length();
            let heading = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let start_pose = Pose::new(start.x, start.y, heading);
            let mut scenario = self.base.clone();
            scenario.seed = sim::rng::mix(options.seed ^ index as u64);
            scenario.robot.start = start_pose;
            scenario.commands.clear();
            scenario.people = self.wanderers(&mut rng, options.people, start, goal);
            scenario.people_ignore_robot = options.people_ignore_robot;
            let max_speed = scenario.robot.max_speed.max(0.1);
            let time_limit = 30.0 + 3.0 * optimal_length / max_speed;
            return Some(EpisodeSetup { start: start_pose, goal, optimal_length, time_limit, scenario });
        }
        None
    }

    /// A free point drawn uniformly from the lattice (`new` makes sure there is one).
    pub fn pick_free(&self, rng: &mut SimRng) -> Point2<f64> {
        self.free[((rng.uniform() * self.free.len() as f64) as usize).min(self.free.len() - 1)]
    }

    /// People who wander the whole map, starting at least 2 m from the start and the goal.
    fn wanderers(&self, rng: &mut SimRng, count: usize, start: Point2<f64>, goal: Point2<f64>) -> Vec<PersonSpec> {
        let mut people: Vec<PersonSpec> = Vec::with_capacity(count);
        let mut tries = 0;
        while people.len() < count && tries < 100 * count.max(1) {
            tries += 1;
            let at = self.pick_free(rng);
            let crowded = people.iter().any(|p| (p.start.position - at).norm() < 1.0);
            if (at - start).norm() < 2.0 || (at - goal).norm() < 2.0 || crowded {
                continue;
            }
            let name = format!("walker_{}", people.len() + 1);
            people.push(PersonSpec {
                face_seed: hash_name(&name),
                name,
                height: rng.range(1.55, 1.9),
                radius: 0.25,
                start: Pose::new(at.x, at.y, rng.range(-std::f64::consts::PI, std::f64::consts::PI)),
                appear: 0.0,
                leave: None,
                speed: rng.range(0.9, 1.4),
                behaviour: Behaviour::Wander { area: None, pause: rng.range(0.5, 3.0) },
                speech: Vec::new(),
                touch: None,
                follows: None,
            });
        }
        people
    }

    /// Runs one episode and measures it.
    pub fn run(&self, setup: &EpisodeSetup, options: &EvalOptions) -> Result<EpisodeMetrics, NavEvalError> {
        let mut world = World::new(setup.scenario.clone());
        world.admit_people();
        let mut robot = WorldRobot::new(world).map_err(NavEvalError::EpisodeMap)?;
        let goal = Goal { at: setup.goal, heading: None, tolerance: GOAL_TOLERANCE };
        let mut navigator = Navigator::new(&self.costmap, robot.limits(), NavConfig::default(), goal);
        // the navigator sees people only as the tracker gives them, as it does in a mission
        let perception = Perception::new();
        let period = 1.0 / options.hz;
        let mut samples = vec![sample(robot.world())];
        let mut next_control = 0.0;
        let outcome = loop {
            let world_time = robot.world().time();
            if world_time >= setup.time_limit {
                break Outcome::Timeout;
            }
            if world_time + 1e-9 >= next_control {
                perception.update(&robot);
                let people = perception.people();
                match navigator.step(&mut robot, &people, period) {
                    NavStatus::Running => {}
                    NavStatus::Arrived => break Outcome::Success,
                    NavStatus::Failed(why) => break Outcome::Failure(why),
                }
                next_control += period;
            }
            robot.world_mut().step();
            samples.push(sample(robot.world()));
        };
        let episode = Episode {
            start: setup.start.position,
            goal: setup.goal,
            optimal_length: setup.optimal_length,
            robot_radius: robot.limits().radius,
            samples,
            outcome,
        };
        Ok(metrics::episode_metrics(&episode))
    }
}

fn sample(world: &World) -> Sample {
    let robot = world.robot();
    let position = robot.pose.position;
    Sample {
        time: world.time(),
        position,
        heading: robot.pose.heading,
        speed: robot.speed,
        people: world
            .people()
            .iter()
            .filter(|p| p.present())
            .map(|p| PersonSample { id: p.id, position: p.position, radius: p.radius, is_target: false })
            .collect(),
        wall_clearance: world.map().nearest(position).map_or(f64::INFINITY, |n| n.distance),
    }
}

/// Runs every episode on all cores; `done(index, metrics)` is called as each finishes (in
/// any order). The results are in episode order.
pub fn evaluate(
    base: Scenario,
    options: &EvalOptions,
    done: impl Fn(usize, &EpisodeMetrics) + Sync,
) -> Result<Vec<EpisodeMetrics>, NavEvalError> {
    let arena = Arena::new(base)?;
    crate::parallel::in_order(options.episodes, |index| {
        let result = match arena.setup(options, index) {
            Some(setup) => arena.run(&setup, options),
            None => Err(NavEvalError::NoStartAndGoal(index)),
        };
        if let Ok(metrics) = &result {
            done(index, metrics);
        }
        result
    })
    .into_iter()
    .collect()
}
