//! The measurement behind the built-in intent model's word-vector settings
//! (`word_vectors::DISTILLATION`, `builtin::VECTOR_WEIGHT`; docs/SKILLS.md): the encoder's
//! tokens are encoded once, then each setting is distilled from them, the built-in
//! classifier trained on the project's training sentences, and its figures printed on the
//! validation files only. It needs the encoder (`arbor models install minilm`) and a few
//! minutes:
//!
//! ```text
//! cargo run -p arbor-skills --release --example intent_word_vectors_sweep [SETTING…]
//! ```
//!
//! A setting is `DIMENSIONS,SIF_A|none,pieces|words,VECTOR_WEIGHT` (`64,0.001,pieces,0.5`);
//! without one it runs the sweep in docs/SKILLS.md. With CLINC150's validation split beside
//! the repository (`../shared/datasets/clinc150-subset/val.tsv`) it reports on that too.

use std::process::ExitCode;

use arbor_skills::dialogue::intent::builtin::{class_of, row_weighted, threshold_for, TRAINING};
use arbor_skills::dialogue::intent::classifier::Classifier;
use arbor_skills::dialogue::intent::evaluation::Evaluation;
use arbor_skills::dialogue::intent::features::features;
use arbor_skills::dialogue::intent::minilm::{self, Encoder};
use arbor_skills::dialogue::intent::word_vectors::{encode_tokens, reduce, Distillation, WordVectors};
use arbor_skills::dialogue::intent::Intent;
use arbor_skills::dialogue::intent_data::{
    builtin_splits, read_extra_file, Example, INTENTS, TRAINING_SPLITS, VALIDATION_SPLITS,
};

/// The figures of the classifier over `row` on `validation` and on `others` (each: accuracy,
/// in-scope, unknown recall), its threshold chosen on `validation`.
fn measure(
    train: &[Example],
    validation: &[Example],
    others: &[Vec<Example>],
    row: &dyn Fn(&str) -> Vec<f32>,
) -> Result<String, String> {
    let labels =
        train.iter().map(|e| class_of(&e.label)).collect::<Result<Vec<usize>, _>>().map_err(|e| e.to_string())?;
    let rows: Vec<Vec<f32>> = train.iter().map(|e| row(&e.text)).collect();
    let mut head =
        Classifier::train(&rows, &labels, INTENTS.len() + 1, &TRAINING, &|_, _| {}).map_err(|e| e.to_string())?;
    let probabilities = |texts: &[&str]| head.probabilities(&texts.iter().map(|t| row(t)).collect::<Vec<_>>());
    let threshold = threshold_for(validation, probabilities).map_err(|e| e.to_string())?;
    head.threshold = threshold;
    let mut out = String::new();
    for examples in std::iter::once(validation).chain(others.iter().map(Vec::as_slice)) {
        let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
        let rows = head.probabilities(&texts.iter().map(|t| row(t)).collect::<Vec<_>>()).map_err(|e| e.to_string())?;
        let predicted = Intent::decide_all(&rows, threshold);
        let e = Evaluation::new(examples, &predicted);
        out.push_str(&format!(
            " | accuracy {:.3}, in-scope {:.3}, unknown recall {:.3}",
            e.accuracy(),
            e.in_scope_accuracy().unwrap_or(f64::NAN),
            e.unknown_recall().unwrap_or(f64::NAN)
        ));
    }
    Ok(out)
}

fn run() -> Result<(), String> {
    if !minilm::is_installed() {
        return Err(format!(
            "the sentence encoder is not installed in `{}`: run `arbor models install minilm`",
            minilm::install_dir().display()
        ));
    }
    let encoder = Encoder::installed().map_err(|e| e.to_string())?;
    let train = builtin_splits(&TRAINING_SPLITS).map_err(|e| e.to_string())?;
    let validation = builtin_splits(&VALIDATION_SPLITS).map_err(|e| e.to_string())?;
    let (tokens, encoded) = encode_tokens(&encoder, true).map_err(|e| e.to_string())?;
    println!("{} tokens encoded", tokens.len());
    // CLINC150's validation split, beside the repository when there
    let clinc = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/datasets/clinc150-subset/val.tsv");
    let others: Vec<Vec<Example>> = match clinc.is_file() {
        true => vec![read_extra_file(&clinc).map_err(|e| e.to_string())?.0],
        false => Vec::new(),
    };
    println!("ours (validation){}", if others.is_empty() { "" } else { " | CLINC150 val.tsv" });
    println!("n-grams alone{}", measure(&train, &validation, &others, &|t| features(t))?);
    let settings: Vec<(Distillation, f32)> =
        std::env::args().skip(1).map(|arg| parse_setting(&arg)).collect::<Result<_, _>>()?;
    let settings = match settings.is_empty() {
        false => settings,
        true => vec![
            (Distillation { dimensions: 64, sif_a: Some(1e-3), pieces: true }, 1.0),
            (Distillation { dimensions: 64, sif_a: Some(1e-3), pieces: true }, 2.0),
            (Distillation { dimensions: 64, sif_a: Some(1e-3), pieces: true }, 0.5),
            (Distillation { dimensions: 64, sif_a: None, pieces: true }, 1.0),
            (Distillation { dimensions: 64, sif_a: Some(1e-4), pieces: true }, 1.0),
            (Distillation { dimensions: 64, sif_a: Some(1e-2), pieces: true }, 1.0),
            (Distillation { dimensions: 64, sif_a: Some(1e-3), pieces: false }, 1.0),
            (Distillation { dimensions: 32, sif_a: Some(1e-3), pieces: true }, 1.0),
        ],
    };
    for (settings, weight) in settings {
        let (kept, rows): (Vec<String>, Vec<Vec<f32>>) = tokens
            .iter()
            .zip(&encoded)
            .filter(|(token, _)| settings.pieces || !token.starts_with("##"))
            .map(|(token, row)| (token.clone(), row.clone()))
            .unzip();
        let table: WordVectors = reduce(kept, &rows, &train, &settings).map_err(|e| e.to_string())?;
        let figures = measure(&train, &validation, &others, &|t| row_weighted(&table, t, weight))?;
        println!("{settings:?}, vector weight {weight}{figures}");
    }
    Ok(())
}

/// A setting on the command line: `DIMENSIONS,SIF_A|none,pieces|words,VECTOR_WEIGHT`, such
/// as `64,0.001,pieces,0.5`.
fn parse_setting(arg: &str) -> Result<(Distillation, f32), String> {
    let bad = || format!("`{arg}`: a setting is DIMENSIONS,SIF_A|none,pieces|words,VECTOR_WEIGHT");
    let parts: Vec<&str> = arg.split(',').collect();
    let [dimensions, a, pieces, weight] = parts[..] else { return Err(bad()) };
    let settings = Distillation {
        dimensions: dimensions.parse().map_err(|_| bad())?,
        sif_a: match a {
            "none" => None,
            a => Some(a.parse().map_err(|_| bad())?),
        },
        pieces: match pieces {
            "pieces" => true,
            "words" => false,
            _ => return Err(bad()),
        },
    };
    Ok((settings, weight.parse().map_err(|_| bad())?))
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(why) => {
            eprintln!("error: {why}");
            ExitCode::from(2)
        }
    }
}
