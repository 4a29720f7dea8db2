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
    let (code, _, stderr) = arbor_in(&dir, &["train", "intention", "--hidden", "0"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`0` is not a count of units from 1 to 1024"), "{stderr}");
    assert!(!dir.join("w.safetensors").exists());
}

#[test]
fn eval_reports_the_classes_the_curve_the_shift_and_ends_with_the_accuracy_line() {
    let dir = temp_dir("eval_intention");
    let (code, stdout, stderr) = arbor_in(
        &dir,
        &["eval", "intention", "--episodes", "18", "--seed", "77", "--shift", "--plot", "confusion.png"],
    );
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    for label in skills::intention::Intention::ALL.map(|i| i.label()) {
        assert!(stdout.lines().any(|l| l.starts_with(label)), "{label} missing:\n{stdout}");
    }
    assert!(stdout.contains("avoiding_left as towards_left: "), "{stdout}");
    let curve: Vec<&str> = stdout.lines().skip_while(|l| !l.starts_with("early prediction")).skip(1).take(8).collect();
    assert_eq!(curve.len(), 8, "{stdout}");
    assert!(curve[0].trim_start().starts_with("4: ") && curve[7].trim_start().starts_with("32: "), "{curve:?}");
    // two people, each shifted one way: the first two ways, each against themselves unshifted
    assert!(stdout.contains("shifted people (outside the training ranges, one way each): 0."), "{stdout}");
    for kind in ["taller:", "shorter:"] {
        let line =
            stdout.lines().find(|l| l.trim_start().starts_with(kind)).unwrap_or_else(|| panic!("{kind}\n{stdout}"));
        assert!(line.contains(" as drawn for training: ") && line.ends_with(" points"), "{line}");
    }
    assert!(stdout.contains("wrote the confusion matrix to confusion.png"), "{stdout}");
    let png = std::fs::read(dir.join("confusion.png")).expect("the plot is written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let size = |at: usize| u32::from_be_bytes([png[at], png[at + 1], png[at + 2], png[at + 3]]);
    assert!(size(16) > 600 && size(20) > 600, "{} × {}", size(16), size(20));
    let last = stdout.lines().last().unwrap_or("");
    assert!(last.starts_with("accuracy: 0.") && last.ends_with(" windows)"), "{last}");
}

#[test]
fn a_plot_name_without_a_picture_format_is_refused_before_any_walk() {
    let dir = temp_dir("eval_intention_plot");
    let (code, stdout, stderr) = arbor_in(&dir, &["eval", "intention", "--plot", "confusion.jpg"]);
    assert_eq!(code, Some(2), "{stdout}");
    assert!(stderr.contains("cannot tell the picture format of `confusion.jpg`"), "{stderr}");
    assert!(stderr.contains("name it `….svg` or `….png`"), "{stderr}");
    assert!(!stdout.contains("generating"), "{stdout}");
    let (code, stdout, stderr) = arbor_in(&dir, &["eval", "intention", "--plot", "missing/confusion.png"]);
    assert_eq!(code, Some(2), "{stdout}");
    assert!(stderr.contains("cannot write `missing/confusion.png`: there is no folder `missing`"), "{stderr}");
    assert!(!stdout.contains("generating"), "{stdout}");
}

#[test]
fn eval_refuses_weights_that_are_not_a_model() {
    let dir = temp_dir("eval_intention_bad_model");
    std::fs::write(dir.join("bad.safetensors"), b"nonsense").expect("write");
    let (code, stdout, stderr) = arbor_in(&dir, &["eval", "intention", "--model", "bad.safetensors"]);
    assert_eq!(code, Some(2), "{stdout}");
    assert!(stderr.starts_with("error: bad.safetensors: "), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["eval", "intention", "--model", "missing.safetensors"]);
    assert_eq!(code, Some(2));
    assert!(stderr.starts_with("error: cannot read missing.safetensors: "), "{stderr}");
}

#[test]
fn the_greeter_is_scored_on_generated_visits() {
    let dir = temp_dir("eval_greeter");
    let (code, stdout, stderr) = arbor_in(&dir, &["eval", "corridor_greeter", "--episodes", "2", "--seed", "5"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let counted: usize = stdout
        .lines()
        .filter(|l| skills::intention::Intention::ALL.iter().any(|i| l.starts_with(i.label())))
        .map(|l| l.split_whitespace().skip(1).filter_map(|n| n.parse::<usize>().ok()).sum::<usize>())
        .sum();
    assert_eq!(counted, 6, "two episodes of three visitors:\n{stdout}");
    let last = stdout.lines().last().unwrap_or("");
    assert!(last.starts_with("right: ") && last.ends_with(" (6 visitors)"), "{last}");
    let (code, _, stderr) = arbor_in(&dir, &["eval", "corridor_greeter", "--episodes", "0"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("at least one episode is needed"), "{stderr}");
}
