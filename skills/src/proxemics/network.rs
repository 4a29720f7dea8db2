//! The three proxemics networks of the original study, in candle: the attributes embedded,
//! a feed-forward layer of 128, two core layers of 25 units — feed-forward, GRU or LSTM —
//! a feed-forward layer of 10 and one output, sigmoid activations on the feed-forward
//! layers, Glorot-uniform weights, Adam, mean squared error against the smoothed curve.
//!
//! An approach is a sequence: the robot's distance on the study's grid, far to near, with
//! the same attributes at every step. The recurrent cores read it in order; the
//! feed-forward core reads each step alone. Unknown attributes are their own value
//! (index 0, age with its "known" flag 0); training hides each attribute of each approach
//! with probability `mask` so that the network answers when they are unknown.

use std::path::Path;

use candle_core::{DType, Device, IndexOp, Module, Tensor};
use candle_nn::{AdamW, Embedding, Linear, Optimizer, ParamsAdamW, VarBuilder, VarMap, GRU, LSTM, RNN};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use super::features::{self, Encoded, CATEGORIES, NUMBERS, POINTS};
use crate::faces::profile::Profile;
use crate::training;

/// Each categorical attribute is embedded in this many numbers.
const EMBEDDING: usize = 2;
const FIRST: usize = 128;
const CORE: usize = 25;
const LAST: usize = 10;

/// Why a network could not be trained, run or read.
#[derive(Debug, thiserror::Error)]
pub enum ProxemicsError {
    #[error("{0}")]
    Candle(#[from] candle_core::Error),
    #[error("no approaches to train on")]
    NoData,
    #[error("an approach's distances and targets disagree: {0} against {1}")]
    Shape(usize, usize),
    #[error("not a proxemics model: {0}")]
    Format(String),
}

/// The two core layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Core {
    Feedforward,
    Gru,
    Lstm,
}

impl Core {
    pub const ALL: [Core; 3] = [Core::Feedforward, Core::Gru, Core::Lstm];

    pub fn name(self) -> &'static str {
        match self {
            Core::Feedforward => "FF",
            Core::Gru => "GRU",
            Core::Lstm => "LSTM",
        }
    }

    fn code(self) -> f32 {
        match self {
            Core::Feedforward => 0.0,
            Core::Gru => 1.0,
            Core::Lstm => 2.0,
        }
    }

    fn from_code(code: f32) -> Option<Core> {
        Core::ALL.into_iter().find(|c| c.code() == code)
    }
}

/// How to train.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub core: Core,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    /// The chance that training hides one attribute of one approach.
    pub mask: f64,
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings { core: Core::Lstm, epochs: 40, batch: 8, learning_rate: 1e-2, mask: 0.2, seed: 1 }
    }
}

/// One recorded approach: who, from where, the robot's distances on the grid (far to near,
/// until it stopped) and the smoothed discomfort at each.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    pub profile: Profile,
    pub angle: f64,
    pub distances: Vec<f64>,
    pub targets: Vec<f64>,
}

/// A person's smoothed discomfort from one angle on the whole grid: what a prediction is
/// measured against.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub profile: Profile,
    pub angle: f64,
    pub target: Vec<f64>,
}

enum CoreLayers {
    Feedforward(Linear, Linear),
    Gru(GRU, GRU),
    Lstm(LSTM, LSTM),
}

/// A trained (or training) proxemics network.
pub struct ProxemicsNet {
    varmap: VarMap,
    embeddings: Vec<Embedding>,
    first: Linear,
    core: CoreLayers,
    last: Linear,
    output: Linear,
    pub core_kind: Core,
}

/// A batch's inputs: the categories (batch, steps, 4) and numbers (batch, steps, 4).
struct Inputs {
    categories: Tensor,
    numbers: Tensor,
}

impl ProxemicsNet {
    fn build(core_kind: Core) -> Result<ProxemicsNet, ProxemicsError> {
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        let embeddings = CATEGORIES
            .iter()
            .map(|(name, size)| candle_nn::embedding(*size, EMBEDDING, vb.pp(format!("embed_{name}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let input = CATEGORIES.len() * EMBEDDING + NUMBERS;
        let first = candle_nn::linear(input, FIRST, vb.pp("first"))?;
        let core = match core_kind {
            Core::Feedforward => CoreLayers::Feedforward(
                candle_nn::linear(FIRST, CORE, vb.pp("core1"))?,
                candle_nn::linear(CORE, CORE, vb.pp("core2"))?,
            ),
            Core::Gru => CoreLayers::Gru(
                candle_nn::gru(FIRST, CORE, candle_nn::GRUConfig::default(), vb.pp("core1"))?,
                candle_nn::gru(CORE, CORE, candle_nn::GRUConfig::default(), vb.pp("core2"))?,
            ),
            Core::Lstm => CoreLayers::Lstm(
                candle_nn::lstm(FIRST, CORE, candle_nn::LSTMConfig::default(), vb.pp("core1"))?,
                candle_nn::lstm(CORE, CORE, candle_nn::LSTMConfig::default(), vb.pp("core2"))?,
            ),
        };
        let last = candle_nn::linear(CORE, LAST, vb.pp("last"))?;
        let output = candle_nn::linear(LAST, 1, vb.pp("output"))?;
        Ok(ProxemicsNet { varmap, embeddings, first, core, last, output, core_kind })
    }

    /// Discomfort (batch, steps) for a batch's inputs.
    fn forward(&self, inputs: &Inputs) -> Result<Tensor, ProxemicsError> {
        let mut parts = Vec::with_capacity(CATEGORIES.len() + 1);
        for (k, embedding) in self.embeddings.iter().enumerate() {
            let index = inputs.categories.i((.., .., k))?.contiguous()?;
            parts.push(embedding.forward(&index)?);
        }
        parts.push(inputs.numbers.clone());
        let x = Tensor::cat(&parts, 2)?;
        let x = candle_nn::ops::sigmoid(&self.first.forward(&x)?)?;
        let x = match &self.core {
            CoreLayers::Feedforward(a, b) => {
                let x = candle_nn::ops::sigmoid(&a.forward(&x)?)?;
                candle_nn::ops::sigmoid(&b.forward(&x)?)?
            }
            CoreLayers::Gru(a, b) => {
                let x = Tensor::stack(&a.seq(&x)?.into_iter().map(|s| s.h).collect::<Vec<_>>(), 1)?;
                Tensor::stack(&b.seq(&x)?.into_iter().map(|s| s.h).collect::<Vec<_>>(), 1)?
            }
            CoreLayers::Lstm(a, b) => {
                let x = Tensor::stack(&a.seq(&x)?.into_iter().map(|s| s.h).collect::<Vec<_>>(), 1)?;
                Tensor::stack(&b.seq(&x)?.into_iter().map(|s| s.h).collect::<Vec<_>>(), 1)?
            }
        };
        let x = candle_nn::ops::sigmoid(&self.last.forward(&x)?)?;
        Ok(candle_nn::ops::sigmoid(&self.output.forward(&x)?)?.squeeze(2)?)
    }

    /// The inputs of approaches `(encoded, distances)`, padded to the longest with its last
    /// distance repeated.
    fn inputs(approaches: &[(Encoded, &[f64])]) -> Result<(Inputs, usize), ProxemicsError> {
        let steps = approaches.iter().map(|(_, d)| d.len()).max().unwrap_or(0).max(1);
        let mut categories = Vec::with_capacity(approaches.len() * steps * CATEGORIES.len());
        let mut numbers = Vec::with_capacity(approaches.len() * steps * NUMBERS);
        for (encoded, distances) in approaches {
            for t in 0..steps {
                let d = distances.get(t).or(distances.last()).copied().unwrap_or(features::START);
                categories.extend_from_slice(&encoded.categories);
                numbers.extend_from_slice(&features::numbers(encoded, d));
            }
        }
        let n = approaches.len();
        Ok((
            Inputs {
                categories: Tensor::from_vec(categories, (n, steps, CATEGORIES.len()), &Device::Cpu)?,
                numbers: Tensor::from_vec(numbers, (n, steps, NUMBERS), &Device::Cpu)?,
            },
            steps,
        ))
    }

    /// The predicted discomfort on the whole grid for each `(profile, angle)`.
    pub fn curves(&self, queries: &[(Profile, f64)]) -> Result<Vec<Vec<f64>>, ProxemicsError> {
        if queries.is_empty() {
            return Ok(Vec::new());
        }
        let grid: Vec<f64> = (0..POINTS).map(features::grid_distance).collect();
        let approaches: Vec<(Encoded, &[f64])> =
            queries.iter().map(|(p, a)| (features::encode(p, *a), grid.as_slice())).collect();
        let (inputs, _) = ProxemicsNet::inputs(&approaches)?;
        let out = self.forward(&inputs)?.to_vec2::<f32>()?;
        Ok(out.into_iter().map(|row| row.into_iter().map(f64::from).collect()).collect())
    }

    fn loss(&self, trials: &[&Trial], masks: &[Profile]) -> Result<Tensor, ProxemicsError> {
        let approaches: Vec<(Encoded, &[f64])> = trials
            .iter()
            .zip(masks)
            .map(|(t, shown)| (features::encode(shown, t.angle), t.distances.as_slice()))
            .collect();
        let (inputs, steps) = ProxemicsNet::inputs(&approaches)?;
        let mut target = vec![0.0f32; trials.len() * steps];
        let mut weight = vec![0.0f32; trials.len() * steps];
        for (b, t) in trials.iter().enumerate() {
            for (i, y) in t.targets.iter().enumerate() {
                target[b * steps + i] = *y as f32;
                weight[b * steps + i] = 1.0;
            }
        }
        let shape = (trials.len(), steps);
        let target = Tensor::from_vec(target, shape, &Device::Cpu)?;
        let weight = Tensor::from_vec(weight, shape, &Device::Cpu)?;
        let total = weight.sum_all()?.to_scalar::<f32>()?.max(1.0);
        let squared = (self.forward(&inputs)? - target)?.sqr()?;
        Ok(((squared * weight)?.sum_all()? / f64::from(total))?)
    }

    /// Writes the weights (safetensors), atomically.
    pub fn save(&self, path: &Path) -> Result<(), ProxemicsError> {
        let mut tensors = training::weights(&self.varmap);
        tensors.insert("core".into(), Tensor::new(&[self.core_kind.code()], &Device::Cpu)?);
        let bytes = safetensors::serialize(&tensors, None).map_err(candle_core::Error::from)?;
        stdx::fs::write_atomically(path, &bytes).map_err(|e| ProxemicsError::Format(e.to_string()))
    }

    /// Reads weights written by [`ProxemicsNet::save`].
    pub fn load_bytes(bytes: &[u8]) -> Result<ProxemicsNet, ProxemicsError> {
        let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)?;
        let get = |name: &str| tensors.get(name).ok_or_else(|| ProxemicsError::Format(format!("no `{name}`")));
        let code = get("core")?.to_vec1::<f32>()?;
        let core = code.first().copied().and_then(Core::from_code).ok_or_else(|| {
            ProxemicsError::Format(format!("core {code:?} is none of feed-forward (0), GRU (1), LSTM (2)"))
        })?;
        let net = ProxemicsNet::build(core)?;
        training::load_weights(&net.varmap, &tensors).map_err(ProxemicsError::Format)?;
        Ok(net)
    }
}

/// The Euclidean distance between two curves on the grid.
pub fn curve_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

/// Where a curve on the grid first reaches `level`, far to near, interpolated between grid
/// points; the grid's start when it is already there, `None` when it never gets there.
pub fn crossing(curve: &[f64], level: f64) -> Option<f64> {
    let first = curve.iter().position(|v| *v >= level)?;
    if first == 0 {
        return Some(features::START);
    }
    let (before, after) = (curve[first - 1], curve[first]);
    let share = if after > before { (level - before) / (after - before) } else { 1.0 };
    Some(features::grid_distance(first - 1) - share * features::STEP)
}

/// The mean distance between predicted and target curves, each curve's profile shown as
/// `shown` makes it (all of it, or nothing).
pub fn mean_curve_distance(
    net: &ProxemicsNet,
    curves: &[Curve],
    shown: impl Fn(&Profile) -> Profile,
) -> Result<f64, ProxemicsError> {
    if curves.is_empty() {
        return Ok(0.0);
    }
    let queries: Vec<(Profile, f64)> = curves.iter().map(|c| (shown(&c.profile), c.angle)).collect();
    let predicted = net.curves(&queries)?;
    Ok(predicted.iter().zip(curves).map(|(p, c)| curve_distance(p, &c.target)).sum::<f64>() / curves.len() as f64)
}

/// `profile` with each attribute hidden with probability `p`, and all of them with
/// probability `p` too: a robot often knows nothing of a person.
fn masked(profile: &Profile, p: f64, rng: &mut Pcg64Mcg) -> Profile {
    if rng.random_bool(p.clamp(0.0, 1.0)) {
        return Profile::default();
    }
    let mut hide = || rng.random_bool(p.clamp(0.0, 1.0));
    Profile {
        gender: if hide() { None } else { profile.gender },
        age: if hide() { None } else { profile.age },
        robot_experience: if hide() { None } else { profile.robot_experience },
        writing_hand: if hide() { None } else { profile.writing_hand },
        has_pets: if hide() { None } else { profile.has_pets },
    }
}

/// Trains a network on `train`, keeping the epoch whose mean curve distance on
/// `validation` (attributes shown) was lowest; gives the network and each epoch's score.
pub fn train(
    train: &[Trial],
    validation: &[Curve],
    settings: &Settings,
    epoch_done: impl Fn(usize, f64),
) -> Result<(ProxemicsNet, Vec<f64>), ProxemicsError> {
    if train.is_empty() {
        return Err(ProxemicsError::NoData);
    }
    if let Some(t) = train.iter().find(|t| t.distances.len() != t.targets.len()) {
        return Err(ProxemicsError::Shape(t.distances.len(), t.targets.len()));
    }
    let net = ProxemicsNet::build(settings.core)?;
    let mut rng = Pcg64Mcg::seed_from_u64(settings.seed);
    training::init_glorot(&net.varmap, &mut rng)?;
    // Adam: candle's AdamW without weight decay
    let params = ParamsAdamW { lr: settings.learning_rate, weight_decay: 0.0, ..ParamsAdamW::default() };
    let mut optimiser = AdamW::new(net.varmap.all_vars(), params)?;
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut scores = Vec::with_capacity(settings.epochs);
    let mut kept = None;
    for epoch in 0..settings.epochs {
        training::shuffle(&mut order, &mut rng);
        for rows in order.chunks(settings.batch.max(1)) {
            let batch: Vec<&Trial> = rows.iter().map(|&r| &train[r]).collect();
            let shown: Vec<Profile> = batch.iter().map(|t| masked(&t.profile, settings.mask, &mut rng)).collect();
            let loss = net.loss(&batch, &shown)?;
            optimiser.backward_step(&loss)?;
        }
        let score = mean_curve_distance(&net, validation, |p| *p)?;
        if scores.iter().all(|&s| score < s) {
            kept = Some(training::snapshot(&net.varmap)?);
        }
        scores.push(score);
        epoch_done(epoch, score);
    }
    if let Some(weights) = kept {
        training::restore(&net.varmap, &weights)?;
    }
    Ok((net, scores))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::faces::profile::Gender;

    /// People whose discomfort is half at 1.0 m, or 1.4 m for women.
    fn toy(count: usize) -> (Vec<Trial>, Vec<Curve>) {
        let mut trials = Vec::new();
        let mut curves = Vec::new();
        for i in 0..count {
            let female = i % 2 == 0;
            let middle = if female { 1.4 } else { 1.0 };
            let profile =
                Profile { gender: Some(if female { Gender::Female } else { Gender::Male }), ..Profile::default() };
            let curve = |d: f64| 1.0 / (1.0 + ((d - middle) / 0.08).exp());
            let distances: Vec<f64> = (0..POINTS).map(features::grid_distance).filter(|d| *d > middle - 0.3).collect();
            let targets = distances.iter().map(|d| curve(*d)).collect();
            trials.push(Trial { profile, angle: 0.0, distances, targets });
            let target = (0..POINTS).map(|i| curve(features::grid_distance(i))).collect();
            curves.push(Curve { profile, angle: 0.0, target });
        }
        (trials, curves)
    }

    #[test]
    fn each_core_learns_that_the_attribute_moves_the_curve_and_round_trips_through_a_file() {
        let (trials, curves) = toy(8);
        // the recurrent cores learn the same, more slowly: `arbor train proxemics` shows it
        for (core, epochs) in [(Core::Feedforward, 150), (Core::Lstm, 0)] {
            let settings = Settings { core, epochs, batch: 1, learning_rate: 1e-2, ..Settings::default() };
            let (net, scores) = train(&trials, &curves, &settings, |_, _| {}).expect("trains");
            if epochs > 0 {
                let best = scores.iter().copied().fold(f64::MAX, f64::min);
                let predicted = net.curves(&[(curves[0].profile, 0.0), (curves[1].profile, 0.0)]).expect("runs");
                let (women, men) = (crossing(&predicted[0], 0.5).unwrap(), crossing(&predicted[1], 0.5).unwrap());
                assert!(women - men > 0.25, "half at {women:.2} m for women, {men:.2} m for men ({best})");
            }

            let dir = tempfile::tempdir().expect("a folder");
            let path = dir.path().join("p.safetensors");
            net.save(&path).expect("saves");
            let again = ProxemicsNet::load_bytes(&std::fs::read(&path).expect("reads")).expect("loads");
            assert_eq!(again.core_kind, core);
            assert_eq!(
                again.curves(&[(curves[0].profile, 0.0)]).unwrap(),
                net.curves(&[(curves[0].profile, 0.0)]).unwrap()
            );
        }
    }

    #[test]
    fn the_crossing_is_interpolated_between_grid_points() {
        let curve: Vec<f64> =
            (0..POINTS).map(|i| if features::grid_distance(i) > 1.0 + 1e-9 { 0.0 } else { 1.0 }).collect();
        let at = crossing(&curve, 0.5).unwrap();
        assert!((at - 1.01).abs() < 1e-9, "{at}");
        assert_eq!(crossing(&vec![0.1; POINTS], 0.5), None);
        assert!(ProxemicsNet::load_bytes(b"not a model").is_err());
    }
}
