//! The built-in intent backend: a sentence's [word vector](super::word_vectors) (what it
//! means, from vectors distilled from the sentence encoder) beside its
//! [`features`](super::features) (hashed word and character n-grams: its words and
//! spellings) into a [`Classifier`], trained by `arbor train intent` from
//! `skills/data/intents/` and shipped in the binary from
//! `skills/models/intent_builtin.safetensors` and
//! `skills/models/intent_word_vectors.safetensors`. It needs no encoder to run.

use std::path::Path;
use std::sync::Arc;

use super::classifier::{choose_threshold, Classifier, Training};
use super::features::{features, BUCKETS};
use super::word_vectors::WordVectors;
use super::{Backend, IntentError, IntentModel, Progress, Step, TO_MEASURE, TO_SHIP};
use crate::dialogue::intent_data::{Example, INTENTS, UNKNOWN};

/// The weights `arbor train intent` wrote last, compiled in.
const SHIPPED: &[u8] = include_bytes!("../../../models/intent_builtin.safetensors");

/// The training `arbor train intent` does, chosen on the validation files.
/// A sweep over hidden widths 0/32/64, input dropout 0/0.2/0.4, 200 or 400 steps and
/// weight decay 0/0.01 put the linear model with a little dropout at the top (accuracy
/// 0.84 on validation) and the hidden layers no better: 25 sentences an intent are too few
/// to learn more than which n-grams go with which intent.
pub const TRAINING: Training =
    Training { hidden: 0, steps: 400, learning_rate: 0.01, weight_decay: 0.0, input_dropout: 0.2, seed: 1 };

pub struct BuiltinModel {
    classifier: Classifier,
    vectors: Arc<WordVectors>,
}

/// How much the word vector weighs beside the n-grams (each is unit length), chosen on
/// the validation files (docs/SKILLS.md).
pub const VECTOR_WEIGHT: f32 = 0.5;

/// What the classifier reads of `text`: its word vector (times [`VECTOR_WEIGHT`]), then its
/// n-grams.
pub fn row(vectors: &WordVectors, text: &str) -> Vec<f32> {
    row_weighted(vectors, text, VECTOR_WEIGHT)
}

/// [`row`] with the word vector times `weight`.
pub fn row_weighted(vectors: &WordVectors, text: &str, weight: f32) -> Vec<f32> {
    let mut row: Vec<f32> = vectors.sentence_vector(text).into_iter().map(|x| x * weight).collect();
    row.extend(features(text));
    row
}

impl BuiltinModel {
    /// The shipped model.
    pub fn shipped() -> Result<BuiltinModel, IntentError> {
        BuiltinModel::from_bytes(SHIPPED).map_err(|e| {
            IntentError::new(format!("the built-in intent model is damaged ({e}); run `arbor train intent`"))
        })
    }

    /// A model from the bytes of a weights file, reading the shipped word vectors.
    pub fn from_bytes(bytes: &[u8]) -> Result<BuiltinModel, IntentError> {
        BuiltinModel::with_vectors(bytes, WordVectors::shipped()?)
    }

    /// A model from the bytes of a weights file and the word vectors it was trained with.
    pub fn with_vectors(bytes: &[u8], vectors: Arc<WordVectors>) -> Result<BuiltinModel, IntentError> {
        let classifier = Classifier::from_bytes(bytes)?;
        let inputs = vectors.dimensions() + BUCKETS;
        if classifier.inputs() != inputs || classifier.classes() != INTENTS.len() + 1 {
            return Err(IntentError::new(format!(
                "the weights are for {} inputs and {} classes, not {inputs} and {} (the intents and `unknown`)",
                classifier.inputs(),
                classifier.classes(),
                INTENTS.len() + 1
            )));
        }
        Ok(BuiltinModel { classifier, vectors })
    }

    /// Trains on `train` (the six intents and `unknown` as a seventh class) with `vectors`,
    /// then chooses the `unknown` threshold on `validation` (intents and `unknown`
    /// sentences mixed).
    pub fn train(
        train: &[Example],
        validation: &[Example],
        training: &Training,
        vectors: Arc<WordVectors>,
        progress: Progress<'_>,
    ) -> Result<BuiltinModel, IntentError> {
        let (rows, labels) = labelled_rows(&vectors, train)?;
        let report = |done, total| progress(Step { stage: TO_MEASURE.training, done, total });
        let mut classifier = Classifier::train(&rows, &labels, INTENTS.len() + 1, training, &report)?;
        classifier.threshold = threshold_for(validation, |texts| {
            classifier.probabilities(&texts.iter().map(|t| row(&vectors, t)).collect::<Vec<_>>())
        })?;
        Ok(BuiltinModel { classifier, vectors })
    }

    /// The model to ship: trained as [`train`](Self::train) does to choose the threshold on
    /// `validation`, then trained again, with the same settings, on `train` and
    /// `validation` together, keeping that threshold. With 25 sentences an intent, the
    /// ten more of validation are worth more than a threshold fitted to the final weights.
    pub fn train_final(
        train: &[Example],
        validation: &[Example],
        training: &Training,
        vectors: Arc<WordVectors>,
        progress: Progress<'_>,
    ) -> Result<(BuiltinModel, BuiltinModel), IntentError> {
        let chosen = BuiltinModel::train(train, validation, training, Arc::clone(&vectors), progress)?;
        let all: Vec<Example> = train.iter().chain(validation).cloned().collect();
        let (rows, labels) = labelled_rows(&vectors, &all)?;
        let report = |done, total| progress(Step { stage: TO_SHIP.training, done, total });
        let mut classifier = Classifier::train(&rows, &labels, INTENTS.len() + 1, training, &report)?;
        classifier.threshold = chosen.classifier.threshold;
        Ok((chosen, BuiltinModel { classifier, vectors }))
    }
}

/// The feature rows of `examples` and their classes: an intent's index, or
/// `INTENTS.len()` for `unknown`.
fn labelled_rows(vectors: &WordVectors, examples: &[Example]) -> Result<(Vec<Vec<f32>>, Vec<usize>), IntentError> {
    let mut rows = Vec::with_capacity(examples.len());
    let mut labels = Vec::with_capacity(examples.len());
    for example in examples {
        let label = class_of(&example.label)?;
        rows.push(row(vectors, &example.text));
        labels.push(label);
    }
    Ok((rows, labels))
}

/// The class of a label: an intent's index, or `INTENTS.len()` for `unknown`.
pub fn class_of(label: &str) -> Result<usize, IntentError> {
    match INTENTS.iter().position(|i| *i == label) {
        Some(class) => Ok(class),
        None if label == UNKNOWN => Ok(INTENTS.len()),
        None => Err(IntentError::new(format!("unknown label `{label}`"))),
    }
}

/// The threshold [`choose_threshold`] finds for the probabilities `probabilities` gives
/// the sentences of `validation`.
pub fn threshold_for(
    validation: &[Example],
    probabilities: impl Fn(&[&str]) -> Result<Vec<Vec<f32>>, IntentError>,
) -> Result<f32, IntentError> {
    let texts: Vec<&str> = validation.iter().map(|e| e.text.as_str()).collect();
    let rows = probabilities(&texts)?;
    let mut in_scope = Vec::new();
    let mut out_of_scope = Vec::new();
    for (example, row) in validation.iter().zip(rows) {
        match class_of(&example.label)? {
            class if class < INTENTS.len() => in_scope.push((row, class)),
            _ => out_of_scope.push(row),
        }
    }
    Ok(choose_threshold(&in_scope, &out_of_scope))
}

impl super::TrainedModel for BuiltinModel {
    fn save(&self, path: &Path) -> Result<(), IntentError> {
        self.classifier.save(path)
    }
}

impl IntentModel for BuiltinModel {
    fn backend(&self) -> Backend {
        Backend::Builtin
    }

    fn probabilities(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, IntentError> {
        self.classifier.probabilities(&texts.iter().map(|t| row(&self.vectors, t)).collect::<Vec<_>>())
    }

    fn threshold(&self) -> f32 {
        self.classifier.threshold
    }
}
