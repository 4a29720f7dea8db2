//! The reshaping skills as trees meet them: `detect_mood` by the original's rule, robots of
//! one team not taken for people, and `reshape_intention` moving two robots in the
//! example's living room without their meeting.

mod support;

use std::fs;
use std::path::Path;

use support::temp_dir;

fn run_mission(files: &[(&str, &str)], until: &str) -> (Option<i32>, String, String) {
    let dir = temp_dir("reshape");
    for (name, text) in files {
        fs::write(dir.join(name), text).expect("write a mission file");
    }
    support::arbor_in(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        &["run", dir.to_str().expect("a UTF-8 path"), "--no-render", "--until", until, "--trace", "text"],
    )
}

/// A robot at (2, 3) facing +x, and one person walking to `to` from (5, 3) — right up to
/// it if they like: the social force would hold them half a metre off.
fn world_with_walk(to: &str) -> String {
    format!(
        "size: [8, 6]\npeople_ignore_robot: true\nplaces:\n  - {{name: home, at: [2, 3], heading: 0}}\n  - {{name: there, at: {to}, radius: 0.05}}\n\
         robot: {{start: home}}\npeople:\n  - {{name: ada, start: {{at: [5, 3], heading: 180}}, speed: 1.0, behaviour: {{kind: go_to, place: there}}}}\n"
    )
}

const MOOD_TREE: &str = r#"tree main {
  wait_for_person(timeout: 5s, within: 4m) -> visitor
  wait(4s)
  detect_mood(person: visitor, over: 3s) -> mood
  say(text: "mood {mood.label} gap {mood.gap} curiosity {mood.curiosity}")
}
"#;

fn said_mood(stdout: &str) -> &str {
    let line = stdout.lines().find(|l| l.contains("say \"mood ")).expect(stdout);
    line.split("say \"mood ").nth(1).and_then(|rest| rest.split(' ').next()).unwrap_or("")
}

#[test]
fn walking_up_to_the_robot_is_confident_and_passing_it_by_is_suspicious() {
    // to 0.62 m from the robot's centre: under 0.1 m between the bodies, straight at it
    let (code, stdout, stderr) =
        run_mission(&[("mission.tree", MOOD_TREE), ("world.yaml", &world_with_walk("[2.62, 3]"))], "10s");
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert_eq!(said_mood(&stdout), "confident", "{stdout}");
    assert!(stdout.contains("is now confident"), "the change is in the trace: {stdout}");
    // to a point 1.5 m off the robot's side: moving, but neither close nor towards it
    let (code, stdout, stderr) =
        run_mission(&[("mission.tree", MOOD_TREE), ("world.yaml", &world_with_walk("[3.5, 5]"))], "10s");
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert_eq!(said_mood(&stdout), "suspicious", "{stdout}");
}

#[test]
fn a_robot_does_not_take_its_teammate_for_a_person() {
    let world = "size: [8, 6]\nrobots:\n  - {name: stool, start: {at: [2, 2], heading: 0}, scan: {fov: 360}}\n  - {name: chair, start: {at: [3, 2], heading: 180}, scan: {fov: 360}}\npeople:\n  - {name: ada, start: {at: [2.5, 4.5], heading: -90}, behaviour: {kind: stand}}\n";
    let tree = r#"tree main {
  wait_for_person(timeout: 5s, within: 5m) -> visitor
  say(text: "found at {visitor.position}")
}
"#;
    let (code, stdout, stderr) =
        run_mission(&[("world.yaml", world), ("stool.tree", tree), ("chair.tree", tree)], "6s");
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let found: Vec<&str> = stdout.lines().filter(|l| l.contains("say \"found at ")).collect();
    assert_eq!(found.len(), 2, "{stdout}");
    for line in found {
        // the person stands at y = 4.5; the robots are at y = 2
        let y: f64 = line
            .split(", ")
            .nth(1)
            .and_then(|rest| rest.trim_end_matches(|c: char| !c.is_ascii_digit()).parse().ok())
            .expect(line);
        assert!((y - 4.5).abs() < 0.4, "a robot found its teammate, not the person: {line}");
    }
}

#[test]
fn the_example_robots_roam_by_the_visitor_and_never_meet() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (code, stdout, stderr) =
        support::arbor_in(root, &["run", "examples/reshape", "--no-render", "--until", "30s", "--trace", "text"]);
    // 3: stopped by --until while running, as the robots keep at it
    assert_eq!(code, Some(3), "{stdout}{stderr}");
    for robot in ["stool", "chair"] {
        let moves =
            stdout.lines().filter(|l| l.contains(&format!("[{robot}]")) && l.contains("log \"roam: to (")).count();
        assert!(moves >= 1, "{robot} made no move: {stdout}");
    }
    let summary = stdout.lines().find(|l| l.starts_with("world: reshape")).expect(&stdout);
    assert!(summary.ends_with(" 0 bumps"), "{summary}");
}

/// The lines of the example's story: what the world says of the visitor, the moods the
/// robots read, and what they say.
fn story(stdout: &str) -> String {
    stdout
        .lines()
        .filter(|l| {
            (l.contains(" world ada ") && !l.contains("arm") && !l.contains("body"))
                || l.contains(" is now ")
                || l.contains(" say \"")
        })
        .map(|l| format!("{l}\n"))
        .collect()
}

#[test]
fn the_example_brings_the_visitor_to_the_work_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (code, stdout, stderr) =
        support::arbor_in(root, &["run", "examples/reshape", "--no-render", "--trace", "text"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let story = story(&stdout);
    let at = |what: &str| story.find(what).unwrap_or_else(|| panic!("no `{what}` in the story:\n{story}"));
    // curious, then read as confident by a robot, then led, then there
    assert!(at("ada becomes curious") < at("is now confident"), "{story}");
    assert!(at("is now confident") < at("say \"Here is the work table\""), "{story}");
    assert!(at("ada now heads for work table") < at("ada arrives at work table"), "{story}");
    let summary = stdout.lines().find(|l| l.starts_with("world: reshape")).expect(&stdout);
    assert!(summary.ends_with(" 0 bumps"), "{summary}");
    insta::assert_snapshot!("reshape_story", story);
}

#[test]
fn eval_reshape_scores_each_crew_and_ends_with_the_summary_line() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (code, stdout, stderr) = support::arbor_in(root, &["eval", "reshape", "--episodes", "2", "--seed", "21"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    for crew in ["reshape ", "baseline ", "none "] {
        assert!(stdout.lines().any(|l| l.starts_with(crew)), "no row for {crew}: {stdout}");
    }
    let last = stdout.lines().last().unwrap_or("");
    let parts: Vec<&str> = last.split_whitespace().collect();
    assert_eq!(parts.first(), Some(&"success:"), "{last}");
    assert_eq!(&parts[2..3], ["baseline:"], "{last}");
    assert!(last.ends_with("(2 episodes)"), "{last}");
    // robots that stand still bring no one: the visitor goes where they meant to
    assert_eq!(parts.get(5), Some(&"0.00"), "{last}");
    let (code, _, stderr) = support::arbor_in(root, &["eval", "reshape", "--episodes", "0"]);
    assert_eq!(code, Some(2), "{stderr}");
}

#[test]
fn halting_reshape_intention_stops_the_robot() {
    let tree = r#"tree main {
  wait_for_person(timeout: 10s) -> visitor
  fallback {
    timeout(3s) {
      reshape_intention(person: visitor, desired: "work table", goal: "coffee table")
    }
    say(text: "stopped")
  }
  wait(2s)
  say(text: "still")
}
"#;
    let dir = temp_dir("reshape_halt");
    fs::write(dir.join("mission.tree"), tree).expect("write the tree");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = root.join("examples/living_room/world.yaml");
    let (code, stdout, stderr) = support::arbor_in(
        root,
        &[
            "run",
            dir.join("mission.tree").to_str().expect("a UTF-8 path"),
            "--world",
            world.to_str().expect("a UTF-8 path"),
            "--until",
            "30s",
            "--trace",
            "text",
        ],
    );
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("reshape_intention RUNNING -> IDLE (halted)"), "{stdout}");
    let pose_after = |said: &str| {
        let at = stdout.find(&format!("say \"{said}\"")).expect(&stdout);
        let line = stdout[at..].lines().find(|l| l.contains("RUNNING -> SUCCESS at (")).expect(&stdout);
        line.rsplit_once(" at (").map(|(_, pose)| pose.to_owned()).expect(line)
    };
    // it had moved off its home (6.6, 1.2) when halted, and stood still after
    let (stopped, still) = (pose_after("stopped"), pose_after("still"));
    assert!(!stopped.starts_with("6.60, 1.20"), "it never moved: {stdout}");
    assert_eq!(stopped, still, "it moved on after the halt: {stdout}");
}
