//! `arbor train intent`: trains an intent model from labelled sentences and writes its
//! weights.
//!
//! The data is a folder holding `train.tsv` (the intents), optionally
//! `out_of_scope_train.tsv` (`unknown` as a class) and `extra_train.tsv` (more of both),
//! and `validation.tsv` and `out_of_scope_validation.tsv` (for choosing the `unknown`
//! threshold; the model written then learns from them too): by default the project's
//! own, `skills/data/intents/`, read from disk when run in a checkout (so edits count), else
//! the copy compiled into `arbor`. Test files are never read. Exit codes: 0 trained and
//! written, 2 the data cannot be read, training failed or the weights cannot be written.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use skills::dialogue::intent::calibration::Calibration;
use skills::dialogue::intent::evaluation::Evaluation;
use skills::dialogue::intent::tuning::Tuning;
use skills::dialogue::intent::word_vectors;
use skills::dialogue::intent::{self, Backend, Intent, IntentError};
use skills::dialogue::intent_data::{self, DataError, Example};

use crate::arg_values::BackendArg;
use crate::error_report::error_report;
use crate::output::{eprint_str, print_str, shown};

/// Train a learned skill from the project's data: what `arbor train` takes as its subcommand.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum What {
    /// The intent classifier behind `classify_intent`
    Intent(IntentArgs),
    /// The intention network behind `predict_intention`, on walks generated in the simulator
    Intention(super::train_intention::IntentionArgs),
    /// The arm's dynamics model and the touch-anticipation network behind
    /// `detect_perturbation` and `anticipate_contact`, on a simulated study
    Contact(super::train_contact::ContactArgs),
    /// The proxemics networks behind `comfort_distance` and `approach`, on a simulated
    /// study of 27 participants
    Proxemics(super::train_proxemics::ProxemicsArgs),
    /// The goal HMM behind `estimate_goal`, on trajectories tracked in the living room
    Goal(super::train_goal::GoalArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct IntentArgs {
    /// Which model to train: the built-in one, or the sentence encoder's head
    #[arg(long, value_enum, default_value = "builtin")]
    pub backend: BackendArg,

    /// A folder with train.tsv, validation.tsv and out_of_scope_validation.tsv
    /// [default: skills/data/intents]
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,

    /// More labelled sentences to train on, from elsewhere (a TSV file with the columns
    /// `text` and `label`, such as CLINC150's training split); repeated sentences are left
    /// out. May be given more than once
    #[arg(long = "extra-train", value_name = "FILE.tsv")]
    pub extra_train: Vec<PathBuf>,

    /// Fine-tune the sentence encoder before training its head (minilm only): low-rank
    /// adapters on its top layers, saved with the head. Takes a few minutes
    #[arg(long)]
    pub tune: bool,

    /// Distil the built-in model's word vectors from the installed sentence encoder first
    /// (builtin only; `arbor models install minilm`), writing
    /// skills/models/intent_word_vectors.safetensors. Takes about a minute
    #[arg(long)]
    pub distil: bool,

    /// Also print the calibration of the model trained without validation, on validation
    /// (as `arbor eval intents --calibration` prints it)
    #[arg(long)]
    pub calibration: bool,

    /// Where to write the weights [default: the shipped file under skills/models/]
    #[arg(long, value_name = "FILE.safetensors")]
    pub out: Option<PathBuf>,
}

/// The folder of the project's own sentences, from a checkout's root.
const DATA_DIR: &str = "skills/data/intents";

pub fn run(what: &What) -> ExitCode {
    match what {
        What::Intent(intent) => run_intent(intent),
        What::Intention(intention) => super::train_intention::run(intention),
        What::Contact(contact) => super::train_contact::run(contact),
        What::Proxemics(proxemics) => super::train_proxemics::run(proxemics),
        What::Goal(goal) => super::train_goal::run(goal),
    }
}

/// Why a model was not trained or not written.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Data(#[from] DataError),
    #[error("no folder `skills/models` here to hold the shipped weights (run in a checkout of arbor, or name a file with `--out`)")]
    NoModelsFolder,
    #[error("`--tune` fine-tunes the sentence encoder: use it with `--backend minilm`")]
    TuneNeedsMinilm,
    #[error("`--distil` makes the built-in model's word vectors: use it with `--backend builtin`")]
    DistilNeedsBuiltin,
    #[error("cannot distil the word vectors: {0}")]
    Distil(IntentError),
    #[error("training failed: {0}")]
    Training(IntentError),
    #[error("the trained model failed: {0}")]
    Trained(IntentError),
    #[error("cannot write `{}`: {fault}", shown(.path))]
    Write { path: PathBuf, fault: IntentError },
}

fn run_intent(args: &IntentArgs) -> ExitCode {
    match train_intent(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprint_str(&error_report(&err, None));
            ExitCode::from(2)
        }
    }
}

fn train_intent(args: &IntentArgs) -> Result<(), TrainError> {
    let backend = args.backend.backend();
    let (train, validation, origin) = read_data(args.data.as_deref())?;
    let out = match &args.out {
        Some(out) => out.clone(),
        None => {
            let shipped = Path::new("skills/models").join(shipped_name(backend));
            if !shipped.parent().is_some_and(Path::is_dir) {
                return Err(TrainError::NoModelsFolder);
            }
            shipped
        }
    };
    let mut extra = Vec::new();
    let mut from_extra = String::new();
    for path in &args.extra_train {
        let (examples, repeats) = intent_data::read_extra_file(path)?;
        let left_out = match repeats {
            0 => String::new(),
            n => format!(", {n} repeated left out"),
        };
        from_extra.push_str(&format!(" and {} from {}{left_out}", examples.len(), shown(path)));
        extra.extend(examples);
    }
    print_str(&format!(
        "training the {} intent model on {} sentences from {origin}{from_extra} (then again with the {} of validation)\n",
        backend.name(),
        train.len(),
        validation.len()
    ));
    if args.tune && backend != Backend::Minilm {
        return Err(TrainError::TuneNeedsMinilm);
    }
    let tuning = if args.tune { intent::minilm::TUNING } else { Tuning::NONE };
    if args.tune {
        print_str(&format!(
            "fine-tuning the encoder first: rank-{} adapters on its top {} layers, {} epochs (a few minutes)\n",
            tuning.rank, tuning.layers, tuning.epochs
        ));
    }
    let vectors = if args.distil {
        if backend != Backend::Builtin {
            return Err(TrainError::DistilNeedsBuiltin);
        }
        let path = Path::new("skills/models").join(VECTORS_NAME);
        if !path.parent().is_some_and(Path::is_dir) {
            return Err(TrainError::NoModelsFolder);
        }
        print_str("distilling word vectors from the installed sentence encoder (about a minute)\n");
        let encoder = intent::minilm::Encoder::installed().map_err(TrainError::Distil)?;
        let corpus: Vec<Example> = train.iter().chain(&extra).cloned().collect();
        let spinner = crate::output::working("distilling");
        let table = word_vectors::distil(&encoder, &corpus, &word_vectors::DISTILLATION);
        spinner.finish_and_clear();
        let table = table.map_err(TrainError::Distil)?;
        table.save(&path).map_err(|fault| TrainError::Write { path: path.clone(), fault })?;
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        print_str(&format!("wrote {} ({} tokens, {} KB)\n", shown(&path), table.len(), size.div_ceil(1024)));
        Some(std::sync::Arc::new(table))
    } else {
        None
    };
    // one bar, counting each stage's steps under its name
    let bar = crate::output::progress(0, "training");
    let follow = |step: intent::Step| {
        if bar.message() != step.stage {
            bar.set_message(step.stage);
            bar.set_length(step.total as u64);
            bar.reset();
        }
        bar.set_position(step.done as u64);
    };
    let trained = intent::train(backend, &train, &extra, &validation, &tuning, vectors, &follow);
    bar.finish_and_clear();
    let trained = trained.map_err(TrainError::Training)?;
    let texts: Vec<&str> = validation.iter().map(|e| e.text.as_str()).collect();
    let probabilities = trained.measured.probabilities(&texts).map_err(TrainError::Trained)?;
    let threshold = trained.measured.threshold();
    let predicted = Intent::decide_all(&probabilities, threshold);
    let evaluation = Evaluation::new(&validation, &predicted);
    let figure = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |x| format!("{x:.3}"));
    print_str(&format!(
        "validation ({} sentences): in-scope accuracy {}, unknown recall {}, accuracy {:.3}; unknown below {:.3}\n",
        evaluation.sentences(),
        figure(evaluation.in_scope_accuracy()),
        figure(evaluation.unknown_recall()),
        evaluation.accuracy(),
        threshold
    ));
    if args.calibration {
        print_str(&format!(
            "\ncalibration on validation, trained without it:\n{}\n",
            Calibration::new(&validation, &probabilities, threshold).render()
        ));
    }
    let model = trained.final_model;
    model.save(&out).map_err(|fault| TrainError::Write { path: out.clone(), fault })?;
    let size = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    let ship = match args.out {
        None => "; rebuild `arbor` to ship it",
        Some(_) => "",
    };
    print_str(&format!("wrote {} ({} KB){ship}\n", shown(&out), size.div_ceil(1024)));
    Ok(())
}

/// The built-in model's word vectors, beside its weights.
const VECTORS_NAME: &str = "intent_word_vectors.safetensors";

fn shipped_name(backend: Backend) -> &'static str {
    match backend {
        Backend::Builtin => "intent_builtin.safetensors",
        Backend::Minilm => "intent_minilm_head.safetensors",
    }
}

/// The training sentences, the validation sentences (intents and `unknown` together), and
/// where they came from.
fn read_data(dir: Option<&Path>) -> Result<(Vec<Example>, Vec<Example>, String), DataError> {
    let dir = match dir {
        Some(dir) => Some(dir.to_path_buf()),
        None => Some(PathBuf::from(DATA_DIR)).filter(|d| d.join("train.tsv").is_file()),
    };
    match dir {
        Some(dir) => {
            let mut train = Vec::new();
            for name in intent_data::TRAINING_SPLITS {
                let path = dir.join(format!("{name}.tsv"));
                // only `train.tsv` must be there
                if name == "train" || path.is_file() {
                    train.extend(intent_data::read_file(path)?);
                }
            }
            let mut validation = Vec::new();
            for name in intent_data::VALIDATION_SPLITS {
                validation.extend(intent_data::read_file(dir.join(format!("{name}.tsv")))?);
            }
            Ok((train, validation, format!("{}/", shown(&dir))))
        }
        None => Ok((
            intent_data::builtin_splits(&intent_data::TRAINING_SPLITS)?,
            intent_data::builtin_splits(&intent_data::VALIDATION_SPLITS)?,
            "the data built into arbor".to_string(),
        )),
    }
}
