//! `arbor eval contact`: the shipped (or given) labeller and anticipation network on the
//! study's held-out participants ([`crate::contact_eval`]); `--ablations` trains the
//! variants on the training participants and measures them on the same frames; `--plot`
//! draws the ten predictors around the first held-out touch. Exit codes: 0 measured, 2 on
//! errors.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use skills::contact::anticipation::{self, AnticipationModel, AnticipationSettings};
use skills::contact::labels::Labeller;

use crate::commands::train_contact;
use crate::contact_data::StudyOptions;
use crate::contact_eval::{self, ContactEvalError, POSITIVE};
use crate::contact_plot;
use crate::output::{eprint_str, print_str, shown};
use crate::{picture, plot};

#[derive(Debug, Clone, clap::Args)]
pub struct ContactArgs {
    /// The seed of the study: its participants 10, 11 and 12 are the held-out ones
    /// (training uses 1 unless told otherwise, and only participants 0 to 9)
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Approaches per participant
    #[arg(long, default_value_t = 24)]
    pub approaches: usize,

    /// The labeller to use [default: the shipped skills/models/contact_labeller.safetensors]
    #[arg(long, value_name = "FILE.safetensors")]
    pub labeller: Option<PathBuf>,

    /// The network to measure [default: the shipped skills/models/contact_anticipation.safetensors]
    #[arg(long, value_name = "FILE.safetensors")]
    pub model: Option<PathBuf>,

    /// Also train the ablations (no state or action, GRU, occupancy) on the training
    /// participants and measure them on the held-out ones
    #[arg(long)]
    pub ablations: bool,

    /// Epochs for each ablation
    #[arg(long, default_value_t = 15)]
    pub epochs: usize,

    /// Also draw the ten predictors around the first held-out touch (`.png` or `.svg`)
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &ContactArgs) -> ExitCode {
    let plot = match picture::plot_destination(args.plot.as_deref()) {
        Ok(plot) => plot,
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    };
    if args.approaches == 0 {
        eprint_str("error: `--approaches` must be at least 1\n");
        return ExitCode::from(2);
    }
    let loaded = load(args);
    let (labeller, model) = match loaded {
        Ok(models) => models,
        Err(why) => {
            eprint_str(&format!("error: {why}\n"));
            return ExitCode::from(2);
        }
    };
    let options = StudyOptions { seed: args.seed, approaches: args.approaches };
    print_str(&format!(
        "generating {} approaches of each held-out participant (seed {}) …\n",
        args.approaches, args.seed
    ));
    let report = measure(args, &labeller, &model, &options);
    let report = match report {
        Ok(report) => report,
        Err(err) => {
            eprint_str(&format!("error: {err}\n"));
            return ExitCode::from(2);
        }
    };
    if plot.is_some() && report.example.is_none() {
        eprint_str("note: no held-out approach was a touch, so there is no picture of the predictors\n");
    }
    if let (Some((path, format)), Some(trace)) = (plot, &report.example) {
        let title = format!(
            "anticipate_contact: participant {} reaches for the arm (p >= {POSITIVE} counts)",
            trace.participant
        );
        let plot = contact_plot::PredictorsPlot { trace, title: &title };
        if let Err(err) = plot::write(path, &plot, format) {
            print_str(&report.render());
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
        print_str(&format!("wrote the predictors to {}\n", shown(path)));
    }
    print_str(&report.render());
    ExitCode::SUCCESS
}

type Models = (Arc<Labeller>, Arc<AnticipationModel>);

fn load(args: &ContactArgs) -> Result<Models, String> {
    let read = |path: &PathBuf| std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", shown(path)));
    let labeller = match &args.labeller {
        Some(path) => Arc::new(Labeller::load_bytes(&read(path)?).map_err(|e| format!("{}: {e}", shown(path)))?),
        None => skills::contact::shipped_labeller()?,
    };
    let model = match &args.model {
        Some(path) => {
            Arc::new(AnticipationModel::load_bytes(&read(path)?).map_err(|e| format!("{}: {e}", shown(path)))?)
        }
        None => skills::contact::shipped_anticipation()?,
    };
    Ok((labeller, model))
}

fn measure(
    args: &ContactArgs,
    labeller: &Labeller,
    model: &AnticipationModel,
    options: &StudyOptions,
) -> Result<contact_eval::ContactReport, Box<dyn std::error::Error>> {
    let held = contact_eval::held_out(labeller, options)?;
    let mut report = contact_eval::evaluate(model, &held, options)?;
    if args.ablations {
        let (train, validation) = train_contact::labelled_study(labeller, options)?;
        let base = AnticipationSettings { epochs: args.epochs, seed: options.seed, ..AnticipationSettings::default() };
        for (name, settings) in train_contact::ablations(&base) {
            print_str(&format!("training the ablation `{name}` ({} epochs) …\n", settings.epochs));
            let (variant, _) =
                anticipation::train(&train, &validation, &settings, |_, _| {}).map_err(ContactEvalError::from)?;
            let counts =
                anticipation::horizon_counts(&variant, &held.sequences, POSITIVE).map_err(ContactEvalError::from)?;
            report.ablations.push((name.to_owned(), anticipation::all_horizons(&counts), counts[0]));
        }
    }
    Ok(report)
}
