//! `arbor run MISSION_DIR` and `arbor eval nav` as a user meets them: the built binary,
//! its output and exit codes, and every mistake reported rather than crashed on.

mod support;

use std::fs;
use std::path::Path;
use std::process::Command;

use support::temp_dir;

/// A small world: a 12 × 8 m room with a home and a kitchen.
const ROOM: &str = "size: [12, 8]\nplaces:\n  - {name: home, at: [2, 4], heading: 0}\n  - {name: kitchen, at: [10, 4], heading: 90}\nrobot: {start: home}\n";

/// Runs `arbor args…` in the repository; exit code, stdout, stderr.
fn arbor(args: &[&str]) -> (Option<i32>, String, String) {
    support::arbor_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn mission(name: &str, tree: &str, world: &str) -> support::TempDir {
    let dir = temp_dir(name);
    fs::write(dir.join("mission.tree"), tree).expect("write the tree");
    fs::write(dir.join("world.yaml"), world).expect("write the world");
    dir
}

fn path(dir: &Path) -> &str {
    dir.to_str().expect("a UTF-8 temp path")
}

#[test]
fn a_mission_drives_to_a_place_and_its_trace_shows_where_the_robot_ended() {
    let dir = mission("drive", "tree main {\n  navigate(to: \"kitchen\")\n}\n", ROOM);
    let (code, stdout, stderr) = arbor(&["run", path(&dir), "--trace", "text"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let done = stdout.lines().find(|l| l.contains("main/navigate RUNNING -> SUCCESS")).expect("navigate succeeded");
    assert!(done.contains(" at (9.") || done.contains(" at (10."), "{done}");
    assert!(stdout.lines().any(|l| l.starts_with("world: ") && l.contains("; robot at (")), "{stdout}");
    assert!(stdout.lines().last().is_some_and(|l| l.starts_with("ticks=") && l.contains("status=SUCCESS")), "{stdout}");
}

#[test]
fn an_unknown_place_fails_the_skill_with_a_suggestion() {
    let dir = mission("unknown_place", "tree main {\n  navigate(to: \"kitchn\")\n}\n", ROOM);
    let (code, stdout, _) = arbor(&["run", path(&dir), "--trace", "text"]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(stdout.contains("failed: this world has no place named \"kitchn\"; did you mean \"kitchen\"?"), "{stdout}");
}

#[test]
fn a_folder_without_a_mission_or_world_is_explained() {
    let empty = temp_dir("empty_mission");
    let (code, _, stderr) = arbor(&["run", path(&empty), "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("no `mission.tree`"), "{stderr}");
    fs::write(empty.join("mission.tree"), "tree main { stop() }\n").expect("write");
    let (code, _, stderr) = arbor(&["run", path(&empty), "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("no `world.yaml`") && stderr.contains("--world"), "{stderr}");
    // `--world` names another one
    let world = empty.join("other.yaml");
    fs::write(&world, ROOM).expect("write");
    let (code, stdout, stderr) =
        arbor(&["run", path(&empty), "--world", world.to_str().expect("utf-8"), "--trace", "text"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
}

#[test]
fn a_bad_world_is_shown_with_its_line_and_nothing_runs() {
    let dir = mission("bad_world", "tree main { stop() }\n", "size: [12, 8]\nrobot: {start: nowhere}\n");
    let (code, stdout, stderr) = arbor(&["run", path(&dir), "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stdout.is_empty(), "{stdout}");
    assert!(stderr.contains("world.yaml:2:"), "{stderr}");
    assert!(stderr.contains("nothing was run"), "{stderr}");
}

#[test]
fn a_tree_with_mistakes_is_reported_before_the_world_runs() {
    let dir = mission("bad_tree", "tree main {\n  navigate(too: \"kitchen\")\n}\n", ROOM);
    let (code, stdout, stderr) = arbor(&["run", path(&dir), "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stdout.is_empty(), "{stdout}");
    assert!(stderr.contains("mission.tree:2:"), "{stderr}");
}

#[test]
fn render_needs_a_world_and_draws_a_mission() {
    let (code, _, stderr) = arbor(&["run", "trees/announcements.tree", "--render", "out.svg", "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("draws a run against a world"), "{stderr}");
    let dir = mission("render", "tree main {\n  navigate(to: \"kitchen\")\n}\n", ROOM);
    let picture = dir.join("run.svg");
    let (code, _, stderr) =
        arbor(&["run", path(&dir), "--render", picture.to_str().expect("utf-8"), "--trace", "text"]);
    assert_eq!(code, Some(0), "{stderr}");
    let svg = fs::read_to_string(&picture).expect("the picture was written");
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{}", &svg[..svg.len().min(80)]);
    let (code, _, stderr) = arbor(&["run", path(&dir), "--render", "run.gif", "--trace", "text"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("cannot tell the picture format"), "{stderr}");
}

#[test]
fn the_json_trace_is_one_object_per_line_with_world_events_and_poses() {
    let (code, stdout, stderr) = arbor(&["run", "examples/tour", "--trace", "json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let mut poses = 0;
    let mut world_events = 0;
    for line in stdout.lines() {
        let value: serde_json::Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
        poses += usize::from(value.get("pose").is_some());
        world_events += usize::from(value.get("event").and_then(|e| e.as_str()) == Some("world"));
    }
    assert!(poses >= 4, "a pose at each of the four navigations:\n{stdout}");
    assert!(world_events >= 4, "{stdout}");
}

#[test]
fn eval_nav_ends_with_the_summary_line() {
    let (code, stdout, stderr) = arbor(&["eval", "nav", "--episodes", "2", "--people", "4", "--seed", "9"]);
    assert_eq!(code, Some(0), "{stderr}");
    let last = stdout.lines().last().expect("output");
    assert!(last.starts_with("success: ") && last.ends_with("(2 episodes)"), "{last}");
    // piped, the progress bar draws nothing: no carriage returns, no escape codes
    assert!(!stderr.contains('\r') && !stderr.contains('\u{1b}'), "{stderr:?}");
    for field in ["collisions: ", "timeouts: ", "path_ratio: ", "intimate_intrusions: "] {
        assert!(last.contains(field), "{last}");
    }
    assert!(stdout.contains("| path_ratio |"), "the summary table:\n{stdout}");
    let (code, _, stderr) = arbor(&["eval", "nav", "--world", "no/such/world.yaml"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("cannot read the world file"), "{stderr}");
}

#[test]
fn eval_nav_people_ignore_robot_says_so_and_changes_the_episodes() {
    let run = |extra: &[&str]| {
        let mut args = vec!["eval", "nav", "--episodes", "3", "--people", "10", "--seed", "3"];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = arbor(&args);
        assert_eq!(code, Some(0), "{stderr}");
        stdout
    };
    let mode = "people ignore the robot (an invisible robot, as CrowdNav evaluates it)";
    let (seen, ignored) = (run(&[]), run(&["--people-ignore-robot"]));
    assert_eq!(ignored.lines().next(), Some(mode), "{ignored}");
    assert!(!seen.contains(mode), "{seen}");
    fn rows(out: &str) -> Vec<&str> {
        out.lines().filter(|l| l.starts_with(char::is_whitespace)).take(4).collect()
    }
    assert_eq!(rows(&seen).len(), 4, "the header and three rows:\n{seen}");
    assert_ne!(rows(&seen), rows(&ignored), "the same episodes either way:\n{seen}\n{ignored}");
    // the rest of the output keeps its form
    let last = ignored.lines().last().expect("output");
    assert!(last.starts_with("success: ") && last.ends_with("(3 episodes)"), "{last}");
}

#[test]
fn people_who_are_there_from_the_start_are_tracked_within_the_first_ticks_and_scripted_commands_are_ignored() {
    let world = format!(
        "{ROOM}people:\n  - {{name: pat, start: {{at: [6, 4], heading: 180}}, behaviour: {{kind: stand, facing: robot}}}}\ncommands:\n  - {{at: 1, drive: {{speed: 1.0}}}}\n"
    );
    // the tracker reports a person after three detections: 0.2 s at 10 Hz
    let tree = "tree main {\n  wait_for_person(timeout: 0.3s, within: 5m) -> pat\n  approach(person: pat)\n}\n";
    let dir = mission("first_tick", tree, &world);
    let (code, stdout, stderr) = arbor(&["run", path(&dir), "--trace", "text"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stderr.contains("scripted robot command is ignored (they are for `arbor sim`)"), "{stderr}");
    let done = stdout.lines().find(|l| l.contains("main/approach RUNNING -> SUCCESS")).expect("approached pat");
    // pat faces the robot, so it stops at the personal-zone edge, 1.2 m in front of her
    assert!(done.contains(" at (4.7") || done.contains(" at (4.8"), "{done}");
}

#[test]
fn listen_hears_a_visitor_once_and_ask_waits_for_the_answer() {
    let world = format!(
        "{ROOM}people:\n  - name: pat\n    start: {{at: [4, 4], heading: 180}}\n    behaviour: {{kind: stand, facing: robot}}\n    says:\n      - {{at: 1, text: \"Hello robot\"}}\n      - {{when_robot_says: \"your name\", text: \"I am Pat\"}}\n"
    );
    let tree = "tree main {\n  listen(timeout: 5s) -> heard\n  log(text: \"{heard.speaker.id} said {heard.text}\")\n  ask(question: \"What is your name?\", timeout: 5s) -> answer\n  say(text: \"Nice to meet you. You said: {answer.text}\")\n  fallback {\n    listen(timeout: 2s)\n    log(text: \"nothing more\")\n  }\n}\n";
    let dir = mission("listen", tree, &world);
    let (code, stdout, stderr) = arbor(&["run", path(&dir), "--trace", "text"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    // the robot does not know pat's name: she is the track it heard her from
    assert!(stdout.contains(r#"log "track_1 said Hello robot""#), "{stdout}");
    assert!(stdout.contains(r#"say "Nice to meet you. You said: I am Pat""#), "{stdout}");
    // the earlier lines were taken: the last listen hears nothing and fails
    assert!(stdout.contains("main/fallback/listen failed: nobody spoke"), "{stdout}");
    assert!(stdout.contains(r#"log "nothing more""#), "{stdout}");
    // without the trace, what was said and by whom, then the world's and the run's summaries
    let (_, dialogue, _) = arbor(&["run", path(&dir), "--trace", "none"]);
    let folder = dir.file_name().map(|n| n.to_string_lossy().into_owned()).expect("a folder name");
    let dialogue = dialogue.replace(&folder, "[mission folder]");
    insta::assert_snapshot!("run_listen_dialogue", dialogue);
}

/// `--interactive`: a line typed on stdin is said by the person nearest the robot, whom
/// the tree hears and answers; the mission keeps to the wall clock so that the line comes
/// in time, and the trace is the dialogue.
#[test]
fn interactive_lines_are_said_by_the_nearest_person() {
    use std::io::Write as _;
    use std::process::Stdio;

    let world = "size: [10, 6]\nplaces:\n  - {name: home, at: [2, 3], heading: 0}\nrobot: {start: home}\npeople:\n  - name: you\n    start: {at: [3.5, 3], heading: 180}\n";
    let tree = "tree main {\n  listen(timeout: 20s) -> utterance\n  classify_intent(text: utterance.text) -> intent\n  say(text: \"You asked about {intent.label}.\")\n}\n";
    let dir = mission("interactive", tree, world);
    let mut child = Command::new(env!("CARGO_BIN_EXE_arbor"))
        .args(["run", path(&dir), "--interactive", "--intents", "builtin", "--no-render"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("arbor starts");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let mut stdin = child.stdin.take().expect("a pipe");
    stdin.write_all(b"where are the toilets please\n").expect("typed");
    drop(stdin);
    let out = child.wait_with_output().expect("arbor ends");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");
    let heard = stdout.lines().position(|l| l.ends_with("you: where are the toilets please"));
    let answer = stdout.lines().position(|l| l.ends_with("robot: You asked about bathroom."));
    assert!(heard.is_some() && answer > heard, "{stdout}");
    // it waited for the line in real time: the line came after a second of simulated time
    let at: f64 = stdout
        .lines()
        .find(|l| l.ends_with("you: where are the toilets please"))
        .and_then(|l| l.strip_prefix("t="))
        .and_then(|l| l.split('s').next())
        .and_then(|t| t.parse().ok())
        .expect("a time");
    assert!(at >= 1.0, "said at {at} s");
    assert!(!stdout.contains("IDLE -> RUNNING"), "the dialogue only:\n{stdout}");
    let (code, _, stderr) = arbor(&["run", "trees/announcements.tree", "--interactive"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`--interactive` speaks for a person in a world"), "{stderr}");
}

/// What `arbor run MISSION_DIR` prints by default: the story — what is said, the world's
/// events, each skill's outcome in one line — a fraction of the full trace.
#[test]
fn by_default_a_mission_run_tells_its_story_in_a_line_per_skill() {
    let world = format!(
        "{ROOM}people:\n  - name: pat\n    start: {{at: [3.5, 5.5], heading: 180}}\n    behaviour: {{kind: stand, facing: robot}}\n    says:\n      - {{at: 1, text: \"What time is it?\"}}\n"
    );
    let tree = "tree main {\n  listen(timeout: 5s) -> heard\n  classify_intent(text: heard.text) -> intent\n  say(text: \"You asked for the {intent.label}.\")\n  navigate(to: \"kitchen\")\n  fallback {\n    listen(timeout: 1s)\n    say(text: \"Bye.\")\n  }\n}\n";
    let dir = mission("story", tree, &world);
    let (code, story, stderr) = arbor(&["run", path(&dir), "--intents", "builtin", "--no-render"]);
    assert_eq!(code, Some(0), "{story}{stderr}");
    let (_, full, _) = arbor(&["run", path(&dir), "--intents", "builtin", "--no-render", "--trace", "text"]);
    assert!(story.lines().count() * 2 < full.lines().count(), "{story}\n---\n{full}");
    assert!(!story.contains("RUNNING ->"), "{story}");
    let folder = dir.file_name().map(|n| n.to_string_lossy().into_owned()).expect("a folder name");
    insta::assert_snapshot!("run_story", story.replace(&folder, "[mission folder]"));
}
