//! `arbor eval intents` and `arbor train intent` through the binary.

use std::path::Path;
use std::process::Command;

fn arbor(args: &[&str]) -> (Option<i32>, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_arbor"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("ARBOR_MODELS", std::env::temp_dir().join("arbor-no-models-here"))
        .output()
        .expect("arbor runs");
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stdout).into(),
        String::from_utf8_lossy(&output.stderr).into(),
    )
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("arbor-intents-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `arbor eval intents` on the shipped validation files (the test files are read only on
/// purpose, docs/SKILLS.md).
const EVAL_VALIDATION: &[&str] =
    &["eval", "intents", "skills/data/intents/validation.tsv", "skills/data/intents/out_of_scope_validation.tsv"];

#[test]
fn eval_reports_per_intent_figures_and_ends_with_the_accuracy_line() {
    let (code, stdout, stderr) = arbor(&[EVAL_VALIDATION, &["--backend", "builtin"]].concat());
    assert_eq!(code, Some(0), "{stderr}");
    let last = stdout.lines().last().expect("output");
    // The shipped weights learnt from these sentences too, so this is a regression pin, not a
    // measure of generalisation; the test files are read only on purpose (docs/SKILLS.md).
    assert_eq!(last, "accuracy: 1.000 (100 sentences)", "{stdout}");
    // the whole report: a row of figures for each intent and `unknown`, the confusion
    // matrix, in-scope accuracy and unknown recall
    insta::assert_snapshot!("eval_intents_builtin", stdout);
}

#[test]
fn a_bad_file_is_a_located_error() {
    let dir = temp_dir("bad");
    let file = dir.join("bad.tsv");
    std::fs::write(&file, "text\tlabel\nhello\tgreting\nno tab here\n").expect("write");
    let (code, stdout, stderr) = arbor(&["eval", "intents", file.to_str().expect("utf-8"), "--backend", "builtin"]);
    assert_eq!(code, Some(2), "{stdout}");
    assert!(stderr.contains("bad.tsv:2: unknown label `greting` (did you mean `greeting`?)"), "{stderr}");
    assert!(stderr.contains("bad.tsv:3:"), "{stderr}");
    let (code, _, stderr) = arbor(&["eval", "intents", "nowhere.tsv"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("nowhere.tsv: cannot read the file: no such file or folder"), "{stderr}");
}

#[test]
fn train_writes_weights_that_eval_measures_as_train_reported() {
    let dir = temp_dir("train");
    let out = dir.join("model.safetensors");
    let (code, stdout, stderr) = arbor(&["train", "intent", "--out", out.to_str().expect("utf-8")]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("validation (100 sentences): in-scope accuracy 0."), "{stdout}");
    assert!(Path::new(&out).is_file());
    let (code, stdout, stderr) =
        arbor(&["eval", "intents", "skills/data/intents/train.tsv", "--model", out.to_str().expect("utf-8")]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.starts_with("backend: builtin"), "{stdout}");
    // damaged weights are an error, not a panic
    std::fs::write(&out, b"not weights").expect("write");
    let (code, _, stderr) =
        arbor(&["eval", "intents", "skills/data/intents/validation.tsv", "--model", out.to_str().expect("utf-8")]);
    assert_eq!(code, Some(2), "{stderr}");
    // only the sentence encoder can be fine-tuned, and nothing is written when refused
    std::fs::remove_file(&out).expect("remove");
    let (code, _, stderr) = arbor(&["train", "intent", "--tune", "--out", out.to_str().expect("utf-8")]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(stderr, "error: `--tune` fine-tunes the sentence encoder: use it with `--backend minilm`\n");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn train_takes_extra_sentences_leaves_their_repeats_out_and_refuses_a_bad_file() {
    let dir = temp_dir("extra");
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).expect("write");
    write("train.tsv", "text\tlabel\nhello\tgreeting\nbye\tgoodbye\nwhere is the toilet\tbathroom\n");
    write("validation.tsv", "text\tlabel\nhi\tgreeting\nsee you\tgoodbye\n");
    write("out_of_scope_validation.tsv", "text\tlabel\nmy train is late\tunknown\n");
    write(
        "more.tsv",
        "text\tlabel\tsource\ngood morning\tgreeting\tx\nGood morning!\tgreeting\ty\nwhat time is it\ttime\tx\n",
    );
    write("bad.tsv", "text\tlabel\nhey\tgreting\n");
    let path = |name: &str| dir.join(name).to_str().expect("utf-8").to_string();
    let out = path("model.safetensors");
    let data = dir.to_str().expect("utf-8").to_string();
    let (code, stdout, stderr) =
        arbor(&["train", "intent", "--data", &data, "--extra-train", &path("more.tsv"), "--out", &out]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("on 3 sentences from"), "{stdout}");
    assert!(stdout.contains("and 2 from") && stdout.contains("more.tsv, 1 repeated left out"), "{stdout}");
    assert!(Path::new(&out).is_file());
    std::fs::remove_file(&out).expect("remove");
    let (code, _, stderr) =
        arbor(&["train", "intent", "--data", &data, "--extra-train", &path("bad.tsv"), "--out", &out]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("bad.tsv:2: unknown label `greting` (did you mean `greeting`?)"), "{stderr}");
    assert!(!Path::new(&out).exists(), "nothing is written when the data is bad");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn calibration_prints_the_reliability_table_and_accuracy_against_coverage() {
    let (code, stdout, stderr) = arbor(&[EVAL_VALIDATION, &["--backend", "builtin", "--calibration"]].concat());
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("expected calibration error: 0."), "{stdout}");
    // one row per tenth of confidence, and one per threshold, the model's marked
    assert_eq!(stdout.lines().filter(|l| l.trim_start().starts_with("0.") && l.contains('–')).count(), 10, "{stdout}");
    assert_eq!(stdout.matches("(the model's)").count(), 1, "{stdout}");
    // the same report follows, and the last line is still the accuracy
    assert!(stdout.lines().last().is_some_and(|l| l.starts_with("accuracy: ")), "{stdout}");
    // validation is not the test split: nothing to log
    assert!(!stderr.contains("test split"), "{stderr}");
}
