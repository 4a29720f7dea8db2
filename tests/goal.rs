//! `estimate_goal` as a tree meets it, and the shipped goal model measured on the
//! validation trajectories of its training seed (the held-out seed is read only by
//! `arbor eval goal`, and docs/SKILLS.md logs each read).

mod support;

use std::fs;
use std::path::Path;

use arbor::goal_data::{self, Split, DISCOVERING};
use arbor::goal_eval;
use skills::goal::shipped;
use support::temp_dir;

/// The living room with one person coming in at the door and going to the work table.
fn living_room_with(behaviour: &str) -> String {
    let room = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/living_room/world.yaml"))
        .expect("the living room's world");
    let walls_to_places = room.split("\npeople:").next().expect("the room before its people");
    format!("{walls_to_places}\npeople:\n  - {{name: ada, start: door, speed: 1.0, behaviour: {behaviour}}}\n")
}

const TREE: &str = r#"tree main {
  wait_for_person(timeout: 10s) -> visitor
  wait(6s)
  estimate_goal(person: visitor) -> goal
  say(text: "going to {goal.label} p={goal.probability} after {goal.points} points by {goal.path}")
  fallback {
    estimate_goal(person: "nobody")
    say(text: "nobody is tracked")
  }
}
"#;

fn run_tree(world: &str) -> (Option<i32>, String, String) {
    let dir = temp_dir("estimate_goal");
    fs::write(dir.join("mission.tree"), TREE).expect("write the tree");
    fs::write(dir.join("world.yaml"), world).expect("write the world");
    support::arbor_in(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        &["run", dir.to_str().expect("a UTF-8 path"), "--no-render", "--until", "20s", "--trace", "text"],
    )
}

#[test]
fn a_visitor_walking_to_the_work_table_is_read_as_going_there_and_a_stranger_fails() {
    let (code, stdout, stderr) = run_tree(&living_room_with("{kind: go_to, place: work table}"));
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let said = stdout.lines().find(|l| l.contains("going to ")).expect(&stdout);
    assert!(said.contains("going to work table p="), "{said}");
    let points: usize =
        said.split(" after ").nth(1).and_then(|r| r.split(' ').next()).and_then(|n| n.parse().ok()).expect(said);
    // the whole trail since the track was confirmed, five points a second: the six
    // seconds waited and what came before
    assert!((30..=55).contains(&points), "{said}");
    // the trace quotes the said text, so the path's quotes come escaped
    assert!(said.contains(r#"work table\"]"#), "the path ends at the work table: {said}");
    assert!(stdout.contains("\"nobody\" is not tracked"), "{stdout}");
}

#[test]
fn in_a_room_it_was_not_trained_for_the_skill_says_so() {
    let world = "size: [12, 9]\nplaces:\n  - {name: home, at: [2, 2], heading: 0}\nrobot: {start: home}\npeople:\n  - {name: bo, start: {at: [3.5, 2], heading: 180}, behaviour: {kind: stand}}\n";
    let (code, stdout, stderr) = run_tree(world);
    let all = format!("{stdout}{stderr}");
    assert_ne!(code, Some(0), "{all}");
    assert!(all.contains("trained for a 8 × 6 m room") && all.contains("12.0 × 9.0 m"), "{all}");
}

#[test]
fn the_shipped_model_reads_validation_trajectories_far_better_than_chance() {
    let model = shipped().expect("the shipped goal model loads");
    let indices: Vec<usize> = (0..320).filter(|&e| goal_data::split_of(e) == Split::Validation).collect();
    let episodes = goal_data::generate_these(&indices, 1, |_| ()).expect("generates");
    let evaluation = goal_eval::evaluate(&model, &episodes).expect("evaluates");
    // four intentions equally often: chance is 0.25, and a constant answer too
    assert_eq!(evaluation.trajectories(), 64);
    assert!(evaluation.accuracy(5) > 0.65, "{}", goal_eval::render(&evaluation));
    assert!(evaluation.accuracy(8) > 0.8, "{}", goal_eval::render(&evaluation));
    // the answer grows surer as more of the walk is seen
    assert!(evaluation.accuracy(8) > evaluation.accuracy(1), "{}", goal_eval::render(&evaluation));
    let wanderers = &evaluation.confusion_late.counts[DISCOVERING];
    assert!(wanderers[DISCOVERING] * 2 > wanderers.iter().sum::<usize>(), "{}", goal_eval::render(&evaluation));
}
