//! `arbor eval contact`: the anticipation network on the study's three held-out
//! participants, in the original's format.
//!
//! The table counts, per horizon, the frames the labeller labels pushed (true+), those the
//! network predicts (pred+, at p ≥ 0.5), precision, recall and MCC — against the
//! self-supervised labels, as the original's Table II. Beside it, against the simulator's
//! truth (an evaluator's right): how the labels themselves compare with the true contacts;
//! per participant, the share of contacts for which all ten predictors fired ahead of time
//! (predictor k at the frame k before the contact began) and the share anticipated at
//! least 0.5 s ahead (any predictor, five frames before); and the share of feints that
//! raised the risk.

use skills::contact::anticipation::{self, AnticipationError, AnticipationModel, Counts, Sequence, HORIZON};
use skills::contact::dynamics::DynamicsError;
use skills::contact::labels::{LabelScore, Labeller};

use crate::commands::train_contact::{self, GRACE};
use crate::contact_data::{self, Approach, Split, StudyError, StudyOptions, FRAME_HZ};

/// A prediction counts as positive from this probability: the original's.
pub const POSITIVE: f32 = 0.5;
/// How far ahead a touch must be foreseen to count as anticipated, frames (0.5 s).
pub const AHEAD: usize = 5;

#[derive(Debug, thiserror::Error)]
pub enum ContactEvalError {
    #[error("cannot generate the study: {0}")]
    Study(#[from] StudyError),
    #[error("the labeller failed: {0}")]
    Dynamics(#[from] DynamicsError),
    #[error("the network failed: {0}")]
    Anticipation(#[from] AnticipationError),
}

/// One held-out participant's contacts.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Participant {
    pub participant: usize,
    pub contacts: usize,
    /// Contacts every predictor saw coming: predictor k fired k frames before.
    pub all_ten: usize,
    /// Contacts the risk (the largest of the ten) foresaw at least [`AHEAD`] frames before.
    pub ahead: usize,
    pub feints: usize,
    /// Feints during which the risk passed [`POSITIVE`].
    pub feints_alarmed: usize,
}

/// One approach's predictions, for the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub participant: usize,
    pub probabilities: Vec<[f32; HORIZON]>,
    pub labels: Vec<bool>,
    pub truth: Vec<bool>,
}

/// What the evaluation measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactReport {
    pub seed: u64,
    pub approaches: usize,
    pub horizons: [Counts; HORIZON],
    pub labels: LabelScore,
    pub participants: Vec<Participant>,
    /// Each ablation's counts over all horizons and at t+1, on the same frames.
    pub ablations: Vec<(String, Counts, Counts)>,
    /// The first touch approach, for a picture of the ten predictors.
    pub example: Option<Trace>,
}

/// The held-out participants' approaches, labelled, as sequences with their truth.
pub struct HeldOut {
    pub approaches: Vec<Approach>,
    pub sequences: Vec<Sequence>,
    pub step_labels: Vec<Vec<bool>>,
}

/// Generates and labels the held-out participants' approaches.
pub fn held_out(labeller: &Labeller, options: &StudyOptions) -> Result<HeldOut, ContactEvalError> {
    let approaches = contact_data::approaches(options, &contact_data::participants_of(Split::Test), |_| {})?;
    let mut sequences = Vec::with_capacity(approaches.len());
    let mut step_labels = Vec::with_capacity(approaches.len());
    for approach in &approaches {
        let (sequence, labels) = train_contact::labelled(labeller, approach, options.seed)?;
        sequences.push(sequence);
        step_labels.push(labels);
    }
    Ok(HeldOut { approaches, sequences, step_labels })
}

/// Measures `model` on `held`.
pub fn evaluate(
    model: &AnticipationModel,
    held: &HeldOut,
    options: &StudyOptions,
) -> Result<ContactReport, ContactEvalError> {
    let mut horizons = [Counts::default(); HORIZON];
    let mut labels = LabelScore::default();
    let mut participants: Vec<Participant> = Vec::new();
    let mut example = None;
    for ((approach, sequence), step_labels) in held.approaches.iter().zip(&held.sequences).zip(&held.step_labels) {
        labels.add(step_labels, &contact_data::step_truth(approach), GRACE);
        let p = model.probabilities(sequence)?;
        for (t, row) in p.iter().enumerate() {
            for (k, count) in horizons.iter_mut().enumerate() {
                if let Some(y) = sequence.target(t, k + 1) {
                    count.add(row[k] >= POSITIVE, y);
                }
            }
        }
        let truth = contact_data::frame_truth(approach);
        let index = match participants.iter().position(|q| q.participant == approach.participant) {
            Some(index) => index,
            None => {
                participants.push(Participant { participant: approach.participant, ..Participant::default() });
                participants.len() - 1
            }
        };
        let who = &mut participants[index];
        let risk = |t: usize| p[t].iter().copied().fold(0.0f32, f32::max);
        if approach.feint {
            who.feints += 1;
            who.feints_alarmed += usize::from((0..p.len()).any(|t| risk(t) >= POSITIVE));
        }
        for c in onsets(&truth) {
            who.contacts += 1;
            who.all_ten += usize::from((1..=HORIZON).all(|k| c >= k && p[c - k][k - 1] >= POSITIVE));
            who.ahead += usize::from(c >= AHEAD && risk(c - AHEAD) >= POSITIVE);
        }
        if example.is_none() && !approach.feint {
            example = Some(Trace {
                participant: approach.participant,
                probabilities: p.clone(),
                labels: sequence.labels.clone(),
                truth,
            });
        }
    }
    Ok(ContactReport {
        seed: options.seed,
        approaches: held.approaches.len(),
        horizons,
        labels,
        participants,
        ablations: Vec::new(),
        example,
    })
}

/// The frames where a contact begins.
fn onsets(truth: &[bool]) -> Vec<usize> {
    (0..truth.len()).filter(|&t| truth[t] && (t == 0 || !truth[t - 1])).collect()
}

impl ContactReport {
    pub fn all(&self) -> Counts {
        anticipation::all_horizons(&self.horizons)
    }

    /// The report as printed.
    pub fn render(&self) -> String {
        let mut out = format!(
            "anticipate_contact on the study's held-out participants (seed {}, {} approaches, {} frames at {FRAME_HZ} Hz)\n",
            self.seed,
            self.approaches,
            self.horizons[0].total()
        );
        out.push_str(&format!("labels against the truth: {}\n\n", train_contact::render_label_score(&self.labels)));
        out.push_str("| horizon | true+ | pred+ | precision | recall | MCC |\n|---|---:|---:|---:|---:|---:|\n");
        let row = |name: String, c: &Counts| {
            format!(
                "| {name} | {} | {} | {:.3} | {:.3} | {:.3} |\n",
                c.labelled(),
                c.predicted(),
                c.precision(),
                c.recall(),
                c.mcc()
            )
        };
        for (k, counts) in self.horizons.iter().enumerate() {
            out.push_str(&row(format!("t+{}", k + 1), counts));
        }
        out.push_str(&row("ALL".into(), &self.all()));
        out.push_str(&format!(
            "\n| participant | contacts | all ten fired ahead | foreseen ≥ {:.1} s ahead | feints | feints that raised the risk |\n|---|---:|---:|---:|---:|---:|\n",
            AHEAD as f64 / FRAME_HZ
        ));
        let share =
            |a: usize, b: usize| if b == 0 { "-".to_owned() } else { format!("{:.0} %", 100.0 * a as f64 / b as f64) };
        for p in &self.participants {
            out.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                p.participant,
                p.contacts,
                share(p.all_ten, p.contacts),
                share(p.ahead, p.contacts),
                p.feints,
                share(p.feints_alarmed, p.feints)
            ));
        }
        if !self.ablations.is_empty() {
            out.push_str("\n| network | MCC, all horizons | MCC at t+1 |\n|---|---:|---:|\n");
            for (name, all, first) in &self.ablations {
                out.push_str(&format!("| {name} | {:.3} | {:.3} |\n", all.mcc(), first.mcc()));
            }
        }
        out.push_str(&format!(
            "\nmcc_all: {:.3} mcc_t1: {:.3} ({} steps)\n",
            self.all().mcc(),
            self.horizons[0].mcc(),
            self.horizons[0].total()
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_begins_where_the_truth_turns_on() {
        assert_eq!(onsets(&[false, true, true, false, true]), vec![1, 4]);
        assert_eq!(onsets(&[true, false]), vec![0]);
        assert!(onsets(&[]).is_empty());
    }
}
