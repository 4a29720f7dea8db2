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

/// An accuracy and how many windows it is over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    pub accuracy: f64,
    pub windows: usize,
}

/// The shifted study's figures, each beside the same people as drawn for training (the
/// same walks: only the height, the speed or the camera's noise differ), so that a drop
/// says what the shift cost rather than how hard those people's walks were anyway.
#[derive(Debug, Clone, PartialEq)]
pub struct Shifted {
    pub all: (Measured, Measured),
    pub by_kind: Vec<(Shift, Measured, Measured)>,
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
        Some(measure_shifted(model, &shifted, &episodes)?)
    } else {
        None
    };
    Ok(IntentionReport { walks: episodes.len(), seed: options.seed, confusion, curve, shifted })
}

/// The accuracy over full windows of `shifted` walks and of the same people's `usual`
/// ones: all of them, then each way of being shifted.
pub fn measure_shifted(model: &IntentionModel, shifted: &[Episode], usual: &[Episode]) -> Result<Shifted, ModelError> {
    // the walks of the people shifted `kind` (everyone's for `None`)
    let measure = |episodes: &[Episode], kind: Option<Shift>| -> Result<Measured, ModelError> {
        let theirs = episodes.iter().filter(|e| kind.is_none_or(|kind| Shift::of(e.person) == kind));
        let windows = full_windows(theirs, WINDOW);
        Ok(Measured { accuracy: model.accuracy(&windows)?, windows: windows.len() })
    };
    let all = (measure(shifted, None)?, measure(usual, None)?);
    let mut by_kind = Vec::new();
    for kind in Shift::ALL {
        let (shifted, usual) = (measure(shifted, Some(kind))?, measure(usual, Some(kind))?);
        if shifted.windows > 0 && usual.windows > 0 {
            by_kind.push((kind, shifted, usual));
        }
    }
    Ok(Shifted { all, by_kind })
}

impl Shifted {
    /// The lines that say each drop.
    pub fn render(&self) -> String {
        let line = |shifted: &Measured, usual: &Measured| {
            format!(
                "{:.3} ({} windows) against {:.3} ({} windows) as drawn for training: {:+.1} points",
                shifted.accuracy,
                shifted.windows,
                usual.accuracy,
                usual.windows,
                (shifted.accuracy - usual.accuracy) * 100.0
            )
        };
        let mut out =
            format!("shifted people (outside the training ranges, one way each): {}\n", line(&self.all.0, &self.all.1));
        for (kind, shifted, usual) in &self.by_kind {
            let _ = writeln!(out, "  {:<15} {}", format!("{}:", kind.name()), line(shifted, usual));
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
fn full_windows<'a>(episodes: impl IntoIterator<Item = &'a Episode>, frames: usize) -> Windows {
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
            out.push_str(&shifted.render());
        }
        let _ = writeln!(out, "\naccuracy: {accuracy:.3} ({} windows)", self.confusion.total());
        out
    }
}
