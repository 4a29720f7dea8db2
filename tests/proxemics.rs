//! The learned proxemics model behind `comfort_distance` and `approach` (issue 20), as a
//! user meets it: the shipped model knows people apart where the study says they differ
//! (a constant distance fails here), `arbor train proxemics` writes a model that loads,
//! and `arbor eval approach` scores approaches and ends with its summary line. Only the
//! study's training and validation participants are read; the held-out three are read by
//! `arbor train proxemics --held-out`, which a person runs on purpose.

mod support;

use arbor::proxemics_data::{approach_angle, Study};
use skills::faces::profile::{Gender, Profile};
use skills::proxemics::comfort::{self, ComfortModel};
use skills::proxemics::network::crossing;
use support::{arbor_in, temp_dir};

fn pearson(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let cov: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let (vx, vy): (f64, f64) = (xs.iter().map(|x| (x - mx).powi(2)).sum(), ys.iter().map(|y| (y - my).powi(2)).sum());
    if vx == 0.0 || vy == 0.0 {
        0.0
    } else {
        cov / (vx * vy).sqrt()
    }
}

#[test]
fn the_shipped_model_tells_people_apart_as_their_hand_raises_did() {
    let model = comfort::shipped().expect("the shipped model loads");
    let study = Study::generate(1);
    let known: Vec<usize> = study.train.iter().chain(&study.validation).copied().collect();
    let (mut predicted, mut measured) = (Vec::new(), Vec::new());
    for curve in study.curves(&known) {
        predicted.push(model.stop_distance(&curve.profile, curve.angle).expect("answers").distance);
        measured.push(crossing(&curve.target, 0.5).expect("every curve crosses the middle"));
    }
    let r = pearson(&predicted, &measured);
    let error = predicted.iter().zip(&measured).map(|(p, m)| (p - m).abs()).sum::<f64>() / predicted.len() as f64;
    // a constant distance has no correlation at all, and the fixed formula knows only angles
    assert!(r > 0.8, "correlation with the measured middle distances {r:.3}");
    assert!(error < 0.08, "mean error {error:.3} m");

    let reference =
        Profile { gender: Some(Gender::Male), age: Some(30), robot_experience: Some(1), ..Profile::default() };
    let at = |p: &Profile, degrees: f64| model.stop_distance(p, approach_angle(degrees)).expect("answers").distance;
    let woman = Profile { gender: Some(Gender::Female), ..reference };
    let pet_owner = Profile { has_pets: Some(true), ..reference };
    assert!(at(&reference, 90.0) < at(&reference, 0.0) - 0.1, "the side is closer than the front");
    assert!(at(&woman, 0.0) > at(&reference, 0.0), "women keep more distance");
    assert!(at(&pet_owner, 0.0) < at(&reference, 0.0), "pet owners let a robot closer");
}

#[test]
fn a_short_training_writes_a_model_that_loads_and_the_refusals_say_why() {
    let dir = temp_dir("train_proxemics");
    let (code, stdout, stderr) = arbor_in(
        &dir,
        &[
            "train",
            "proxemics",
            "--seed",
            "77",
            "--repeats",
            "1",
            "--epochs",
            "1",
            "--cores",
            "ff",
            "-o",
            "p.safetensors",
        ],
    );
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("study: 27 participants (23 training, 1 validation, 3 held out), 324 approaches"),
        "{stdout}"
    );
    assert!(stdout.contains("chose FF"), "{stdout}");
    let bytes = std::fs::read(dir.join("p.safetensors")).expect("written");
    assert_eq!(ComfortModel::from_bytes(&bytes).expect("loads").core_name(), "FF");

    let (code, _, stderr) = arbor_in(&dir, &["train", "proxemics", "--cores", "transformer"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`transformer` is not one of ff, gru, lstm"), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["train", "proxemics", "--repeats", "0", "-o", "q.safetensors"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`--repeats` and `--epochs` must be at least 1"), "{stderr}");
    assert!(!dir.join("q.safetensors").exists());
}

#[test]
fn eval_approach_scores_every_approach_three_ways() {
    let dir = temp_dir("eval_approach");
    let (code, stdout, stderr) = arbor_in(&dir, &["eval", "approach", "--episodes", "4", "--seed", "77"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    for arm in ["learned, profiles in the face database", "learned, nothing known", "fixed formula"] {
        let row = stdout.lines().find(|l| l.starts_with(&format!("| {arm}"))).unwrap_or_else(|| panic!("{stdout}"));
        assert!(row.contains("| 4 |"), "{row}");
    }
    let last = stdout.lines().last().unwrap_or_default();
    assert!(last.starts_with("in_band: 0.") || last.starts_with("in_band: 1."), "{last}");
    assert!(last.ends_with("(4 approaches)"), "{last}");
}
