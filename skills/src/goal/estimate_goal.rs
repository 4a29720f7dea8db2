//! `estimate_goal(person) -> goal`: where a tracked person in the room is going — one of
//! the room's goal places, or discovering it (wandering) — from the trail of their track.
//!
//! It reads only the trail the tracker keeps of the person's track (`Perception::trail`,
//! five points a second) and the shipped goal model (`skills/models/goal.safetensors`, written by
//! `arbor train goal`). The forward filter runs online: each activation feeds it the trail
//! points that came since the last one, so that a tree ticking it every tick costs one
//! step of the filter a tick; a new track (the person lost and found again) starts it
//! afresh. Viterbi over the whole trail gives the path.

use std::sync::Arc;

use rhai::{Array, Map};
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::model::{GoalFilter, GoalModel};
use crate::motion::kit::MotionKit;
use crate::motion::values::{rounded, PersonKey};
use crate::robot;

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// Trail points the estimate needs: one second of walking.
pub const ENOUGH_POINTS: usize = 5;

/// Estimates where a tracked person is going.
pub const ESTIMATE_GOAL: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("person", PortType::Person, "a person record, or a name or track id as text")],
    output: Some(PortType::Record("goal")),
    output_fields: GOAL_FIELDS,
    description: "Estimates where a tracked person is going — to one of the room's goal places (the living room's coffee table, bookshelf or work table) or discovering the room — from the cells and headings of their track's trail, with an HMM trained by `arbor train goal` (forward filter online, Viterbi for the path).\n\
        - RUNNING until the person has been tracked for a second (5 trail points)\n\
        - SUCCESS with the likeliest intention\n\
        - FAILURE when the person is not tracked (or the track is lost while waiting)\n\
        - halted: stops waiting",
    example: "wait_for_person() -> visitor\nestimate_goal(person: visitor) -> goal\ncheck goal.label == \"work table\"",
    ..NodeSpec::skill("estimate_goal")
};

/// The fields of a goal record, bound by `estimate_goal(…) -> goal`.
pub const GOAL_FIELDS: &[Field] = &[
    ("label", PortType::String, "the likeliest intention: a goal place's name, or discovering"),
    ("probability", PortType::Float, "its probability given the trail so far, 0 to 1"),
    ("probabilities", PortType::Map, "every intention's probability, summing to 1"),
    (
        "path",
        PortType::List,
        "the most likely sequence of intentions over the trail (Viterbi), each change once, oldest first",
    ),
    ("points", PortType::Int, "how many trail points the estimate read"),
];

/// The shipped model's bytes.
const SHIPPED: &[u8] = include_bytes!("../../models/goal.safetensors");

/// The shipped goal model, or why it does not load.
pub fn shipped() -> Result<Arc<GoalModel>, String> {
    static MODEL: std::sync::OnceLock<Result<Arc<GoalModel>, String>> = std::sync::OnceLock::new();
    MODEL
        .get_or_init(|| {
            GoalModel::from_bytes(SHIPPED)
                .map(Arc::new)
                .map_err(|e| format!("the goal model is damaged ({e}); run `arbor train goal`"))
        })
        .clone()
}

/// The filter of one track, and how far along its trail it has read.
struct Following {
    track: String,
    filter: GoalFilter,
    /// The time of the last trail point fed in.
    last: f64,
    /// The symbols fed in, for Viterbi.
    symbols: Vec<usize>,
}

pub struct EstimateGoal {
    kit: Arc<MotionKit>,
    who: Option<PersonKey>,
    following: Option<Following>,
    /// Whether the model was checked against the robot's room.
    checked: bool,
}

impl EstimateGoal {
    pub fn new(kit: Arc<MotionKit>) -> EstimateGoal {
        EstimateGoal { kit, who: None, following: None, checked: false }
    }

    /// The model, once checked against the robot's map and places.
    fn model(&mut self) -> Result<Arc<GoalModel>, SkillError> {
        let model = shipped().map_err(SkillError::new)?;
        if !self.checked {
            let robot = robot::lock(self.kit.robot());
            let map = robot.static_map();
            let (width, depth) = (map.width as f64 * map.resolution, map.height as f64 * map.resolution);
            let o = model.observation();
            if (width - o.width).abs() > 0.1 || (depth - o.depth).abs() > 0.1 {
                return Err(SkillError::new(format!(
                    "the goal model was trained for a {} × {} m room, and this map is {width:.1} × {depth:.1} m; train one for it with `arbor train goal`",
                    o.width, o.depth
                )));
            }
            let missing: Vec<&str> = model
                .intentions()
                .iter()
                .filter(|i| !i.wanders && !robot.places().iter().any(|p| p.name == i.label))
                .map(|i| i.label.as_str())
                .collect();
            if !missing.is_empty() {
                return Err(SkillError::new(format!(
                    "the goal model's places {} are not places of this world",
                    missing.iter().map(|m| format!("\"{m}\"")).collect::<Vec<_>>().join(", ")
                )));
            }
            self.checked = true;
        }
        Ok(model)
    }

    fn attempt(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let Some(key) = self.who.clone() else {
            return Err(SkillError::new("estimate_goal was ticked without being started"));
        };
        let model = self.model()?;
        let Some(track) = key.find(&self.kit.people()).map(|p| p.id.clone()) else {
            ctx.explain_failure(format!("{} is not tracked", key.label()));
            return Ok(Status::Failure);
        };
        let trail = self.kit.perception().trail(&track);
        let following = match self.following.take() {
            Some(f) if f.track == track => f,
            _ => {
                Following { track: track.clone(), filter: model.filter(), last: f64::NEG_INFINITY, symbols: Vec::new() }
            }
        };
        let mut following = following;
        let since = following.last;
        for point in trail.iter().filter(|p| p.time > since) {
            following.last = point.time;
            let velocity = (point.velocity.x, point.velocity.y);
            // an estimate beyond the room's walls says nothing of where they are going
            let Ok(symbol) = model.observation().symbol(point.position.x, point.position.y, velocity) else {
                continue;
            };
            model.observe(&mut following.filter, symbol).map_err(|e| SkillError::new(e.to_string()))?;
            following.symbols.push(symbol);
        }
        let enough = following.symbols.len() >= ENOUGH_POINTS;
        let record = enough.then(|| record(&model, &following)).transpose()?;
        self.following = Some(following);
        match record {
            None => Ok(Status::Running),
            Some(record) => {
                ctx.set_output(record.into());
                Ok(Status::Success)
            }
        }
    }
}

/// The goal record of what `following` has read.
fn record(model: &GoalModel, following: &Following) -> Result<Map, SkillError> {
    let labels: Vec<&str> = model.intentions().iter().map(|i| i.label.as_str()).collect();
    let probabilities_now = following.filter.probabilities();
    let best = probabilities_now.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map_or(0, |(i, _)| i);
    let mut probabilities = Map::new();
    for (label, p) in labels.iter().zip(probabilities_now) {
        probabilities.insert((*label).into(), rounded(*p));
    }
    let steps = model.path(&following.symbols).map_err(|e| SkillError::new(e.to_string()))?;
    let mut path = Array::new();
    let mut previous = None;
    for step in steps {
        if previous != Some(step) {
            path.push(labels.get(step).copied().unwrap_or("").into());
            previous = Some(step);
        }
    }
    let mut record = Map::new();
    record.insert("label".into(), labels.get(best).copied().unwrap_or("").into());
    record.insert("probability".into(), rounded(probabilities_now.get(best).copied().unwrap_or(0.0)));
    record.insert("probabilities".into(), probabilities.into());
    record.insert("path".into(), path.into());
    record.insert("points".into(), (following.symbols.len() as i64).into());
    Ok(record)
}

impl Skill for EstimateGoal {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.who = Some(PersonKey::from_input(inputs, "estimate_goal")?);
        self.attempt(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.attempt(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.who = None;
    }
}
