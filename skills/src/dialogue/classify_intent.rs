//! `classify_intent(text) -> intent`: what a sentence asks for, as `{label, confidence}`.
//!
//! The model is loaded once per run, on the first call, and shared by every
//! `classify_intent` node of the run: the sentence encoder when it is installed, else the
//! built-in model (see [`intent::load_preferred`]).

use std::sync::{Arc, OnceLock};

use rhai::{Dynamic, Map};
use runtime::{Inputs, Skill, SkillContext, SkillError, Status};

use super::intent::{self, Backend, Intent, IntentModel};

use lang::catalog::{Field, NodeSpec, PortSpec, PortType, Range};

/// Recognises the intent of a sentence.
pub const CLASSIFY_INTENT: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("text", PortType::String, "the sentence, e.g. an utterance's text"),
        PortSpec::optional(
            "min_confidence",
            PortType::Float,
            "0",
            "unknown when the likeliest intent's probability is below this, or below the model's own threshold (docs/SKILLS.md: calibration)",
        )
        .within(Range::Fraction),
    ],
    output: Some(PortType::Record("intent")),
    output_fields: INTENT_FIELDS,
    description: "Recognises what a sentence asks for: greeting, goodbye, bathroom, tour, time or add_to_db, and unknown below a confidence threshold; the sentence-encoder backend when installed, else the built-in one.\n\
        - SUCCESS in the same tick, binding the intent (`unknown` included)",
    example: r#"classify_intent(text: "where are the toilets?") -> intent"#,
    ..NodeSpec::skill("classify_intent")
};

/// The fields of an intent record, bound by `classify_intent(…) -> intent`.
pub const INTENT_FIELDS: &[Field] = &[
    (
        "label",
        PortType::String,
        "greeting, goodbye, bathroom, tour, time, add_to_db, or unknown below the confidence threshold",
    ),
    ("confidence", PortType::Float, "the classifier's probability for the label, 0 to 1"),
];

/// A loaded model and the line saying which one it is, or why none loads.
type Loaded = Result<(Arc<dyn IntentModel>, String), String>;

/// The model of a run, loaded on first use.
#[derive(Default)]
pub struct SharedModel {
    model: OnceLock<Loaded>,
    /// The backend asked for; `None`: the one `load_preferred` picks.
    backend: Option<Backend>,
}

impl SharedModel {
    /// `backend`'s model, or with `None` the one `load_preferred` picks, loaded on the first
    /// call.
    pub fn new(backend: Option<Backend>) -> Arc<SharedModel> {
        Arc::new(SharedModel { model: OnceLock::new(), backend })
    }

    fn loaded(&self) -> &Loaded {
        self.model.get_or_init(|| {
            let model = match self.backend {
                Some(backend) => intent::load(backend).map(|model| {
                    let note = format!("intents: the {} model", backend.name());
                    (model, note)
                }),
                None => intent::load_preferred(),
            };
            model.map_err(|e| e.to_string())
        })
    }

    /// Which model answers (loading it now, once for the run), or why none loads.
    pub fn note(&self) -> String {
        match self.loaded() {
            Ok((_, note)) => note.clone(),
            Err(why) => format!("intents: no model loads: {why}"),
        }
    }

    fn get(&self) -> Result<Arc<dyn IntentModel>, SkillError> {
        match self.loaded() {
            Ok((model, _)) => Ok(Arc::clone(model)),
            Err(why) => Err(SkillError::new(why.clone())),
        }
    }
}

pub struct ClassifyIntent {
    model: Arc<SharedModel>,
}

impl ClassifyIntent {
    pub fn new(model: Arc<SharedModel>) -> ClassifyIntent {
        ClassifyIntent { model }
    }
}

/// The intent record: `{label, confidence}`, the confidence to three decimals.
pub fn intent_record(intent: &Intent) -> Dynamic {
    let mut map = Map::new();
    map.insert("label".into(), intent.label.into());
    map.insert("confidence".into(), ((f64::from(intent.confidence) * 1000.0).round() / 1000.0).into());
    map.into()
}

impl Skill for ClassifyIntent {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        let text = inputs.string("text")?;
        let min_confidence = inputs.float("min_confidence")? as f32;
        let model = self.model.get()?;
        let rows = model.probabilities(&[&text]).map_err(|e| SkillError::new(e.to_string()))?;
        let row = rows.first().ok_or_else(|| SkillError::new("the intent model answered nothing"))?;
        let intent = Intent::decide(row, model.threshold().max(min_confidence));
        ctx.set_output(intent_record(&intent));
        Ok(Status::Success)
    }

    fn on_running(&mut self, _ctx: &mut SkillContext) -> Result<Status, SkillError> {
        Err(SkillError::new("classify_intent finishes in the tick it starts"))
    }

    fn on_halted(&mut self, _ctx: &mut SkillContext) {}
}
