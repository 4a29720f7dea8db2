//! The sweep behind `minilm::TUNING` (docs/SKILLS.md, "Fine-tuning the encoder"): each
//! setting fine-tunes the installed encoder on the project's training sentences and
//! CLINC150's training split, trains the head, and prints the validation figures, ours and
//! CLINC's. It needs the encoder (`arbor models install minilm`), the CLINC150 subset (the
//! folder holding its `train.tsv` and `val.tsv`, `shared/datasets/clinc150-subset` beside
//! the repository), and about a minute a setting on two cores:
//!
//! ```text
//! cargo run -p arbor-skills --release --example intent_tuning_sweep -- \
//!     ../shared/datasets/clinc150-subset 0,0,0,0,1,0 8,16,2,3,32,0.001,1
//! ```
//!
//! A setting is `rank,alpha,layers,epochs,batch,learning_rate[,seed]` (seed 1 when left
//! out); rank 0 is no tuning. It prints one line a setting.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use arbor_skills::dialogue::intent::evaluation::Evaluation;
use arbor_skills::dialogue::intent::minilm::{self, Encoder, MinilmModel, TRAINING};
use arbor_skills::dialogue::intent::tuning::Tuning;
use arbor_skills::dialogue::intent::{quiet, IntentModel};
use arbor_skills::dialogue::intent_data::{
    builtin_splits, read_extra_file, Example, TRAINING_SPLITS, VALIDATION_SPLITS,
};

const USAGE: &str = "usage: intent_tuning_sweep CLINC150_FOLDER SETTING...\n  \
    a SETTING is rank,alpha,layers,epochs,batch,learning_rate[,seed]; rank 0 is no tuning";

fn figures(model: &dyn IntentModel, examples: &[Example]) -> Result<Evaluation, String> {
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    Ok(Evaluation::new(examples, &model.classify(&texts).map_err(|e| e.to_string())?))
}

/// `rank,alpha,layers,epochs,batch,learning_rate[,seed]`.
fn parse_setting(text: &str) -> Result<Tuning, String> {
    let fields: Vec<&str> = text.split(',').collect();
    if !(6..=7).contains(&fields.len()) {
        return Err(format!("`{text}` has {} fields, not 6 or 7\n{USAGE}", fields.len()));
    }
    let whole = |i: usize| fields[i].parse::<usize>().map_err(|e| format!("`{}` in `{text}`: {e}", fields[i]));
    let real = |i: usize| fields[i].parse::<f64>().map_err(|e| format!("`{}` in `{text}`: {e}", fields[i]));
    let seed = match fields.get(6) {
        Some(seed) => seed.parse::<u64>().map_err(|e| format!("`{seed}` in `{text}`: {e}"))?,
        None => 1,
    };
    Ok(Tuning {
        rank: whole(0)?,
        alpha: real(1)?,
        layers: whole(2)?,
        epochs: whole(3)?,
        batch: whole(4)?,
        learning_rate: real(5)?,
        seed,
    })
}

fn run(clinc: &Path, settings: &[String]) -> Result<(), String> {
    if !minilm::is_installed() {
        return Err(format!(
            "the sentence encoder is not installed in `{}`: run `arbor models install minilm`",
            minilm::install_dir().display()
        ));
    }
    let tunings = settings.iter().map(|s| parse_setting(s)).collect::<Result<Vec<_>, _>>()?;
    let read = |file: &str| read_extra_file(clinc.join(file)).map(|(examples, _)| examples).map_err(|e| e.to_string());
    let extra = read("train.tsv")?;
    let clinc_validation = read("val.tsv")?;
    let train = builtin_splits(&TRAINING_SPLITS).map_err(|e| e.to_string())?;
    let validation = builtin_splits(&VALIDATION_SPLITS).map_err(|e| e.to_string())?;
    let encoder = Arc::new(Encoder::installed().map_err(|e| e.to_string())?);
    for (setting, tuning) in settings.iter().zip(&tunings) {
        let model =
            MinilmModel::train_with_extra(Arc::clone(&encoder), &train, &extra, &validation, &TRAINING, tuning, &quiet)
                .map_err(|e| e.to_string())?;
        let ours = figures(&model, &validation)?;
        let theirs = figures(&model, &clinc_validation)?;
        println!(
            "{setting}: ours acc {:.3} in {:.3?} unk {:.3?} | clinc val in {:.3?} unk {:.3?}",
            ours.accuracy(),
            ours.in_scope_accuracy(),
            ours.unknown_recall(),
            theirs.in_scope_accuracy(),
            theirs.unknown_recall()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((clinc, settings)) = args.split_first().filter(|(_, settings)| !settings.is_empty()) else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    match run(&PathBuf::from(clinc), settings) {
        Ok(()) => ExitCode::SUCCESS,
        Err(why) => {
            eprintln!("error: {why}");
            ExitCode::from(2)
        }
    }
}
