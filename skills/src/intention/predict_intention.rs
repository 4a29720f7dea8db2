//! `predict_intention(person) -> intention`: what a tracked person is about to do, read
//! from their body's keypoints over the track's last camera frames.
//!
//! It reads only the tracker's keypoints of the person's track (`Perception::keypoints`), the
//! window's features as `features` makes them, and the shipped network
//! (`skills/models/intention.safetensors`, written by `arbor train intention`).

use std::sync::{Arc, OnceLock};

use rhai::Map;
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::features::{window_features, Keypoints, Scaling, WINDOW};
use super::model::{IntentionModel, Windows};
use super::Intention;
use crate::confusion::argmax;
use crate::motion::kit::MotionKit;
use crate::motion::values::{rounded, PersonKey};

use lang::catalog::{Field, NodeSpec, PortSpec, PortType};

/// Frames a track needs before the prediction is made: half a window (1.6 s at the
/// camera's 10 Hz). On the validation people the shipped network reads 0.925 there, 3.4
/// points under a full window, and each 0.4 s more buys about a point (docs/SKILLS.md).
pub const ENOUGH_FRAMES: usize = 16;

/// Predicts what a tracked person is about to do.
pub const PREDICT_INTENTION: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("person", PortType::Person, "a person record, or a name or track id as text")],
    output: Some(PortType::Record("intention")),
    output_fields: INTENTION_FIELDS,
    description: "Predicts which of nine interactions a tracked person is acting out — crossing_left, crossing_right, meeting, leaving, avoiding_left, avoiding_right, towards_left, towards_right, standing (left and right are the robot's) — from their body's keypoints over the track's last 32 camera frames, with an LSTM trained on simulated walks by `arbor train intention`.\n\
        - RUNNING until the camera has seen the person in 16 frames\n\
        - SUCCESS with the likeliest interaction\n\
        - FAILURE when the person is not tracked (or the track is lost while waiting)\n\
        - halted: stops waiting",
    example: "wait_for_person() -> visitor\npredict_intention(person: visitor) -> intention",
    ..NodeSpec::skill("predict_intention")
};

/// The fields of an intention record, bound by `predict_intention(…) -> intention`.
pub const INTENTION_FIELDS: &[Field] = &[
    ("label", PortType::String, "the likeliest interaction: crossing_left, crossing_right, meeting, leaving, avoiding_left, avoiding_right, towards_left, towards_right or standing"),
    ("confidence", PortType::Float, "the network's probability for the label, 0 to 1"),
    ("probabilities", PortType::Map, "every label's probability, summing to 1"),
    ("frames", PortType::Int, "how many camera frames of the person the prediction read, 16 to 32"),
];

/// The shipped network, read once.
const SHIPPED: &[u8] = include_bytes!("../../models/intention.safetensors");

/// The shipped network, or why it does not load.
pub fn shipped() -> Result<Arc<IntentionModel>, String> {
    static MODEL: OnceLock<Result<Arc<IntentionModel>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            IntentionModel::from_bytes(SHIPPED)
                .map(Arc::new)
                .map_err(|e| format!("the intention model is damaged ({e}); run `arbor train intention`"))
        })
        .clone()
}

/// A prediction from a window of frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub intention: Intention,
    pub probabilities: Vec<f32>,
    pub frames: usize,
}

/// Predicts from the track's frames (oldest first; the last [`WINDOW`] count).
pub fn predict(model: &IntentionModel, frames: &[Keypoints], image_width: f32) -> Result<Prediction, String> {
    let mut windows = Windows::default();
    // the label is not read
    windows.push(&window_features(frames, Scaling::Body, image_width), Intention::Standing);
    let probabilities = model.probabilities(&windows).map_err(|e| e.to_string())?.pop().unwrap_or_default();
    let intention = Intention::ALL[argmax(&probabilities).min(Intention::ALL.len() - 1)];
    Ok(Prediction { intention, probabilities, frames: frames.len().min(WINDOW) })
}

pub struct PredictIntention {
    kit: Arc<MotionKit>,
    who: Option<PersonKey>,
}

impl PredictIntention {
    pub fn new(kit: Arc<MotionKit>) -> PredictIntention {
        PredictIntention { kit, who: None }
    }

    fn attempt(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let Some(key) = self.who.clone() else {
            return Err(SkillError::new("predict_intention was ticked without being started"));
        };
        let Some(person) = key.find(&self.kit.people()).map(|p| p.id.clone()) else {
            ctx.explain_failure(format!("{} is not tracked", key.label()));
            return Ok(Status::Failure);
        };
        let perception = self.kit.perception();
        let frames: Vec<Keypoints> = perception.keypoints(&person).iter().map(|f| f.keypoints).collect();
        if frames.len() < ENOUGH_FRAMES {
            return Ok(Status::Running);
        }
        let width = perception.intrinsics().width as f32;
        let model = shipped().map_err(SkillError::new)?;
        let prediction = predict(&model, &frames, width).map_err(SkillError::new)?;
        let mut probabilities = Map::new();
        for (intention, p) in Intention::ALL.iter().zip(&prediction.probabilities) {
            probabilities.insert(intention.label().into(), rounded(f64::from(*p)));
        }
        let confidence = prediction.probabilities.get(prediction.intention.index()).copied().unwrap_or(0.0);
        let mut record = Map::new();
        record.insert("label".into(), prediction.intention.label().into());
        record.insert("confidence".into(), rounded(f64::from(confidence)));
        record.insert("probabilities".into(), probabilities.into());
        record.insert("frames".into(), (prediction.frames as i64).into());
        ctx.set_output(record.into());
        Ok(Status::Success)
    }
}

impl Skill for PredictIntention {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.who = Some(PersonKey::from_input(inputs, "predict_intention")?);
        self.attempt(ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.attempt(ctx)
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {
        self.who = None;
    }
}
