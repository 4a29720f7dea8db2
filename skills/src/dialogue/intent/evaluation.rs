//! Measuring an intent model on labelled sentences: the confusion matrix, each label's
//! precision and recall, and the accuracy, as `arbor eval intents` prints them.

use std::fmt::Write as _;

use super::Intent;
use crate::confusion::{share, Confusion};
use crate::dialogue::intent_data::{Example, INTENTS, UNKNOWN};

/// The labels in table order: the intents, then `unknown`.
fn labels() -> Vec<&'static str> {
    INTENTS.iter().copied().chain([UNKNOWN]).collect()
}

fn index_of(label: &str) -> usize {
    labels().iter().position(|l| *l == label).unwrap_or(INTENTS.len())
}

/// The counts behind every figure.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Evaluation {
    /// Truth against answer, in [`labels`] order.
    pub confusion: Confusion,
    /// The sentences the model got wrong: text, truth, prediction.
    pub mistakes: Vec<(String, &'static str, &'static str)>,
}

impl Evaluation {
    /// Compares `predicted` with the labels of `examples` (in the same order).
    pub fn new(examples: &[Example], predicted: &[Intent]) -> Evaluation {
        let mut confusion = Confusion::new(labels());
        let mut mistakes = Vec::new();
        for (example, intent) in examples.iter().zip(predicted) {
            let truth = index_of(&example.label);
            let guess = index_of(intent.label);
            confusion.add(truth, guess);
            if truth != guess {
                mistakes.push((example.text.clone(), labels()[truth], labels()[guess]));
            }
        }
        Evaluation { confusion, mistakes }
    }

    pub fn sentences(&self) -> usize {
        self.confusion.total()
    }

    fn right(&self, rows: std::ops::Range<usize>) -> (usize, usize) {
        self.confusion.right(rows)
    }

    /// The share labelled right, of all sentences.
    pub fn accuracy(&self) -> f64 {
        self.confusion.accuracy()
    }

    /// The share labelled right, of the sentences that are one of the intents; `None`
    /// when there are none.
    pub fn in_scope_accuracy(&self) -> Option<f64> {
        let (right, all) = self.right(0..INTENTS.len());
        (all > 0).then(|| share((right, all)))
    }

    /// The share of `unknown` sentences labelled `unknown`; `None` when there are none.
    pub fn unknown_recall(&self) -> Option<f64> {
        let (right, all) = self.right(INTENTS.len()..labels().len());
        (all > 0).then(|| share((right, all)))
    }

    /// Precision and recall of a label (`None` when nothing was predicted as it, or when
    /// no sentence is it).
    pub fn precision_recall(&self, label: usize) -> (Option<f64>, Option<f64>) {
        self.confusion.precision_recall(label)
    }

    /// The report: per-label precision and recall, the confusion matrix, the mistakes
    /// (at most `show_mistakes`), and last `accuracy: 0.xxx (N sentences)`.
    pub fn render(&self, show_mistakes: usize) -> String {
        let labels = labels();
        let mut out = self.confusion.table("sentences");
        if !self.mistakes.is_empty() && show_mistakes > 0 {
            let _ = writeln!(out, "\nmistakes ({}):", self.mistakes.len());
            for (text, truth, guess) in self.mistakes.iter().take(show_mistakes) {
                let _ = writeln!(out, "  {truth} read as {guess}: {text}");
            }
            if self.mistakes.len() > show_mistakes {
                let _ = writeln!(out, "  … and {} more", self.mistakes.len() - show_mistakes);
            }
        }
        out.push('\n');
        if let Some(x) = self.in_scope_accuracy() {
            let (right, all) = self.right(0..INTENTS.len());
            let _ = writeln!(out, "in-scope accuracy: {x:.3} ({right} of {all})");
        }
        if let Some(x) = self.unknown_recall() {
            let (right, all) = self.right(INTENTS.len()..labels.len());
            let _ = writeln!(out, "unknown recall: {x:.3} ({right} of {all})");
        }
        let _ = writeln!(out, "accuracy: {:.3} ({} sentences)", self.accuracy(), self.sentences());
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(text: &str, label: &str) -> Example {
        Example { text: text.to_string(), label: label.to_string() }
    }

    fn intent(label: &'static str) -> Intent {
        Intent { label, confidence: 0.9 }
    }

    #[test]
    fn figures_follow_from_the_counts() {
        let examples = [
            example("hi", "greeting"),
            example("hello", "greeting"),
            example("bye", "goodbye"),
            example("tickets?", "unknown"),
        ];
        let predicted = [intent("greeting"), intent("goodbye"), intent("goodbye"), intent("unknown")];
        let evaluation = Evaluation::new(&examples, &predicted);
        assert_eq!(evaluation.sentences(), 4);
        assert!((evaluation.accuracy() - 0.75).abs() < 1e-12);
        assert_eq!(evaluation.in_scope_accuracy(), Some(2.0 / 3.0));
        assert_eq!(evaluation.unknown_recall(), Some(1.0));
        // goodbye: predicted twice, right once; every goodbye found
        assert_eq!(evaluation.precision_recall(1), (Some(0.5), Some(1.0)));
        // greeting: precision 1, recall 1/2
        assert_eq!(evaluation.precision_recall(0), (Some(1.0), Some(0.5)));
        // no tour at all
        assert_eq!(evaluation.precision_recall(3), (None, None));
        assert_eq!(evaluation.mistakes, vec![("hello".to_string(), "greeting", "goodbye")]);
        let report = evaluation.render(10);
        assert!(report.ends_with("accuracy: 0.750 (4 sentences)\n"), "{report}");
        assert!(report.contains("greeting read as goodbye: hello"), "{report}");
        assert!(report.contains("in-scope accuracy: 0.667 (2 of 3)"), "{report}");
    }
}
