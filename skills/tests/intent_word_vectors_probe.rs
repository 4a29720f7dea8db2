//! A measurement for a decision the team has to make (issue 6): would static word vectors
//! distilled from the sentence encoder let the built-in model place sentences with words
//! it never saw in training? Each whole word of the encoder's vocabulary is encoded alone
//! (as Model2Vec distils a sentence transformer), a sentence is the mean of its words'
//! vectors, and the built-in model's classifier reads that beside its n-grams. Validation
//! files only; nothing here is shipped. Ignored: it needs the encoder (`arbor models
//! install minilm`) and a minute or two.
//!
//! ```text
//! cargo test -p arbor-skills --test intent_word_vectors_probe -- --ignored --nocapture
//! ```

use std::collections::HashMap;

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

struct Probe<'a> {
    table: &'a HashMap<String, Vec<f32>>,
    reads: Reads,
    head: Classifier,
}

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

#[test]
#[ignore]
fn distilled_word_vectors_on_validation() {
    if !minilm::is_installed() {
        println!("skipped: needs the encoder (`arbor models install minilm`)");
        return;
    }
    let encoder = Encoder::installed().expect("loads");
    let words: Vec<String> = encoder
        .vocabulary()
        .into_iter()
        .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_lowercase()))
        .collect();
    let vectors = encoder.encode(&words.iter().map(String::as_str).collect::<Vec<_>>()).expect("encodes");
    let table: HashMap<String, Vec<f32>> = words.into_iter().zip(vectors).collect();
    println!("{} whole words distilled", table.len());
    let train: Vec<Example> = builtin_splits(&TRAINING_SPLITS).expect("shipped");
    let validation: Vec<Example> = builtin_splits(&VALIDATION_SPLITS).expect("shipped");
    let labels: Vec<usize> = train.iter().map(|e| class_of(&e.label).expect("a label")).collect();
    for reads in [Reads::NGrams, Reads::Vectors, Reads::Both] {
        let rows: Vec<Vec<f32>> = train.iter().map(|e| row(&table, reads, &e.text)).collect();
        let mut head = Classifier::train(&rows, &labels, INTENTS.len() + 1, &TRAINING).expect("trains");
        head.threshold = threshold_for(&validation, |texts| {
            head.probabilities(&texts.iter().map(|t| row(&table, reads, t)).collect::<Vec<_>>())
        })
        .expect("a threshold");
        let probe = Probe { table: &table, reads, head };
        let texts: Vec<&str> = validation.iter().map(|e| e.text.as_str()).collect();
        let e = Evaluation::new(&validation, &probe.classify(&texts).expect("classifies"));
        println!(
            "PROBE {reads:?}: validation accuracy {:.3}, in-scope {:.3?}, unknown recall {:.3?}",
            e.accuracy(),
            e.in_scope_accuracy(),
            e.unknown_recall()
        );
    }
}
