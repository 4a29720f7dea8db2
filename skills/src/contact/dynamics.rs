//! The arm's deep dynamics model: from its state and action now to its state next, with
//! dropout kept on when predicting, so that many passes give a mean and a spread.
//!
//! The original's model: an MLP with dropout, trained on motor babbling with nobody near,
//! and T stochastic forward passes (Monte Carlo dropout) at prediction time. Where the
//! sensed next state departs from the passes' mean by more than their spread explains, the
//! arm was pushed ([`Prediction::surprise`]). Inputs and the state's change are
//! standardised with the training set's means and spreads; the network predicts the
//! change. Every weight, batch order and dropout mask comes from a seeded `rand_pcg`
//! generator, so training and prediction repeat exactly (candle's own dropout draws from a
//! generator that cannot be seeded).

use std::collections::HashMap;

use candle_core::{DType, Device, Module, Tensor};
use candle_nn::{AdamW, Linear, Optimizer, ParamsAdamW, VarBuilder, VarMap};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::training;

/// Why a model was not trained or run.
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    #[error("{0}")]
    Candle(#[from] candle_core::Error),
    #[error("no transitions to train on")]
    NoData,
    #[error("a transition has {found} numbers where {expected} were expected")]
    Shape { expected: usize, found: usize },
    #[error("not a dynamics model: {0}")]
    Format(String),
}

/// Transitions `(state, action) → next state`, row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Transitions {
    pub state_size: usize,
    pub action_size: usize,
    /// `state ++ action` per row.
    pub inputs: Vec<f32>,
    /// The next state per row.
    pub next: Vec<f32>,
}

impl Transitions {
    pub fn new(state_size: usize, action_size: usize) -> Transitions {
        Transitions { state_size, action_size, inputs: Vec::new(), next: Vec::new() }
    }

    pub fn len(&self) -> usize {
        self.next.len() / self.state_size.max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.next.is_empty()
    }

    pub fn push(&mut self, state: &[f32], action: &[f32], next: &[f32]) -> Result<(), DynamicsError> {
        for (part, size) in [(state, self.state_size), (action, self.action_size), (next, self.state_size)] {
            if part.len() != size {
                return Err(DynamicsError::Shape { expected: size, found: part.len() });
            }
        }
        self.inputs.extend_from_slice(state);
        self.inputs.extend_from_slice(action);
        self.next.extend_from_slice(next);
        Ok(())
    }

    fn input_size(&self) -> usize {
        self.state_size + self.action_size
    }

    fn state(&self, row: usize) -> &[f32] {
        &self.inputs[row * self.input_size()..row * self.input_size() + self.state_size]
    }

    fn change(&self, row: usize) -> impl Iterator<Item = f32> + '_ {
        let next = &self.next[row * self.state_size..(row + 1) * self.state_size];
        next.iter().zip(self.state(row)).map(|(n, s)| n - s)
    }
}

/// How the model is trained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DynamicsSettings {
    pub hidden: usize,
    /// The chance a hidden unit is dropped, in training and in each prediction pass.
    pub dropout: f64,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
}

impl Default for DynamicsSettings {
    fn default() -> DynamicsSettings {
        DynamicsSettings { hidden: 128, dropout: 0.1, epochs: 30, batch: 256, learning_rate: 1e-3, seed: 1 }
    }
}

/// Means and spreads to standardise with.
#[derive(Debug, Clone, PartialEq)]
struct Scale {
    mean: Vec<f32>,
    spread: Vec<f32>,
}

impl Scale {
    fn of(columns: usize, rows: usize, value: impl Fn(usize, usize) -> f32) -> Scale {
        let n = rows.max(1) as f64;
        let mean: Vec<f64> = (0..columns).map(|c| (0..rows).map(|r| f64::from(value(r, c))).sum::<f64>() / n).collect();
        let spread = (0..columns)
            .map(|c| {
                let var = (0..rows).map(|r| (f64::from(value(r, c)) - mean[c]).powi(2)).sum::<f64>() / n;
                // a column that never changes is left as it is
                if var > 1e-12 {
                    var.sqrt() as f32
                } else {
                    1.0
                }
            })
            .collect();
        Scale { mean: mean.iter().map(|m| *m as f32).collect(), spread }
    }
}

/// The trained network and the scales it reads and writes in.
pub struct DynamicsModel {
    layers: [Linear; 3],
    dropout: f64,
    inputs: Scale,
    change: Scale,
    state_size: usize,
    action_size: usize,
}

/// What the passes predicted for one transition: the next state's mean and variance.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub mean: Vec<f32>,
    pub variance: Vec<f32>,
}

impl Prediction {
    /// How far `sensed` is from the prediction for the spread the passes show: the sum over
    /// the state of `(sensed − mean)² / (variance + floor)`, `floor` the variance of the
    /// sensors' own noise (which the passes do not see), per number.
    pub fn surprise(&self, sensed: &[f32], floor: &[f32]) -> f64 {
        sensed
            .iter()
            .zip(&self.mean)
            .zip(&self.variance)
            .zip(floor)
            .map(|(((s, m), v), f)| f64::from((s - m).powi(2)) / f64::from(v + f).max(1e-12))
            .sum()
    }
}

impl DynamicsModel {
    fn build(varmap: &VarMap, input: usize, hidden: usize, output: usize) -> Result<[Linear; 3], DynamicsError> {
        let vb = VarBuilder::from_varmap(varmap, DType::F32, &Device::Cpu);
        Ok([
            candle_nn::linear(input, hidden, vb.pp("in"))?,
            candle_nn::linear(hidden, hidden, vb.pp("hidden"))?,
            candle_nn::linear(hidden, output, vb.pp("out"))?,
        ])
    }

    /// The standardised change for standardised `x`, hidden units dropped by masks from
    /// `rng` when given.
    fn forward(&self, x: &Tensor, rng: Option<&mut Pcg64Mcg>) -> Result<Tensor, DynamicsError> {
        let mut rng = rng;
        let mut h = x.clone();
        for (i, layer) in self.layers.iter().enumerate() {
            h = layer.forward(&h)?;
            if i + 1 < self.layers.len() {
                h = h.relu()?;
                if let Some(rng) = rng.as_deref_mut() {
                    h = h.mul(&mask(h.dims(), self.dropout, rng)?)?;
                }
            }
        }
        Ok(h)
    }

    fn standardised(&self, rows: &[&[f32]]) -> Result<Tensor, DynamicsError> {
        let size = self.state_size + self.action_size;
        let mut x = Vec::with_capacity(rows.len() * size);
        for row in rows {
            if row.len() != size {
                return Err(DynamicsError::Shape { expected: size, found: row.len() });
            }
            x.extend(row.iter().enumerate().map(|(c, v)| (v - self.inputs.mean[c]) / self.inputs.spread[c]));
        }
        Ok(Tensor::from_vec(x, (rows.len(), size), &Device::Cpu)?)
    }

    /// The next state predicted by `passes` stochastic passes for each `(state ++ action)`
    /// row, the masks drawn from `seed`.
    pub fn predict(&self, rows: &[&[f32]], passes: usize, seed: u64) -> Result<Vec<Prediction>, DynamicsError> {
        let passes = passes.max(1);
        let x = self.standardised(rows)?;
        // all passes in one batch: each row repeated, each copy with its own masks
        let repeated = x.repeat((passes, 1))?;
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let out = self.forward(&repeated, Some(&mut rng))?.to_vec2::<f32>()?;
        let n = self.state_size;
        let mut predictions = Vec::with_capacity(rows.len());
        for (r, row) in rows.iter().enumerate() {
            let mut mean = vec![0.0f64; n];
            let mut square = vec![0.0f64; n];
            for pass in 0..passes {
                for (c, z) in out[pass * rows.len() + r].iter().enumerate() {
                    let next = f64::from(row[c]) + f64::from(z * self.change.spread[c] + self.change.mean[c]);
                    mean[c] += next;
                    square[c] += next * next;
                }
            }
            let k = passes as f64;
            predictions.push(Prediction {
                mean: mean.iter().map(|m| (m / k) as f32).collect(),
                variance: mean.iter().zip(&square).map(|(m, s)| ((s / k - (m / k).powi(2)).max(0.0)) as f32).collect(),
            });
        }
        Ok(predictions)
    }

    /// The numbers of the state it predicts.
    pub fn state_size(&self) -> usize {
        self.state_size
    }

    /// The weights, the scales and the shape, for a safetensors file, under `prefix`.
    pub fn tensors(&self, prefix: &str) -> Result<HashMap<String, Tensor>, DynamicsError> {
        let mut out = HashMap::new();
        for (name, layer) in ["in", "hidden", "out"].iter().zip(&self.layers) {
            out.insert(format!("{prefix}{name}.weight"), layer.weight().clone());
            if let Some(bias) = layer.bias() {
                out.insert(format!("{prefix}{name}.bias"), bias.clone());
            }
        }
        let cpu = &Device::Cpu;
        for (name, values) in [
            ("inputs.mean", &self.inputs.mean),
            ("inputs.spread", &self.inputs.spread),
            ("change.mean", &self.change.mean),
            ("change.spread", &self.change.spread),
        ] {
            out.insert(format!("{prefix}{name}"), Tensor::new(values.as_slice(), cpu)?);
        }
        let shape = [self.state_size as f32, self.action_size as f32, self.dropout as f32];
        out.insert(format!("{prefix}shape"), Tensor::new(&shape, cpu)?);
        Ok(out)
    }

    /// A model from [`DynamicsModel::tensors`]' names under `prefix`.
    pub fn from_tensors(tensors: &HashMap<String, Tensor>, prefix: &str) -> Result<DynamicsModel, DynamicsError> {
        let get = |name: &str| {
            tensors.get(&format!("{prefix}{name}")).ok_or_else(|| DynamicsError::Format(format!("no `{prefix}{name}`")))
        };
        let shape = get("shape")?.to_vec1::<f32>()?;
        let [state, action, dropout] = shape.as_slice() else {
            return Err(DynamicsError::Format("a shape of the wrong size".into()));
        };
        let (state_size, action_size) = (*state as usize, *action as usize);
        let layer = |name: &str| -> Result<Linear, DynamicsError> {
            Ok(Linear::new(get(&format!("{name}.weight"))?.clone(), Some(get(&format!("{name}.bias"))?.clone())))
        };
        let layers = [layer("in")?, layer("hidden")?, layer("out")?];
        let scale = |name: &str, size: usize| -> Result<Vec<f32>, DynamicsError> {
            let values = get(name)?.to_vec1::<f32>()?;
            if values.len() == size {
                Ok(values)
            } else {
                Err(DynamicsError::Format(format!("`{name}` has {} numbers, not {size}", values.len())))
            }
        };
        let input = state_size + action_size;
        let (first, last) = (layers[0].weight().dims(), layers[2].weight().dims());
        if first.get(1) != Some(&input) || last.first() != Some(&state_size) {
            return Err(DynamicsError::Format("layers that do not fit the shape".into()));
        }
        Ok(DynamicsModel {
            layers,
            dropout: f64::from(*dropout),
            inputs: Scale { mean: scale("inputs.mean", input)?, spread: scale("inputs.spread", input)? },
            change: Scale { mean: scale("change.mean", state_size)?, spread: scale("change.spread", state_size)? },
            state_size,
            action_size,
        })
    }

    /// The mean squared error of the standardised change over `data`, without dropout.
    pub fn error(&self, data: &Transitions) -> Result<f64, DynamicsError> {
        if data.is_empty() {
            return Ok(0.0);
        }
        let rows: Vec<usize> = (0..data.len()).collect();
        let (x, y) = self.batch(data, &rows)?;
        Ok(f64::from((self.forward(&x, None)? - y)?.sqr()?.mean_all()?.to_scalar::<f32>()?))
    }

    fn batch(&self, data: &Transitions, rows: &[usize]) -> Result<(Tensor, Tensor), DynamicsError> {
        let size = data.input_size();
        let inputs: Vec<&[f32]> = rows.iter().map(|&r| &data.inputs[r * size..(r + 1) * size]).collect();
        let x = self.standardised(&inputs)?;
        let mut y = Vec::with_capacity(rows.len() * data.state_size);
        for &r in rows {
            y.extend(data.change(r).enumerate().map(|(c, d)| (d - self.change.mean[c]) / self.change.spread[c]));
        }
        Ok((x, Tensor::from_vec(y, (rows.len(), data.state_size), &Device::Cpu)?))
    }
}

/// Inverted-dropout masks: each unit kept with probability `1 − p` and scaled by `1 / (1 − p)`.
fn mask(dims: &[usize], p: f64, rng: &mut Pcg64Mcg) -> Result<Tensor, DynamicsError> {
    let count = dims.iter().product();
    let keep = (1.0 - p).max(1e-6);
    let values: Vec<f32> =
        (0..count).map(|_| if rng.random::<f64>() < keep { (1.0 / keep) as f32 } else { 0.0 }).collect();
    Ok(Tensor::from_vec(values, dims, &Device::Cpu)?)
}

/// Trains a model on `train`, keeping the weights of the epoch with the lowest error on
/// `validation`; the validation error after each epoch.
pub fn train(
    train: &Transitions,
    validation: &Transitions,
    settings: &DynamicsSettings,
) -> Result<(DynamicsModel, Vec<f64>), DynamicsError> {
    if train.is_empty() {
        return Err(DynamicsError::NoData);
    }
    let (n, size) = (train.len(), train.input_size());
    let varmap = VarMap::new();
    let layers = DynamicsModel::build(&varmap, size, settings.hidden, train.state_size)?;
    let mut rng = Pcg64Mcg::seed_from_u64(settings.seed);
    // weights in PyTorch's default range, ±1/√fan_in, from the seeded generator
    training::init_uniform(&varmap, &mut rng, &[], settings.hidden)?;
    let model = DynamicsModel {
        layers,
        dropout: settings.dropout,
        inputs: Scale::of(size, n, |r, c| train.inputs[r * size + c]),
        change: {
            let changes: Vec<Vec<f32>> = (0..n).map(|r| train.change(r).collect()).collect();
            Scale::of(train.state_size, n, |r, c| changes[r][c])
        },
        state_size: train.state_size,
        action_size: train.action_size,
    };
    let params = ParamsAdamW { lr: settings.learning_rate, weight_decay: 0.0, ..ParamsAdamW::default() };
    let mut optimiser = AdamW::new(varmap.all_vars(), params)?;
    let mut order: Vec<usize> = (0..n).collect();
    let mut errors = Vec::with_capacity(settings.epochs);
    let mut kept = None;
    for _ in 0..settings.epochs {
        training::shuffle(&mut order, &mut rng);
        for rows in order.chunks(settings.batch.max(1)) {
            let (x, y) = model.batch(train, rows)?;
            let loss = (model.forward(&x, Some(&mut rng))? - y)?.sqr()?.mean_all()?;
            optimiser.backward_step(&loss)?;
        }
        let error = model.error(validation)?;
        if errors.iter().all(|&e| error < e) {
            kept = Some(training::snapshot(&varmap)?);
        }
        errors.push(error);
    }
    if let Some(weights) = kept {
        training::restore(&varmap, &weights)?;
    }
    Ok((model, errors))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped point driven by its action: x' = x + 0.1 v, v' = 0.9 v + 0.5 a, and noise.
    fn system(rows: usize, seed: u64, reach: f32) -> Transitions {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut data = Transitions::new(2, 1);
        for _ in 0..rows {
            let (x, v, a) =
                (rng.random_range(-reach..reach), rng.random_range(-reach..reach), rng.random_range(-1.0..1.0));
            let noise = rng.random_range(-0.002..0.002);
            data.push(&[x, v], &[a], &[x + 0.1 * v + noise, 0.9 * v + 0.5 * a + noise]).expect("sizes");
        }
        data
    }

    fn settings() -> DynamicsSettings {
        DynamicsSettings { hidden: 32, epochs: 15, batch: 64, learning_rate: 3e-3, ..DynamicsSettings::default() }
    }

    #[test]
    fn it_learns_a_system_and_training_repeats_exactly() {
        let (train_set, validation) = (system(2000, 1, 1.0), system(300, 2, 1.0));
        let (model, errors) = train(&train_set, &validation, &settings()).expect("trains");
        let best = errors.iter().copied().fold(f64::MAX, f64::min);
        // standardised: predicting the mean change scores 1
        assert!(best < 0.05, "{errors:?}");
        assert_eq!(model.error(&validation).expect("runs"), best, "the best epoch's weights are kept");
        let row: Vec<f32> = vec![0.5, -0.2, 0.8];
        let p = model.predict(&[&row], 30, 9).expect("runs");
        assert!((p[0].mean[0] - (0.5 - 0.02)).abs() < 0.05 && (p[0].mean[1] - (-0.18 + 0.4)).abs() < 0.05, "{p:?}");
        let (again, _) = train(&train_set, &validation, &settings()).expect("trains");
        assert_eq!(again.predict(&[&row], 30, 9).expect("runs"), p);
        // through a labeller's file and back, the same predictions
        let labeller = crate::contact::labels::Labeller { model, floor: vec![1e-4, 1e-4], threshold: 12.5 };
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join("labeller.safetensors");
        labeller.save(&path).expect("saves");
        let read = crate::contact::labels::Labeller::load_bytes(&std::fs::read(&path).expect("reads")).expect("loads");
        assert_eq!((read.floor.clone(), read.threshold), (labeller.floor.clone(), 12.5));
        assert_eq!(read.model.predict(&[&row], 30, 9).expect("runs"), p);
        assert!(crate::contact::labels::Labeller::load_bytes(b"no model").is_err());
    }

    #[test]
    fn the_passes_spread_wider_far_from_the_training_data_and_a_push_is_a_surprise() {
        let (train_set, validation) = (system(2000, 1, 1.0), system(300, 2, 1.0));
        let (model, _) = train(&train_set, &validation, &settings()).expect("trains");
        let (near, far): (Vec<f32>, Vec<f32>) = (vec![0.2, 0.1, 0.0], vec![6.0, -5.0, 0.0]);
        let p = model.predict(&[&near, &far], 50, 3).expect("runs");
        let spread = |p: &Prediction| p.variance.iter().sum::<f32>();
        assert!(spread(&p[1]) > 4.0 * spread(&p[0]), "{p:?}");
        // what the system does from `near`, and the same pushed
        let floor = [4e-6f32, 4e-6];
        let expected = [0.2 + 0.01, 0.09];
        let pushed = [0.2 + 0.01, 0.09 - 0.3];
        assert!(p[0].surprise(&pushed, &floor) > 20.0 * p[0].surprise(&expected, &floor).max(1.0), "{p:?}");
    }

    #[test]
    fn rows_of_the_wrong_size_are_refused() {
        let mut data = Transitions::new(2, 1);
        assert!(matches!(data.push(&[0.0], &[0.0], &[0.0, 0.0]), Err(DynamicsError::Shape { expected: 2, found: 1 })));
        assert!(matches!(train(&data, &data, &settings()), Err(DynamicsError::NoData)));
    }
}
