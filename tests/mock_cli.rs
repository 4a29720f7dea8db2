//! `arbor run --mock` and `arbor test` as a user meets them: the sample folder passes, a
//! changed expectation fails with a readable diff, `--bless` writes them, and a malformed
//! rules file is a located error.

mod support;

use support::arbor_in;

use std::fs;
use std::path::Path;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of `examples/testing` to change.
fn sample_copy(name: &str) -> support::TempDir {
    let dir = support::temp_dir(name);
    for entry in fs::read_dir(repo().join("examples/testing")).expect("the sample folder") {
        let path = entry.expect("an entry").path();
        fs::copy(&path, dir.join(path.file_name().expect("a name"))).expect("copy");
    }
    dir
}

#[test]
fn the_sample_folder_passes() {
    let (code, stdout, stderr) = arbor_in(repo(), &["test", "examples/testing"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    // a line a test, then the tally
    insta::assert_snapshot!("test_sample_folder", stdout);
}

#[test]
fn a_changed_expectation_fails_with_a_diff_and_bless_writes_it_again() {
    let dir = sample_copy("mock-bless");
    let expected = dir.join("greet_by_name.expected");
    let text = fs::read_to_string(&expected).expect("read");
    fs::write(&expected, text.replace("Hello Alice!", "Hello Bob!")).expect("write");
    let (code, stdout, _) = arbor_in(&dir, &["test", "."]);
    assert_eq!(code, Some(1), "{stdout}");
    // the failing test, the diff of its trace (- Bob expected, + Alice now), the tally
    insta::assert_snapshot!("test_changed_expectation", stdout);

    let (code, stdout, _) = arbor_in(&dir, &["test", ".", "--bless"]);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(stdout.contains("2 blessed"), "{stdout}");
    assert_eq!(fs::read_to_string(&expected).expect("read"), text);
    let (code, stdout, _) = arbor_in(&dir, &["test", "."]);
    assert_eq!(code, Some(0), "{stdout}");

    // a test without an expectation fails and says how to write one
    fs::remove_file(dir.join("foreign_leaves.expected")).expect("remove");
    let (code, stdout, _) = arbor_in(&dir, &["test", "."]);
    assert_eq!(code, Some(1));
    insta::assert_snapshot!("test_missing_expectation", stdout);
}

#[test]
fn a_folder_without_tests_is_an_error() {
    let dir = support::temp_dir("mock-empty");
    let (code, _, stderr) = arbor_in(&dir, &["test", "."]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("no tests in `.`"), "{stderr}");
}

#[test]
fn run_with_mock_rules_records_every_call_and_warns_of_rules_that_match_nothing() {
    let dir = sample_copy("mock-run");
    fs::write(
        dir.join("rules.yaml"),
        "- skill: open_gripper\n  statuses: [SUCCESS]\n- skill: move_to_shelf\n  statuses: [RUNNING, SUCCESS]\n- skill: read_barcode\n  writes: {value: \"1\"}\n- path: \"main/nowhere/*\"\n",
    )
    .expect("write");
    let (code, stdout, stderr) =
        arbor_in(&dir, &["run", "foreign_leaves.tree", "--mock", "rules.yaml", "--trace", "text"]);
    assert_eq!(code, Some(0), "{stderr}");
    // a note for each leaf a rule declares, a warning for the rule that matches no node
    insta::assert_snapshot!("mock_run_stderr", stderr);
    // every call, a tick that changes no status (move_to_shelf RUNNING twice) all the same
    insta::assert_snapshot!("mock_run_trace", stdout);
    let (code, stdout, _) = arbor_in(&dir, &["run", "foreign_leaves.tree", "--mock", "rules.yaml", "--trace", "json"]);
    assert_eq!(code, Some(0));
    let mock: Vec<serde_json::Value> = stdout
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|v| v["event"] == "mock")
        .collect();
    assert_eq!(mock[0]["call"], "tick");
    assert_eq!(mock[0]["path"], "main/retry/open_gripper");
    assert_eq!(mock[0]["status"], "SUCCESS");
}

#[test]
fn a_malformed_rules_file_is_a_located_error_and_nothing_runs() {
    let dir = sample_copy("mock-bad");
    fs::write(dir.join("bad.yaml"), "- skill: open_gripper\n  statuses: [SUCCESS, MAYBE]\n- skil: x\n").expect("write");
    let (code, stdout, stderr) =
        arbor_in(&dir, &["run", "foreign_leaves.tree", "--mock", "bad.yaml", "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stdout.is_empty(), "{stdout}");
    assert!(stderr.contains("bad.yaml:3:3: unknown field `skil`"), "{stderr}");
    fs::write(dir.join("bad.yaml"), "- skill: open_gripper\n  statuses: [SUCCESS, MAYBE]\n").expect("write");
    let (code, _, stderr) = arbor_in(&dir, &["run", "foreign_leaves.tree", "--mock", "bad.yaml", "--trace", "text"]);
    assert_eq!(code, Some(2));
    // the value at its line and column, the statuses that are allowed
    insta::assert_snapshot!("mock_rules_bad_status", stderr);
    // without rules, the foreign leaves are unknown nodes
    let (code, _, stderr) = arbor_in(&dir, &["run", "foreign_leaves.tree", "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("unknown node `open_gripper`"), "{stderr}");
}

#[test]
fn a_mission_runs_against_its_world_with_a_skill_mocked() {
    let dir = support::temp_dir("mock-mission");
    let rules = dir.join("rules.yaml");
    fs::write(&rules, "- skill: classify_intent\n  writes: {label: goodbye, confidence: 1.0}\n").expect("write");
    let rules = rules.to_str().expect("UTF-8").to_owned();
    let (code, stdout, stderr) = arbor_in(
        repo(),
        &["run", "examples/station_master", "--mock", &rules, "--no-render", "--trace", "none", "--until", "20s"],
    );
    assert_eq!(code, Some(3), "{stderr}");
    // whatever Alice asks, the double hears goodbye: the dialogue of the first 20 s
    insta::assert_snapshot!("mock_mission_dialogue", stdout);
    // no intent model is loaded for it, so none is named
    assert!(!stderr.contains("intents:"), "{stderr}");
}

#[test]
fn check_knows_the_leaves_that_mock_rules_declare() {
    let tree = "examples/testing/foreign_leaves.tree";
    let (code, _, stderr) = arbor_in(repo(), &["check", tree]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("unknown node `open_gripper`"), "{stderr}");
    let (code, _, stderr) = arbor_in(repo(), &["check", tree, "--mock", "examples/testing/foreign_leaves.mock.yaml"]);
    assert_eq!(code, Some(0), "{stderr}");
}
