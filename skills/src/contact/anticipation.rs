//! Anticipating a touch: a conv-recurrent network over the robot's egocentric depth grid,
//! with the arm's state and action, giving for each of the next [`HORIZON`] frames the
//! chance that the arm is pushed then.
//!
//! A convolutional encoder feeding an LSTM (or a GRU), not a ConvLSTM: the grid is mostly
//! empty floor with one person in it, so a small encoder can squeeze a frame to a vector
//! that says where they are, how tall, and whether an arm reaches out, and the recurrence
//! over that vector carries how they move. A ConvLSTM keeps its state as feature maps and
//! convolves it every step, which costs tens of times more per frame on a CPU, and candle
//! has none, so it would be hand-built from `conv2d` — for a scene whose dynamics is one
//! body's path. Encoder: three strided 2-D convolutions (8, 16 and 16 channels; 4 × 4
//! patches, then 3 × 3: 64 → 16 → 8 → 4 cells) and a linear layer to 64 numbers; the state and action are standardised
//! and joined to them; one recurrent layer; a linear head of [`HORIZON`] logits.
//!
//! Trained only on the self-supervised labels (`labels.rs`), with the original's weighted
//! binary cross-entropy: a positive counts `positive_weight` (w = 3) times a negative.
//! Every weight and batch order comes from a seeded generator, so training repeats.

use std::path::Path;

use candle_core::{DType, Device, Module, Tensor};
use candle_nn::{AdamW, Conv2d, Conv2dConfig, Linear, Optimizer, ParamsAdamW, VarBuilder, VarMap, GRU, LSTM, RNN};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::confusion::share;
use crate::training;

/// Frames ahead the network predicts: the original's k.
pub const HORIZON: usize = 10;
/// Cells along each side of the grid it reads.
pub const GRID: usize = 64;
/// The arm's state (three joints' angles, velocities and torques) and action (three
/// commanded velocities).
pub const STATE_ACTION: usize = 12;
/// Numbers the encoder squeezes a grid to.
const EMBEDDING: usize = 64;

/// A depth grid's heights (metres) as the network's cells: centimetres, 255 for 2.55 m or
/// more (nothing the grid sees stands taller but a wall, 2.5 m).
pub fn grid_cells(heights: &[f32]) -> Vec<u8> {
    heights.iter().map(|h| (h * 100.0).round().clamp(0.0, 255.0) as u8).collect()
}

/// Why a model was not trained, run, read or written.
#[derive(Debug, thiserror::Error)]
pub enum AnticipationError {
    #[error("{0}")]
    Candle(#[from] candle_core::Error),
    #[error("no sequences to train on")]
    NoData,
    #[error("a sequence's parts disagree: {0}")]
    Shape(String),
    #[error("not an anticipation model: {0}")]
    Format(String),
}

/// One episode's frames as the model reads them.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// `len() × GRID × GRID` heights, centimetres.
    pub grids: Vec<u8>,
    /// `len() × STATE_ACTION`.
    pub state_action: Vec<f32>,
    /// Each frame's own label: whether the arm was (labelled) pushed during it.
    pub labels: Vec<bool>,
}

impl Sequence {
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    fn check(&self) -> Result<(), AnticipationError> {
        let n = self.len();
        if self.grids.len() != n * GRID * GRID || self.state_action.len() != n * STATE_ACTION {
            return Err(AnticipationError::Shape(format!(
                "{n} labels, {} grid cells, {} state numbers",
                self.grids.len(),
                self.state_action.len()
            )));
        }
        Ok(())
    }

    /// The target of frame `t` at horizon `k` (1-based): the label of frame `t + k`;
    /// `None` past the end.
    pub fn target(&self, t: usize, k: usize) -> Option<bool> {
        self.labels.get(t + k).copied()
    }
}

/// The recurrent cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    Lstm,
    Gru,
}

/// How the grid is given to the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GridInput {
    /// Heights, metres.
    Depth,
    /// Whether anything stands in a cell: 1 or 0.
    Occupancy,
}

/// How a model is built and trained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnticipationSettings {
    pub cell: Cell,
    pub grid: GridInput,
    /// Whether the arm's state and action are read besides the grid.
    pub state_action: bool,
    pub hidden: usize,
    pub epochs: usize,
    /// Sequences per batch.
    pub batch: usize,
    pub learning_rate: f64,
    /// How much more a positive counts than a negative: the original's w = 3.
    pub positive_weight: f64,
    pub seed: u64,
}

impl Default for AnticipationSettings {
    fn default() -> AnticipationSettings {
        AnticipationSettings {
            cell: Cell::Lstm,
            grid: GridInput::Depth,
            state_action: true,
            hidden: 64,
            epochs: 30,
            batch: 4,
            learning_rate: 1e-3,
            positive_weight: 3.0,
            seed: 1,
        }
    }
}

enum Recurrent {
    Lstm(LSTM),
    Gru(GRU),
}

/// The network with its weights.
pub struct AnticipationModel {
    varmap: VarMap,
    convs: [Conv2d; 3],
    embed: Linear,
    recurrent: Recurrent,
    head: Linear,
    /// The state and action's means and spreads, from the training set.
    mean: Vec<f32>,
    spread: Vec<f32>,
    pub settings: AnticipationSettings,
}

/// A streaming prediction's memory: the recurrent state after the frames seen so far.
pub enum Memory {
    Lstm(candle_nn::rnn::LSTMState),
    Gru(candle_nn::rnn::GRUState),
}

impl AnticipationModel {
    fn build(settings: AnticipationSettings) -> Result<AnticipationModel, AnticipationError> {
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        let conv = |cin, cout, k, stride, padding, name: &str| {
            candle_nn::conv2d(cin, cout, k, Conv2dConfig { padding, stride, ..Default::default() }, vb.pp(name))
        };
        // 4 × 4 patches of 20 cm first (a hand still lights its patch), then two strided
        // 3 × 3 layers: 64 → 16 → 8 → 4 cells
        let convs = [conv(1, 8, 4, 4, 0, "conv1")?, conv(8, 16, 3, 2, 1, "conv2")?, conv(16, 16, 3, 2, 1, "conv3")?];
        let embed = candle_nn::linear(16 * (GRID / 16) * (GRID / 16), EMBEDDING, vb.pp("embed"))?;
        let input = EMBEDDING + if settings.state_action { STATE_ACTION } else { 0 };
        let recurrent = match settings.cell {
            Cell::Lstm => Recurrent::Lstm(candle_nn::lstm(
                input,
                settings.hidden,
                candle_nn::LSTMConfig::default(),
                vb.pp("lstm"),
            )?),
            Cell::Gru => {
                Recurrent::Gru(candle_nn::gru(input, settings.hidden, candle_nn::GRUConfig::default(), vb.pp("gru"))?)
            }
        };
        let head = candle_nn::linear(settings.hidden, HORIZON, vb.pp("head"))?;
        Ok(AnticipationModel {
            varmap,
            convs,
            embed,
            recurrent,
            head,
            mean: vec![0.0; STATE_ACTION],
            spread: vec![1.0; STATE_ACTION],
            settings,
        })
    }

    /// Grid heights (centimetres) as the network reads them.
    fn grid_value(&self, height: u8) -> f32 {
        match self.settings.grid {
            GridInput::Depth => f32::from(height) / 100.0,
            GridInput::Occupancy => f32::from(u8::from(height > 0)),
        }
    }

    /// `(n, EMBEDDING)` for `n` grids of `(n, 1, GRID, GRID)`.
    fn encode(&self, grids: &Tensor) -> Result<Tensor, AnticipationError> {
        let mut x = grids.clone();
        for conv in &self.convs {
            x = conv.forward(&x)?.relu()?;
        }
        Ok(self.embed.forward(&x.flatten_from(1)?)?.relu()?)
    }

    /// The recurrent layer's input for `(batch, frames)` grids and state-actions.
    fn frame_inputs(
        &self,
        grids: &[f32],
        state_action: &[f32],
        batch: usize,
        frames: usize,
    ) -> Result<Tensor, AnticipationError> {
        let g = Tensor::from_vec(grids.to_vec(), (batch * frames, 1, GRID, GRID), &Device::Cpu)?;
        let embedded = self.encode(&g)?.reshape((batch, frames, EMBEDDING))?;
        if !self.settings.state_action {
            return Ok(embedded);
        }
        let sa = Tensor::from_vec(state_action.to_vec(), (batch, frames, STATE_ACTION), &Device::Cpu)?;
        Ok(Tensor::cat(&[&embedded, &sa], 2)?)
    }

    /// The inputs of `sequences` padded to the longest: grids, state-actions, frames.
    fn padded(&self, sequences: &[&Sequence]) -> (Vec<f32>, Vec<f32>, usize) {
        let frames = sequences.iter().map(|s| s.len()).max().unwrap_or(0);
        let mut grids = vec![0.0f32; sequences.len() * frames * GRID * GRID];
        let mut sa = vec![0.0f32; sequences.len() * frames * STATE_ACTION];
        for (b, s) in sequences.iter().enumerate() {
            let base = b * frames * GRID * GRID;
            for (i, h) in s.grids.iter().enumerate() {
                grids[base + i] = self.grid_value(*h);
            }
            let base = b * frames * STATE_ACTION;
            for (i, v) in s.state_action.iter().enumerate() {
                let c = i % STATE_ACTION;
                sa[base + i] = (v - self.mean[c]) / self.spread[c];
            }
        }
        (grids, sa, frames)
    }

    /// Logits `(batch, frames, HORIZON)` for `sequences`, each from a fresh memory.
    fn logits(&self, sequences: &[&Sequence]) -> Result<(Tensor, usize), AnticipationError> {
        let (grids, sa, frames) = self.padded(sequences);
        let x = self.frame_inputs(&grids, &sa, sequences.len(), frames)?;
        // each frame's hidden state, stacked along the frames (candle's GRU
        // `states_to_tensor` concatenates them instead, so neither is used)
        let states: Vec<Tensor> = match &self.recurrent {
            Recurrent::Lstm(lstm) => lstm.seq(&x)?.into_iter().map(|s| s.h).collect(),
            Recurrent::Gru(gru) => gru.seq(&x)?.into_iter().map(|s| s.h).collect(),
        };
        let hidden = Tensor::stack(&states, 1)?;
        Ok((self.head.forward(&hidden)?, frames))
    }

    /// For each frame of `sequence`, the chances of a push 1 … [`HORIZON`] frames on.
    pub fn probabilities(&self, sequence: &Sequence) -> Result<Vec<[f32; HORIZON]>, AnticipationError> {
        sequence.check()?;
        if sequence.is_empty() {
            return Ok(Vec::new());
        }
        let (logits, _) = self.logits(&[sequence])?;
        let p = candle_nn::ops::sigmoid(&logits)?.squeeze(0)?.to_vec2::<f32>()?;
        Ok(p.iter().map(|row| std::array::from_fn(|k| row[k])).collect())
    }

    /// An empty memory, for [`AnticipationModel::step`].
    pub fn memory(&self) -> Result<Memory, AnticipationError> {
        Ok(match &self.recurrent {
            Recurrent::Lstm(lstm) => Memory::Lstm(lstm.zero_state(1)?),
            Recurrent::Gru(gru) => Memory::Gru(gru.zero_state(1)?),
        })
    }

    /// One frame on: the chances for the next [`HORIZON`] frames given this frame's grid
    /// (`GRID × GRID` heights, centimetres) and the arm's state and action, `memory` moved
    /// on by the frame.
    pub fn step(
        &self,
        memory: &mut Memory,
        grid: &[u8],
        state_action: &[f32],
    ) -> Result<[f32; HORIZON], AnticipationError> {
        if grid.len() != GRID * GRID || state_action.len() != STATE_ACTION {
            return Err(AnticipationError::Shape(format!(
                "a frame of {} cells and {} state numbers",
                grid.len(),
                state_action.len()
            )));
        }
        let grids: Vec<f32> = grid.iter().map(|h| self.grid_value(*h)).collect();
        let sa: Vec<f32> = state_action.iter().enumerate().map(|(c, v)| (v - self.mean[c]) / self.spread[c]).collect();
        let x = self.frame_inputs(&grids, &sa, 1, 1)?.squeeze(1)?;
        let h = match (&self.recurrent, memory) {
            (Recurrent::Lstm(lstm), Memory::Lstm(state)) => {
                *state = lstm.step(&x, state)?;
                state.h.clone()
            }
            (Recurrent::Gru(gru), Memory::Gru(state)) => {
                *state = gru.step(&x, state)?;
                state.h.clone()
            }
            (Recurrent::Lstm(_), Memory::Gru(_)) | (Recurrent::Gru(_), Memory::Lstm(_)) => {
                return Err(AnticipationError::Shape("a memory of the other cell".into()))
            }
        };
        let p = candle_nn::ops::sigmoid(&self.head.forward(&h)?)?.squeeze(0)?.to_vec1::<f32>()?;
        Ok(std::array::from_fn(|k| p[k]))
    }

    /// The weighted binary cross-entropy of `sequences`, masked past each one's end.
    fn loss(&self, sequences: &[&Sequence]) -> Result<Tensor, AnticipationError> {
        let (logits, frames) = self.logits(sequences)?;
        let mut target = vec![0.0f32; sequences.len() * frames * HORIZON];
        let mut weight = vec![0.0f32; target.len()];
        let w = self.settings.positive_weight as f32;
        for (b, s) in sequences.iter().enumerate() {
            for t in 0..s.len() {
                for k in 0..HORIZON {
                    if let Some(y) = s.target(t, k + 1) {
                        let i = (b * frames + t) * HORIZON + k;
                        target[i] = f32::from(u8::from(y));
                        weight[i] = if y { w } else { 1.0 };
                    }
                }
            }
        }
        let shape = (sequences.len(), frames, HORIZON);
        let target = Tensor::from_vec(target, shape, &Device::Cpu)?;
        let weight = Tensor::from_vec(weight, shape, &Device::Cpu)?;
        // −[y log σ(z) + (1 − y) log(1 − σ(z))] = softplus(z) − y z, computed stably
        let softplus = (logits.relu()? + (logits.abs()?.neg()?.exp()? + 1.0)?.log()?)?;
        let per = (softplus - (&target * &logits)?)?;
        let total = weight.sum_all()?.to_scalar::<f32>()?.max(1.0);
        Ok(((per * weight)?.sum_all()? / f64::from(total))?)
    }

    /// Writes the weights, the settings that shape them and the state's scale.
    pub fn save(&self, path: &Path) -> Result<(), AnticipationError> {
        let mut tensors = training::weights(&self.varmap);
        let s = &self.settings;
        let shape = [
            match s.cell {
                Cell::Lstm => 0.0,
                Cell::Gru => 1.0,
            },
            match s.grid {
                GridInput::Depth => 0.0,
                GridInput::Occupancy => 1.0,
            },
            f32::from(u8::from(s.state_action)),
            s.hidden as f32,
        ];
        tensors.insert("shape".into(), Tensor::new(&shape, &Device::Cpu)?);
        tensors.insert("scale.mean".into(), Tensor::new(self.mean.as_slice(), &Device::Cpu)?);
        tensors.insert("scale.spread".into(), Tensor::new(self.spread.as_slice(), &Device::Cpu)?);
        let bytes = safetensors::serialize(&tensors, None).map_err(candle_core::Error::from)?;
        stdx::fs::write_atomically(path, &bytes).map_err(|e| AnticipationError::Format(e.to_string()))
    }

    /// Reads weights written by [`AnticipationModel::save`].
    pub fn load_bytes(bytes: &[u8]) -> Result<AnticipationModel, AnticipationError> {
        let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)?;
        let get = |name: &str| tensors.get(name).ok_or_else(|| AnticipationError::Format(format!("no `{name}`")));
        let shape = get("shape")?.to_vec1::<f32>()?;
        let [cell, grid, state_action, hidden] = shape.as_slice() else {
            return Err(AnticipationError::Format("a shape of the wrong size".into()));
        };
        if !(1.0..=4096.0).contains(hidden) {
            return Err(AnticipationError::Format(format!("{hidden} hidden units")));
        }
        let settings = AnticipationSettings {
            cell: if *cell == 0.0 { Cell::Lstm } else { Cell::Gru },
            grid: if *grid == 0.0 { GridInput::Depth } else { GridInput::Occupancy },
            state_action: *state_action != 0.0,
            hidden: *hidden as usize,
            ..AnticipationSettings::default()
        };
        let mut model = AnticipationModel::build(settings)?;
        model.mean = get("scale.mean")?.to_vec1::<f32>()?;
        model.spread = get("scale.spread")?.to_vec1::<f32>()?;
        if model.mean.len() != STATE_ACTION || model.spread.len() != STATE_ACTION {
            return Err(AnticipationError::Format("a scale of the wrong size".into()));
        }
        training::load_weights(&model.varmap, &tensors).map_err(AnticipationError::Format)?;
        Ok(model)
    }
}

/// Per-horizon counts of predicted against labelled pushes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    pub true_positive: usize,
    pub false_positive: usize,
    pub false_negative: usize,
    pub true_negative: usize,
}

impl Counts {
    pub fn add(&mut self, predicted: bool, labelled: bool) {
        match (predicted, labelled) {
            (true, true) => self.true_positive += 1,
            (true, false) => self.false_positive += 1,
            (false, true) => self.false_negative += 1,
            (false, false) => self.true_negative += 1,
        }
    }

    pub fn merge(&mut self, other: &Counts) {
        self.true_positive += other.true_positive;
        self.false_positive += other.false_positive;
        self.false_negative += other.false_negative;
        self.true_negative += other.true_negative;
    }

    /// Labelled positives, predicted positives, all.
    pub fn labelled(&self) -> usize {
        self.true_positive + self.false_negative
    }

    pub fn predicted(&self) -> usize {
        self.true_positive + self.false_positive
    }

    pub fn total(&self) -> usize {
        self.labelled() + self.false_positive + self.true_negative
    }

    pub fn precision(&self) -> f64 {
        share((self.true_positive, self.predicted()))
    }

    pub fn recall(&self) -> f64 {
        share((self.true_positive, self.labelled()))
    }

    /// Matthews correlation coefficient; 0 when a row or column is empty.
    pub fn mcc(&self) -> f64 {
        let (tp, fp, fn_, tn) = (
            self.true_positive as f64,
            self.false_positive as f64,
            self.false_negative as f64,
            self.true_negative as f64,
        );
        let denominator = ((tp + fp) * (tp + fn_) * (tn + fp) * (tn + fn_)).sqrt();
        if denominator > 0.0 {
            (tp * tn - fp * fn_) / denominator
        } else {
            0.0
        }
    }
}

/// The counts at each horizon over `sequences`, a prediction positive at `threshold`.
pub fn horizon_counts(
    model: &AnticipationModel,
    sequences: &[Sequence],
    threshold: f32,
) -> Result<[Counts; HORIZON], AnticipationError> {
    let mut counts = [Counts::default(); HORIZON];
    for s in sequences {
        let p = model.probabilities(s)?;
        for (t, row) in p.iter().enumerate() {
            for (k, count) in counts.iter_mut().enumerate() {
                if let Some(y) = s.target(t, k + 1) {
                    count.add(row[k] >= threshold, y);
                }
            }
        }
    }
    Ok(counts)
}

/// The counts of every horizon together.
pub fn all_horizons(counts: &[Counts; HORIZON]) -> Counts {
    let mut all = Counts::default();
    for c in counts {
        all.merge(c);
    }
    all
}

/// Trains a model on `train`, keeping the epoch with the best MCC over all horizons on
/// `validation`; that MCC after each epoch.
pub fn train(
    train: &[Sequence],
    validation: &[Sequence],
    settings: &AnticipationSettings,
    epoch_done: impl Fn(usize, f64),
) -> Result<(AnticipationModel, Vec<f64>), AnticipationError> {
    if train.is_empty() {
        return Err(AnticipationError::NoData);
    }
    for s in train.iter().chain(validation) {
        s.check()?;
    }
    let mut model = AnticipationModel::build(*settings)?;
    let mut rng = Pcg64Mcg::seed_from_u64(settings.seed);
    training::init_uniform(&model.varmap, &mut rng, &["lstm.", "gru."], settings.hidden)?;
    let (mean, spread) = scale(train);
    (model.mean, model.spread) = (mean, spread);
    let params = ParamsAdamW { lr: settings.learning_rate, weight_decay: 0.0, ..ParamsAdamW::default() };
    let mut optimiser = AdamW::new(model.varmap.all_vars(), params)?;
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut scores = Vec::with_capacity(settings.epochs);
    let mut kept = None;
    for epoch in 0..settings.epochs {
        training::shuffle(&mut order, &mut rng);
        for rows in order.chunks(settings.batch.max(1)) {
            let batch: Vec<&Sequence> = rows.iter().map(|&r| &train[r]).collect();
            let loss = model.loss(&batch)?;
            optimiser.backward_step(&loss)?;
        }
        let score = all_horizons(&horizon_counts(&model, validation, 0.5)?).mcc();
        if scores.iter().all(|&s| score > s) {
            kept = Some(training::snapshot(&model.varmap)?);
        }
        scores.push(score);
        epoch_done(epoch, score);
    }
    if let Some(weights) = kept {
        training::restore(&model.varmap, &weights)?;
    }
    Ok((model, scores))
}

/// The state and action's means and spreads over `sequences`.
fn scale(sequences: &[Sequence]) -> (Vec<f32>, Vec<f32>) {
    let mut sum = [0.0f64; STATE_ACTION];
    let mut square = [0.0f64; STATE_ACTION];
    let mut n = 0usize;
    for s in sequences {
        for row in s.state_action.chunks(STATE_ACTION) {
            for (c, v) in row.iter().enumerate() {
                sum[c] += f64::from(*v);
                square[c] += f64::from(*v).powi(2);
            }
            n += 1;
        }
    }
    let n = n.max(1) as f64;
    let mean: Vec<f32> = sum.iter().map(|s| (s / n) as f32).collect();
    let spread =
        sum.iter().zip(&square).map(|(s, q)| ((q / n - (s / n).powi(2)).max(0.0).sqrt() as f32).max(1e-3)).collect();
    (mean, spread)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sequences where a tall block walks in from the far edge, row by row, and the label
    /// turns on when it reaches the near rows: the network must see it coming.
    fn approaching(count: usize, seed: u64) -> Vec<Sequence> {
        use rand::RngExt;
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        (0..count)
            .map(|_| {
                let frames = 20;
                let start = rng.random_range(0..4usize);
                let col = rng.random_range(10..50usize);
                let mut grids = vec![0u8; frames * GRID * GRID];
                let mut labels = vec![false; frames];
                for t in 0..frames {
                    let row =
                        (GRID as isize - 1 - 4 * (t as isize - start as isize)).clamp(0, GRID as isize - 1) as usize;
                    if t >= start {
                        for c in col..col + 6 {
                            grids[t * GRID * GRID + row * GRID + c] = 170;
                        }
                    }
                    labels[t] = t >= start && row < 8;
                }
                Sequence { grids, state_action: vec![0.0; frames * STATE_ACTION], labels }
            })
            .collect()
    }

    #[test]
    fn it_learns_to_see_a_push_coming_and_training_repeats_exactly() {
        let (train_set, validation) = (approaching(16, 1), approaching(4, 2));
        let settings = AnticipationSettings {
            epochs: 8,
            batch: 2,
            hidden: 16,
            learning_rate: 3e-3,
            ..AnticipationSettings::default()
        };
        let (model, scores) = train(&train_set, &validation, &settings, |_, _| {}).expect("trains");
        let best = scores.iter().copied().fold(f64::MIN, f64::max);
        assert!(best > 0.5, "MCC on validation {scores:?}");
        let (again, _) = train(&train_set, &validation, &settings, |_, _| {}).expect("trains");
        assert_eq!(
            model.probabilities(&validation[0]).expect("runs"),
            again.probabilities(&validation[0]).expect("runs")
        );

        // streaming frame by frame gives what the whole sequence gives
        let whole = model.probabilities(&validation[0]).expect("runs");
        let mut memory = model.memory().expect("memory");
        for (t, expected) in whole.iter().enumerate() {
            let grid = &validation[0].grids[t * GRID * GRID..(t + 1) * GRID * GRID];
            let sa = &validation[0].state_action[t * STATE_ACTION..(t + 1) * STATE_ACTION];
            let p = model.step(&mut memory, grid, sa).expect("steps");
            for k in 0..HORIZON {
                assert!((p[k] - expected[k]).abs() < 1e-4, "frame {t}: {p:?} against {expected:?}");
            }
        }

        // written and read back, the same model
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join("contact.safetensors");
        model.save(&path).expect("saves");
        let read = AnticipationModel::load_bytes(&std::fs::read(&path).expect("reads")).expect("loads");
        assert_eq!(read.probabilities(&validation[0]).expect("runs"), whole);
        assert!(AnticipationModel::load_bytes(b"not a model").is_err());
    }

    #[test]
    fn every_variant_gives_ten_chances_a_frame() {
        let sequences = approaching(2, 3);
        for (cell, grid, state_action) in
            [(Cell::Gru, GridInput::Depth, true), (Cell::Lstm, GridInput::Occupancy, false)]
        {
            let settings = AnticipationSettings {
                cell,
                grid,
                state_action,
                epochs: 1,
                hidden: 8,
                ..AnticipationSettings::default()
            };
            let (model, _) = train(&sequences, &sequences, &settings, |_, _| {}).expect("trains");
            let p = model.probabilities(&sequences[0]).expect("runs");
            assert_eq!(p.len(), sequences[0].len(), "{cell:?}");
            let mut memory = model.memory().expect("memory");
            let first =
                model.step(&mut memory, &sequences[0].grids[..GRID * GRID], &sequences[0].state_action[..STATE_ACTION]);
            assert!((first.expect("steps")[0] - p[0][0]).abs() < 1e-4, "{cell:?}");
        }
    }

    #[test]
    fn mcc_is_one_for_perfect_and_zero_for_constant_answers() {
        let mut perfect = Counts::default();
        let mut constant = Counts::default();
        for i in 0..100 {
            let y = i % 7 == 0;
            perfect.add(y, y);
            constant.add(false, y);
        }
        assert!((perfect.mcc() - 1.0).abs() < 1e-12);
        assert_eq!(constant.mcc(), 0.0);
        assert_eq!(constant.recall(), 0.0);
        assert_eq!((perfect.labelled(), perfect.total()), (15, 100));
    }
}
