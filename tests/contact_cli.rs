//! `arbor train contact`, `arbor eval contact` and `arbor eval safe_arm` as a user meets
//! them: a short training that writes models that load, the reports' last lines, and the
//! refusals. Seed 77 is another study: none of its people trained or are held out.

mod support;

use skills::contact::anticipation::AnticipationModel;
use skills::contact::labels::Labeller;
use support::{arbor_in, temp_dir};

#[test]
fn a_short_training_writes_a_labeller_and_a_network_that_load() {
    let dir = temp_dir("train_contact");
    let (code, stdout, stderr) = arbor_in(
        &dir,
        &["train", "contact", "--seed", "77", "--approaches", "1", "--babbling", "5", "--epochs", "1", "--out", "."],
    );
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("labels against the truth"), "{stdout}");
    let labeller = Labeller::load_bytes(&std::fs::read(dir.join("contact_labeller.safetensors")).expect("written"));
    assert!(labeller.expect("loads").threshold > 0.0);
    let network = std::fs::read(dir.join("contact_anticipation.safetensors")).expect("written");
    assert!(AnticipationModel::load_bytes(&network).is_ok());
}

#[test]
fn the_refusals_say_why_and_write_nothing() {
    let dir = temp_dir("contact_refused");
    let (code, _, stderr) = arbor_in(&dir, &["train", "contact", "--babbling", "2", "--out", "."]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`--babbling` needs at least 5 episodes"), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["train", "contact", "--cell", "transformer"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`transformer` is not one of lstm, gru"), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["eval", "contact", "--approaches", "0"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`--approaches` must be at least 1"), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["eval", "contact", "--model", "missing.safetensors"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("cannot read missing.safetensors"), "{stderr}");
    let (code, _, stderr) = arbor_in(&dir, &["eval", "safe_arm", "--episodes", "0"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("at least one episode is needed"), "{stderr}");
    assert!(!dir.join("contact_labeller.safetensors").exists());
}

#[test]
fn the_evaluations_end_with_their_summary_lines() {
    let dir = temp_dir("eval_contact");
    let (code, stdout, stderr) =
        arbor_in(&dir, &["eval", "contact", "--seed", "77", "--approaches", "2", "--plot", "p.png"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("| t+10 |") && stdout.contains("| ALL |"), "{stdout}");
    let last = stdout.lines().last().unwrap_or("");
    assert!(last.starts_with("mcc_all: ") && last.contains(" mcc_t1: ") && last.ends_with(" steps)"), "{stdout}");
    assert!(std::fs::read(dir.join("p.png")).expect("drawn").starts_with(b"\x89PNG"));
    let (code, stdout, stderr) = arbor_in(&dir, &["eval", "safe_arm", "--episodes", "2", "--seed", "77"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let last = stdout.lines().last().unwrap_or("");
    assert!(last.starts_with("anticipated: ") && last.ends_with("(2 episodes)"), "{stdout}");
}
