//! The built-in intent backend: [`features`](super::features) (hashed word and character
//! n-grams) into a [`Classifier`] with one hidden layer, trained by `arbor train intent`
//! from `skills/data/intents/` and shipped in the binary from
//! `skills/models/intent_builtin.safetensors`.

use std::path::Path;

use super::classifier::{choose_threshold, Classifier, Training};
use super::features::{features, BUCKETS};
use super::{Backend, IntentError, IntentModel};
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
}

impl BuiltinModel {
    /// The shipped model.
    pub fn shipped() -> Result<BuiltinModel, IntentError> {
        BuiltinModel::from_bytes(SHIPPED).map_err(|e| {
            IntentError::new(format!("the built-in intent model is damaged ({e}); run `arbor train intent`"))
        })
    }

    /// A model from the bytes of a weights file.
    pub fn from_bytes(bytes: &[u8]) -> Result<BuiltinModel, IntentError> {
        let classifier = Classifier::from_bytes(bytes)?;
        if classifier.inputs() != BUCKETS || classifier.classes() != INTENTS.len() + 1 {
            return Err(IntentError::new(format!(
                "the weights are for {} inputs and {} classes, not {BUCKETS} and {} (the intents and `unknown`)",
                classifier.inputs(),
                classifier.classes(),
                INTENTS.len() + 1
            )));
        }
        Ok(BuiltinModel { classifier })
    }

    /// Trains on `train` (the six intents and `unknown` as a seventh class), then chooses
    /// the `unknown` threshold on `validation` (intents and `unknown` sentences mixed).
    pub fn train(train: &[Example], validation: &[Example], training: &Training) -> Result<BuiltinModel, IntentError> {
        let (rows, labels) = labelled_rows(train)?;
        let mut classifier = Classifier::train(&rows, &labels, INTENTS.len() + 1, training)?;
        classifier.threshold = threshold_on(&classifier, validation)?;
        Ok(BuiltinModel { classifier })
    }

    /// The model to ship: trained as [`train`](Self::train) does to choose the threshold on
    /// `validation`, then trained again, with the same settings, on `train` and
    /// `validation` together, keeping that threshold. With 25 sentences an intent, the
    /// ten more of validation are worth more than a threshold fitted to the final weights.
    pub fn train_final(
        train: &[Example],
        validation: &[Example],
        training: &Training,
    ) -> Result<(BuiltinModel, BuiltinModel), IntentError> {
        let chosen = BuiltinModel::train(train, validation, training)?;
        let all: Vec<Example> = train.iter().chain(validation).cloned().collect();
        let (rows, labels) = labelled_rows(&all)?;
        let mut classifier = Classifier::train(&rows, &labels, INTENTS.len() + 1, training)?;
        classifier.threshold = chosen.classifier.threshold;
        Ok((chosen, BuiltinModel { classifier }))
    }
}

/// The feature rows of `examples` and their classes: an intent's index, or
/// `INTENTS.len()` for `unknown`.
fn labelled_rows(examples: &[Example]) -> Result<(Vec<Vec<f32>>, Vec<usize>), IntentError> {
    let mut rows = Vec::with_capacity(examples.len());
    let mut labels = Vec::with_capacity(examples.len());
    for example in examples {
        let label = class_of(&example.label)?;
        rows.push(features(&example.text));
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

/// The threshold [`choose_threshold`] finds on `validation`.
pub(crate) fn threshold_on(classifier: &Classifier, validation: &[Example]) -> Result<f32, IntentError> {
    threshold_for(validation, |texts| classifier.probabilities(&texts.iter().map(|t| features(t)).collect::<Vec<_>>()))
}

/// The threshold for the probabilities `probabilities` gives the sentences of `validation`.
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
        self.classifier.probabilities(&texts.iter().map(|t| features(t)).collect::<Vec<_>>())
    }

    fn threshold(&self) -> f32 {
        self.classifier.threshold
    }
}
