//! `predict_intention` as a tree meets it, and the shipped network measured on walks it
//! never saw (another seed: other people, other walks).

mod support;

use std::fs;
use std::path::Path;

use arbor::intention_data::{self, DataOptions, Views};
use skills::intention::features::{Scaling, WINDOW};
use skills::intention::predict_intention::{shipped, ENOUGH_FRAMES};
use skills::intention::Intention;
use support::temp_dir;

/// A hall with the robot at home facing +x and one person walking up to it from 9 m.
const WORLD: &str = "size: [22, 12]
places:
  - {name: home, at: [5, 6], heading: 0}
robot: {start: home, camera: {range: 12}}
people:
  - {name: mel, behaviour: {kind: meeting, distance: 9}}
";

const TREE: &str = r#"tree main {
  wait_for_person(timeout: 10s) -> visitor
  predict_intention(person: visitor) -> intention
  say(text: "{intention.label} after {intention.frames} frames, {intention.confidence}")
  fallback {
    predict_intention(person: "nobody")
    say(text: "nobody is tracked")
  }
}
"#;

#[test]
fn a_walker_is_read_once_enough_frames_are_seen_and_a_stranger_fails() {
    let dir = temp_dir("predict_intention");
    fs::write(dir.join("mission.tree"), TREE).expect("write the tree");
    fs::write(dir.join("world.yaml"), WORLD).expect("write the world");
    let (code, stdout, stderr) = support::arbor_in(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        &["run", dir.to_str().expect("a UTF-8 path"), "--no-render", "--until", "20s", "--trace", "text"],
    );
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let said = stdout.lines().find(|l| l.contains(" after ") && l.contains(" frames, ")).expect(&stdout);
    let label = said.split("say \"").nth(1).and_then(|rest| rest.split(' ').next()).unwrap_or("");
    assert!(Intention::from_label(label).is_some(), "{said}");
    let frames: usize =
        said.split(" after ").nth(1).and_then(|r| r.split(' ').next()).and_then(|n| n.parse().ok()).expect(said);
    assert!((ENOUGH_FRAMES..=WINDOW).contains(&frames), "{said}");
    assert!(stdout.contains("\"nobody\" is not tracked"), "{stdout}");
    assert!(stdout.contains("say \"nobody is tracked\""), "{stdout}");
}

#[test]
fn the_shipped_network_beats_any_constant_answer_on_walks_it_never_saw() {
    let model = shipped().expect("the shipped weights load");
    let options = DataOptions { episodes: 27, seed: 9_001, ..DataOptions::default() };
    let episodes = intention_data::generate(&options, |_| {}).expect("generates");
    let windows = intention_data::windows(&episodes, None, Scaling::Body, 2, Views::Whole, false);
    let accuracy = model.accuracy(&windows).expect("runs");
    // a constant answer is right as often as its class is common
    let mut counts = [0usize; Intention::ALL.len()];
    for &label in &windows.labels {
        counts[label as usize] += 1;
    }
    let majority = *counts.iter().max().unwrap_or(&0) as f64 / windows.len().max(1) as f64;
    assert!(accuracy > majority + 0.3, "accuracy {accuracy:.3}, majority class {majority:.3}");
}
