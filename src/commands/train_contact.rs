//! `arbor train contact`: the two learned parts of issue 19, in order.
//!
//! 1. The arm babbles in the empty lab ([`crate::contact_data::babbling`]); the dynamics
//!    model learns it; its surprise's floor and threshold come from babbling it never
//!    trained on. That is the labeller.
//! 2. The study's training and validation participants (never the three held out) make
//!    their approaches; the labeller labels every step, with no truth; the anticipation
//!    network learns the labels, the validation participant picking the epoch.
//!
//! Besides the weights it prints how the labels compare with the simulator's truth on the
//! training participants — the only use of the truth here, to report. `--ablations`
//! trains the variants of issue 19 on the same labels and prints their table instead of
//! writing weights. Exit codes: 0 trained, 2 on errors.

#![allow(clippy::disallowed_methods, reason = "training times are reported to people; no tree sees them")]

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use skills::contact::anticipation::{self, AnticipationError, AnticipationSettings, Cell, GridInput, Sequence};
use skills::contact::dynamics::{self, DynamicsError, DynamicsSettings, Transitions};
use skills::contact::labels::{self, LabelScore, Labeller};

use crate::contact_data::{self, Approach, ArmStep, Split, StudyError, StudyOptions, ACTION, STATE};
use crate::error_report::error_report;
use crate::output::{eprint_str, print_str, shown};

/// Where the shipped weights live, from a checkout's root.
pub const SHIPPED_LABELLER: &str = "skills/models/contact_labeller.safetensors";
pub const SHIPPED_ANTICIPATION: &str = "skills/models/contact_anticipation.safetensors";

/// Steps after a contact ends whose labels still belong to it: 0.2 s at 50 Hz, the
/// push's wake in the arm's motion.
pub const GRACE: usize = 10;
/// The quantile of quiet babbling's surprise above which a step is labelled pushed.
pub const QUANTILE: f64 = 0.99;

#[derive(Debug, Clone, clap::Args)]
pub struct ContactArgs {
    /// The seed of the babbling, the participants and their approaches
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Approaches per participant
    #[arg(long, default_value_t = 24)]
    pub approaches: usize,

    /// Babbling episodes of 10 s the dynamics model learns from (a fifth more validate)
    #[arg(long, default_value_t = 40)]
    pub babbling: usize,

    /// Epochs of the anticipation network; the best on validation is kept
    #[arg(long, default_value_t = 20)]
    pub epochs: usize,

    /// The recurrent cell: lstm or gru
    #[arg(long, default_value = "lstm", value_parser = parse_cell)]
    pub cell: Cell,

    /// Give the network a plain occupancy grid instead of depth
    #[arg(long)]
    pub occupancy: bool,

    /// Leave the arm's state and action out of the network's input
    #[arg(long)]
    pub no_state_action: bool,

    /// Train the ablations (without state and action, GRU, occupancy) beside the full
    /// network on the same labels and print the table (writes nothing)
    #[arg(long)]
    pub ablations: bool,

    /// The folder to write contact_labeller.safetensors and
    /// contact_anticipation.safetensors into [default: skills/models]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn parse_cell(text: &str) -> Result<Cell, String> {
    match text {
        "lstm" => Ok(Cell::Lstm),
        "gru" => Ok(Cell::Gru),
        _ => Err(format!("`{text}` is not one of lstm, gru")),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TrainContactError {
    #[error("cannot generate the study: {0}")]
    Study(#[from] StudyError),
    #[error("the dynamics model failed: {0}")]
    Dynamics(#[from] DynamicsError),
    #[error("the anticipation network failed: {0}")]
    Anticipation(#[from] AnticipationError),
    #[error("no `{0}` folder here to write the weights into; give `--out DIR`")]
    NoFolder(String),
    #[error("`--babbling` needs at least 5 episodes and `--approaches` at least 1")]
    TooFew,
}

pub fn run(args: &ContactArgs) -> ExitCode {
    match train(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprint_str(&error_report(&err, None));
            ExitCode::from(2)
        }
    }
}

fn train(args: &ContactArgs) -> Result<(), TrainContactError> {
    if args.babbling < 5 || args.approaches == 0 {
        return Err(TrainContactError::TooFew);
    }
    let folder = args.out.clone().unwrap_or_else(|| PathBuf::from("skills/models"));
    if !args.ablations && !folder.is_dir() {
        return Err(TrainContactError::NoFolder(shown(&folder)));
    }
    let started = Instant::now();
    let labeller = train_labeller(args.seed, args.babbling)?;

    let options = StudyOptions { seed: args.seed, approaches: args.approaches };
    let (train_set, validation) = labelled_study(&labeller, &options)?;
    let positives = |set: &[Sequence]| set.iter().map(|s| s.labels.iter().filter(|l| **l).count()).sum::<usize>();
    let frames = |set: &[Sequence]| set.iter().map(Sequence::len).sum::<usize>();
    print_str(&format!(
        "anticipation: {} training frames ({} labelled pushed), {} validation frames ({})\n",
        frames(&train_set),
        positives(&train_set),
        frames(&validation),
        positives(&validation)
    ));
    let base = AnticipationSettings {
        cell: args.cell,
        grid: if args.occupancy { GridInput::Occupancy } else { GridInput::Depth },
        state_action: !args.no_state_action,
        epochs: args.epochs,
        seed: args.seed,
        ..AnticipationSettings::default()
    };
    if args.ablations {
        print_str("| network | validation MCC, all horizons | best epoch | training time |\n|---|---:|---:|---:|\n");
        for (name, settings) in ablations(&base) {
            let (_, scores, seconds) = fit(&train_set, &validation, &settings, false)?;
            let (best, epoch) = best(&scores);
            print_str(&format!("| {name} | {best:.3} | {epoch} | {seconds:.0} s |\n"));
        }
        return Ok(());
    }
    let (model, scores, seconds) = fit(&train_set, &validation, &base, true)?;
    let (best, epoch) = best(&scores);
    let labeller_path = folder.join(file_name(SHIPPED_LABELLER));
    let anticipation_path = folder.join(file_name(SHIPPED_ANTICIPATION));
    labeller.save(&labeller_path)?;
    model.save(&anticipation_path)?;
    print_str(&format!(
        "validation MCC over all horizons {best:.3} at epoch {epoch} ({seconds:.0} s of training, {:.0} s in all); wrote {} and {}\n",
        started.elapsed().as_secs_f64(),
        shown(&labeller_path),
        shown(&anticipation_path)
    ));
    Ok(())
}

fn file_name(path: &str) -> &str {
    Path::new(path).file_name().and_then(|n| n.to_str()).unwrap_or(path)
}

/// The variants issue 19 compares, the full network first.
pub fn ablations(base: &AnticipationSettings) -> Vec<(&'static str, AnticipationSettings)> {
    vec![
        ("LSTM, depth, state and action", AnticipationSettings { cell: Cell::Lstm, ..*base }),
        ("LSTM, depth, no state or action", AnticipationSettings { cell: Cell::Lstm, state_action: false, ..*base }),
        ("GRU, depth, state and action", AnticipationSettings { cell: Cell::Gru, ..*base }),
        (
            "LSTM, occupancy, state and action",
            AnticipationSettings { cell: Cell::Lstm, grid: GridInput::Occupancy, ..*base },
        ),
    ]
}

/// The best score and its epoch (1-based).
fn best(scores: &[f64]) -> (f64, usize) {
    scores.iter().enumerate().fold((f64::MIN, 0), |(b, e), (i, s)| if *s > b { (*s, i + 1) } else { (b, e) })
}

/// The dynamics model on babbling, with the floor and threshold from babbling it did not
/// train on.
pub fn train_labeller(seed: u64, episodes: usize) -> Result<Labeller, TrainContactError> {
    let started = Instant::now();
    let held = (episodes / 5).max(1);
    print_str(&format!("babbling: {episodes} episodes to learn from, {held} to set the threshold (seed {seed}) …\n"));
    let babbling = contact_data::babbling(seed, episodes + held, 10.0)?;
    let (learn, quiet) = babbling.split_at(episodes);
    let (learn_from, validate_on) = learn.split_at(episodes - (episodes / 5).max(1));
    let settings = DynamicsSettings { seed, ..DynamicsSettings::default() };
    let (model, errors) = dynamics::train(&transitions(learn_from), &transitions(validate_on), &settings)?;
    let quiet_steps: Vec<labels::Step<'_>> = quiet.iter().flat_map(|steps| contact_data::step_rows(steps)).collect();
    let predictions = labels::predictions(&model, &quiet_steps, seed)?;
    let floor = labels::residual_floor(&predictions, &quiet_steps);
    let threshold = labels::quantile(&labels::surprises(&predictions, &quiet_steps, &floor), QUANTILE);
    print_str(&format!(
        "dynamics: validation error {:.3} (standardised; 1 = the mean change), threshold {threshold:.1} (the {:.0}th percentile of quiet babbling's surprise), {:.0} s\n",
        errors.iter().copied().fold(f64::MAX, f64::min),
        QUANTILE * 100.0,
        started.elapsed().as_secs_f64()
    ));
    Ok(Labeller { model, floor, threshold })
}

fn transitions(episodes: &[Vec<ArmStep>]) -> Transitions {
    let mut data = Transitions::new(STATE, ACTION);
    for steps in episodes {
        for row in contact_data::step_rows(steps) {
            // the sizes are the study's constants
            let _ = data.push(row.state, row.action, row.next);
        }
    }
    data
}

/// The training and validation participants' approaches, labelled by `labeller`, as the
/// network reads them; prints how the labels compare with the truth.
pub fn labelled_study(
    labeller: &Labeller,
    options: &StudyOptions,
) -> Result<(Vec<Sequence>, Vec<Sequence>), TrainContactError> {
    let started = Instant::now();
    let mut train = Vec::new();
    let mut validation = Vec::new();
    let mut score = LabelScore::default();
    for split in [Split::Train, Split::Validation] {
        let participants = contact_data::participants_of(split);
        let approaches = contact_data::approaches(options, &participants, |_| {})?;
        for approach in &approaches {
            let (sequence, step_labels) = labelled(labeller, approach, options.seed)?;
            score.add(&step_labels, &contact_data::step_truth(approach), GRACE);
            match split {
                Split::Train => train.push(sequence),
                Split::Validation | Split::Test => validation.push(sequence),
            }
        }
    }
    print_str(&format!(
        "labels against the truth (training and validation participants): {}, {:.0} s\n",
        render_label_score(&score),
        started.elapsed().as_secs_f64()
    ));
    Ok((train, validation))
}

/// One approach labelled: the network's sequence, and the label of each step.
pub fn labelled(labeller: &Labeller, approach: &Approach, seed: u64) -> Result<(Sequence, Vec<bool>), DynamicsError> {
    let step_labels = contact_data::step_labels(labeller, &approach.steps, seed)?;
    Ok((contact_data::sequence(approach, &step_labels), step_labels))
}

/// Precision, recall and delay in one line.
pub fn render_label_score(score: &LabelScore) -> String {
    let delay = score.median_delay().map_or("none".to_owned(), |d| format!("{:.2} s", d as f64 * 0.02));
    format!(
        "precision {:.3} ({} of {} labelled steps in a contact), recall {:.3} ({} of {} contacts), median delay {delay}",
        score.precision(),
        score.labelled_in_contact,
        score.labelled,
        score.recall(),
        score.found,
        score.contacts
    )
}

/// Trains one network, printing each epoch when `verbose`; its validation scores and
/// the seconds it took.
fn fit(
    train: &[Sequence],
    validation: &[Sequence],
    settings: &AnticipationSettings,
    verbose: bool,
) -> Result<(anticipation::AnticipationModel, Vec<f64>, f64), TrainContactError> {
    let started = Instant::now();
    let (model, scores) = anticipation::train(train, validation, settings, |epoch, score| {
        if verbose {
            print_str(&format!(
                "epoch {}: validation MCC {score:.3} ({:.0} s)\n",
                epoch + 1,
                started.elapsed().as_secs_f64()
            ));
        }
    })?;
    Ok((model, scores, started.elapsed().as_secs_f64()))
}
