//! `arbor train intention`: walks generated in the simulator, the networks of
//! `predict_intention` trained on them, and the weights written.
//!
//! Episodes come from [`crate::intention_data`]: one in five people (all their walks) is
//! validation, which picks the epoch. The training windows are every `stride`-th window of
//! each walk, each also cut shorter and played back faster or slower
//! ([`Views::WholeAndVaried`]), and all of those mirrored; validation is every window as
//! the skill reads it. `--compare` trains the four
//! architectures with and without normalisation on the same split and prints the table
//! instead of writing weights. Exit codes: 0 trained, 2 on errors.

#![allow(clippy::disallowed_methods, reason = "training times are reported to people; no tree sees them")]

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use skills::intention::features::Scaling;
use skills::intention::model::{self, Architecture, IntentionModel, ModelError, Settings, MAX_HIDDEN};

use crate::error_report::error_report;
use crate::intention_data::{self, DataError, DataOptions, Split, Views};
use crate::output::{eprint_str, print_str, shown};

/// Where the shipped weights live, from a checkout's root.
pub const SHIPPED: &str = "skills/models/intention.safetensors";

#[derive(Debug, Clone, clap::Args)]
pub struct IntentionArgs {
    /// How many walks to generate (nine interactions a person)
    #[arg(long, default_value_t = 900)]
    pub episodes: usize,

    /// The seed of the people and their walks
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// The network: lstm, gru, conv or mlp
    #[arg(long, default_value = "lstm", value_parser = parse_architecture)]
    pub architecture: Architecture,

    /// Hidden units of the network: the recurrent state or the convolution's channels
    /// (the MLP's layer has four times as many; the original's LSTM had 30)
    #[arg(long, default_value_t = Settings::default().hidden, value_parser = parse_hidden)]
    pub hidden: usize,

    /// Epochs of training; the best on validation is kept
    #[arg(long, default_value_t = Settings::default().epochs)]
    pub epochs: usize,

    /// Train on the pixels instead of body-centred, torso-scaled keypoints
    #[arg(long)]
    pub raw: bool,

    /// Train every architecture on each kind of keypoints and print the table
    /// (writes nothing)
    #[arg(long)]
    pub compare: bool,

    /// Where to write the weights [default: skills/models/intention.safetensors]
    #[arg(long, value_name = "FILE.safetensors")]
    pub out: Option<PathBuf>,
}

fn parse_architecture(text: &str) -> Result<Architecture, String> {
    Architecture::from_name(text).ok_or_else(|| format!("`{text}` is not one of lstm, gru, conv, mlp"))
}

fn parse_hidden(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(units) if (1..=MAX_HIDDEN).contains(&units) => Ok(units),
        Ok(_) | Err(_) => Err(format!("`{text}` is not a count of units from 1 to {MAX_HIDDEN}")),
    }
}

/// Every this many windows of a walk is trained on: neighbours overlap in 31 of 32 frames.
const STRIDE: usize = 4;

#[derive(Debug, thiserror::Error)]
pub enum TrainIntentionError {
    #[error("cannot generate the walks: {0}")]
    Data(#[from] DataError),
    #[error("training failed: {0}")]
    Model(#[from] ModelError),
    #[error("no `skills/models/` here to write the shipped weights into; give `--out FILE`")]
    NoModelsFolder,
    #[error("{0} walks leave no validation person: give at least 45")]
    TooFew(usize),
}

pub fn run(args: &IntentionArgs) -> ExitCode {
    match train(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprint_str(&error_report(&err, None));
            ExitCode::from(2)
        }
    }
}

fn train(args: &IntentionArgs) -> Result<(), TrainIntentionError> {
    // person 4 is the first validation person: five people, nine walks each
    if args.episodes < 45 {
        return Err(TrainIntentionError::TooFew(args.episodes));
    }
    let out = match &args.out {
        Some(out) => out.clone(),
        None if args.compare => PathBuf::new(),
        None => {
            let shipped = PathBuf::from(SHIPPED);
            if !shipped.parent().is_some_and(Path::is_dir) {
                return Err(TrainIntentionError::NoModelsFolder);
            }
            shipped
        }
    };
    let started = Instant::now();
    let options = DataOptions { episodes: args.episodes, seed: args.seed, ..DataOptions::default() };
    print_str(&format!("generating {} walks (seed {}) …\n", options.episodes, options.seed));
    let episodes = intention_data::generate(&options, |_| {})?;
    print_str(&format!("generated in {:.0} s\n", started.elapsed().as_secs_f64()));
    let settings = Settings {
        architecture: args.architecture,
        hidden: args.hidden,
        epochs: args.epochs,
        seed: args.seed,
        ..Settings::default()
    };
    if args.compare {
        print_str(
            "| network | keypoints | validation accuracy | best epoch | training time |\n|---|---|---:|---:|---:|\n",
        );
        for scaling in [Scaling::Body, Scaling::Shape, Scaling::Image] {
            for architecture in Architecture::ALL {
                let settings = Settings { architecture, ..settings };
                let (_, figures) = fit(&episodes, scaling, &settings, false)?;
                print_str(&format!(
                    "| {} | {} | {:.3} | {} | {:.0} s |\n",
                    architecture.name(),
                    scaling_name(scaling),
                    figures.0,
                    figures.1,
                    figures.2
                ));
            }
        }
        return Ok(());
    }
    let scaling = if args.raw { Scaling::Image } else { Scaling::Body };
    let (model, figures) = fit(&episodes, scaling, &settings, true)?;
    if scaling == Scaling::Body {
        // how many frames are enough for `predict_intention`, judged on validation only
        let validation: Vec<_> =
            episodes.iter().filter(|e| intention_data::split_of(e.person) == Split::Validation).cloned().collect();
        let points: Vec<String> = crate::intention_eval::curve(&model, &validation)?
            .iter()
            .map(|(frames, accuracy, _)| format!("{frames}: {accuracy:.3}"))
            .collect();
        print_str(&format!("validation early prediction (frames seen: accuracy): {}\n", points.join(", ")));
        // the validation people again, each outside the training ranges one way
        let shifted: Vec<_> = intention_data::generate(&DataOptions { shift: true, ..options }, |_| {})?
            .into_iter()
            .filter(|e| intention_data::split_of(e.person) == Split::Validation)
            .collect();
        print_str(&format!(
            "validation, {}",
            crate::intention_eval::measure_shifted(&model, &shifted, &validation)?.render()
        ));
    }
    model.save(&out)?;
    print_str(&format!(
        "validation accuracy {:.3} at epoch {} ({:.0} s of training); wrote {}\n",
        figures.0,
        figures.1,
        figures.2,
        shown(&out)
    ));
    Ok(())
}

fn scaling_name(scaling: Scaling) -> &'static str {
    match scaling {
        Scaling::Body => "normalised, with place",
        Scaling::Shape => "normalised",
        Scaling::Image => "pixels",
    }
}

/// Trains one network; its best validation accuracy, that epoch and the seconds it took.
fn fit(
    episodes: &[intention_data::Episode],
    scaling: Scaling,
    settings: &Settings,
    verbose: bool,
) -> Result<(IntentionModel, (f64, usize, f64)), TrainIntentionError> {
    let train = intention_data::windows(episodes, Some(Split::Train), scaling, STRIDE, Views::WholeAndVaried, true);
    let validation = intention_data::windows(episodes, Some(Split::Validation), scaling, 1, Views::Whole, false);
    if verbose {
        print_str(&format!(
            "training a {} of {} units on {} windows (mirrored included), validating on {}\n",
            settings.architecture.name(),
            settings.hidden,
            train.len(),
            validation.len()
        ));
    }
    let started = Instant::now();
    let (model, epochs) = model::train(&train, &validation, settings, |epoch| {
        if verbose {
            print_str(&format!(
                "epoch {:>3}: loss {:.4}, validation accuracy {:.3}\n",
                epoch.epoch, epoch.loss, epoch.validation_accuracy
            ));
        }
    })?;
    let (accuracy, epoch) = model::best_epoch(&epochs).map_or((0.0, 0), |b| (b.validation_accuracy, b.epoch));
    Ok((model, (accuracy, epoch, started.elapsed().as_secs_f64())))
}
