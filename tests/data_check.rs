//! `arbor data check`: held-out sentences seen in training are found, each named with the
//! training sentence it leaks from, and a clean file passes.

mod support;

use std::fs;
use std::path::Path;

use support::temp_dir;

fn check(args: &[&str]) -> (Option<i32>, String, String) {
    let mut all = vec!["data", "check"];
    all.extend_from_slice(args);
    support::arbor_in(Path::new(env!("CARGO_MANIFEST_DIR")), &all)
}

#[test]
fn a_leaking_sentence_is_named_with_its_training_twin_and_a_clean_file_passes() {
    let dir = temp_dir("data_check");
    let held = dir.join("held.tsv");
    fs::write(&held, "text\tlabel\nwhere is the tolet\tbathroom\nwhat a lovely old clock tower\tunknown\n")
        .expect("write the held-out file");
    let (code, stdout, stderr) = check(&[held.to_str().expect("a UTF-8 path")]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("\"where is the tolet\" is 1 letter from train: \"where is the toilet\""), "{stdout}");
    assert!(!stdout.contains("clock tower"), "{stdout}");
    assert!(stdout.lines().last().unwrap_or("").starts_with("leaks: 1 of 2 held-out sentences"), "{stdout}");

    let clean = dir.join("clean.tsv");
    fs::write(&clean, "text\tlabel\nwhat a lovely old clock tower\tunknown\n").expect("write the clean file");
    let (code, stdout, stderr) = check(&[clean.to_str().expect("a UTF-8 path")]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");

    // a training file of one's own counts too
    let training = dir.join("mine.tsv");
    fs::write(&training, "text\tlabel\nwhat a lovely old clock tower!\tunknown\n").expect("write the training file");
    let (code, stdout, _) =
        check(&[clean.to_str().expect("a UTF-8 path"), "--training", training.to_str().expect("a UTF-8 path")]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(stdout.contains("equals"), "{stdout}");

    let (code, _, stderr) = check(&[dir.join("missing.tsv").to_str().expect("a UTF-8 path")]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("missing.tsv"), "{stderr}");
}

#[test]
fn the_shipped_held_out_files_hold_no_sentence_seen_in_training() {
    // every shipped training sentence, CLINC150's training split among them (the MiniLM
    // head learns from it), against every validation and test sentence
    let (code, stdout, stderr) = check(&[]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert_eq!(
        stdout.lines().last().unwrap_or(""),
        "leaks: 0 of 184 held-out sentences (0 equal, 0 contained, 0 reordered, 0 near), against 1570 training sentences",
        "{stdout}"
    );
}

#[test]
fn the_record_of_moved_sentences_is_true() {
    // each sentence the check moved out of validation and test still leaks, so the record
    // says why it went; were the rule loosened, this would show what it lets back in
    let (code, stdout, stderr) = check(&["skills/data/intents/moved_from_held_out.tsv"]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.lines().last().unwrap_or("").starts_with("leaks: 59 of 59 held-out sentences"), "{stdout}");
}

#[test]
fn the_shipped_clinc150_copy_is_the_shared_one() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets/clinc150-subset/train.tsv");
    if !shared.is_file() {
        eprintln!("skipped: {} is not here to compare with", shared.display());
        return;
    }
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("skills/data/clinc150/train.tsv");
    assert_eq!(fs::read(shipped).expect("the shipped copy"), fs::read(shared).expect("the shared file"));
}
