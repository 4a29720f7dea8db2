//! Self-supervised perturbation labels: the dynamics model's surprise at each step, the
//! threshold above which a step counts as pushed, and how such labels compare with when a
//! hand truly was on the arm.
//!
//! The score of a step is [`super::dynamics::Prediction::surprise`]: the squared
//! departure of the sensed next state from the passes' mean, per number, over the passes'
//! variance plus a floor — the variance the passes cannot show, the sensors' noise and the
//! model's own error, measured as the mean squared residual on quiet validation babbling
//! ([`residual_floor`]). The threshold is a high quantile of the scores on that quiet
//! babbling ([`quantile`]): a push is what quiet motion almost never scores.

use super::dynamics::{DynamicsError, DynamicsModel, Prediction};
use crate::confusion::share;

/// Monte Carlo passes per prediction: the original's T.
pub const PASSES: usize = 20;

/// One step's row for the model, `state ++ action`, and the state sensed after it.
pub struct Step<'a> {
    pub state: &'a [f32],
    pub action: &'a [f32],
    pub next: &'a [f32],
}

/// The passes' predictions for `steps`, in chunks so that memory stays small.
pub fn predictions(model: &DynamicsModel, steps: &[Step<'_>], seed: u64) -> Result<Vec<Prediction>, DynamicsError> {
    let rows: Vec<Vec<f32>> = steps.iter().map(|s| s.state.iter().chain(s.action).copied().collect()).collect();
    let mut out = Vec::with_capacity(rows.len());
    for (i, chunk) in rows.chunks(512).enumerate() {
        let refs: Vec<&[f32]> = chunk.iter().map(Vec::as_slice).collect();
        out.extend(model.predict(&refs, PASSES, seed.wrapping_add(i as u64))?);
    }
    Ok(out)
}

/// The variance the passes cannot see, per number of the state: the mean squared
/// difference of the sensed next state from the passes' mean over quiet steps.
pub fn residual_floor(predictions: &[Prediction], steps: &[Step<'_>]) -> Vec<f32> {
    let n = steps.first().map_or(0, |s| s.next.len());
    let mut sum = vec![0.0f64; n];
    for (p, s) in predictions.iter().zip(steps) {
        for (c, total) in sum.iter_mut().enumerate() {
            *total += f64::from((s.next[c] - p.mean[c]).powi(2));
        }
    }
    let count = predictions.len().min(steps.len()).max(1) as f64;
    sum.iter().map(|total| (total / count) as f32).collect()
}

/// Each step's surprise.
pub fn surprises(predictions: &[Prediction], steps: &[Step<'_>], floor: &[f32]) -> Vec<f64> {
    predictions.iter().zip(steps).map(|(p, s)| p.surprise(s.next, floor)).collect()
}

/// The `q` quantile of `scores` (0 for none), `q` in [0, 1].
pub fn quantile(scores: &[f64], q: f64) -> f64 {
    let mut sorted: Vec<f64> = scores.iter().copied().filter(|s| s.is_finite()).collect();
    if sorted.is_empty() {
        return 0.0;
    }
    sorted.sort_by(f64::total_cmp);
    let at = ((sorted.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    sorted[at]
}

/// The labeller: the dynamics model, the floor of its surprise and the threshold above
/// which a step is labelled pushed, shipped together in one file.
pub struct Labeller {
    pub model: DynamicsModel,
    pub floor: Vec<f32>,
    pub threshold: f64,
}

impl Labeller {
    /// Each step's surprise and whether it is labelled pushed.
    pub fn label(&self, steps: &[Step<'_>], seed: u64) -> Result<Vec<(f64, bool)>, DynamicsError> {
        let predictions = predictions(&self.model, steps, seed)?;
        Ok(surprises(&predictions, steps, &self.floor).into_iter().map(|s| (s, s > self.threshold)).collect())
    }

    pub fn save(&self, path: &std::path::Path) -> Result<(), DynamicsError> {
        let mut tensors = self.model.tensors("dynamics.")?;
        let cpu = &candle_core::Device::Cpu;
        tensors.insert("floor".into(), candle_core::Tensor::new(self.floor.as_slice(), cpu)?);
        tensors.insert("threshold".into(), candle_core::Tensor::new(&[self.threshold as f32], cpu)?);
        let bytes = safetensors::serialize(&tensors, None).map_err(candle_core::Error::from)?;
        stdx::fs::write_atomically(path, &bytes).map_err(|e| DynamicsError::Format(e.to_string()))
    }

    pub fn load_bytes(bytes: &[u8]) -> Result<Labeller, DynamicsError> {
        let tensors = candle_core::safetensors::load_buffer(bytes, &candle_core::Device::Cpu)?;
        let model = DynamicsModel::from_tensors(&tensors, "dynamics.")?;
        let get = |name: &str| tensors.get(name).ok_or_else(|| DynamicsError::Format(format!("no `{name}`")));
        let floor = get("floor")?.to_vec1::<f32>()?;
        let threshold = get("threshold")?.to_vec1::<f32>()?;
        match threshold.as_slice() {
            [threshold] if threshold.is_finite() && floor.len() == model.state_size() => {
                Ok(Labeller { model, floor, threshold: f64::from(*threshold) })
            }
            _ => Err(DynamicsError::Format("a floor or threshold of the wrong size".into())),
        }
    }
}

/// How labels compare with the truth, summed over episodes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LabelScore {
    /// Steps labelled, and those of them during a true contact (or within the grace after).
    pub labelled: usize,
    pub labelled_in_contact: usize,
    /// True contacts, and those with a label during them (or within the grace after).
    pub contacts: usize,
    pub found: usize,
    /// For each contact found: steps from its start to its first label.
    pub delays: Vec<usize>,
}

impl LabelScore {
    /// Adds one episode: `labels` and `truth` per step; a label up to `grace` steps after
    /// a contact ends still belongs to it (the push's wake in the arm's motion).
    pub fn add(&mut self, labels: &[bool], truth: &[bool], grace: usize) {
        let n = labels.len().min(truth.len());
        let mut near = vec![false; n];
        let mut start = None;
        // one step past the end closes a contact still going
        for (i, touching) in truth[..n].iter().copied().chain([false]).enumerate() {
            match (start, touching) {
                (None, true) => start = Some(i),
                (Some(first), false) => {
                    self.contacts += 1;
                    let end = (i + grace).min(n);
                    for flag in &mut near[first..end] {
                        *flag = true;
                    }
                    if let Some(at) = (first..end).find(|&j| labels[j]) {
                        self.found += 1;
                        self.delays.push(at - first);
                    }
                    start = None;
                }
                (None, false) | (Some(_), true) => {}
            }
        }
        for (label, near) in labels[..n].iter().zip(&near) {
            if *label {
                self.labelled += 1;
                self.labelled_in_contact += usize::from(*near);
            }
        }
    }

    /// The share of labelled steps that were during a contact.
    pub fn precision(&self) -> f64 {
        share((self.labelled_in_contact, self.labelled))
    }

    /// The share of contacts that got a label.
    pub fn recall(&self) -> f64 {
        share((self.found, self.contacts))
    }

    /// The median delay from a contact's start to its first label, steps.
    pub fn median_delay(&self) -> Option<usize> {
        let mut delays = self.delays.clone();
        delays.sort_unstable();
        delays.get(delays.len() / 2).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_inside_or_just_after_a_contact_finds_it() {
        let mut score = LabelScore::default();
        let truth = [false, true, true, true, false, false, false, false, true, true];
        let labels = [true, false, false, true, false, true, false, false, false, false];
        score.add(&labels, &truth, 2);
        assert_eq!((score.contacts, score.found), (2, 1));
        assert_eq!(score.delays, vec![2]);
        // the label at 0 is before any contact, the one at 5 within the grace
        assert_eq!((score.labelled, score.labelled_in_contact), (3, 2));
        assert!((score.precision() - 2.0 / 3.0).abs() < 1e-12);
        assert!((score.recall() - 0.5).abs() < 1e-12);
        assert_eq!(score.median_delay(), Some(2));
    }

    #[test]
    fn quantiles_skip_what_is_not_a_number() {
        let scores = [3.0, f64::NAN, 1.0, 2.0, 4.0, 5.0];
        assert_eq!(quantile(&scores, 0.0), 1.0);
        assert_eq!(quantile(&scores, 1.0), 5.0);
        assert_eq!(quantile(&scores, 0.5), 3.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
    }
}
