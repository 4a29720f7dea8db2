//! A measurement for a decision the team has to make (issue 6, docs/SKILLS.md "static word
//! vectors"): would static word vectors distilled from the sentence encoder let the built-in
//! intent model place sentences with words it never saw in training?
//!
//! Each whole word of the encoder's vocabulary is encoded alone (as Model2Vec distils a
//! sentence transformer), a sentence is the mean of its words' vectors, and the built-in
//! model's classifier reads that beside its n-grams, or instead of them. It trains on the
//! project's training sentences and prints the figures on the validation files only; nothing
//! here is shipped. It needs the encoder (`arbor models install minilm`) and a minute or two:
//!
//! ```text
//! cargo run -p arbor-skills --release --example intent_word_vectors
//! ```
//!
//! It prints one line for each of what the classifier reads: n-grams (what ships), word
//! vectors, and both.

use std::collections::HashMap;
use std::process::ExitCode;

use arbor_skills::dialogue::intent::builtin::{class_of, threshold_for, TRAINING};
use arbor_skills::dialogue::intent::classifier::Classifier;
use arbor_skills::dialogue::intent::evaluation::Evaluation;
use arbor_skills::dialogue::intent::features::features;
use arbor_skills::dialogue::intent::minilm::{self, Encoder};
use arbor_skills::dialogue::intent::{Backend, IntentError, IntentModel};
use arbor_skills::dialogue::intent_data::{builtin_splits, Example, INTENTS, TRAINING_SPLITS, VALIDATION_SPLITS};

/// What a model reads: word vectors, n-grams, or both.
#[derive(Clone, Copy, Debug)]
enum Reads {
    NGrams,
    Vectors,
    Both,
}

/// The built-in classifier over what [`Reads`] says.
struct Probe<'a> {
    table: &'a HashMap<String, Vec<f32>>,
    reads: Reads,
    head: Classifier,
}

/// The normalised mean of the vectors of a sentence's known whole words.
fn sentence_vector(table: &HashMap<String, Vec<f32>>, text: &str) -> Vec<f32> {
    let size = table.values().next().map_or(0, Vec::len);
    let mut sum = vec![0.0f32; size];
    let lower = text.to_lowercase();
    for word in lower.split(|c: char| !c.is_ascii_alphabetic()).filter(|w| !w.is_empty()) {
        if let Some(vector) = table.get(word) {
            sum.iter_mut().zip(vector).for_each(|(s, v)| *s += v);
        }
    }
    let length = sum.iter().map(|x| x * x).sum::<f32>().sqrt();
    if length > 0.0 {
        sum.iter_mut().for_each(|x| *x /= length);
    }
    sum
}

fn row(table: &HashMap<String, Vec<f32>>, reads: Reads, text: &str) -> Vec<f32> {
    match reads {
        Reads::NGrams => features(text),
        Reads::Vectors => sentence_vector(table, text),
        Reads::Both => {
            let mut row = sentence_vector(table, text);
            row.extend(features(text));
            row
        }
    }
}

impl IntentModel for Probe<'_> {
    fn backend(&self) -> Backend {
        Backend::Builtin
    }

    fn probabilities(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, IntentError> {
        self.head.probabilities(&texts.iter().map(|t| row(self.table, self.reads, t)).collect::<Vec<_>>())
    }

    fn threshold(&self) -> f32 {
        self.head.threshold
    }
}

fn run() -> Result<(), String> {
    if !minilm::is_installed() {
        return Err(format!(
            "the sentence encoder is not installed in `{}`: run `arbor models install minilm`",
            minilm::install_dir().display()
        ));
    }
    let encoder = Encoder::installed().map_err(|e| e.to_string())?;
    let words: Vec<String> = encoder
        .vocabulary()
        .into_iter()
        .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_lowercase()))
        .collect();
    let vectors = encoder.encode(&words.iter().map(String::as_str).collect::<Vec<_>>()).map_err(|e| e.to_string())?;
    let table: HashMap<String, Vec<f32>> = words.into_iter().zip(vectors).collect();
    println!("{} whole words distilled", table.len());
    let train: Vec<Example> = builtin_splits(&TRAINING_SPLITS).map_err(|e| e.to_string())?;
    let validation: Vec<Example> = builtin_splits(&VALIDATION_SPLITS).map_err(|e| e.to_string())?;
    let labels =
        train.iter().map(|e| class_of(&e.label)).collect::<Result<Vec<usize>, _>>().map_err(|e| e.to_string())?;
    for reads in [Reads::NGrams, Reads::Vectors, Reads::Both] {
        let rows: Vec<Vec<f32>> = train.iter().map(|e| row(&table, reads, &e.text)).collect();
        let mut head = Classifier::train(&rows, &labels, INTENTS.len() + 1, &TRAINING).map_err(|e| e.to_string())?;
        head.threshold = threshold_for(&validation, |texts| {
            head.probabilities(&texts.iter().map(|t| row(&table, reads, t)).collect::<Vec<_>>())
        })
        .map_err(|e| e.to_string())?;
        let probe = Probe { table: &table, reads, head };
        let texts: Vec<&str> = validation.iter().map(|e| e.text.as_str()).collect();
        let e = Evaluation::new(&validation, &probe.classify(&texts).map_err(|e| e.to_string())?);
        println!(
            "{reads:?}: validation accuracy {:.3}, in-scope {:.3?}, unknown recall {:.3?}",
            e.accuracy(),
            e.in_scope_accuracy(),
            e.unknown_recall()
        );
    }
    Ok(())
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
