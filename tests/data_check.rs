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
fn the_shipped_held_out_files_are_checked_and_their_leaks_counted() {
    // The shipped validation and test files still hold sentences seen in training (issue
    // 22's first point moves them next, and this becomes "leaks: 0"); the exact count, so
    // that any change to the files or the rule is seen.
    let (code, stdout, stderr) = check(&[]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert_eq!(
        stdout.lines().last().unwrap_or(""),
        "leaks: 50 of 211 held-out sentences (0 equal, 21 contained, 29 near), against 876 training sentences",
        "{stdout}"
    );
    // with CLINC150's training split, which the MiniLM head learns from too
    let clinc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets/clinc150-subset/train.tsv");
    if !clinc.is_file() {
        eprintln!("skipped: the CLINC150 part, as {} is not here", clinc.display());
        return;
    }
    let (code, stdout, stderr) = check(&["--training", clinc.to_str().expect("a UTF-8 path")]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("test: \"well hello\" equals "), "{stdout}");
    assert_eq!(
        stdout.lines().last().unwrap_or(""),
        "leaks: 57 of 211 held-out sentences (13 equal, 17 contained, 27 near), against 1570 training sentences",
        "{stdout}"
    );
}
