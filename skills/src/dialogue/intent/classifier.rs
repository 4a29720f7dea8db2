//! A small softmax classifier over fixed-length feature vectors, trained with candle: one
//! hidden ReLU layer (or none) and an output layer, and the probability below which a
//! sentence is `unknown`.
//!
//! Both intent backends end in one: the built-in one over hashed n-grams, the sentence
//! encoder's over MiniLM embeddings. Training is deterministic for a seed: candle's CPU
//! generator cannot be seeded, so the weights are initialised and the dropout masks drawn
//! from [`SeededRng`] here.
//!
//! The weights are a safetensors file: `hidden.weight`, `hidden.bias` (absent without a
//! hidden layer), `output.weight`, `output.bias` and `threshold` (one number).

use std::collections::HashMap;
use std::path::Path;

use candle_core::{DType, Device, Module, Tensor, Var, D};
use candle_nn::{AdamW, Linear, Optimizer, ParamsAdamW};

use super::{Intent, IntentError};
use crate::dialogue::intent_data::{INTENTS, UNKNOWN};

/// How to train a [`Classifier`].
#[derive(Clone, Debug, PartialEq)]
pub struct Training {
    /// Width of the hidden layer; 0 for none (a linear model).
    pub hidden: usize,
    /// Full-batch AdamW steps.
    pub steps: usize,
    pub learning_rate: f64,
    pub weight_decay: f64,
    /// The share of inputs dropped in each training step (of n-grams, or embedding
    /// dimensions), so the model cannot lean on any one of them.
    pub input_dropout: f32,
    pub seed: u64,
}

/// A trained classifier.
#[derive(Clone, Debug)]
pub struct Classifier {
    hidden: Option<Linear>,
    output: Linear,
    inputs: usize,
    classes: usize,
    /// Below this top probability a sentence is `unknown`.
    pub threshold: f32,
}

impl Classifier {
    /// Trains on `rows` (each `inputs` long) labelled by `labels` (each below `classes`),
    /// telling `progress` of each step done (done, total).
    pub fn train(
        rows: &[Vec<f32>],
        labels: &[usize],
        classes: usize,
        training: &Training,
        progress: &dyn Fn(usize, usize),
    ) -> Result<Classifier, IntentError> {
        let inputs = rows.first().map(Vec::len).ok_or_else(|| IntentError::new("no training sentences"))?;
        if rows.iter().any(|r| r.len() != inputs) || rows.len() != labels.len() || labels.iter().any(|&l| l >= classes)
        {
            return Err(IntentError::new("malformed training data"));
        }
        let device = Device::Cpu;
        let mut rng = SeededRng::new(training.seed);
        let layer = |rng: &mut SeededRng, fan_in: usize, fan_out: usize| -> Result<(Var, Var), IntentError> {
            // PyTorch's default for a linear layer: uniform in ±1/√fan_in
            let bound = 1.0 / (fan_in as f32).sqrt();
            let weights = (0..fan_in * fan_out).map(|_| rng.uniform(-bound, bound)).collect::<Vec<_>>();
            let biases = (0..fan_out).map(|_| rng.uniform(-bound, bound)).collect::<Vec<_>>();
            Ok((
                Var::from_tensor(&Tensor::from_vec(weights, (fan_out, fan_in), &device)?)?,
                Var::from_tensor(&Tensor::from_vec(biases, fan_out, &device)?)?,
            ))
        };
        let hidden = match training.hidden {
            0 => None,
            width => Some(layer(&mut rng, inputs, width)?),
        };
        let output = layer(&mut rng, if training.hidden == 0 { inputs } else { training.hidden }, classes)?;
        let mut vars: Vec<Var> = hidden.iter().flat_map(|(w, b)| [w.clone(), b.clone()]).collect();
        vars.extend([output.0.clone(), output.1.clone()]);
        let params =
            ParamsAdamW { lr: training.learning_rate, weight_decay: training.weight_decay, ..ParamsAdamW::default() };
        let mut optimiser = AdamW::new(vars, params)?;
        let x = Tensor::from_vec(rows.concat(), (rows.len(), inputs), &device)?;
        let targets = Tensor::from_vec(labels.iter().map(|&l| l as u32).collect::<Vec<_>>(), labels.len(), &device)?;
        let keep = 1.0 - training.input_dropout.clamp(0.0, 0.9);
        for step in 0..training.steps {
            progress(step, training.steps);
            let x = if training.input_dropout > 0.0 {
                let mask: Vec<f32> =
                    (0..rows.len() * inputs).map(|_| if rng.unit() < keep { 1.0 / keep } else { 0.0 }).collect();
                x.mul(&Tensor::from_vec(mask, (rows.len(), inputs), &device)?)?
            } else {
                x.clone()
            };
            let model = Classifier::from_vars(hidden.as_ref(), &output, inputs, classes);
            let loss = candle_nn::loss::cross_entropy(&model.logits(&x)?, &targets)?;
            optimiser.backward_step(&loss)?;
        }
        progress(training.steps, training.steps);
        Ok(Classifier::from_vars(hidden.as_ref(), &output, inputs, classes))
    }

    fn from_vars(hidden: Option<&(Var, Var)>, output: &(Var, Var), inputs: usize, classes: usize) -> Classifier {
        let linear = |(w, b): &(Var, Var)| Linear::new(w.as_tensor().clone(), Some(b.as_tensor().clone()));
        Classifier { hidden: hidden.map(linear), output: linear(output), inputs, classes, threshold: 0.0 }
    }

    /// Reads a classifier from the bytes of its safetensors file.
    pub fn from_bytes(bytes: &[u8]) -> Result<Classifier, IntentError> {
        Classifier::from_tensors(candle_core::safetensors::load_buffer(bytes, &Device::Cpu)?)
    }

    /// Reads a classifier from a safetensors file's tensors; others beside its own (an
    /// encoder's adapter) are passed over.
    pub fn from_tensors(mut tensors: HashMap<String, Tensor>) -> Result<Classifier, IntentError> {
        let mut take = |name: &str| {
            tensors.remove(name).ok_or_else(|| IntentError::new(format!("the weights have no tensor `{name}`")))
        };
        let output = Linear::new(take("output.weight")?, Some(take("output.bias")?));
        let hidden = match take("hidden.weight") {
            Ok(weight) => Some(Linear::new(weight, Some(take("hidden.bias")?))),
            Err(_) => None,
        };
        let threshold = take("threshold")?.flatten_all()?.to_vec1::<f32>()?;
        let (classes, last) = output.weight().dims2()?;
        let inputs = match &hidden {
            Some(layer) => {
                let (width, inputs) = layer.weight().dims2()?;
                if width != last {
                    return Err(IntentError::new("the weights' layers do not fit together"));
                }
                inputs
            }
            None => last,
        };
        let threshold = *threshold.first().ok_or_else(|| IntentError::new("the weights' `threshold` is empty"))?;
        Ok(Classifier { hidden, output, inputs, classes, threshold })
    }

    /// Writes the classifier to `path` as safetensors, atomically (`stdx::fs`: a crash
    /// leaves the old weights or the new).
    pub fn save(&self, path: &Path) -> Result<(), IntentError> {
        self.save_with(path, HashMap::new())
    }

    /// [`save`](Self::save), with `extra` tensors in the same file (an encoder's adapter
    /// beside its head); [`from_bytes`](Self::from_bytes) passes over them.
    pub fn save_with(&self, path: &Path, extra: HashMap<String, Tensor>) -> Result<(), IntentError> {
        let mut tensors = extra;
        if let Some(hidden) = &self.hidden {
            tensors.insert("hidden.weight".into(), hidden.weight().clone());
            tensors.insert(
                "hidden.bias".into(),
                hidden.bias().cloned().unwrap_or(Tensor::zeros(0, DType::F32, &Device::Cpu)?),
            );
        }
        tensors.insert("output.weight".into(), self.output.weight().clone());
        if let Some(bias) = self.output.bias() {
            tensors.insert("output.bias".into(), bias.clone());
        }
        tensors.insert("threshold".into(), Tensor::new(&[self.threshold], &Device::Cpu)?);
        // the bytes candle's `safetensors::save` would write, written by the one atomic writer
        let bytes = safetensors::serialize(&tensors, None).map_err(candle_core::Error::from)?;
        stdx::fs::write_atomically(path, &bytes).map_err(IntentError::io)
    }

    /// The length of an input row.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// How many classes it tells apart.
    pub fn classes(&self) -> usize {
        self.classes
    }

    fn logits(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        let x = match &self.hidden {
            Some(hidden) => hidden.forward(x)?.relu()?,
            None => x.clone(),
        };
        self.output.forward(&x)
    }

    /// The probability of each class, for each row.
    pub fn probabilities(&self, rows: &[Vec<f32>]) -> Result<Vec<Vec<f32>>, IntentError> {
        if rows.is_empty() {
            return Ok(Vec::new());
        }
        if rows.iter().any(|r| r.len() != self.inputs) {
            return Err(IntentError::new(format!("an input row is not {} long", self.inputs)));
        }
        let x = Tensor::from_vec(rows.concat(), (rows.len(), self.inputs), &Device::Cpu)?;
        let probabilities = candle_nn::ops::softmax(&self.logits(&x)?, D::Minus1)?;
        Ok(probabilities.to_vec2::<f32>()?)
    }
}

/// Chooses the `unknown` threshold: the intent probability that best separates
/// `in_scope` (each row's probabilities and its true intent) from `out_of_scope`, deciding
/// as [`Intent::decide`] does, and scoring a threshold by the mean of the in-scope accuracy
/// and the `unknown` recall (so that 60 in-scope and 40 out-of-scope sentences weigh the
/// same). Of equally good thresholds, the middle one.
pub fn choose_threshold(in_scope: &[(Vec<f32>, usize)], out_of_scope: &[Vec<f32>]) -> f32 {
    let top = |p: &[f32]| p.iter().take(INTENTS.len()).copied().fold(0.0f32, f32::max);
    let mut candidates: Vec<f32> =
        in_scope.iter().map(|(p, _)| top(p)).chain(out_of_scope.iter().map(|p| top(p))).collect();
    candidates.push(0.0);
    candidates.sort_by(f32::total_cmp);
    candidates.dedup();
    let score = |threshold: f32| {
        let right = in_scope
            .iter()
            .filter(|(p, class)| INTENTS.get(*class) == Some(&Intent::decide(p, threshold).label))
            .count();
        let rejected = out_of_scope.iter().filter(|p| Intent::decide(p, threshold).label == UNKNOWN).count();
        let share = |n: usize, of: usize| if of == 0 { 1.0 } else { n as f64 / of as f64 };
        (share(right, in_scope.len()) + share(rejected, out_of_scope.len())) / 2.0
    };
    let scores: Vec<f64> = candidates.iter().map(|&t| score(t)).collect();
    let best = scores.iter().copied().fold(f64::MIN, f64::max);
    // thresholds between two neighbouring candidates score as the upper one; a run of best
    // candidates spans from the gap below its first to its last
    let first = scores.iter().position(|&s| s == best).unwrap_or(0);
    let last = scores.iter().rposition(|&s| s == best).unwrap_or(first);
    let low = if first == 0 { candidates[0] } else { candidates[first - 1] };
    (low + candidates[last]) / 2.0
}

pub use crate::confusion::argmax;

/// splitmix64: the seeded generator for weights and dropout masks.
///
/// The one generator of its kind left outside `rand_pcg`, on purpose: the shipped intent
/// weights and the figures in docs/SKILLS.md (some read once on a test split) come from
/// this stream, so swapping it means retraining both models. Issue 22 retrains them;
/// it moves this to `rand_pcg` then.
pub(crate) struct SeededRng(u64);

impl SeededRng {
    pub(crate) fn new(seed: u64) -> SeededRng {
        SeededRng(seed)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }

    pub(crate) fn uniform(&mut self, low: f32, high: f32) -> f32 {
        low + (high - low) * self.unit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blobs() -> (Vec<Vec<f32>>, Vec<usize>) {
        // three classes, each a corner of the unit cube with a little spread
        let mut rng = SeededRng::new(7);
        let mut rows = Vec::new();
        let mut labels = Vec::new();
        for i in 0..90 {
            let class = i % 3;
            let mut row: Vec<f32> = (0..3).map(|_| rng.uniform(-0.2, 0.2)).collect();
            row[class] += 1.0;
            rows.push(row);
            labels.push(class);
        }
        (rows, labels)
    }

    fn training(hidden: usize) -> Training {
        Training { hidden, steps: 200, learning_rate: 0.05, weight_decay: 0.0, input_dropout: 0.0, seed: 3 }
    }

    #[test]
    fn it_learns_separable_classes_with_and_without_a_hidden_layer() {
        let (rows, labels) = blobs();
        for hidden in [0, 8] {
            let model = Classifier::train(&rows, &labels, 3, &training(hidden), &|_, _| {}).expect("trains");
            let probabilities = model.probabilities(&rows).expect("runs");
            let right = probabilities.iter().zip(&labels).filter(|(p, &l)| argmax(p) == l).count();
            assert_eq!(right, rows.len(), "hidden {hidden}");
            assert!(probabilities.iter().all(|p| (p.iter().sum::<f32>() - 1.0).abs() < 1e-4));
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_weights_and_a_saved_model_loads_as_it_was() {
        let (rows, labels) = blobs();
        let a = Classifier::train(&rows, &labels, 3, &training(4), &|_, _| {}).expect("trains");
        let mut b = Classifier::train(&rows, &labels, 3, &training(4), &|_, _| {}).expect("trains");
        assert_eq!(a.probabilities(&rows).expect("runs"), b.probabilities(&rows).expect("runs"));
        b.threshold = 0.625;
        let dir = std::env::temp_dir().join(format!("arbor-classifier-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("model.safetensors");
        b.save(&path).expect("saves");
        let loaded = Classifier::from_bytes(&std::fs::read(&path).expect("reads")).expect("loads");
        assert_eq!(loaded.threshold, 0.625);
        assert_eq!((loaded.inputs(), loaded.classes()), (3, 3));
        assert_eq!(loaded.probabilities(&rows).expect("runs"), b.probabilities(&rows).expect("runs"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_weights_are_an_error_not_a_panic() {
        assert!(Classifier::from_bytes(b"").is_err());
        assert!(Classifier::from_bytes(b"not safetensors at all").is_err());
    }

    #[test]
    fn the_threshold_sits_between_in_scope_and_out_of_scope_confidences() {
        let in_scope = vec![(vec![0.9, 0.1], 0), (vec![0.2, 0.8], 1), (vec![0.95, 0.05], 0)];
        let out_of_scope = vec![vec![0.6, 0.4], vec![0.5, 0.5]];
        let threshold = choose_threshold(&in_scope, &out_of_scope);
        assert!(threshold > 0.6 && threshold <= 0.8, "{threshold}");
    }
}
