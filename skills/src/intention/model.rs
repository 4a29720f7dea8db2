//! The networks that read a window of keypoint features, and their training.
//!
//! Four architectures over the same `(batch, WINDOW, FRAME_FEATURES)` input, for the
//! original's comparison: an LSTM (the original's: its last hidden state into a linear
//! layer), a GRU the same way, a 1-D temporal convolution (two layers of width-5
//! kernels, the second with stride 2, its frames read in order by a linear layer), and an
//! MLP over the flattened window. Trained with Adam on cross-entropy in mini-batches;
//! every weight starts from a seeded generator and batches are shuffled by it, so a
//! training is repeatable on one machine (candle's own CPU generator cannot be seeded).

use std::path::Path;

use candle_core::{DType, Device, Module, Tensor, D};
use candle_nn::{AdamW, Conv1d, Conv1dConfig, Linear, Optimizer, ParamsAdamW, VarBuilder, VarMap, GRU, LSTM, RNN};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use super::features::{FRAME_FEATURES, WINDOW};
use super::Intention;
use crate::confusion::argmax;
use crate::training;

/// Classes the networks tell apart.
pub const CLASSES: usize = Intention::ALL.len();

/// The widest network trained or read, units.
pub const MAX_HIDDEN: usize = 1024;

/// Which network.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Architecture {
    Lstm,
    Gru,
    Conv,
    Mlp,
}

impl Architecture {
    pub const ALL: [Architecture; 4] = [Architecture::Lstm, Architecture::Gru, Architecture::Conv, Architecture::Mlp];

    pub fn name(self) -> &'static str {
        match self {
            Architecture::Lstm => "lstm",
            Architecture::Gru => "gru",
            Architecture::Conv => "conv",
            Architecture::Mlp => "mlp",
        }
    }

    pub fn from_name(name: &str) -> Option<Architecture> {
        Architecture::ALL.into_iter().find(|a| a.name() == name)
    }

    fn code(self) -> f32 {
        self as u8 as f32
    }
}

/// How a network is trained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub architecture: Architecture,
    /// Hidden units (the original's 30).
    pub hidden: usize,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings { architecture: Architecture::Lstm, hidden: 30, epochs: 40, batch: 512, learning_rate: 3e-3, seed: 1 }
    }
}

/// Why a model was not trained, read or run.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{0}")]
    Candle(#[from] candle_core::Error),
    #[error("the weights are not an intention model: {0}")]
    Format(String),
    #[error("cannot write {path}: {source}")]
    Write { path: String, source: std::io::Error },
    #[error("no windows to train on")]
    NoData,
}

/// Labelled windows: `features` holds `labels.len()` windows of `WINDOW × FRAME_FEATURES`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Windows {
    pub features: Vec<f32>,
    pub labels: Vec<u32>,
}

impl Windows {
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    pub fn push(&mut self, features: &[f32], label: Intention) {
        debug_assert_eq!(features.len(), WINDOW * FRAME_FEATURES);
        self.features.extend_from_slice(features);
        self.labels.push(label.index() as u32);
    }

    fn tensor(&self, rows: &[usize], device: &Device) -> Result<(Tensor, Tensor), ModelError> {
        let size = WINDOW * FRAME_FEATURES;
        let mut x = Vec::with_capacity(rows.len() * size);
        for &r in rows {
            x.extend_from_slice(&self.features[r * size..(r + 1) * size]);
        }
        let y: Vec<u32> = rows.iter().map(|&r| self.labels[r]).collect();
        Ok((
            Tensor::from_vec(x, (rows.len(), WINDOW, FRAME_FEATURES), device)?,
            Tensor::from_vec(y, rows.len(), device)?,
        ))
    }
}

enum Net {
    Lstm(LSTM, Linear),
    Gru(GRU, Linear),
    Conv(Conv1d, Conv1d, Linear),
    Mlp(Linear, Linear),
}

/// A network with its weights.
pub struct IntentionModel {
    varmap: VarMap,
    net: Net,
    pub architecture: Architecture,
    pub hidden: usize,
}

impl IntentionModel {
    /// A network with weights from `seed`'s generator (PyTorch's default ranges).
    pub fn new(architecture: Architecture, hidden: usize, seed: u64) -> Result<IntentionModel, ModelError> {
        let varmap = VarMap::new();
        let model = IntentionModel::build(varmap, architecture, hidden)?;
        // PyTorch's defaults: ±1/√hidden for a recurrent layer, else ±1/√fan_in
        training::init_uniform(&model.varmap, &mut Pcg64Mcg::seed_from_u64(seed), &["lstm.", "gru."], hidden)?;
        Ok(model)
    }

    fn build(varmap: VarMap, architecture: Architecture, hidden: usize) -> Result<IntentionModel, ModelError> {
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        let net = match architecture {
            Architecture::Lstm => Net::Lstm(
                candle_nn::lstm(FRAME_FEATURES, hidden, candle_nn::LSTMConfig::default(), vb.pp("lstm"))?,
                candle_nn::linear(hidden, CLASSES, vb.pp("head"))?,
            ),
            Architecture::Gru => Net::Gru(
                candle_nn::gru(FRAME_FEATURES, hidden, candle_nn::GRUConfig::default(), vb.pp("gru"))?,
                candle_nn::linear(hidden, CLASSES, vb.pp("head"))?,
            ),
            Architecture::Conv => {
                let same = Conv1dConfig { padding: 2, ..Default::default() };
                let strided = Conv1dConfig { padding: 2, stride: 2, ..Default::default() };
                Net::Conv(
                    candle_nn::conv1d(FRAME_FEATURES, hidden, 5, same, vb.pp("conv1"))?,
                    candle_nn::conv1d(hidden, hidden, 5, strided, vb.pp("conv2"))?,
                    // the second layer halves the frames; the head reads them all, in order
                    candle_nn::linear(hidden * WINDOW.div_ceil(2), CLASSES, vb.pp("head"))?,
                )
            }
            Architecture::Mlp => Net::Mlp(
                candle_nn::linear(WINDOW * FRAME_FEATURES, hidden * 4, vb.pp("hidden"))?,
                candle_nn::linear(hidden * 4, CLASSES, vb.pp("head"))?,
            ),
        };
        Ok(IntentionModel { varmap, net, architecture, hidden })
    }

    /// Class scores (logits), `(batch, CLASSES)`, for `x` of `(batch, WINDOW, FRAME_FEATURES)`.
    pub fn logits(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        Ok(match &self.net {
            Net::Lstm(lstm, head) => {
                let states = lstm.seq(x)?;
                let last = states.last().ok_or_else(|| ModelError::Format("an empty window".into()))?;
                head.forward(last.h())?
            }
            Net::Gru(gru, head) => {
                let states = gru.seq(x)?;
                let last = states.last().ok_or_else(|| ModelError::Format("an empty window".into()))?;
                head.forward(&last.h)?
            }
            Net::Conv(first, second, head) => {
                let x = x.transpose(1, 2)?.contiguous()?;
                // GELU, not ReLU: windows are mostly zeros (front padding, missed joints),
                // and ReLU units died in the first steps of Adam, leaving nothing to learn
                let x = first.forward(&x)?.gelu()?;
                let x = second.forward(&x)?.gelu()?;
                head.forward(&x.flatten_from(1)?)?
            }
            Net::Mlp(hidden, head) => {
                let x = x.flatten_from(1)?;
                head.forward(&hidden.forward(&x)?.relu()?)?
            }
        })
    }

    /// Class probabilities, one row of [`CLASSES`] per window.
    pub fn probabilities(&self, windows: &Windows) -> Result<Vec<Vec<f32>>, ModelError> {
        let mut out = Vec::with_capacity(windows.len());
        let rows: Vec<usize> = (0..windows.len()).collect();
        for chunk in rows.chunks(2048) {
            let (x, _) = windows.tensor(chunk, &Device::Cpu)?;
            let p = candle_nn::ops::softmax(&self.logits(&x)?, D::Minus1)?;
            out.extend(p.to_vec2::<f32>()?);
        }
        Ok(out)
    }

    /// The fraction of windows whose likeliest class is their label.
    pub fn accuracy(&self, windows: &Windows) -> Result<f64, ModelError> {
        if windows.is_empty() {
            return Ok(0.0);
        }
        let probabilities = self.probabilities(windows)?;
        let right = probabilities.iter().zip(&windows.labels).filter(|(p, &l)| argmax(p) == l as usize).count();
        Ok(right as f64 / windows.len() as f64)
    }

    /// Writes the weights, with the architecture and width, as safetensors.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let mut tensors = crate::training::weights(&self.varmap);
        let shape = [self.architecture.code(), self.hidden as f32];
        tensors.insert("shape".into(), Tensor::new(&shape, &Device::Cpu)?);
        let bytes = safetensors::serialize(&tensors, None).map_err(candle_core::Error::from)?;
        stdx::fs::write_atomically(path, &bytes)
            .map_err(|source| ModelError::Write { path: path.display().to_string(), source })
    }

    /// Reads weights that [`save`](Self::save) wrote.
    pub fn from_bytes(bytes: &[u8]) -> Result<IntentionModel, ModelError> {
        let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)?;
        let shape =
            tensors.get("shape").ok_or_else(|| ModelError::Format("no `shape` tensor".into()))?.to_vec1::<f32>()?;
        let [code, hidden] = shape[..] else { return Err(ModelError::Format("`shape` is not two numbers".into())) };
        let architecture = Architecture::ALL
            .into_iter()
            .find(|a| a.code() == code)
            .ok_or_else(|| ModelError::Format(format!("unknown architecture {code}")))?;
        if !((1.0..=MAX_HIDDEN as f32).contains(&hidden) && hidden.fract() == 0.0) {
            return Err(ModelError::Format(format!("a width of {hidden}")));
        }
        let model = IntentionModel::build(VarMap::new(), architecture, hidden as usize)?;
        crate::training::load_weights(&model.varmap, &tensors).map_err(ModelError::Format)?;
        Ok(model)
    }
}

/// The epoch with the best validation accuracy (the first of equals): the one whose
/// weights [`train`] keeps.
pub fn best_epoch(epochs: &[Epoch]) -> Option<&Epoch> {
    epochs.iter().fold(None, |best: Option<&Epoch>, e| match best {
        Some(b) if b.validation_accuracy >= e.validation_accuracy => Some(b),
        Some(_) | None => Some(e),
    })
}

/// One epoch's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Epoch {
    pub epoch: usize,
    pub loss: f64,
    pub validation_accuracy: f64,
}

/// Trains a network on `train`, measuring `validation` after each epoch, and keeps the
/// weights of the epoch with the best validation accuracy (the first of equals).
pub fn train(
    train: &Windows,
    validation: &Windows,
    settings: &Settings,
    mut progress: impl FnMut(&Epoch),
) -> Result<(IntentionModel, Vec<Epoch>), ModelError> {
    if train.is_empty() {
        return Err(ModelError::NoData);
    }
    let model = IntentionModel::new(settings.architecture, settings.hidden, settings.seed)?;
    let params = ParamsAdamW { lr: settings.learning_rate, weight_decay: 0.0, ..ParamsAdamW::default() };
    let mut optimiser = AdamW::new(model.varmap.all_vars(), params)?;
    let mut rng = Pcg64Mcg::seed_from_u64(settings.seed ^ 0x5eed);
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut epochs = Vec::with_capacity(settings.epochs);
    let mut kept = None;
    for epoch in 1..=settings.epochs {
        training::shuffle(&mut order, &mut rng);
        let (mut total, mut batches) = (0.0, 0);
        for rows in order.chunks(settings.batch.max(1)) {
            let (x, y) = train.tensor(rows, &Device::Cpu)?;
            let loss = candle_nn::loss::cross_entropy(&model.logits(&x)?, &y)?;
            optimiser.backward_step(&loss)?;
            total += f64::from(loss.to_scalar::<f32>()?);
            batches += 1;
        }
        let validation_accuracy = model.accuracy(validation)?;
        let figures = Epoch { epoch, loss: total / batches.max(1) as f64, validation_accuracy };
        progress(&figures);
        epochs.push(figures);
        if best_epoch(&epochs).is_some_and(|best| best.epoch == epoch) {
            kept = Some(training::snapshot(&model.varmap)?);
        }
    }
    if let Some(weights) = kept {
        training::restore(&model.varmap, &weights)?;
    }
    Ok((model, epochs))
}

#[cfg(test)]
mod tests {
    use rand::RngExt;

    use super::*;

    /// Windows whose class is written in one feature's drift, with noise.
    fn toy(count: usize, seed: u64) -> Windows {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut windows = Windows::default();
        for i in 0..count {
            let label = Intention::ALL[i % CLASSES];
            let slope = label.index() as f32 / CLASSES as f32 - 0.5;
            let mut features = vec![0.0f32; WINDOW * FRAME_FEATURES];
            for t in 0..WINDOW {
                features[t * FRAME_FEATURES + 3] = slope * t as f32 / WINDOW as f32 + rng.random_range(-0.02..0.02);
                features[t * FRAME_FEATURES + 5] = 1.0;
            }
            windows.push(&features, label);
        }
        windows
    }

    #[test]
    fn every_architecture_learns_a_drift_and_training_repeats_exactly() {
        let (train_set, validation) = (toy(360, 1), toy(90, 2));
        for architecture in Architecture::ALL {
            let settings = Settings { architecture, hidden: 12, epochs: 30, batch: 64, learning_rate: 1e-2, seed: 3 };
            let (model, epochs) = train(&train_set, &validation, &settings, |_| {}).expect("trains");
            let accuracy = model.accuracy(&validation).expect("runs");
            // the majority class is 1 in 9
            assert!(accuracy > 0.6, "{}: {accuracy} ({epochs:?})", architecture.name());
            if architecture == Architecture::Lstm {
                let (again, _) = train(&train_set, &validation, &settings, |_| {}).expect("trains");
                assert_eq!(
                    model.probabilities(&validation).expect("runs"),
                    again.probabilities(&validation).expect("runs")
                );
            }
        }
    }

    #[test]
    fn saved_weights_load_and_answer_the_same() {
        let windows = toy(18, 4);
        let model = IntentionModel::new(Architecture::Gru, 8, 5).expect("builds");
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("intention.safetensors");
        model.save(&path).expect("saves");
        let loaded = IntentionModel::from_bytes(&std::fs::read(&path).expect("reads")).expect("loads");
        assert_eq!(loaded.architecture, Architecture::Gru);
        assert_eq!(model.probabilities(&windows).expect("runs"), loaded.probabilities(&windows).expect("runs"));
        assert!(IntentionModel::from_bytes(b"not weights").is_err());
    }
}
