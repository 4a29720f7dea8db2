//! `arbor eval intention`: the intention network measured on walks generated afresh.
//!
//! The walks come from [`crate::intention_data`] with the evaluation's own seed: other
//! people, other walks than any training saw. The headline figure is over windows of the
//! full 32 frames; the early-prediction curve reads the same walks through shorter windows
//! (the last k frames, for windows that had at least k). With `--shift`, the same count of
//! walks by people outside the training ranges is measured too — each person shifted one
//! way, so that the drop is told apart by cause — and the drop said.

use std::fmt::Write as _;

use skills::confusion::argmax;
use skills::confusion::Confusion;
use skills::intention::features::{Scaling, WINDOW};
use skills::intention::model::{IntentionModel, ModelError, Windows};
use skills::intention::Intention;

use crate::intention_data::{self, DataError, DataOptions, Episode, Shift, Views};

/// Frames seen, for the early-prediction curve.
pub const CURVE: [usize; 8] = [4, 8, 12, 16, 20, 24, 28, 32];

/// Pairs the original found hard, reported apart: how often one was read as the other.
const HARD_PAIRS: [(Intention, Intention); 4] = [
    (Intention::AvoidingLeft, Intention::TowardsLeft),
    (Intention::AvoidingRight, Intention::TowardsRight),
    (Intention::CrossingLeft, Intention::Leaving),
    (Intention::CrossingRight, Intention::Leaving),
];

#[derive(Debug, thiserror::Error)]
pub enum IntentionEvalError {
    #[error(transparent)]
    Data(#[from] DataError),
    #[error("the network failed: {0}")]
    Model(#[from] ModelError),
}

/// What the evaluation measured.
#[derive(Debug, Clone, PartialEq)]
pub struct IntentionReport {
    pub walks: usize,
    pub seed: u64,
    /// Over full windows.
    pub confusion: Confusion,
    /// `(frames, accuracy, windows)`.
    pub curve: Vec<(usize, f64, usize)>,
    /// Over full windows of people outside the training ranges, when asked: all of them,
    /// then each way of being outside, as `(accuracy, windows)`.
    pub shifted: Option<Shifted>,
}

/// The shifted study's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Shifted {
    pub all: (f64, usize),
    pub by_kind: Vec<(Shift, f64, usize)>,
}

/// Measures `model` on `options.episodes` fresh walks (and as many shifted ones when
/// `shift`).
pub fn evaluate(
    model: &IntentionModel,
    options: &DataOptions,
    shift: bool,
) -> Result<IntentionReport, IntentionEvalError> {
    let episodes = intention_data::generate(options, |_| {})?;
    let mut confusion = Confusion::new(Intention::ALL.iter().map(|i| i.label()).collect());
    let full = full_windows(&episodes, WINDOW);
    for (p, &truth) in model.probabilities(&full)?.iter().zip(&full.labels) {
        confusion.add(truth as usize, argmax(p));
    }
    let curve = curve(model, &episodes)?;
    let shifted = if shift {
        let shifted = intention_data::generate(&DataOptions { shift: true, ..*options }, |_| {})?;
        Some(measure_shifted(model, &shifted)?)
    } else {
        None
    };
    Ok(IntentionReport { walks: episodes.len(), seed: options.seed, confusion, curve, shifted })
}

/// The accuracy over full windows of shifted walks: all of them, then each way.
pub fn measure_shifted(model: &IntentionModel, shifted: &[Episode]) -> Result<Shifted, ModelError> {
    let windows = full_windows(shifted, WINDOW);
    let all = (model.accuracy(&windows)?, windows.len());
    let mut by_kind = Vec::new();
    for kind in Shift::ALL {
        let theirs: Vec<Episode> = shifted.iter().filter(|e| e.shift == Some(kind)).cloned().collect();
        let windows = full_windows(&theirs, WINDOW);
        if !windows.is_empty() {
            by_kind.push((kind, model.accuracy(&windows)?, windows.len()));
        }
    }
    Ok(Shifted { all, by_kind })
}

impl Shifted {
    /// The lines that say the drop from `accuracy`, the usual people's.
    pub fn render(&self, accuracy: f64) -> String {
        let (all, windows) = self.all;
        let mut out = format!(
            "shifted people (outside the training ranges, one way each): {all:.3} ({windows} windows), {:+.1} points\n",
            (all - accuracy) * 100.0
        );
        for (kind, shifted, windows) in &self.by_kind {
            let _ = writeln!(
                out,
                "  {:<15} {shifted:.3} ({windows} windows), {:+.1} points",
                format!("{}:", kind.name()),
                (shifted - accuracy) * 100.0
            );
        }
        out
    }
}

/// The early-prediction curve over `episodes`: for each count of [`CURVE`], the accuracy
/// over the windows that saw that many frames, cut to their last that many, and how many
/// windows that was.
pub fn curve(model: &IntentionModel, episodes: &[Episode]) -> Result<Vec<(usize, f64, usize)>, ModelError> {
    CURVE
        .iter()
        .map(|&frames| {
            let windows = full_windows(episodes, frames);
            Ok((frames, model.accuracy(&windows)?, windows.len()))
        })
        .collect()
}

/// The windows that saw at least `frames` frames, cut to their last `frames`, as the
/// shipped network reads them.
fn full_windows(episodes: &[Episode], frames: usize) -> Windows {
    intention_data::windows(episodes, None, Scaling::Body, 1, Views::Last(frames), false)
}

impl IntentionReport {
    /// The report as `arbor eval intention` prints it, ending with the accuracy line.
    pub fn render(&self) -> String {
        let mut out = format!(
            "walks: {} (seed {}), windows of {WINDOW} frames: {}\n\n",
            self.walks,
            self.seed,
            self.confusion.total()
        );
        out.push_str(&self.confusion.table("windows"));
        out.push_str("\nhard pairs (windows of the first read as the second, and back):\n");
        for (a, b) in HARD_PAIRS {
            let (ia, ib) = (a.index(), b.index());
            let counts = &self.confusion.counts;
            let _ = writeln!(
                out,
                "  {} as {}: {} of {}; {} as {}: {} of {}",
                a.label(),
                b.label(),
                counts[ia][ib],
                counts[ia].iter().sum::<usize>(),
                b.label(),
                a.label(),
                counts[ib][ia],
                counts[ib].iter().sum::<usize>()
            );
        }
        out.push_str("\nearly prediction (frames seen: accuracy, windows):\n");
        for (frames, accuracy, windows) in &self.curve {
            let _ = writeln!(out, "  {frames:>2}: {accuracy:.3} ({windows})");
        }
        let accuracy = self.confusion.accuracy();
        if let Some(shifted) = &self.shifted {
            out.push('\n');
            out.push_str(&shifted.render(accuracy));
        }
        let _ = writeln!(out, "\naccuracy: {accuracy:.3} ({} windows)", self.confusion.total());
        out
    }
}
