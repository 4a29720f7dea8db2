//! The contact models as the skills run them (issue 19's goal: 50 Hz, 20 ms a step, on one
//! core): the dynamics model's prediction for one step, 20 Monte Carlo passes in one batch,
//! as `detect_perturbation` makes it every control step; and one frame of the shipped
//! anticipation network (the depth grid encoded, one recurrent step, ten chances), as
//! `anticipate_contact` makes it every frame. Run with `RAYON_NUM_THREADS=1`.

use std::hint::black_box;

use arbor_skills::contact::anticipation::{GRID, STATE_ACTION};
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

    let network = arbor_skills::contact::shipped_anticipation().expect("the shipped network loads");
    let grid: Vec<u8> = (0..GRID * GRID).map(|i| if (i / GRID).is_multiple_of(9) { 170 } else { 0 }).collect();
    let state_action: Vec<f32> = (0..STATE_ACTION).map(|i| i as f32 * 0.1).collect();
    let mut memory = network.memory().expect("a memory");
    c.bench_function("anticipation_one_frame", |b| {
        b.iter(|| network.step(&mut memory, black_box(&grid), black_box(&state_action)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
