//! `reshape_intention(person, desired, goal, mood) -> move`: one move of a contextual
//! robot that would change where a person is going, chosen by the elastic network
//! (`elastic.rs`) and driven slowly.
//!
//! The person's current intention (`goal`, as `estimate_goal` read it) and the desired
//! one each get a route from the person over the goal model's learned trajectories; the
//! waypoint minimising the network's energy with the weights of the person's mood (`mood`,
//! as `detect_mood` read it: suspicious roams by the current intention, confident leads
//! along the desired one) is where the robot drives, at `speed`, keeping `standoff` from
//! the person. It reads only the person's track, the robot's map, places and pose.

use std::sync::Arc;

use nalgebra::{Point2, Vector2};

use rhai::Map;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::elastic::{self, Weights, LEAD, ROAM};
use crate::motion::costmap::is_lethal;
use crate::motion::kit::{drive_to_goal, stop_robot, MotionKit, Period};
use crate::motion::navigator::{Goal, NavConfig, Navigator};
use crate::motion::values::{rounded, PersonKey};
use crate::perception::TrackedPerson;
use crate::robot;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// Moves a contextual robot to reshape where a person is going.
pub const RESHAPE_INTENTION: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "a person record, or a name or track id as text"),
        PortSpec::required("desired", PortType::String, "the goal place the person should come to want (a place of the goal model)"),
        PortSpec::optional("goal", PortType::String, r#""discovering""#, "where they are going now: `goal.label` from estimate_goal"),
        PortSpec::optional("mood", PortType::String, r#""suspicious""#, "their mood: `mood.label` from detect_mood; suspicious roams by their current intention, confident leads"),
        PortSpec::optional("speed", PortType::Float, "0.3", "the drive's top speed, m/s: slow, as an approach that raises curiosity must be"),
        PortSpec::optional("standoff", PortType::Distance, "0.9m", "the least distance from the person's centre to the waypoint"),
        PortSpec::optional("within", PortType::Duration, "8s", "the longest a move lasts: a waypoint not reached by then (the person stepped into the way) is left for the next move"),
        PortSpec::optional("side", PortType::String, r#""middle""#, "\"left\" or \"right\" of the way from the person to the waypoint (0.45 m off it), or \"middle\": so that two robots moving together keep apart"),
    ],
    output: Some(PortType::Record("move")),
    output_fields: MOVE_FIELDS,
    description: "Moves a contextual robot so as to reshape where a person is going: an elastic network over the goal model's learned trajectories chooses a waypoint — near the person's current intention while they are suspicious (roam), ahead of them along the desired intention's route once confident (lead) — and the robot drives there slowly.\n\
        - RUNNING while driving\n\
        - SUCCESS on arriving at the waypoint, or when `within` has passed, binding the move\n\
        - FAILURE when the person is not tracked or the waypoint cannot be reached\n\
        - halted: the robot stops",
    example: "wait_for_person() -> visitor\nestimate_goal(person: visitor) -> goal\ndetect_mood(person: visitor) -> mood\nreshape_intention(person: visitor, desired: \"work table\", goal: goal.label, mood: mood.label) -> move\nsay(text: \"{move.mode} to {move.waypoint}\")",
    ..NodeSpec::skill("reshape_intention")
};

/// The fields of a move record, bound by `reshape_intention(…) -> move`.
pub const MOVE_FIELDS: &[Field] = &[
    ("mode", PortType::String, "roam (the person suspicious) or lead (confident)"),
    ("waypoint", PortType::Map, "where the robot drove: {x, y}, metres, world frame"),
    ("reached", PortType::Bool, "whether the robot arrived at the waypoint (false: `within` passed first)"),
    ("energy", PortType::Float, "the elastic network's energy at the waypoint, m²"),
    ("weights", PortType::Map, "the energy's weights: desired, next, current, and lead (metres)"),
];

/// How far to the side of the way a robot on one side goes, metres: two robots of 0.25 m
/// on either side keep 0.4 m apart.
const SIDE_OFFSET: f64 = 0.45;

/// How far round from where a person faces a roaming robot comes up to them, radians: in
/// their view, and beside them rather than between them and what they stand at.
const IN_VIEW: f64 = 75.0 * std::f64::consts::PI / 180.0;

/// How far from the person a roaming robot starts its approach, metres: inside the
/// distance at which people notice a robot (3 m), and far enough that a slow approach to
/// `standoff` lasts a few seconds.
const ROAM_RADIUS: f64 = 2.0;
/// The steps round the person in which a roaming robot looks for a free spot, radians.
const VIEW_STEP: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Leading a person this near the desired place, the robots settle beside it, metres, and
/// this far to their side of the way.
const SETTLE_NEAR: f64 = 2.5;
const SETTLE_ASIDE: f64 = 1.2;

/// How far round from each other two roaming robots on the two sides take their spots:
/// this each way from the waypoint's side, radians.
const SIDE_TURN: f64 = 35.0 * std::f64::consts::PI / 180.0;

/// Between a roaming spot and a teammate's body, at least, metres.
const SPOT_CLEARANCE: f64 = 0.4;

/// How close to the waypoint counts as there, metres.
const TOLERANCE: f64 = 0.2;

/// Where the robot drives for a waypoint `chosen` by the network, the person as `seen`
/// (where they are and face), the robot at `robot`, moved `flank` to the side of the way from the
/// person.
///
/// Leading, it is the chosen point, at least `standoff` from the person: the robot goes
/// ahead of them whichever side it starts from. Roaming (`approach`), the robot alternates
/// two moves, so that what the person sees is a slow approach straight at them:
/// - from afar, behind them, or right beside them: to the chosen point's side of them, at
///   [`ROAM_RADIUS`] and within [`IN_VIEW`] of where they face;
/// - from there: straight at them, stopping `standoff` from them.
fn drive_point(
    chosen: Point2<f64>,
    seen: &TrackedPerson,
    robot: Point2<f64>,
    standoff: f64,
    flank: f64,
    approach: bool,
    free: impl Fn(Point2<f64>) -> bool,
) -> Point2<f64> {
    let (person, facing) = (seen.position, seen.heading);
    let way = chosen - person;
    let mut at = chosen;
    if flank != 0.0 && way.norm() > 1e-6 {
        at += Vector2::new(-way.y, way.x) / way.norm() * flank;
    }
    let off = at - person;
    let to_robot = robot - person;
    let towards_robot = to_robot.try_normalize(1e-6).unwrap_or_else(|| Vector2::new(1.0, 0.0));
    if !approach {
        return if off.norm() >= standoff {
            at
        } else {
            person + off.try_normalize(1e-6).unwrap_or(towards_robot) * standoff
        };
    }
    let bearing_of = |v: Vector2<f64>| stdx::angle::wrap(v.y.atan2(v.x) - facing);
    // at its spot (which was chosen in their view: where they face, as a tracker estimates
    // it of someone standing, wavers too much to be asked again)
    let distance = to_robot.norm();
    if distance <= ROAM_RADIUS + 0.3 && distance > standoff + TOLERANCE {
        return person + towards_robot * standoff;
    }
    // the chosen side (turned by the flank, so that two robots take two sides) if the
    // robot can stand there, else the nearest free one, in view before out of it
    let turn = if flank == 0.0 { 0.0 } else { flank.signum() * SIDE_TURN };
    let side = bearing_of(off.try_normalize(1e-6).unwrap_or(towards_robot))
        .clamp(-IN_VIEW + SIDE_TURN, IN_VIEW - SIDE_TURN)
        + turn;
    let steps = (std::f64::consts::PI / VIEW_STEP).round() as i32;
    let mut candidates: Vec<(f64, f64)> = (-steps..steps)
        .map(|k| {
            let bearing = f64::from(k) * VIEW_STEP;
            let out_of_view = if bearing.abs() > IN_VIEW { std::f64::consts::PI } else { 0.0 };
            (bearing, stdx::angle::wrap(bearing - side).abs() + out_of_view)
        })
        .collect();
    candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
    let point = |radius: f64, bearing: f64| {
        let at = facing + bearing;
        person + Vector2::new(at.cos(), at.sin()) * radius
    };
    [ROAM_RADIUS, 0.5 * (ROAM_RADIUS + standoff)]
        .iter()
        .flat_map(|&radius| candidates.iter().map(move |&(bearing, _)| point(radius, bearing)))
        .find(|p| free(*p))
        .unwrap_or_else(|| person + towards_robot * standoff)
}

pub struct ReshapeIntention {
    kit: Arc<MotionKit>,
    navigator: Option<Navigator>,
    period: Period,
    record: Map,
    /// When the move must end, seconds on the run's clock.
    ends_at: f64,
}

impl ReshapeIntention {
    pub fn new(kit: Arc<MotionKit>) -> ReshapeIntention {
        ReshapeIntention { kit, navigator: None, period: Period::new(), record: Map::new(), ends_at: 0.0 }
    }

    /// The place's position, or why it is not one.
    fn place(&self, name: &str) -> Result<Point2<f64>, String> {
        self.place_and_heading(name).map(|(at, _)| at)
    }

    /// The place's position and the heading to stand there with, if it has one.
    fn place_and_heading(&self, name: &str) -> Result<(Point2<f64>, Option<f64>), String> {
        let robot = robot::lock(self.kit.robot());
        robot
            .places()
            .iter()
            .find(|p| p.name == name)
            .map(|p| (Point2::new(p.at.x, p.at.y), p.heading))
            .ok_or_else(|| format!("\"{name}\" is not a place of this world"))
    }

    fn finish(&mut self, status: Status, ctx: &mut SkillContext) -> Status {
        if status == Status::Running && ctx.now().as_secs_f64() >= self.ends_at {
            self.navigator = None;
            stop_robot(&self.kit);
            self.record.insert("reached".into(), false.into());
            ctx.set_output(std::mem::take(&mut self.record).into());
            return Status::Success;
        }
        if status == Status::Success {
            self.record.insert("reached".into(), true.into());
            ctx.set_output(std::mem::take(&mut self.record).into());
        }
        status
    }
}

impl Skill for ReshapeIntention {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let key = PersonKey::from_input(inputs, "reshape_intention")?;
        let desired = inputs.string("desired")?;
        let goal = inputs.string("goal")?;
        let (weights, mode): (Weights, &str) = match inputs.string("mood")?.as_str() {
            "suspicious" => (ROAM, "roam"),
            "confident" => (LEAD, "lead"),
            other => {
                return Err(SkillError::new(format!("`mood` is \"confident\" or \"suspicious\", not \"{other}\"")))
            }
        };
        let speed = inputs.float("speed")?;
        let standoff = inputs.float("standoff")?;
        let within = inputs.float("within")?;
        if !(within.is_finite() && within > 0.0) {
            return Err(SkillError::new(format!("`within` should be a duration above 0, found {within} s")));
        }
        let flank = match inputs.string("side")?.as_str() {
            "left" => SIDE_OFFSET,
            "right" => -SIDE_OFFSET,
            "middle" => 0.0,
            other => {
                return Err(SkillError::new(format!("`side` is \"left\", \"right\" or \"middle\", not \"{other}\"")))
            }
        };
        if !(speed.is_finite() && speed > 0.0) {
            return Err(SkillError::new(format!("`speed` should be above 0 m/s, found {speed}")));
        }
        if !(standoff.is_finite() && standoff >= 0.0) {
            return Err(SkillError::new(format!("`standoff` should be a distance of 0 or more, found {standoff}")));
        }
        let model = super::shipped().map_err(SkillError::new)?;
        let index = |label: &str| model.intentions().iter().position(|i| i.label == label);
        let Some(desired_index) = index(&desired).filter(|&i| !model.intentions()[i].wanders) else {
            let places: Vec<String> =
                model.intentions().iter().filter(|i| !i.wanders).map(|i| format!("\"{}\"", i.label)).collect();
            return Err(SkillError::new(format!(
                "the desired intention \"{desired}\" is not a goal place of the goal model ({})",
                places.join(", ")
            )));
        };
        let Some(current_index) = index(&goal) else {
            return Err(SkillError::new(format!("\"{goal}\" is not an intention of the goal model")));
        };
        let Some(person) = key.find(&self.kit.people()).cloned() else {
            ctx.explain_failure(format!("{} is not tracked", key.label()));
            return Ok(Status::Failure);
        };
        let (desired_at, desired_heading) = self.place_and_heading(&desired).map_err(SkillError::new)?;
        let desired_route = elastic::route(&model.density(desired_index), person.position, desired_at);
        let current_route = if model.intentions()[current_index].wanders {
            // wandering has no place: their next node is a second along their way
            vec![person.position, person.position + person.velocity]
        } else {
            let at = self.place(&goal).map_err(SkillError::new)?;
            elastic::route(&model.density(current_index), person.position, at)
        };
        let chosen = elastic::waypoint(&desired_route, &current_route, &weights);
        let (pose, limits) = {
            let robot = robot::lock(self.kit.robot());
            (robot.pose(), robot.limits())
        };
        let roaming = mode == "roam";
        let costmap = self.kit.costmap()?;
        let teammates = robot::lock(self.kit.robot()).teammates();
        let free = |p: Point2<f64>| costmap.cost_at(p).is_some_and(|cost| !is_lethal(cost));
        // a roaming spot is also clear of where the teammates stand, so that two robots do
        // not make for one spot
        let spot_free = |p: Point2<f64>| {
            free(p) && teammates.iter().all(|m| (m.position - p).norm() > m.radius + limits.radius + SPOT_CLEARANCE)
        };
        let at = drive_point(chosen.at, &person, pose.position(), standoff, flank, roaming, spot_free);
        // near the desired place, leading is settling beside it and staying there, on the
        // robot's side of the one standing at it (facing the place's heading; else the way
        // from the person): people take the place where the robots that led them came to
        // rest, and a robot that moves with them never has
        let at = if !roaming && (desired_at - person.position).norm() <= SETTLE_NEAR {
            let facing = match desired_heading {
                Some(heading) => Vector2::new(heading.cos(), heading.sin()),
                None => (desired_at - person.position).try_normalize(1e-6).unwrap_or_else(|| Vector2::new(1.0, 0.0)),
            };
            let aside = if flank == 0.0 { 0.0 } else { flank.signum() * SETTLE_ASIDE };
            desired_at + Vector2::new(-facing.y, facing.x) * aside
        } else {
            at
        };
        // a lead point on furniture: the nearest the robot can stand
        let at = if free(at) { at } else { costmap.nearest_free(at).unwrap_or(at) };
        ctx.log(format!(
            "{mode}: to ({:.2}, {:.2}) for {} at ({:.2}, {:.2}, {:.0}°) going to {goal}, towards {desired}; energy {:.3} m² (weights desired {}, next {}, current {}, lead {} m)",
            at.x,
            at.y,
            key.label(),
            person.position.x,
            person.position.y,
            person.heading.to_degrees(),
            chosen.energy,
            weights.desired,
            weights.next,
            weights.current,
            weights.lead
        ));
        let mut waypoint = Map::new();
        waypoint.insert("x".into(), rounded(at.x));
        waypoint.insert("y".into(), rounded(at.y));
        let mut weight_map = Map::new();
        weight_map.insert("desired".into(), rounded(weights.desired));
        weight_map.insert("next".into(), rounded(weights.next));
        weight_map.insert("current".into(), rounded(weights.current));
        weight_map.insert("lead".into(), rounded(weights.lead));
        self.record = Map::new();
        self.record.insert("mode".into(), mode.into());
        self.record.insert("waypoint".into(), waypoint.into());
        self.record.insert("energy".into(), rounded(chosen.energy));
        self.record.insert("weights".into(), weight_map.into());
        let slow = crate::robot::DriveLimits { max_speed: limits.max_speed.min(speed), ..limits };
        let goal = Goal { at, heading: None, tolerance: TOLERANCE };
        let mut navigator = Navigator::new(costmap, slow, NavConfig::default(), goal);
        if roaming {
            // the person is whom the robot comes to: standing near the way is no obstacle
            navigator.set_target(Some(person.id.clone()));
        }
        self.navigator = Some(navigator);
        self.period.reset();
        self.ends_at = ctx.now().as_secs_f64() + within;
        let period = self.period.next(ctx.now());
        let status = drive_to_goal(&self.kit, &mut self.navigator, period, "the waypoint", ctx)?;
        Ok(self.finish(status, ctx))
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let period = self.period.next(ctx.now());
        let status = drive_to_goal(&self.kit, &mut self.navigator, period, "the waypoint", ctx)?;
        Ok(self.finish(status, ctx))
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.navigator = None;
        stop_robot(&self.kit);
    }
}
