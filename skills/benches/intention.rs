//! `predict_intention`'s network: loading the shipped weights (the goal: under 50 ms),
//! and reading five tracked people's 32-frame windows in one call (the goal: under 2 ms a
//! camera frame on one core).

use std::hint::black_box;

use arbor_skills::intention::features::{window_features, Keypoints, Scaling, WINDOW};
use arbor_skills::intention::model::{IntentionModel, Windows};
use arbor_skills::intention::Intention;
use criterion::{criterion_group, criterion_main, Criterion};

const SHIPPED: &[u8] = include_bytes!("../models/intention.safetensors");

/// A body walking across the image, its torso `torso` pixels long.
fn walk(offset: f32, torso: f32) -> Vec<Keypoints> {
    (0..WINDOW)
        .map(|t| {
            let (u, v) = (200.0 + offset + 2.0 * t as f32, 200.0);
            let mut k = [[0.0f32; 3]; 18];
            for (i, point) in k.iter_mut().enumerate() {
                let row = (i / 3) as f32;
                *point = [u + (i % 3) as f32 * 0.2 * torso, v + row * 0.3 * torso, 0.9];
            }
            k
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    c.bench_function("intention_load", |b| b.iter(|| IntentionModel::from_bytes(black_box(SHIPPED))));
    let model = IntentionModel::from_bytes(SHIPPED).expect("the shipped weights load");
    let mut windows = Windows::default();
    for person in 0..5 {
        let frames = walk(person as f32 * 40.0, 40.0 + person as f32 * 5.0);
        windows.push(&window_features(&frames, Scaling::Body, 640.0), Intention::Standing);
    }
    c.bench_function("intention_five_people", |b| b.iter(|| model.probabilities(black_box(&windows))));
}

criterion_group!(benches, bench);
criterion_main!(benches);
