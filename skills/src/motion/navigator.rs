//! The navigator: what `navigate`, `go_home`, `approach`, `follow` and `guide` share, in
//! the shape of Nav2's `NavigateToPose`.
//!
//! Each control step (one tick of the tree) it
//!
//! 1. puts the people the robot perceives into the costmap's social layer;
//! 2. replans with A* when it has no path, once a second (Nav2's default BT replans at
//!    1 Hz), when the goal moved, or when a person stands on the path ahead;
//! 3. asks the dynamic-window local planner for (v, ω) and commands it;
//! 4. watches progress like Nav2's progress checker: when the robot has neither moved
//!    0.2 m nor come 0.2 m closer to the goal for 6 s (a goal that walks away, as in
//!    `follow`, is progress as long as the robot keeps up), or the local planner finds no
//!    safe velocity, it recovers — rotate,
//!    back up, wait, in turn — and gives up with a reason after six recoveries;
//! 5. within the goal's tolerance it turns to the goal's heading (if it has one) and
//!    arrives once the robot stands still.

use nalgebra::Point2;

use super::costmap::{is_lethal, Costmap, PersonCost};
use super::local::{LocalConfig, LocalError, LocalInput, LocalPerson, LocalPlanner};
use super::planner::{PlanError, Planner, PlannerConfig};
use super::turn_to::turn_rate;
use crate::perception::TrackedPerson;
use crate::robot::{DriveLimits, Pose, Robot};
use stdx::angle::wrap;

/// How the navigator behaves; the defaults follow Nav2's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavConfig {
    /// Seconds between plans while driving.
    pub replan_period: f64,
    /// The goal moved by more than this: replan now, metres.
    pub goal_moved: f64,
    /// Progress is coming this much closer, metres …
    pub progress_distance: f64,
    /// … within this many seconds.
    pub progress_timeout: f64,
    /// Recoveries before giving up.
    pub max_recoveries: u32,
    /// How close to the goal's heading counts as facing it, radians.
    pub heading_tolerance: f64,
    /// A speed cap below the robot's limit (guiding at walking pace), m/s.
    pub max_speed: Option<f64>,
    /// The robot counts as standing still below these speeds (m/s, rad/s).
    pub still_speed: f64,
    pub still_turn_rate: f64,
}

impl Default for NavConfig {
    fn default() -> Self {
        NavConfig {
            replan_period: 1.0,
            goal_moved: 0.25,
            progress_distance: 0.2,
            progress_timeout: 6.0,
            max_recoveries: 6,
            heading_tolerance: 0.1,
            max_speed: None,
            still_speed: 0.05,
            still_turn_rate: 0.1,
        }
    }
}

/// Where to go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    pub at: Point2<f64>,
    /// The heading to arrive with.
    pub heading: Option<f64>,
    /// How close counts as arrived, metres.
    pub tolerance: f64,
}

/// The answer of one control step.
#[derive(Debug, Clone, PartialEq)]
pub enum NavStatus {
    Running,
    /// At the goal, facing its heading, standing still.
    Arrived,
    /// Given up; the reason, in words.
    Failed(String),
}

/// A recovery behaviour, as Nav2's recovery server has them.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Recovery {
    /// Turn on the spot to this heading, to see round and free the local planner.
    Rotate { to: f64 },
    /// Drive backwards from here until this far away.
    BackUp { from: Point2<f64>, distance: f64 },
    /// Stand still: people move.
    Wait,
}

impl Recovery {
    fn name(&self) -> &'static str {
        match self {
            Recovery::Rotate { .. } => "rotate",
            Recovery::BackUp { .. } => "back up",
            Recovery::Wait => "wait",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Driving,
    /// Within tolerance: turning to the goal's heading and braking.
    Arriving,
    Recovering {
        recovery: Recovery,
        until: f64,
    },
}

/// Seconds a recovery may take at most.
const RECOVERY_TIME: f64 = 4.0;
/// The wait recovery, seconds.
const WAIT_TIME: f64 = 2.0;
/// Backing up: how far and how fast.
const BACK_UP_DISTANCE: f64 = 0.3;
const BACK_UP_SPEED: f64 = 0.15;
/// How far ahead along the path a person counts as blocking it, metres.
const BLOCK_LOOKAHEAD: f64 = 3.0;
/// A blocker who moved this far is a new reason to replan, metres.
const BLOCKER_MOVED: f64 = 0.3;
/// Within this gap to a person's body the robot slows down, metres …
const SLOW_GAP: f64 = 1.0;
/// … to this speed at contact, m/s.
const NEAR_PEOPLE_SPEED: f64 = 0.3;
/// Escaping from inside the inflation: how fast, m/s.
const ESCAPE_SPEED: f64 = 0.15;

/// Where and when the robot last made progress.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Progress {
    remaining: f64,
    at: Point2<f64>,
    time: f64,
}

impl Progress {
    fn none() -> Progress {
        Progress { remaining: f64::INFINITY, at: Point2::origin(), time: 0.0 }
    }
}

/// Drives a robot to a goal among people; see the module docs.
pub struct Navigator {
    config: NavConfig,
    limits: DriveLimits,
    costmap: Costmap,
    planner: Planner,
    local: LocalPlanner,
    goal: Goal,
    path: Vec<Point2<f64>>,
    /// When and for which goal the path was planned; `None` forces a plan.
    planned: Option<(f64, Point2<f64>)>,
    phase: Phase,
    /// The last progress: the remaining distance, the robot's position, and when.
    progress: Progress,
    recoveries: u32,
    /// Why the last recovery started.
    stuck_because: String,
    /// People not to treat as obstacles to the goal (the one being approached).
    target: Option<String>,
    /// Where the last person who blocked the path stood.
    blocker: Option<Point2<f64>>,
    log: Vec<String>,
}

impl Navigator {
    /// A navigator over a copy of `costmap` (its static layer, built once per map).
    pub fn new(costmap: &Costmap, limits: DriveLimits, config: NavConfig, goal: Goal) -> Navigator {
        let max_speed = config.max_speed.map_or(limits.max_speed, |cap| cap.min(limits.max_speed));
        let local = LocalPlanner::new(LocalConfig {
            max_speed,
            max_turn_rate: limits.max_turn_rate,
            max_accel: limits.max_accel,
            max_turn_accel: limits.max_turn_accel,
            robot_radius: limits.radius,
            // people walk on after the prediction was made; 0.1 m more than the planner's
            // default keeps the robot's body outside their intimate zone when they veer
            people_clearance: LocalConfig::default().people_clearance + 0.1,
            ..LocalConfig::default()
        });
        Navigator {
            config,
            limits,
            costmap: costmap.clone(),
            planner: Planner::new(PlannerConfig::default()),
            local,
            goal,
            path: Vec::new(),
            planned: None,
            phase: Phase::Driving,
            progress: Progress::none(),
            recoveries: 0,
            stuck_because: String::new(),
            target: None,
            blocker: None,
            log: Vec::new(),
        }
    }

    pub fn goal(&self) -> &Goal {
        &self.goal
    }

    /// Moves the goal (a person walked on); the next step replans if it moved far.
    pub fn set_goal(&mut self, goal: Goal) {
        self.goal = goal;
    }

    /// The person being approached: their body is the goal, not an obstacle on the path.
    pub fn set_target(&mut self, id: Option<String>) {
        self.target = id;
    }

    /// The current global path, for drawing.
    pub fn path(&self) -> &[Point2<f64>] {
        &self.path
    }

    /// Lines for the trace since the last call: replans, recoveries.
    pub fn take_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    /// One control step: plans round `people` (as the tracker perceives them) and commands
    /// the robot; `period` is the time until the next step, seconds.
    pub fn step(&mut self, robot: &mut dyn Robot, people: &[TrackedPerson], period: f64) -> NavStatus {
        let now = robot.time();
        let pose = robot.pose();
        let velocity = robot.velocity();
        self.update_people(people);
        if self.progress.remaining.is_infinite() {
            self.mark_progress(&pose, now);
        }
        let status = match self.phase {
            Phase::Recovering { recovery, until } => self.recover(robot, &pose, people, recovery, until, now),
            Phase::Arriving => self.arrive(robot, &pose, velocity),
            Phase::Driving => self.drive(robot, &pose, velocity, people, now, period),
        };
        if status != NavStatus::Running {
            robot.stop();
        }
        status
    }

    fn update_people(&mut self, people: &[TrackedPerson]) {
        let costs: Vec<PersonCost> = people
            .iter()
            .map(|p| {
                let speed = p.velocity.norm();
                let heading = if speed > 0.1 { p.velocity.y.atan2(p.velocity.x) } else { p.heading };
                PersonCost { x: p.position.x, y: p.position.y, heading, speed }
            })
            .collect();
        self.costmap.set_people(&costs);
    }

    fn drive(
        &mut self,
        robot: &mut dyn Robot,
        pose: &Pose,
        velocity: (f64, f64),
        people: &[TrackedPerson],
        now: f64,
        period: f64,
    ) -> NavStatus {
        let remaining = (pose.position() - self.goal.at).norm();
        if remaining <= self.goal.tolerance {
            self.phase = Phase::Arriving;
            return self.arrive(robot, pose, velocity);
        }
        if let Some(why) = self.replan_reason(pose, people, now) {
            if let Err(failure) = self.plan(pose, now) {
                return NavStatus::Failed(failure);
            }
            if why != "due" {
                self.log.push(format!("replanned: {why}"));
            }
        }
        if self.costmap.cost_at(pose.position()).is_some_and(is_lethal) {
            // Pushed or started too close to something: the local planner rejects every
            // rollout from here, so head for the nearest cell the robot fits in (Nav2 users
            // know this as the "robot is in collision" escape).
            if let Some(free) = self.costmap.nearest_free(pose.position()) {
                let error = wrap((free.y - pose.y).atan2(free.x - pose.x) - pose.heading);
                let v = if error.abs() < 0.3 { ESCAPE_SPEED } else { 0.0 };
                robot.drive(v, if error.abs() > 0.05 { turn_rate(error, &self.limits) } else { 0.0 });
                return NavStatus::Running;
            }
        }
        let local_people: Vec<LocalPerson> = people
            .iter()
            .filter(|p| self.target.as_ref() != Some(&p.id))
            .map(|p| LocalPerson { position: p.position, velocity: p.velocity, radius: p.radius })
            .collect();
        self.local.set_max_speed(self.speed_near(pose, &local_people));
        let input = LocalInput {
            pose: (pose.x, pose.y, pose.heading),
            velocity,
            path: &self.path,
            goal: self.goal.at,
            costmap: &self.costmap,
            people: &local_people,
            period,
        };
        match self.local.step(&input) {
            Ok(command) => robot.drive(command.v, command.w),
            Err(LocalError::NoAdmissibleVelocity) => {
                return self.start_recovery(robot, pose, now, "every velocity in reach would hit something");
            }
        }
        let moved = (pose.position() - self.progress.at).norm();
        let closer = self.progress.remaining - remaining;
        if moved >= self.config.progress_distance || closer >= self.config.progress_distance {
            self.mark_progress(pose, now);
        } else if now - self.progress.time > self.config.progress_timeout {
            let why = format!("no progress for {:.0} s", self.config.progress_timeout);
            return self.start_recovery(robot, pose, now, &why);
        }
        NavStatus::Running
    }

    /// The speed limit among people: full speed with nobody near, slowing linearly to
    /// [`NEAR_PEOPLE_SPEED`] as the gap to someone's body closes from [`SLOW_GAP`] to 0, so
    /// the robot never sweeps past a person at a metre a second.
    fn speed_near(&self, pose: &Pose, people: &[LocalPerson]) -> f64 {
        let top = self.config.max_speed.map_or(self.limits.max_speed, |cap| cap.min(self.limits.max_speed));
        people.iter().fold(top, |limit, p| {
            let gap = (p.position - pose.position()).norm() - p.radius - self.limits.radius;
            let fraction = (gap / SLOW_GAP).clamp(0.0, 1.0);
            limit.min(NEAR_PEOPLE_SPEED.min(top) + (top - NEAR_PEOPLE_SPEED).max(0.0) * fraction)
        })
    }

    /// Why to plan now, if at all.
    fn replan_reason(&mut self, pose: &Pose, people: &[TrackedPerson], now: f64) -> Option<&'static str> {
        let Some((at, goal)) = self.planned else { return Some("due") };
        if (goal - self.goal.at).norm() > self.config.goal_moved {
            return Some("the goal moved");
        }
        // People are never lethal, so a new path may still pass someone who has nowhere to
        // go; replan for a blocker once, and again only when they have moved.
        if let Some(blocker) = self.path_blocked(pose, people) {
            let seen = self.blocker.is_some_and(|known| (known - blocker).norm() < BLOCKER_MOVED);
            if !seen {
                self.blocker = Some(blocker);
                return Some("a person stands on the path");
            }
        }
        (now - at >= self.config.replan_period).then_some("due")
    }

    /// Where someone other than the target stands on the next few metres of the path.
    fn path_blocked(&self, pose: &Pose, people: &[TrackedPerson]) -> Option<Point2<f64>> {
        let clear = self.limits.radius + 0.2;
        let standing: Vec<&TrackedPerson> = people
            .iter()
            .filter(|p| self.target.as_ref() != Some(&p.id) && p.velocity.norm() < 0.2)
            .filter(|p| (p.position - pose.position()).norm() < BLOCK_LOOKAHEAD + 1.0)
            .collect();
        if standing.is_empty() {
            return None;
        }
        // the path from the robot on: smoothed paths have few points, so test segments
        let start = nearest_index(&self.path, pose.position());
        let mut from = pose.position();
        let mut travelled = 0.0;
        for &to in &self.path[start..] {
            if let Some(p) = standing.iter().find(|p| distance_to_segment(p.position, from, to) < p.radius + clear) {
                return Some(p.position);
            }
            travelled += (to - from).norm();
            if travelled > BLOCK_LOOKAHEAD {
                break;
            }
            from = to;
        }
        None
    }

    fn plan(&mut self, pose: &Pose, now: f64) -> Result<(), String> {
        let mut start = pose.position();
        // The robot may stand where the inflation says it should not (it was pushed, or
        // started by a wall): plan from the nearest cell it may be in.
        if self.costmap.cost_at(start).is_some_and(is_lethal) {
            if let Some(free) = self.costmap.nearest_free(start) {
                start = free;
            }
        }
        let mut goal = self.goal.at;
        if self.costmap.cost_at(goal).is_some_and(is_lethal) {
            // A goal by a wall: the nearest cell the robot fits in, if within tolerance.
            match self.costmap.nearest_free(goal) {
                Some(free) if (free - goal).norm() <= self.goal.tolerance.max(0.1) => goal = free,
                Some(_) | None => {
                    return Err(format!(
                        "the goal [{:.2}, {:.2}] is inside an obstacle, or too close to one for the robot",
                        self.goal.at.x, self.goal.at.y
                    ))
                }
            }
        }
        match self.planner.plan(&self.costmap, start, goal) {
            Ok(path) => {
                self.path = path.points;
                self.planned = Some((now, self.goal.at));
                Ok(())
            }
            Err(PlanError::NoPath) => Err(format!("no path to [{:.2}, {:.2}]", self.goal.at.x, self.goal.at.y)),
            Err(PlanError::OutsideMap) => {
                Err(format!("[{:.2}, {:.2}] is outside the map", self.goal.at.x, self.goal.at.y))
            }
            Err(PlanError::StartBlocked) => Err("the robot is boxed in by obstacles".to_owned()),
            Err(PlanError::GoalBlocked) => {
                Err(format!("the goal [{:.2}, {:.2}] is inside an obstacle", self.goal.at.x, self.goal.at.y))
            }
        }
    }

    /// Within tolerance: face the goal's heading, brake, and arrive once still.
    fn arrive(&mut self, robot: &mut dyn Robot, pose: &Pose, velocity: (f64, f64)) -> NavStatus {
        let remaining = (pose.position() - self.goal.at).norm();
        // Braking may carry the robot a little past the edge; only well outside does it
        // drive again.
        if remaining > self.goal.tolerance + 0.15 {
            self.phase = Phase::Driving;
            self.planned = None;
            // standing at a goal that then moved on is not being stuck
            self.progress = Progress::none();
            return NavStatus::Running;
        }
        let error = self.goal.heading.map_or(0.0, |h| wrap(h - pose.heading));
        let still = velocity.0.abs() < self.config.still_speed && velocity.1.abs() < self.config.still_turn_rate;
        if error.abs() <= self.config.heading_tolerance {
            robot.stop();
            return if still { NavStatus::Arrived } else { NavStatus::Running };
        }
        robot.drive(0.0, turn_rate(error, &self.limits));
        NavStatus::Running
    }

    fn start_recovery(&mut self, robot: &mut dyn Robot, pose: &Pose, now: f64, why: &str) -> NavStatus {
        if self.recoveries >= self.config.max_recoveries {
            return NavStatus::Failed(format!(
                "stuck: {why} after {} recoveries (rotate, back up, wait)",
                self.recoveries
            ));
        }
        let recovery = match self.recoveries % 3 {
            0 => Recovery::Rotate { to: wrap(pose.heading + std::f64::consts::FRAC_PI_2) },
            1 => Recovery::BackUp { from: pose.position(), distance: BACK_UP_DISTANCE },
            _ => Recovery::Wait,
        };
        self.recoveries += 1;
        self.stuck_because = why.to_owned();
        let until = now + if recovery == Recovery::Wait { WAIT_TIME } else { RECOVERY_TIME };
        self.log.push(format!("recovery {}: {} ({why})", self.recoveries, recovery.name()));
        self.phase = Phase::Recovering { recovery, until };
        robot.stop();
        NavStatus::Running
    }

    fn recover(
        &mut self,
        robot: &mut dyn Robot,
        pose: &Pose,
        people: &[TrackedPerson],
        recovery: Recovery,
        until: f64,
        now: f64,
    ) -> NavStatus {
        let done = now >= until
            || match recovery {
                Recovery::Rotate { to } => {
                    let error = wrap(to - pose.heading);
                    if error.abs() > 0.1 {
                        robot.drive(0.0, turn_rate(error, &self.limits));
                    }
                    error.abs() <= 0.1
                }
                Recovery::BackUp { from, distance } => {
                    let behind = Point2::new(pose.x - 0.4 * pose.heading.cos(), pose.y - 0.4 * pose.heading.sin());
                    // social costs are never lethal: look for people behind as well
                    let nobody_behind =
                        people.iter().all(|p| (p.position - behind).norm() > p.radius + self.limits.radius + 0.3);
                    let free_behind = nobody_behind && self.costmap.cost_at(behind).is_some_and(|c| !is_lethal(c));
                    let moved = (pose.position() - from).norm() >= distance;
                    if free_behind && !moved {
                        robot.drive(-BACK_UP_SPEED, 0.0);
                    }
                    moved || !free_behind
                }
                Recovery::Wait => {
                    robot.stop();
                    false
                }
            };
        if done {
            robot.stop();
            self.phase = Phase::Driving;
            self.planned = None;
            self.mark_progress(pose, now);
        }
        NavStatus::Running
    }

    fn mark_progress(&mut self, pose: &Pose, now: f64) {
        self.progress = Progress { remaining: (pose.position() - self.goal.at).norm(), at: pose.position(), time: now };
    }
}

/// The distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// The index of the path point nearest `p` (0 for an empty path).
fn nearest_index(path: &[Point2<f64>], p: Point2<f64>) -> usize {
    path.iter()
        .enumerate()
        .min_by(|a, b| (a.1 - p).norm_squared().total_cmp(&(b.1 - p).norm_squared()))
        .map_or(0, |(i, _)| i)
}
