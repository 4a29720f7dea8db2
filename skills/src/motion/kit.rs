//! What every skill of a run that acts through the robot shares: the robot, what it
//! perceives of people, and the static costmap built from its map once (inflating a
//! 40 × 25 m hall at 5 cm takes tens of milliseconds, too long to repeat for every
//! `navigate`).

use std::sync::{Arc, OnceLock};

use runtime::{SkillContext, SkillError, Status, Time};

use super::costmap::{Costmap, CostmapConfig, CostmapError, InflationConfig, StaticGrid};
use super::navigator::{NavStatus, Navigator};
use crate::perception::{Perception, SeenFace, TrackedPerson};
use crate::robot::{self, DriveLimits, SharedRobot};

/// The robot, its perception and its costmap, shared by the skills of one run.
pub struct MotionKit {
    robot: SharedRobot,
    perception: Arc<Perception>,
    costmap: OnceLock<Result<Costmap, String>>,
}

impl MotionKit {
    pub fn new(robot: SharedRobot) -> Arc<MotionKit> {
        MotionKit::with_perception(robot, Perception::new())
    }

    pub fn with_perception(robot: SharedRobot, perception: Arc<Perception>) -> Arc<MotionKit> {
        Arc::new(MotionKit { robot, perception, costmap: OnceLock::new() })
    }

    pub fn robot(&self) -> &SharedRobot {
        &self.robot
    }

    /// The people tracker, brought up to the robot's latest sensor frame.
    pub fn perception(&self) -> &Perception {
        self.perception.update(&*robot::lock(&self.robot));
        &self.perception
    }

    /// The people perceived now, nearest first.
    pub fn people(&self) -> Vec<TrackedPerson> {
        self.perception().people()
    }

    /// The faces in the camera's latest frame, with their tracks.
    pub fn faces(&self) -> Vec<SeenFace> {
        self.perception().faces()
    }

    /// The static costmap, inflated for the robot's radius.
    pub fn costmap(&self) -> Result<&Costmap, SkillError> {
        let built = self.costmap.get_or_init(|| {
            let (grid, limits) = {
                let robot = robot::lock(&self.robot);
                (robot.static_map(), robot.limits())
            };
            build_costmap(&grid, &limits).map_err(|err| format!("the robot's map cannot be made into a costmap: {err}"))
        });
        built.as_ref().map_err(|why| SkillError::new(why.clone()))
    }
}

/// The static costmap every motion skill plans on: the map inflated for the robot's radius
/// (a metre of inflation, or the radius if that is larger).
pub fn build_costmap(grid: &StaticGrid, limits: &DriveLimits) -> Result<Costmap, CostmapError> {
    let defaults = InflationConfig::default();
    let inflation = InflationConfig {
        robot_radius: limits.radius,
        inflation_radius: defaults.inflation_radius.max(limits.radius),
        ..defaults
    };
    Costmap::new(grid, CostmapConfig { inflation, ..CostmapConfig::default() })
}

/// The time between two ticks of a skill: the control period the local planner plans for.
/// The first tick of an activation assumes the default rate of 10 Hz.
pub struct Period {
    last: Option<Time>,
}

impl Period {
    pub fn new() -> Period {
        Period { last: None }
    }

    /// Seconds since the previous call (0.1 on the first), between 1 ms and 1 s.
    pub fn next(&mut self, now: Time) -> f64 {
        let period = self.last.map_or(0.1, |last| (now.as_secs_f64() - last.as_secs_f64()).clamp(0.001, 1.0));
        self.last = Some(now);
        period
    }

    pub fn reset(&mut self) {
        self.last = None;
    }
}

impl Default for Period {
    fn default() -> Self {
        Period::new()
    }
}

/// Steps `navigator` once and writes its log lines to the trace.
pub fn step_navigator(kit: &MotionKit, navigator: &mut Navigator, period: f64, ctx: &mut SkillContext) -> NavStatus {
    let mut people = kit.people();
    let status = {
        let mut robot = robot::lock(kit.robot());
        // the team's other robots are kept clear of as people are: the perception does not
        // report them as people, and the static map does not hold them
        people.extend(robot.teammates().into_iter().enumerate().map(|(i, mate)| TrackedPerson {
            id: format!("teammate_{i}"),
            name: String::new(),
            similarity: 0.0,
            identified_at: None,
            position: mate.position,
            velocity: nalgebra::Vector2::zeros(),
            heading: 0.0,
            radius: mate.radius,
            last_seen: robot.time(),
        }));
        navigator.step(&mut *robot, &people, period)
    };
    for line in navigator.take_log() {
        ctx.log(line);
    }
    status
}

/// One step of a drive to a goal, as a skill answers it: RUNNING, SUCCESS on arrival, and
/// FAILURE with "cannot reach `label`: why" in the trace. The navigator is dropped when the
/// drive ends.
pub fn drive_to_goal(
    kit: &MotionKit,
    navigator: &mut Option<Navigator>,
    period: f64,
    label: &str,
    ctx: &mut SkillContext,
) -> Result<Status, SkillError> {
    let Some(active) = navigator.as_mut() else {
        return Err(SkillError::new("a drive was ticked before it started"));
    };
    Ok(match step_navigator(kit, active, period, ctx) {
        NavStatus::Running => Status::Running,
        NavStatus::Arrived => {
            *navigator = None;
            Status::Success
        }
        NavStatus::Failed(why) => {
            ctx.explain_failure(format!("cannot reach {label}: {why}"));
            *navigator = None;
            Status::Failure
        }
    })
}

/// Stops the robot: what every halted motion skill does.
pub fn stop_robot(kit: &MotionKit) {
    robot::lock(kit.robot()).stop();
}
