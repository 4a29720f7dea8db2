//! How far an intent model's confidence can be trusted, and what the `unknown` threshold
//! trades: a reliability table with its expected calibration error, and an
//! accuracy–coverage curve over thresholds, as `arbor eval intents --calibration` and
//! `arbor train intent` print them. A tree author reads them to pick the confidence below
//! which a mission asks again (`classify_intent(text, min_confidence: …)`).

use std::fmt::Write as _;

use super::Intent;
use crate::dialogue::intent_data::{Example, UNKNOWN};

/// The reliability table's bins: confidences 0–0.1, 0.1–0.2, …, 0.9–1.
pub const BINS: usize = 10;

/// The thresholds of the accuracy–coverage curve, besides the model's own.
pub const THRESHOLDS: [f32; 10] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

/// One bin of the reliability table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bin {
    pub sentences: usize,
    pub mean_confidence: f64,
    pub accuracy: f64,
}

/// The answers at one threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub threshold: f32,
    /// The share of all sentences answered with an intent (not `unknown`).
    pub coverage: f64,
    /// The share of those answers that are right.
    pub answered_accuracy: Option<f64>,
    pub in_scope_accuracy: Option<f64>,
    pub unknown_recall: Option<f64>,
    /// Right answers, `unknown` included, of all sentences.
    pub accuracy: f64,
}

/// Calibration figures of one model on labelled sentences.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// [`BINS`] bins, empty ones with no sentences.
    pub bins: Vec<Bin>,
    /// The expected calibration error: the bins' gaps between confidence and accuracy,
    /// weighted by how many sentences each holds.
    pub expected_error: f64,
    /// The curve at each of [`THRESHOLDS`] and at the model's threshold, in order.
    pub curve: Vec<Point>,
    pub model_threshold: f32,
}

fn share(part: usize, all: usize) -> Option<f64> {
    (all > 0).then(|| part as f64 / all as f64)
}

/// The answers at `threshold`.
fn point(examples: &[Example], probabilities: &[Vec<f32>], threshold: f32) -> Point {
    let (mut answered, mut answered_right, mut in_scope, mut in_scope_right, mut unknown, mut unknown_right) =
        (0, 0, 0, 0, 0, 0);
    for (example, row) in examples.iter().zip(probabilities) {
        let intent = Intent::decide(row, threshold);
        let right = intent.label == example.label;
        if intent.label != UNKNOWN {
            answered += 1;
            answered_right += usize::from(right);
        }
        if example.label == UNKNOWN {
            unknown += 1;
            unknown_right += usize::from(right);
        } else {
            in_scope += 1;
            in_scope_right += usize::from(right);
        }
    }
    let all = examples.len().min(probabilities.len());
    Point {
        threshold,
        coverage: share(answered, all).unwrap_or(0.0),
        answered_accuracy: share(answered_right, answered),
        in_scope_accuracy: share(in_scope_right, in_scope),
        unknown_recall: share(unknown_right, unknown),
        accuracy: share(in_scope_right + unknown_right, all).unwrap_or(0.0),
    }
}

impl Calibration {
    /// The figures for `probabilities` (one row per example, as
    /// [`IntentModel::probabilities`](super::IntentModel::probabilities) gives them) at
    /// the model's `threshold`.
    pub fn new(examples: &[Example], probabilities: &[Vec<f32>], threshold: f32) -> Calibration {
        let mut counts = vec![(0usize, 0.0f64, 0usize); BINS];
        for (example, row) in examples.iter().zip(probabilities) {
            let intent = Intent::decide(row, threshold);
            let confidence = f64::from(intent.confidence);
            // a confidence of exactly 1 belongs to the top bin
            let bin = ((confidence * BINS as f64) as usize).min(BINS - 1);
            counts[bin].0 += 1;
            counts[bin].1 += confidence;
            counts[bin].2 += usize::from(intent.label == example.label);
        }
        let total: usize = counts.iter().map(|c| c.0).sum();
        let bins: Vec<Bin> = counts
            .iter()
            .map(|&(n, confidence, right)| Bin {
                sentences: n,
                mean_confidence: share(1, n).map_or(0.0, |one| confidence * one),
                accuracy: share(right, n).unwrap_or(0.0),
            })
            .collect();
        let expected_error = bins
            .iter()
            .map(|b| share(b.sentences, total).unwrap_or(0.0) * (b.mean_confidence - b.accuracy).abs())
            .sum();
        let mut thresholds = THRESHOLDS.to_vec();
        thresholds.push(threshold);
        thresholds.sort_by(f32::total_cmp);
        thresholds.dedup();
        let curve = thresholds.into_iter().map(|t| point(examples, probabilities, t)).collect();
        Calibration { bins, expected_error, curve, model_threshold: threshold }
    }

    /// Both tables, as `arbor eval intents --calibration` prints them.
    pub fn render(&self) -> String {
        let figure = |x: Option<f64>| x.map_or_else(|| "    -".to_owned(), |x| format!("{x:.3}"));
        let mut out = String::from("reliability (the decided label's confidence):\n");
        let _ = writeln!(out, "  confidence  sentences  mean confidence  accuracy");
        for (at, bin) in self.bins.iter().enumerate() {
            let (low, high) = (at as f64 / BINS as f64, (at + 1) as f64 / BINS as f64);
            let (mean, accuracy) = match bin.sentences {
                0 => ("    -".to_owned(), "    -".to_owned()),
                _ => (format!("{:.3}", bin.mean_confidence), format!("{:.3}", bin.accuracy)),
            };
            let _ = writeln!(out, "  {low:.1}–{high:.1}     {:>9}  {mean:>15}  {accuracy:>8}", bin.sentences);
        }
        let _ = writeln!(out, "expected calibration error: {:.3}", self.expected_error);
        let _ = writeln!(out, "\naccuracy against coverage (unknown below the threshold):");
        let _ = writeln!(out, "  threshold  answered  right when answered  in-scope  unknown recall  accuracy");
        for p in &self.curve {
            let mark = if p.threshold == self.model_threshold { " (the model's)" } else { "" };
            let _ = writeln!(
                out,
                "  {:>9.3}  {:>8.3}  {:>19}  {:>8}  {:>14}  {:>8.3}{mark}",
                p.threshold,
                p.coverage,
                figure(p.answered_accuracy),
                figure(p.in_scope_accuracy),
                figure(p.unknown_recall),
                p.accuracy
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dialogue::intent_data::INTENTS;

    /// The intents, and `unknown` after them.
    const CLASSES: usize = INTENTS.len() + 1;

    fn example(label: &str) -> Example {
        Example { text: String::new(), label: label.to_owned() }
    }

    fn row(intent: usize, p: f32) -> Vec<f32> {
        let mut row = vec![(1.0 - p) / (CLASSES - 1) as f32; CLASSES];
        row[intent] = p;
        row
    }

    #[test]
    fn a_model_right_as_often_as_it_is_sure_has_no_calibration_error() {
        // ten answers at 0.95 confidence, nine right: 0.05 apart
        let mut examples = Vec::new();
        let mut rows = Vec::new();
        for i in 0..10 {
            examples.push(example(if i < 9 { "greeting" } else { "goodbye" }));
            rows.push(row(0, 0.95));
        }
        let c = Calibration::new(&examples, &rows, 0.5);
        assert_eq!(c.bins[9].sentences, 10);
        assert!((c.bins[9].accuracy - 0.9).abs() < 1e-9);
        assert!((c.expected_error - 0.05).abs() < 1e-6, "{}", c.expected_error);
        // overconfident: the same answers all wrong
        let wrong: Vec<Example> = (0..10).map(|_| example("tour")).collect();
        assert!((Calibration::new(&wrong, &rows, 0.5).expected_error - 0.95).abs() < 1e-6);
    }

    #[test]
    fn a_higher_threshold_answers_less_and_finds_more_unknowns() {
        let examples = [example("greeting"), example("time"), example(UNKNOWN), example(UNKNOWN)];
        let rows = [row(0, 0.9), row(4, 0.55), row(1, 0.6), row(6, 0.8)];
        let c = Calibration::new(&examples, &rows, 0.65);
        let at = |t: f32| c.curve.iter().find(|p| p.threshold == t).copied().expect("a point");
        assert_eq!(at(0.0).coverage, 0.75);
        assert_eq!(at(0.0).unknown_recall, Some(0.5));
        assert_eq!(at(0.65).coverage, 0.25);
        assert_eq!(at(0.65).unknown_recall, Some(1.0));
        assert_eq!(at(0.65).in_scope_accuracy, Some(0.5));
        assert_eq!(at(0.65).answered_accuracy, Some(1.0));
        assert!(c.render().contains("(the model's)"), "{}", c.render());
        assert_eq!(at(0.9).coverage, 0.25);
    }
}
