//! Face identification as `detect_face` does it for every frame: read the face database
//! from disk, then identify each face in view by cosine similarity. Issue 6's goal: 5
//! people in view at 30 frames a second or more on one core (the original system: 1 Hz).
//! The database holds 50 people; criterion runs on the calling thread only.

use std::hint::black_box;

use arbor_skills::faces::db::FaceDb;
use arbor_skills::faces::{identify, open_database};
use criterion::{criterion_group, criterion_main, Criterion};

/// A unit vector of 128 numbers from a seed (`rand_pcg`), like a face model's embedding.
fn embedding(seed: u64) -> Vec<f32> {
    let mut rng: rand_pcg::Pcg64Mcg = rand::SeedableRng::seed_from_u64(seed);
    let mut next = || rand::RngExt::random::<f32>(&mut rng) - 0.5;
    let v: Vec<f32> = (0..128).map(|_| next()).collect();
    let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    v.into_iter().map(|x| x / norm).collect()
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("arbor-bench-faces-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).expect("a new database");
    for person in 0..50 {
        db.insert(&format!("person {person}"), &[embedding(person)], "09:00").expect("a new name");
    }
    db.save().expect("written");
    // five people in view: three known (noisy views of stored faces), two strangers
    let in_view: Vec<Vec<f32>> = [3u64, 17, 42, 1000, 1001]
        .iter()
        .map(|&seed| {
            let noise = embedding(seed + 7777);
            let face = embedding(seed);
            let v: Vec<f32> = face.iter().zip(&noise).map(|(f, n)| f + 0.3 * n).collect();
            let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt();
            v.into_iter().map(|x| x / norm).collect()
        })
        .collect();
    let frame = || {
        let db = open_database(Some(&path)).expect("the database reads");
        let known = in_view.iter().filter(|face| identify(db.as_ref(), face).known()).count();
        assert_eq!(known, 3, "three of the five are in the database");
        known
    };
    frame();
    c.bench_function("identify 5 faces in view, database of 50 read from disk", |b| b.iter(|| black_box(frame())));
    let db = open_database(Some(&path)).expect("the database reads");
    c.bench_function("identify 5 faces in view, database of 50 in memory", |b| {
        b.iter(|| in_view.iter().filter(|face| identify(db.as_ref(), black_box(face)).known()).count())
    });
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
