//! Skills sense; they never peek. Missions run through the built `arbor` against the
//! simulator, in which the people have names: what a tree can learn of them is only what
//! the robot's sensors and its face database give.

mod support;

use std::fs;
use std::path::Path;

use support::temp_dir;

/// A 10 × 8 m room; the robot at home facing +x, `person` standing 1.5 m in front of it.
fn world(person: &str, faces: bool) -> String {
    let faces = if faces { "faces: faces.yaml\n" } else { "" };
    format!(
        "size: [10, 8]\n{faces}places:\n  - {{name: home, at: [3, 4], heading: 0}}\nrobot: {{start: home, camera: {{tilt: 10}}}}\n\
         people:\n  - {{name: {person}, start: {{at: [4.5, 4], heading: 180}}, behaviour: {{kind: stand, facing: robot}}}}\n"
    )
}

/// What the robot says of the person before and after looking at their face.
const TREE: &str = r#"tree main {
  wait_for_person(timeout: 10s) -> visitor
  say(text: "before: name={visitor.name} known={visitor.known} id={visitor.id}")
  detect_face() -> face
  wait(1s)
  wait_for_person(timeout: 10s) -> again
  say(text: "after: name={again.name} known={again.known} id={again.id}")
}
"#;

fn run(dir: &Path) -> String {
    let (code, stdout, stderr) = support::arbor_in(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        &["run", dir.to_str().expect("a UTF-8 path"), "--no-render", "--until", "30s", "--trace", "text"],
    );
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    stdout
}

fn said<'a>(trace: &'a str, prefix: &str) -> &'a str {
    let line = trace.lines().find(|l| l.contains(&format!("say \"{prefix}"))).unwrap_or_else(|| panic!("{trace}"));
    line.split_once(prefix).map_or(line, |(_, rest)| rest)
}

#[test]
fn a_stranger_is_nameless_and_unknown_however_the_world_calls_them() {
    let dir = temp_dir("stranger");
    fs::write(dir.join("mission.tree"), TREE).expect("write the tree");
    fs::write(dir.join("world.yaml"), world("Mallory", false)).expect("write the world");
    let trace = run(&dir);
    let before = said(&trace, "before: ");
    let after = said(&trace, "after: ");
    assert!(before.starts_with("name= known=false id=track_"), "{before}");
    assert!(after.starts_with("name= known=false id=track_"), "{after}");
    // the tree's own lines never hold the world's name for her
    let robot_lines: Vec<&str> = trace.lines().filter(|l| l.contains("say \"")).collect();
    assert!(robot_lines.iter().all(|l| !l.contains("Mallory")), "{robot_lines:#?}");
}

#[test]
fn a_known_face_names_its_track_only_once_it_is_recognised() {
    let dir = temp_dir("known");
    fs::write(dir.join("mission.tree"), TREE).expect("write the tree");
    fs::write(dir.join("world.yaml"), world("Alice", true)).expect("write the world");
    // the station master's database, which knows Alice's face
    let faces = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/station_master/faces.yaml");
    fs::copy(faces, dir.join("faces.yaml")).expect("copy the face database");
    let trace = run(&dir);
    let before = said(&trace, "before: ");
    let after = said(&trace, "after: ");
    assert!(before.starts_with("name= known=false id=track_"), "{before}");
    assert!(after.starts_with("name=Alice known=true id=track_"), "{after}");
    let id = |text: &str| text.split("id=").nth(1).map(str::to_owned);
    assert_eq!(id(before), id(after), "the same track, now named:\n{trace}");
}

#[test]
fn who_is_speaking_is_told_by_direction_not_by_the_world() {
    // Two people stand either side of the robot; the one on its left speaks.
    let dir = temp_dir("speaker");
    let world = "size: [10, 8]\nplaces:\n  - {name: home, at: [5, 4], heading: 0}\nrobot: {start: home, earshot: 4}\n\
                 people:\n  - {name: Left, start: {at: [6, 5.5], heading: 180}, behaviour: {kind: stand, facing: robot}, says: [{when_robot_says: \"anyone\", text: \"Me, on your left!\"}]}\n\
                 \x20 - {name: Right, start: {at: [6, 2.5], heading: 180}, behaviour: {kind: stand, facing: robot}}\n";
    let tree = r#"tree main {
  wait(1s)
  say(text: "Is anyone there?")
  listen(timeout: 10s) -> utterance
  say(text: "heard: bearing={utterance.speaker.bearing} id={utterance.speaker.id} name={utterance.speaker.name}")
}
"#;
    fs::write(dir.join("mission.tree"), tree).expect("write the tree");
    fs::write(dir.join("world.yaml"), world).expect("write the world");
    let trace = run(&dir);
    let heard = said(&trace, "heard: ");
    let bearing: f64 = heard
        .strip_prefix("bearing=")
        .and_then(|rest| rest.split(' ').next())
        .and_then(|b| b.parse().ok())
        .unwrap_or_else(|| panic!("{heard}"));
    // the speaker on the left is at +56°; the one on the right at −56°
    assert!(bearing > 0.5, "{heard}\n{trace}");
    assert!(heard.contains("id=track_") && heard.ends_with("name=\""), "{heard}");
}

#[test]
fn listen_from_a_person_keeps_only_what_their_track_says() {
    // The nearer one is bound; the farther one answers first, then the bound one speaks.
    let dir = temp_dir("listen_from");
    let world = "size: [10, 8]\nplaces:\n  - {name: home, at: [5, 4], heading: 0}\nrobot: {start: home, earshot: 4}\n\
                 people:\n  - {name: Near, start: {at: [6.2, 5], heading: 180}, behaviour: {kind: stand, facing: robot}, says: [{at: 4, text: \"It is me you asked.\"}]}\n\
                 \x20 - {name: Far, start: {at: [7, 2], heading: 180}, behaviour: {kind: stand, facing: robot}, says: [{when_robot_says: \"anyone\", text: \"Not me!\"}]}\n";
    let tree = r#"tree main {
  wait_for_person(timeout: 2s, within: 2m) -> visitor
  say(text: "Is anyone there?")
  listen(timeout: 10s, from: visitor) -> utterance
  say(text: "heard: {utterance.text} from={utterance.speaker.id} bound={visitor.id}")
}
"#;
    fs::write(dir.join("mission.tree"), tree).expect("write the tree");
    fs::write(dir.join("world.yaml"), world).expect("write the world");
    let trace = run(&dir);
    assert!(trace.contains("world Far says \"Not me!\""), "{trace}");
    let heard = said(&trace, "heard: ");
    assert!(heard.starts_with("It is me you asked. "), "{heard}\n{trace}");
    let ids: Vec<&str> = heard.split(['=', ' ', '"']).filter(|w| w.starts_with("track_")).collect();
    assert!(ids.len() == 2 && ids[0] == ids[1], "{heard}");
}
