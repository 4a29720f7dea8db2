//! Intent recognition: what a visitor's sentence asks for, one of
//! [`INTENTS`](crate::dialogue::intent_data::INTENTS) or `unknown`.
//!
//! Two backends behind [`IntentModel`]: the built-in one ([`builtin`], hashed n-grams and
//! a small network, shipped in the binary) and the sentence encoder ([`minilm`],
//! all-MiniLM-L6-v2 with a trained head, when its files are installed). Both end in a
//! [`classifier::Classifier`] whose top probability, below its threshold, makes the
//! answer `unknown`.

pub mod bert;
pub mod builtin;
pub mod calibration;
pub mod classifier;
pub mod evaluation;
pub mod features;
pub mod minilm;
pub mod tuning;
pub mod word_vectors;

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use crate::dialogue::intent_data::{Example, INTENTS, UNKNOWN};

/// What a sentence asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct Intent {
    /// One of `INTENTS`, or `unknown`.
    pub label: &'static str,
    /// The probability of `label`; for `unknown`, one minus the top intent's.
    pub confidence: f32,
}

impl Intent {
    /// The decision for one row of probabilities over `INTENTS`, and optionally
    /// `unknown` after them: the likeliest intent, unless `unknown` is likelier or the
    /// intent's probability is below `threshold`.
    pub fn decide(probabilities: &[f32], threshold: f32) -> Intent {
        let intents = &probabilities[..probabilities.len().min(INTENTS.len())];
        let best = classifier::argmax(intents);
        let top = intents.get(best).copied().unwrap_or(0.0);
        let unknown = probabilities.get(INTENTS.len()).copied().unwrap_or(0.0);
        match INTENTS.get(best) {
            Some(label) if top >= threshold && top >= unknown => Intent { label, confidence: top },
            Some(_) | None => Intent { label: UNKNOWN, confidence: 1.0 - top },
        }
    }

    /// [`decide`](Self::decide) for each row.
    pub fn decide_all(rows: &[Vec<f32>], threshold: f32) -> Vec<Intent> {
        rows.iter().map(|row| Intent::decide(row, threshold)).collect()
    }
}

/// Which backend answers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    Builtin,
    Minilm,
}

impl Backend {
    /// As `--backend` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Builtin => "builtin",
            Backend::Minilm => "minilm",
        }
    }
}

/// A trained intent classifier.
pub trait IntentModel: Send + Sync {
    fn backend(&self) -> Backend;

    /// The probabilities over `INTENTS` (and, for a model that learnt it as a class,
    /// `unknown` after them), one row per text, in order.
    fn probabilities(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, IntentError>;

    /// Below this top probability the answer is `unknown`.
    fn threshold(&self) -> f32;

    /// The intents of `texts`, in order.
    fn classify(&self, texts: &[&str]) -> Result<Vec<Intent>, IntentError> {
        let threshold = self.threshold();
        Ok(Intent::decide_all(&self.probabilities(texts)?, threshold))
    }
}

/// A model that cannot be trained, loaded or run; the message says why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IntentError(String);

impl IntentError {
    pub fn new(message: impl Into<String>) -> IntentError {
        IntentError(message.into())
    }

    fn io(err: std::io::Error) -> IntentError {
        IntentError(err.to_string())
    }
}

impl fmt::Display for IntentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for IntentError {}

impl From<candle_core::Error> for IntentError {
    /// candle's message, without the backtrace it carries when `RUST_BACKTRACE` is set.
    fn from(err: candle_core::Error) -> IntentError {
        let text = err.to_string();
        IntentError(text.lines().next().unwrap_or("candle failed").to_string())
    }
}

/// The model of `backend`.
pub fn load(backend: Backend) -> Result<Arc<dyn IntentModel>, IntentError> {
    match backend {
        Backend::Builtin => Ok(Arc::new(builtin::BuiltinModel::shipped()?)),
        Backend::Minilm => Ok(Arc::new(minilm::MinilmModel::installed()?)),
    }
}

/// The sentence encoder when it is installed and loads, else the built-in model; and a
/// line saying which, for `arbor run` to print.
pub fn load_preferred() -> Result<(Arc<dyn IntentModel>, String), IntentError> {
    match load(Backend::Minilm) {
        Ok(model) => Ok((model, "intents: the sentence encoder (all-MiniLM-L6-v2)".to_string())),
        Err(why) => {
            let model = load(Backend::Builtin)?;
            Ok((model, format!("intents: the built-in model (the sentence encoder is not in use: {why})")))
        }
    }
}

/// The sentence encoder with the head in `head` (safetensors bytes) instead of the shipped
/// one.
pub fn minilm_with_head(head: &[u8]) -> Result<Arc<dyn IntentModel>, IntentError> {
    Ok(Arc::new(minilm::MinilmModel::installed_with_head(head)?))
}

/// A freshly trained model, to be measured and written.
pub trait TrainedModel: IntentModel {
    /// Writes the weights atomically.
    fn save(&self, path: &Path) -> Result<(), IntentError>;
}

/// A training's result.
pub struct Trained {
    /// The model to write, which has also learnt from validation.
    pub final_model: Box<dyn TrainedModel>,
    /// The same training on the training sentences only: its validation figures are
    /// honest, and the final model keeps its threshold.
    pub measured: Box<dyn IntentModel>,
}

impl TrainedModel for minilm::MinilmModel {
    fn save(&self, path: &Path) -> Result<(), IntentError> {
        self.save_head(path)
    }
}

/// How far a training has come: `done` of `total` steps of `stage`, for a command to show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub stage: &'static str,
    pub done: usize,
    pub total: usize,
}

/// Where a training reports its steps; [`quiet`] for nowhere.
pub type Progress<'a> = &'a dyn Fn(Step);

/// Reports nothing.
pub fn quiet(_: Step) {}

/// The names of one model's stages, as they are reported.
pub struct Stages {
    pub tuning: &'static str,
    pub encoding: &'static str,
    pub training: &'static str,
}

/// The stages of the model that is measured on validation (and gives the threshold)...
pub const TO_MEASURE: Stages = Stages {
    tuning: "fine-tuning the model to measure",
    encoding: "encoding the sentences of the model to measure",
    training: "training the model to measure",
};

/// ...and of the model that is shipped, trained on validation too.
pub const TO_SHIP: Stages = Stages {
    tuning: "fine-tuning the model to ship",
    encoding: "encoding the sentences of the model to ship",
    training: "training the model to ship",
};

/// Trains `backend`'s model on `train` and `extra_train` (intents, and `unknown`
/// sentences as a class of their own), choosing its `unknown` threshold on `validation`;
/// the model to ship then learns from `validation` too, keeping that threshold.
/// `extra_train` is for sentences from elsewhere (the shipped MiniLM head also learnt from
/// CLINC150's training split). `tuning` fine-tunes the sentence encoder first
/// ([`tuning::Tuning::NONE`] for none; the built-in model has no encoder to tune).
/// `vectors` is the built-in model's word-vector table, the shipped one when `None`.
/// Each stage's steps are reported to `progress`.
pub fn train(
    backend: Backend,
    train: &[Example],
    extra_train: &[Example],
    validation: &[Example],
    tuning: &tuning::Tuning,
    vectors: Option<Arc<word_vectors::WordVectors>>,
    progress: Progress<'_>,
) -> Result<Trained, IntentError> {
    let (measured, final_model): (Box<dyn IntentModel>, Box<dyn TrainedModel>) = match backend {
        Backend::Builtin if tuning.rank > 0 => {
            return Err(IntentError::new("the built-in model has no encoder to fine-tune"));
        }
        Backend::Builtin => {
            let all: Vec<Example> = train.iter().chain(extra_train).cloned().collect();
            let vectors = match vectors {
                Some(vectors) => vectors,
                None => word_vectors::WordVectors::shipped()?,
            };
            let (measured, final_model) =
                builtin::BuiltinModel::train_final(&all, validation, &builtin::TRAINING, vectors, progress)?;
            (Box::new(measured), Box::new(final_model))
        }
        Backend::Minilm => {
            let encoder = minilm::Encoder::installed()?;
            let (measured, final_model) = minilm::MinilmModel::train_final(
                encoder,
                train,
                extra_train,
                validation,
                &minilm::TRAINING,
                tuning,
                progress,
            )?;
            (Box::new(measured), Box::new(final_model))
        }
    };
    Ok(Trained { final_model, measured })
}
