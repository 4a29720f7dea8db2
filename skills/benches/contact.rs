//! The arm's dynamics model: one step's prediction, 20 Monte Carlo passes in one batch, as
//! `detect_perturbation` will make it every control step (the 50 Hz is 20 ms).

use std::hint::black_box;

use arbor_skills::contact::dynamics::{train, DynamicsSettings, Transitions};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Transitions of a driven point, enough to fit a model the size the arm's will be.
fn data(rows: usize) -> Transitions {
    let mut rng = Pcg64Mcg::seed_from_u64(1);
    let mut out = Transitions::new(9, 3);
    for _ in 0..rows {
        let state: Vec<f32> = (0..9).map(|_| rng.random_range(-1.0..1.0)).collect();
        let action: Vec<f32> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let next: Vec<f32> = state.iter().enumerate().map(|(i, s)| s + 0.02 * action[i % 3]).collect();
        out.push(&state, &action, &next).expect("sizes");
    }
    out
}

fn bench(c: &mut Criterion) {
    let (train_set, validation) = (data(2000), data(200));
    let settings = DynamicsSettings { epochs: 2, ..DynamicsSettings::default() };
    let (model, _) = train(&train_set, &validation, &settings).expect("trains");
    let row: Vec<f32> = (0..12).map(|i| i as f32 * 0.05).collect();
    c.bench_function("dynamics_twenty_passes", |b| b.iter(|| model.predict(black_box(&[&row]), 20, 3)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
