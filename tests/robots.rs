//! Missions of several robots: each robot's tree from `mission.yaml` or `<name>.tree`,
//! ticked together on one world, the trace naming the robot of each line; the mistakes a
//! mission folder can make told clearly; `arbor run` and `arbor repl` on such a folder.

mod support;

use std::fs;
use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

use arbor::mission::{self, Mission, MissionError, MissionOptions, Trace};
use arbor::report::Style;
use runtime::run::RunOptions;
use runtime::Status;
use support::{arbor_in, temp_dir};

/// Two robots facing each other across a room, 6 m apart.
const WORLD: &str = "\
size: [12, 8]
places:
  - {name: door, at: [6, 6]}
robots:
  - name: stool
    start: {at: [3, 3], heading: 0}
  - name: chair
    start: {at: [9, 3], heading: 180}
";

/// The stool speaks and waits; the chair waits longer, then speaks.
const STOOL: &str = "tree main {\n  sequence {\n    say(text: \"I am the stool\")\n    wait(0.5s)\n  }\n}\n";
const CHAIR: &str = "tree main {\n  sequence {\n    wait(1s)\n    say(text: \"I am the chair\")\n  }\n}\n";

fn setup() -> mission::Setup {
    mission::Setup { seed: None, faces: None, intents: Some(skills::dialogue::intent::Backend::Builtin), mocks: None }
}

fn folder(name: &str, files: &[(&str, &str)]) -> support::TempDir {
    let dir = temp_dir(name);
    for (file, text) in files {
        fs::write(dir.join(file), text).expect("write a mission file");
    }
    dir
}

/// The mission in `dir` run to its end: the status, the trace and the world's line.
fn run(dir: &Path, trace: Trace) -> Result<(Status, String), MissionError> {
    let mission = Mission::find(dir, None)?.expect("a mission with a world");
    let prepared = mission::prepare(&mission, &setup(), Style::PLAIN)?;
    let options = MissionOptions { run: RunOptions::default(), seed: None, trace };
    let mut text = String::new();
    let end = prepared.run(&options, |lines| text.push_str(lines));
    text.push_str(&format!("{}\n{}\n", end.world_line, end.summary.line()));
    Ok((end.summary.status, text))
}

fn error(dir: &Path) -> String {
    match run(dir, Trace::Text) {
        Ok((status, trace)) => panic!("ran ({status}):\n{trace}"),
        Err(err) => err.render(Style::PLAIN),
    }
}

#[test]
fn two_robots_run_their_trees_from_mission_yaml_and_the_trace_names_each() {
    let yaml = "world: world.yaml\nrobots:\n  stool: stool.tree\n  chair: chair.tree\n";
    let dir =
        folder("two", &[("world.yaml", WORLD), ("mission.yaml", yaml), ("stool.tree", STOOL), ("chair.tree", CHAIR)]);
    let (status, trace) = run(&dir, Trace::Text).expect("runs");
    assert_eq!(status, Status::Success, "{trace}");
    let lines: Vec<&str> = trace.lines().collect();
    // every line of a tree names its robot, after the time
    assert!(lines.contains(&"t=0.00s [stool] #2 say \"I am the stool\""), "{trace}");
    assert!(lines.contains(&"t=1.00s [chair] #3 say \"I am the chair\""), "{trace}");
    assert!(lines.contains(&"t=2.10s [stool] #0 main RUNNING -> SUCCESS"), "{trace}");
    let tree_lines = lines.iter().filter(|l| l.contains(" #")).count();
    let named = lines.iter().filter(|l| l.contains(" [stool] #") || l.contains(" [chair] #")).count();
    assert_eq!(tree_lines, named, "{trace}");
    // the run lasts until the later tree finishes (saying takes its time), and the
    // world's line names both
    assert!(
        trace.contains("; stool at (3.00, 3.00, 0°), moved 0.0 m; chair at (9.00, 3.00, -180°), moved 0.0 m, 0 bumps"),
        "{trace}"
    );
    assert!(trace.ends_with("status=SUCCESS time=2.60s faults=0\n"), "{trace}");
}

#[test]
fn without_mission_yaml_each_robot_runs_its_named_tree() {
    let dir = folder("named", &[("world.yaml", WORLD), ("stool.tree", STOOL), ("chair.tree", CHAIR)]);
    let (status, trace) = run(&dir, Trace::Dialogue).expect("runs");
    assert_eq!(status, Status::Success, "{trace}");
    assert!(trace.starts_with("t=0.00s stool: I am the stool\nt=1.00s chair: I am the chair\n"), "{trace}");
}

#[test]
fn a_failing_robot_fails_the_mission_and_the_others_run_on() {
    let failing = "tree main {\n  fail()\n}\n";
    let dir = folder("fails", &[("world.yaml", WORLD), ("stool.tree", failing), ("chair.tree", CHAIR)]);
    let (status, trace) = run(&dir, Trace::Text).expect("runs");
    assert_eq!(status, Status::Failure, "{trace}");
    assert!(trace.contains("t=1.00s [chair] #3 say \"I am the chair\""), "{trace}");
}

#[test]
fn a_tree_for_an_unknown_robot_is_named_with_a_suggestion() {
    let yaml = "robots:\n  stool: stool.tree\n  chiar: chair.tree\n";
    let dir = folder(
        "unknown",
        &[("world.yaml", WORLD), ("mission.yaml", yaml), ("stool.tree", STOOL), ("chair.tree", CHAIR)],
    );
    let report = error(&dir);
    let shown = arbor::output::shown(&dir.join("mission.yaml"));
    assert_eq!(
        report,
        format!("error: `{shown}` names the robot `chiar`, but the world has no robot of that name\n  = hint: did you mean `chair`?\n")
    );
}

#[test]
fn a_robot_without_a_tree_is_an_error() {
    let yaml = "robots:\n  stool: stool.tree\n";
    let dir = folder("missing", &[("world.yaml", WORLD), ("mission.yaml", yaml), ("stool.tree", STOOL)]);
    assert_eq!(
        error(&dir),
        "error: the robot `chair` has no tree to run\n  = hint: add `chair: chair.tree` under `robots:` in `mission.yaml`\n"
    );
    let dir = folder("missing_file", &[("world.yaml", WORLD), ("stool.tree", STOOL)]);
    assert_eq!(
        error(&dir),
        "error: the robot `chair` has no tree to run\n  = hint: add `chair.tree` beside `world.yaml`, or a `mission.yaml` naming each robot's tree\n"
    );
}

#[test]
fn one_mission_tree_for_several_robots_is_refused() {
    let dir = folder("one_tree", &[("world.yaml", WORLD), ("mission.tree", STOOL)]);
    assert_eq!(
        error(&dir),
        "error: the world has 2 robots (stool, chair), but `mission.tree` drives one\n  = hint: give each robot its tree: a `mission.yaml` with `robots:`, or one `<robot name>.tree` per robot\n"
    );
}

#[test]
fn an_unreadable_mission_yaml_is_an_error_not_a_panic() {
    for yaml in
        ["robots: [stool.tree]\n", "robots:\n", "robots:\n  stool: [1, 2]\n", "\u{0}\u{1}", "wrld: world.yaml\n"]
    {
        let dir = folder("bad_yaml", &[("world.yaml", WORLD), ("mission.yaml", yaml), ("stool.tree", STOOL)]);
        let report = error(&dir);
        let shown = arbor::output::shown(&dir.join("mission.yaml"));
        assert!(report.starts_with(&format!("error: `{shown}`: ")), "{yaml:?}: {report}");
        assert!(report.contains("  = hint: write `world: world.yaml` and `robots:`"), "{yaml:?}: {report}");
    }
}

#[test]
fn arbor_run_runs_a_folder_of_two_robots_and_draws_both() {
    let dir = folder("cli", &[("world.yaml", WORLD), ("stool.tree", STOOL), ("chair.tree", CHAIR)]);
    let (code, stdout, stderr) = arbor_in(&dir, &["run", ".", "--trace", "json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let says: Vec<&str> = stdout.lines().filter(|l| l.contains("\"say\"") || l.contains("I am the")).collect();
    assert!(says.iter().any(|l| l.contains("\"robot\":\"stool\"") && l.contains("I am the stool")), "{stdout}");
    assert!(says.iter().any(|l| l.contains("\"robot\":\"chair\"") && l.contains("I am the chair")), "{stdout}");
    let picture = fs::read_to_string(dir.join("last_run.svg")).expect("the picture");
    assert!(picture.contains(">stool<") && picture.contains(">chair<"), "both robots are labelled");
}

#[test]
fn the_repl_drives_the_robot_chosen_and_says_which() {
    let dir = folder("repl", &[("world.yaml", WORLD)]);
    let script =
        ":robot\n:robot chiar\n:robot chair\nsay(text: \"Hello from the chair\")\n:robot\n:help robot\n:quit\n";
    let mut child = Command::new(env!("CARGO_BIN_EXE_arbor"))
        .args(["repl", "world.yaml"])
        .current_dir(&*dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("arbor starts");
    let _ = child.stdin.take().expect("stdin").write_all(script.as_bytes());
    let out = child.wait_with_output().expect("arbor ends");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("arbor [stool]> :robot\nrobots: stool (typed nodes drive it), chair\n"), "{stdout}");
    assert!(stdout.contains("error: the world has no robot `chiar`\n  = hint: did you mean `chair`?\n"), "{stdout}");
    assert!(stdout.contains("typed nodes now drive `chair`; the other robots stand idle\n"), "{stdout}");
    assert!(stdout.contains("arbor [chair]> say(text: \"Hello from the chair\")\n"), "{stdout}");
    assert!(stdout.contains("t=0.00s [chair] #1 say \"Hello from the chair\""), "{stdout}");
    assert!(stdout.contains("robots: stool, chair (typed nodes drive it)\n"), "{stdout}");
    assert!(
        stdout.contains(":robot [NAME]\n  the world's robots; with a name, typed nodes drive that one"),
        "{stdout}"
    );
}

#[test]
fn arbor_sim_names_the_robots_of_a_world_of_several() {
    let world =
        format!("{WORLD}commands:\n  - {{at: 0, drive: {{speed: 0.5}}}}\n  - {{at: 1, say: \"Coming through\"}}\n");
    let dir = folder("sim", &[("world.yaml", &world)]);
    let (code, stdout, stderr) = arbor_in(&dir, &["sim", "world.yaml", "--seconds", "2", "--ascii"]);
    assert_eq!(code, Some(0), "{stderr}");
    // the scripted commands drive the first robot
    assert!(stdout.contains("t=1.00s  robot stool says \"Coming through\"\n"), "{stdout}");
    assert!(stdout.contains("> stool at (") && stdout.contains("< chair at (9.0, 3.0) heading -180 deg"), "{stdout}");
}
