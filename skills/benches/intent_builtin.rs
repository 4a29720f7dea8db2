//! The built-in intent model as a run loads and uses it (issue 22: it loads in
//! milliseconds, without the sentence encoder): reading the shipped word-vector table and
//! weights from their bytes, and classifying one sentence.

use std::hint::black_box;

use arbor_skills::dialogue::intent::builtin::BuiltinModel;
use arbor_skills::dialogue::intent::word_vectors::WordVectors;
use arbor_skills::dialogue::intent::IntentModel;
use criterion::{criterion_group, criterion_main, Criterion};

const TABLE: &[u8] = include_bytes!("../models/intent_word_vectors.safetensors");
const WEIGHTS: &[u8] = include_bytes!("../models/intent_builtin.safetensors");

fn bench(c: &mut Criterion) {
    c.bench_function("load the word-vector table", |b| b.iter(|| WordVectors::from_bytes(black_box(TABLE))));
    c.bench_function("load the classifier", |b| b.iter(|| BuiltinModel::from_bytes(black_box(WEIGHTS))));
    let model = BuiltinModel::shipped().expect("the shipped model loads");
    c.bench_function("classify a sentence", |b| {
        b.iter(|| model.classify(black_box(&["excuse me, which way to the lavatory?"])))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
