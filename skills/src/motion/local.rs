//! The local planner: a dynamic window over (v, ω), in the manner of DWA and Nav2's DWB.
//!
//! Each control period, [`LocalPlanner::step`] rolls out a grid of **target** velocities
//! over the whole range (`speed_samples` speeds in `[-max_reverse, max_speed]` ×
//! `turn_samples` turn rates in `±max_turn_rate`, plus v = 0, ω = 0 and the current
//! velocity). A rollout ramps from the current velocity towards its target by at most
//! `max_accel·period` and `max_turn_accel·period` each period, as the robot will if that
//! target keeps winning, over `sim_time` at `sim_step`; the command returned is the first
//! period of the best ramp, so it is always inside the dynamic window (velocity ±
//! acceleration × period). Ramping rather than holding a window velocity for the whole
//! horizon lets a robot at rest see where full speed would take it, and the target (0, 0)
//! is the braking trajectory at full deceleration, so the robot can always stop when
//! stopping is safe; v = 0 with ω ≠ 0 is turning on the spot.
//!
//! A rollout is **rejected** if any pose along it (checked at least once per cell of travel)
//! lies outside the map or in a cell of cost ≥ [`INSCRIBED`]: the costmap's inflation already
//! encodes the robot's radius. If every rollout is rejected, the answer is
//! [`LocalError::NoAdmissibleVelocity`].
//!
//! The others are scored by weighted critics; lower is better:
//!
//! - **path** (`path_weight`): the distance from the rollout's end to the global path, plus
//!   the angle between the end heading and the direction to a point [`LOOKAHEAD`] metres
//!   further along the path, over π (faded out as that point nears, as it does at the goal).
//!   Beside a person the path widens by the gap the robot must keep from them, and the
//!   angle stops counting, so that going round someone standing on the path is not punished
//!   for leaving it;
//! - **goal** (`goal_weight`): how much the remaining path length to the goal changes from
//!   the robot to the rollout's end, over `max_speed·sim_time` (negative is progress). A
//!   rollout that comes within [`GOAL_ZONE`] of the goal is judged, for path and goal, at its
//!   pose nearest the goal: it would brake there, and judging its end would make it creep;
//! - **obstacle** (`obstacle_weight`): the mean costmap cost along the rollout over 252, so
//!   static inflation and the social layer stamped into the costmap both push it away;
//! - **people** (`people_weight`): each person is predicted at constant velocity to each
//!   rollout time, and beyond the horizon for as long again along the straight line the
//!   rollout ends on (at no less than the wanted speed), since an arc only shows that it
//!   heads for someone once it is too late to swerve. The cost is the mean of the worst
//!   and the average shortfall of the surface-to-surface gap below `people_clearance`, as a
//!   fraction of it, discounted from 1 now to ½ at the end of the look so that a near-term
//!   squeeze counts most (a time-to-collision in all but name);
//! - **speed** (`speed_weight`): the distance of the target speed from a wanted speed: the
//!   top speed, limited so that the robot can stop at the goal at half its deceleration,
//!   times the cosine of the heading error to the lookahead point (none when the path is
//!   behind, so the robot turns on the spot instead of driving away);
//! - **turn** (`turn_weight`): `|ω|` and the change from the current ω, over the turn-rate
//!   limit, against needless turning and dithering left and right.
//!
//! People are also a hard rule: a rollout whose disc enters a person's intimate zone
//! ([`INTIMATE_RADIUS`] from their centre, or their body if that is larger) at any predicted
//! time within the horizon is used only when every admissible rollout does, and then the
//! one that keeps the most distance wins. A person walking into a stopped robot is thus not
//! a fault: the robot gets out of the way as well as it can, and a person blocking a narrow
//! passage makes it stop and wait rather than fail.
//!
//! Ties go to the earlier sample (slowest target speed first, then most clockwise turn), so
//! a step depends only on its input. Every buffer belongs to the planner and is reused, so
//! steps allocate nothing once the buffers have grown.

use std::f64::consts::PI;
use std::fmt;

use nalgebra::{Point2, Vector2};
use stdx::angle::wrap;

use super::costmap::{Costmap, INSCRIBED, MAX_NON_LETHAL};

/// How far ahead along the path the heading critic aims, metres.
pub const LOOKAHEAD: f64 = 1.0;
/// Hall's intimate zone around a person's centre, metres; a rollout entering it is a last
/// resort (see the module docs).
pub const INTIMATE_RADIUS: f64 = 0.45;
/// Within this distance of the goal a rollout is judged at its pose nearest the goal, metres.
pub const GOAL_ZONE: f64 = 0.5;

/// The robot's limits, the rollout horizon and the critic weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalConfig {
    /// Top forward speed, m/s.
    pub max_speed: f64,
    /// Top reverse speed, m/s (≥ 0; 0 forbids reversing).
    pub max_reverse: f64,
    /// Top turn rate, rad/s.
    pub max_turn_rate: f64,
    /// Linear acceleration and deceleration limit, m/s².
    pub max_accel: f64,
    /// Angular acceleration limit, rad/s².
    pub max_turn_accel: f64,
    /// The robot's radius, metres (for the gap to people; walls come from the costmap).
    pub robot_radius: f64,
    /// The rollout horizon, seconds.
    pub sim_time: f64,
    /// The rollout's integration step, seconds (collisions are checked at least once per
    /// cell of travel regardless).
    pub sim_step: f64,
    /// Target speeds sampled across `[-max_reverse, max_speed]`, ends included (plus 0 and
    /// the current speed).
    pub speed_samples: usize,
    /// Target turn rates sampled across `±max_turn_rate`, ends included (plus 0 and the
    /// current turn rate).
    pub turn_samples: usize,
    pub path_weight: f64,
    pub goal_weight: f64,
    pub obstacle_weight: f64,
    pub people_weight: f64,
    pub speed_weight: f64,
    pub turn_weight: f64,
    /// The wanted gap between the robot's surface and a person's body surface, metres.
    pub people_clearance: f64,
}

impl Default for LocalConfig {
    fn default() -> Self {
        LocalConfig {
            max_speed: 1.0,
            max_reverse: 0.0,
            max_turn_rate: 1.5,
            max_accel: 1.0,
            max_turn_accel: 3.0,
            robot_radius: 0.3,
            // At top speed the robot sees 1.7 m ahead, more than twice its stopping distance
            // (0.5 m), while a tight corner still has some rollouts that fit.
            sim_time: 1.7,
            sim_step: 0.1,
            // 9 × 17 targets (0.125 m/s and 0.19 rad/s apart) of 17 steps take under half a
            // millisecond with ten people near (see the bench); finer grids change little.
            speed_samples: 9,
            turn_samples: 17,
            path_weight: 1.0,
            goal_weight: 1.0,
            obstacle_weight: 0.5,
            // Strong enough that passing a person 0.1 m inside the clearance costs about as much
            // as ending a metre off the path, so it swerves early rather than squeeze past.
            people_weight: 8.0,
            speed_weight: 1.0,
            turn_weight: 0.05,
            people_clearance: 0.5,
        }
    }
}

/// A person near the robot, predicted forward at constant velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPerson {
    /// Centre, metres.
    pub position: Point2<f64>,
    /// m/s.
    pub velocity: Vector2<f64>,
    /// Body radius, metres.
    pub radius: f64,
}

/// What one step needs to know.
#[derive(Debug, Clone, Copy)]
pub struct LocalInput<'a> {
    /// x, y (metres), heading (radians from +x).
    pub pose: (f64, f64, f64),
    /// The current linear (m/s) and angular (rad/s) velocity.
    pub velocity: (f64, f64),
    /// The global path from (about) the robot to the goal; an empty path means "straight to
    /// the goal".
    pub path: &'a [Point2<f64>],
    pub goal: Point2<f64>,
    /// Static costs, with social costs already stamped in.
    pub costmap: &'a Costmap,
    pub people: &'a [LocalPerson],
    /// The control period, seconds: the window is the velocity ± acceleration × period, and
    /// rollouts change velocity once a period.
    pub period: f64,
}

/// A velocity command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Velocity {
    /// Linear, m/s (positive forward).
    pub v: f64,
    /// Angular, rad/s (positive counter-clockwise).
    pub w: f64,
}

/// Why no velocity was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalError {
    /// Every rollout, braking included, leaves the map or comes within the robot's radius of
    /// an obstacle (or the robot is already there, or its pose is not finite).
    NoAdmissibleVelocity,
}

impl fmt::Display for LocalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LocalError::NoAdmissibleVelocity => {
                "every velocity the robot can reach, braking included, runs into an obstacle or off the map"
            }
        })
    }
}

impl std::error::Error for LocalError {}

/// The dynamic-window planner with its scratch buffers; keep one and call
/// [`LocalPlanner::step`] every control period.
#[derive(Debug, Clone)]
pub struct LocalPlanner {
    config: LocalConfig,
    /// Target speeds and turn rates of the current step, and their pairs.
    speeds: Vec<f64>,
    turns: Vec<f64>,
    samples: Vec<(f64, f64)>,
    /// Cumulative arc length at each path point.
    arc: Vec<f64>,
    /// The people who could come near the robot within the horizon.
    near: Vec<LocalPerson>,
    rollout: Vec<Point2<f64>>,
    best: Vec<Point2<f64>>,
}

impl Default for LocalPlanner {
    fn default() -> Self {
        LocalPlanner::new(LocalConfig::default())
    }
}

/// A rollout's verdict; see [`Score::better_than`].
#[derive(Debug, Clone, Copy)]
struct Score {
    /// Whether the rollout enters someone's intimate zone.
    intrudes: bool,
    /// The least distance between the robot's disc and a person's intimate zone (negative
    /// inside it); infinite with nobody near.
    margin: f64,
    total: f64,
}

impl Score {
    fn better_than(&self, other: &Score) -> bool {
        match (self.intrudes, other.intrudes) {
            (false, true) => true,
            (true, false) => false,
            (false, false) => self.total < other.total,
            (true, true) => self.margin > other.margin || (self.margin == other.margin && self.total < other.total),
        }
    }
}

/// What every rollout of one step shares.
struct Context<'a> {
    config: &'a LocalConfig,
    costmap: &'a Costmap,
    path: &'a [Point2<f64>],
    arc: &'a [f64],
    people: &'a [LocalPerson],
    goal: Point2<f64>,
    start: (f64, f64, f64),
    velocity: (f64, f64),
    /// How often the velocity may change, seconds.
    period: f64,
    /// Integration steps over the horizon and their length.
    steps: usize,
    dt: f64,
    /// The path segments rollout ends are projected onto.
    segments: std::ops::Range<usize>,
    /// The path length left from the robot's projection, plus the path's end to the goal.
    remaining: f64,
    /// The speed the speed critic wants.
    wanted_speed: f64,
}

impl LocalPlanner {
    pub fn new(config: LocalConfig) -> LocalPlanner {
        LocalPlanner {
            config,
            speeds: Vec::new(),
            turns: Vec::new(),
            samples: Vec::new(),
            arc: Vec::new(),
            near: Vec::new(),
            rollout: Vec::new(),
            best: Vec::new(),
        }
    }

    pub fn config(&self) -> &LocalConfig {
        &self.config
    }

    /// Changes the forward speed limit from the next step on (the navigator slows down
    /// near people).
    pub fn set_max_speed(&mut self, max_speed: f64) {
        self.config.max_speed = max_speed;
    }

    /// The best rollout of the last step, one pose per integration step from the robot's
    /// position; empty after an error.
    pub fn last_trajectory(&self) -> &[Point2<f64>] {
        &self.best
    }

    /// Chooses the velocity for the next control period; see the module docs.
    pub fn step(&mut self, input: &LocalInput) -> Result<Velocity, LocalError> {
        let c = self.config;
        self.best.clear();
        let period = if input.period.is_finite() { input.period.max(0.0) } else { 0.0 };
        let (v0, w0) = input.velocity;
        // Limits that are not finite numbers count as zero (`clamp` panics on NaN bounds).
        let finite = |x: f64| if x.is_finite() { x.abs() } else { 0.0 };
        let (v_min, v_max) = (-finite(c.max_reverse), finite(c.max_speed));
        let w_max = finite(c.max_turn_rate);

        // Targets across the whole range, plus stopping, going straight and holding the
        // current velocity (so that a steady speed between two samples can be kept).
        self.samples.clear();
        let (nv, nw) = (c.speed_samples.max(1), c.turn_samples.max(1));
        let (speeds, turns) = (&mut self.speeds, &mut self.turns);
        speeds.clear();
        turns.clear();
        for i in 0..nv {
            push_new(speeds, lerp(v_min, v_max, i, nv));
        }
        push_new(speeds, 0.0);
        push_new(speeds, v0.clamp(v_min, v_max));
        for j in 0..nw {
            push_new(turns, lerp(-w_max, w_max, j, nw));
        }
        push_new(turns, 0.0);
        push_new(turns, w0.clamp(-w_max, w_max));
        for &v in speeds.iter() {
            for &w in turns.iter() {
                self.samples.push((v, w));
            }
        }

        let goal_only = [input.goal];
        let path = if input.path.is_empty() { &goal_only[..] } else { input.path };
        self.arc.clear();
        self.arc.push(0.0);
        for w in path.windows(2) {
            let last = self.arc.last().copied().unwrap_or(0.0);
            self.arc.push(last + (w[1] - w[0]).norm());
        }
        let total = self.arc.last().copied().unwrap_or(0.0);
        let to_goal = path.last().map_or(0.0, |p| (input.goal - p).norm());
        let (x, y, heading) = input.pose;
        let robot = Point2::new(x, y);
        let here = project(path, &self.arc, 0..path.len().saturating_sub(1), robot);
        let (a0, seg0) = (here.arc, here.segment);
        let remaining = total - a0 + to_goal;

        // The rollout ends can only reach so far along the path.
        let top = v_max.max(-v_min).max(v0.abs());
        let sim_time = if c.sim_time.is_finite() { c.sim_time.max(0.0) } else { 0.0 };
        let reach = top * sim_time + c.robot_radius.abs() + 0.5;
        let mut seg1 = seg0;
        while seg1 + 1 < path.len() && self.arc[seg1] <= a0 + reach {
            seg1 += 1;
        }

        // The wanted speed: able to stop at the goal at half the deceleration limit, and
        // none at all while the path is behind.
        let ahead = point_at(path, &self.arc, seg0, a0 + LOOKAHEAD);
        let to_ahead = ahead - robot;
        let heading_error = if to_ahead.norm() > 1e-6 { wrap(to_ahead.y.atan2(to_ahead.x) - heading) } else { 0.0 };
        let stoppable = (c.max_accel.abs() * remaining.max(0.0)).sqrt();
        let wanted_speed = v_max.min(stoppable) * heading_error.cos().max(0.0);

        // The people critic looks twice the horizon ahead.
        let reach_people = reach + top * sim_time + c.people_clearance.max(0.0);
        self.near.clear();
        for person in input.people {
            let finite = person.position.x.is_finite()
                && person.position.y.is_finite()
                && person.velocity.x.is_finite()
                && person.velocity.y.is_finite()
                && person.radius.is_finite();
            if !finite {
                continue;
            }
            let gap = (person.position - robot).norm() - person.radius - person.velocity.norm() * 2.0 * sim_time;
            if gap <= reach_people {
                self.near.push(*person);
            }
        }

        let sim_step = if c.sim_step.is_finite() && c.sim_step > 0.0 { c.sim_step } else { 0.1 };
        // Bounded so that an odd config cannot make a step take forever.
        let steps = ((sim_time / sim_step).ceil() as usize).clamp(1, 1000);
        let dt = sim_time / steps as f64;
        let cx = Context {
            config: &c,
            costmap: input.costmap,
            path,
            arc: &self.arc,
            people: &self.near,
            goal: input.goal,
            start: input.pose,
            velocity: (v0, w0),
            // With no period the window is shut; the rollouts still need a pace to ramp at.
            period: if period > 0.0 { period } else { dt },
            steps,
            dt,
            segments: seg0..seg1,
            remaining,
            wanted_speed,
        };

        let mut best: Option<(Score, Velocity)> = None;
        for &(v, w) in &self.samples {
            let target = Velocity { v, w };
            if let Some(score) = rollout(&cx, target, &mut self.rollout) {
                if best.as_ref().is_none_or(|(b, _)| score.better_than(b)) {
                    best = Some((score, target));
                    std::mem::swap(&mut self.rollout, &mut self.best);
                }
            }
        }
        match best {
            // The first period of the winning ramp: inside the window by construction.
            Some((_, target)) => Ok(Velocity {
                v: approach(v0, target.v, c.max_accel.abs() * period),
                w: approach(w0, target.w, c.max_turn_accel.abs() * period),
            }),
            None => {
                self.best.clear();
                Err(LocalError::NoAdmissibleVelocity)
            }
        }
    }
}

/// Adds `x` unless it is already there or is not finite.
fn push_new(values: &mut Vec<f64>, x: f64) {
    if x.is_finite() && !values.contains(&x) {
        values.push(x);
    }
}

/// Sample `i` of `n` evenly spaced from `lo` to `hi`, both included (the top for one).
fn lerp(lo: f64, hi: f64, i: usize, n: usize) -> f64 {
    if n <= 1 {
        hi
    } else {
        lo + (hi - lo) * i as f64 / (n - 1) as f64
    }
}

/// `x` moved towards `target` by at most `by`, not past it.
fn approach(x: f64, target: f64, by: f64) -> f64 {
    let by = if by.is_finite() { by.abs() } else { 0.0 };
    if x < target {
        (x + by).min(target)
    } else {
        (x - by).max(target)
    }
}

/// The nearest point of the path segments in `segments` to `q`. A one-point path is its
/// point; ties go to the earlier segment.
fn project(path: &[Point2<f64>], arc: &[f64], segments: std::ops::Range<usize>, q: Point2<f64>) -> Projection {
    let first = segments.start.min(path.len().saturating_sub(1));
    let at = path.get(first).copied().unwrap_or(q);
    let mut best = Projection {
        distance: (q - at).norm(),
        arc: arc.get(first).copied().unwrap_or(0.0),
        segment: first,
        point: at,
    };
    for i in segments {
        let (Some(a), Some(b), Some(&s)) = (path.get(i), path.get(i + 1), arc.get(i)) else {
            break;
        };
        let ab = b - a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 { ((q - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let point = a + ab * t;
        let distance = (q - point).norm();
        if distance < best.distance {
            best = Projection { distance, arc: s + t * len2.sqrt(), segment: i, point };
        }
    }
    best
}

/// Where a point meets the path.
#[derive(Debug, Clone, Copy)]
struct Projection {
    distance: f64,
    /// Arc length along the path at the foot.
    arc: f64,
    segment: usize,
    /// The foot.
    point: Point2<f64>,
}

/// The point at arc length `s` along the path, searching forward from segment `from`; the
/// last point beyond the end.
fn point_at(path: &[Point2<f64>], arc: &[f64], from: usize, s: f64) -> Point2<f64> {
    for i in from..path.len().saturating_sub(1) {
        let (Some(a), Some(b), Some(&s0), Some(&s1)) = (path.get(i), path.get(i + 1), arc.get(i), arc.get(i + 1))
        else {
            break;
        };
        if s1 >= s {
            let t = if s1 > s0 { ((s - s0) / (s1 - s0)).clamp(0.0, 1.0) } else { 0.0 };
            return a + (b - a) * t;
        }
    }
    path.last().copied().unwrap_or(Point2::origin())
}

/// [`Costmap::cost_at`] with a multiplication for the division, the rollouts' inner loop.
struct Lookup<'a> {
    costs: &'a [u8],
    width: usize,
    height: usize,
    inv_resolution: f64,
}

impl<'a> Lookup<'a> {
    fn new(map: &'a Costmap) -> Lookup<'a> {
        Lookup {
            costs: map.costs(),
            width: map.width(),
            height: map.height(),
            inv_resolution: map.resolution().recip(),
        }
    }

    /// The cost at a point, or `None` off the map (or not finite).
    fn cost(&self, x: f64, y: f64) -> Option<u8> {
        let (cx, cy) = (x * self.inv_resolution, y * self.inv_resolution);
        // The negated comparison also rejects NaN.
        if !(cx >= 0.0 && cy >= 0.0 && cx < self.width as f64 && cy < self.height as f64) {
            return None;
        }
        self.costs.get(cy as usize * self.width + cx as usize).copied()
    }
}

/// The worst shortfall of the gap to anyone at time `t` from `here`, as a fraction of the
/// wanted clearance, times `discount`; lowers `margin` to the least distance from the robot's
/// disc to an intimate zone when that is near.
fn squeeze(cx: &Context, here: Point2<f64>, t: f64, discount: f64, mut margin: Option<&mut f64>) -> f64 {
    let radius = cx.config.robot_radius.max(0.0);
    let clearance = cx.config.people_clearance.max(1e-6);
    let mut worst = 0.0f64;
    for person in cx.people {
        let there = person.position + person.velocity * t;
        let d2 = (here - there).norm_squared();
        // Beyond this neither the clearance nor the intimate zone is in question; most
        // people are, and need no square root.
        let far = radius + (person.radius + clearance).max(person.radius.max(INTIMATE_RADIUS));
        if d2 >= far * far {
            continue;
        }
        let d = d2.sqrt();
        if let Some(m) = margin.as_deref_mut() {
            *m = m.min(d - radius - person.radius.max(INTIMATE_RADIUS));
        }
        let gap = d - radius - person.radius;
        worst = worst.max(((clearance - gap) / clearance).clamp(0.0, 1.0) * discount);
    }
    worst
}

/// Rolls out the ramp towards `target` into `out` and scores it, or `None` if it is not
/// admissible. The velocity changes once per control period, by at most the acceleration
/// limits, as it will if the same target keeps winning.
fn rollout(cx: &Context, target: Velocity, out: &mut Vec<Point2<f64>>) -> Option<Score> {
    let c = cx.config;
    let (mut x, mut y, mut th) = cx.start;
    out.clear();
    out.push(Point2::new(x, y));
    let map = cx.costmap;
    let lookup = Lookup::new(map);
    let blocked = |x: f64, y: f64| lookup.cost(x, y).is_none_or(|cost| cost >= INSCRIBED);
    if blocked(x, y) {
        return None;
    }
    let (v0, w0) = cx.velocity;
    let (dv, dw) = (c.max_accel.abs() * cx.period, c.max_turn_accel.abs() * cx.period);
    // Enough substeps that consecutive collision checks are at most a cell apart.
    let fastest = v0.abs().max(target.v.abs());
    let substeps = ((fastest * cx.dt / map.resolution()).ceil() as usize).clamp(1, 64);
    let h = cx.dt / substeps as f64;
    let horizon = cx.dt * cx.steps as f64;
    let inv_period = cx.period.recip();
    let (mut cost_sum, mut people_max, mut people_sum, mut margin) = (0.0, 0.0f64, 0.0, f64::INFINITY);
    // The pose nearest the goal: distance, point, heading, time.
    let mut nearest = ((Point2::new(x, y) - cx.goal).norm_squared(), Point2::new(x, y), th, 0.0);
    let radius = c.robot_radius.max(0.0);
    // The heading as a unit vector, turned by cached rotations: sines and cosines are the
    // dearest part of a rollout otherwise, and ω only changes once a period.
    let (mut hs, mut hc) = th.sin_cos();
    let mut turning = (f64::NAN, (0.0, 1.0), (0.0, 1.0)); // ω, half-step and full-step rotations
    for k in 1..=cx.steps {
        for sub in 0..substeps {
            let t_mid = (k - 1) as f64 * cx.dt + (sub as f64 + 0.5) * h;
            // A cast, not `floor`, which is a library call on baseline x86-64.
            let periods = ((t_mid * inv_period) as u64 + 1) as f64;
            let v = approach(v0, target.v, dv * periods);
            let w = approach(w0, target.w, dw * periods);
            if w != turning.0 {
                turning = (w, (0.5 * w * h).sin_cos(), (w * h).sin_cos());
            }
            let ((s_half, c_half), (s_full, c_full)) = (turning.1, turning.2);
            // Midpoint rule: the chord of a constant-curvature arc points along the mean heading.
            let (ms, mc) = (hs * c_half + hc * s_half, hc * c_half - hs * s_half);
            x += v * h * mc;
            y += v * h * ms;
            (hs, hc) = (hs * c_full + hc * s_full, hc * c_full - hs * s_full);
            th += w * h;
            if blocked(x, y) {
                return None;
            }
        }
        let here = Point2::new(x, y);
        out.push(here);
        let t = k as f64 * cx.dt;
        let to_goal = (here - cx.goal).norm_squared();
        if to_goal < nearest.0 {
            nearest = (to_goal, here, th, t);
        }
        cost_sum += f64::from(lookup.cost(x, y).unwrap_or(MAX_NON_LETHAL));
        let worst = squeeze(cx, here, t, 1.0 - 0.25 * t / horizon.max(1e-9), Some(&mut margin));
        people_max = people_max.max(worst);
        people_sum += worst;
    }
    let obstacle = cost_sum / (cx.steps as f64 * f64::from(MAX_NON_LETHAL));
    // The people critic looks one more horizon ahead, along the straight line the rollout
    // ends on at its final speed: an arc is only seen to head for someone standing ahead
    // once it is too late to swerve, while a heading that clears them can be had early.
    // At no less than the wanted speed: stopping short of someone standing on the path
    // solves nothing, the robot will have to go round them anyway.
    let periods = (horizon / cx.period).ceil();
    let v_end = approach(v0, target.v, dv * periods);
    let v_end = if v_end < 0.0 { v_end.min(-cx.wanted_speed) } else { v_end.max(cx.wanted_speed) };
    for k in 1..=cx.steps {
        let t = k as f64 * cx.dt;
        let here = Point2::new(x + v_end * t * hc, y + v_end * t * hs);
        let worst = squeeze(cx, here, horizon + t, 0.75 - 0.25 * t / horizon.max(1e-9), None);
        people_max = people_max.max(worst);
        people_sum += worst;
    }
    // The worst moment, plus the mean: once the robot is already too close, the worst is
    // the same for every rollout, and only the mean rewards getting away sooner.
    let people_cost = 0.5 * (people_max + people_sum / (2 * cx.steps) as f64);

    // Path and goal are judged where the rollout gets nearest the goal, once it gets near:
    // a rollout that would sail past is not to blame, since the speed critic slows the
    // robot as the goal nears and it will brake; judging the end would make it creep.
    let (end, th, t_end) = if nearest.0 < GOAL_ZONE * GOAL_ZONE {
        (nearest.1, nearest.2, nearest.3)
    } else {
        (Point2::new(x, y), th, horizon)
    };
    let foot = project(cx.path, cx.arc, cx.segments.clone(), end);
    // Beside a person the path widens by the gap the robot must keep, and stops pulling
    // the heading back, so that going round someone standing on it costs nothing for the
    // detour itself. `widening(q)` is how far the path widens at `q`, as a fraction of that gap.
    let widening = |q: Point2<f64>| {
        let mut most = 0.0f64;
        for person in cx.people {
            let there = person.position + person.velocity * t_end;
            let keep = radius + person.radius.max(0.0) + c.people_clearance.max(0.0);
            // The half-width of the circle of radius `keep` round the person at `q`.
            let off = (q - there).norm();
            if off < keep {
                most = most.max((keep * keep - off * off).sqrt() / keep);
            }
        }
        most.clamp(0.0, 1.0)
    };
    let keep = radius + c.people_clearance.max(0.0) + cx.people.iter().map(|q| q.radius).fold(0.0, f64::max);
    let beside = widening(foot.point);
    let d_path = (foot.distance - beside * keep).max(0.0);
    let ahead = point_at(cx.path, cx.arc, foot.segment, foot.arc + LOOKAHEAD);
    let to_ahead = ahead - end;
    let fade = (to_ahead.norm() / LOOKAHEAD).min(1.0) * (1.0 - beside.max(widening(ahead)));
    let heading = if fade > 1e-6 { wrap(to_ahead.y.atan2(to_ahead.x) - th).abs() / PI * fade } else { 0.0 };
    let path = d_path + heading;

    let total_len = cx.arc.last().copied().unwrap_or(0.0);
    let to_goal = cx.path.last().map_or(0.0, |p| (cx.goal - p).norm());
    let remaining = total_len - foot.arc + to_goal;
    let goal = (remaining - cx.remaining) / (c.max_speed.abs() * horizon).max(1e-6);

    let speed = (target.v - cx.wanted_speed).abs() / c.max_speed.abs().max(1e-6);
    // Turning, and changing the turn (against dithering left and right).
    let turn = 0.5 * (target.w.abs() + (target.w - w0).abs()) / c.max_turn_rate.abs().max(1e-6);

    let total = c.path_weight * path
        + c.goal_weight * goal
        + c.obstacle_weight * obstacle
        + c.people_weight * people_cost
        + c.speed_weight * speed
        + c.turn_weight * turn;
    Some(Score { intrudes: margin < 0.0, margin, total })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn approach_stops_at_the_target() {
        assert_eq!(approach(0.5, 1.0, 0.1), 0.6);
        assert_eq!(approach(0.95, 1.0, 0.1), 1.0);
        assert_eq!(approach(0.05, 0.0, 0.1), 0.0);
        assert_eq!(approach(-0.5, 0.0, 0.1), -0.4);
        assert_eq!(approach(1.5, 1.0, 0.1), 1.4);
    }

    #[test]
    fn lerp_and_samples() {
        assert_eq!(lerp(-1.0, 1.0, 0, 3), -1.0);
        assert_eq!(lerp(-1.0, 1.0, 1, 3), 0.0);
        assert_eq!(lerp(-1.0, 1.0, 2, 3), 1.0);
        let mut set = Vec::new();
        for x in [0.0, 1.0, 0.0, f64::NAN, 2.0] {
            push_new(&mut set, x);
        }
        assert_eq!(set, [0.0, 1.0, 2.0]);
    }
}
