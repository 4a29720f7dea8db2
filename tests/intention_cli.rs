//! `arbor train intention` as a user meets it: a short training that writes weights that
//! load, and the refusals.

mod support;

use skills::intention::model::IntentionModel;
use support::{arbor_in, temp_dir};

#[test]
fn a_short_training_writes_weights_that_load() {
    let dir = temp_dir("train_intention");
    let (code, stdout, stderr) =
        arbor_in(&dir, &["train", "intention", "--episodes", "45", "--epochs", "2", "--out", "w.safetensors"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let last = stdout.lines().last().unwrap_or("");
    assert!(last.starts_with("validation accuracy ") && last.ends_with("wrote w.safetensors"), "{stdout}");
    let bytes = std::fs::read(dir.join("w.safetensors")).expect("written");
    let model = IntentionModel::from_bytes(&bytes).expect("loads");
    assert_eq!((model.architecture.name(), model.hidden), ("lstm", 30));
}

#[test]
fn too_few_walks_and_an_unknown_network_are_refused() {
    let dir = temp_dir("train_intention_refused");
    let (code, _, stderr) = arbor_in(&dir, &["train", "intention", "--episodes", "10", "--out", "w.safetensors"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("10 walks leave no validation person: give at least 45"), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["train", "intention", "--architecture", "transformer"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`transformer` is not one of lstm, gru, conv, mlp"), "{stderr}");
    assert!(!dir.join("w.safetensors").exists());
}
