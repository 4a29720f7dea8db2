//! The example missions, run against their worlds: each one succeeds, and its whole trace
//! (the tree's events, the world's, the robot's pose at each skill's completion) is kept
//! as an insta snapshot for two seeds, so any change in what the robot does shows up in
//! review.

use std::path::Path;

use arbor::mission::{self, Mission, MissionOptions, Trace};
use arbor::report::Style;
use runtime::run::RunOptions;
use runtime::Status;

/// The built-in intent model, so that the traces do not depend on what is installed.
fn setup(seed: Option<u64>) -> mission::Setup {
    mission::Setup { seed, faces: None, intents: Some(skills::dialogue::intent::Backend::Builtin), mocks: None }
}

/// The trace, the world's summary line and the run's, as `arbor run DIR --seed S` prints them.
fn run_mission(dir: &str, seed: u64) -> (Status, String) {
    // relative to the package root (the tests' folder), so that the trace's locations are
    // the same on every machine
    let dir = Path::new(dir);
    let mission = Mission::find(dir, None).expect("a mission folder").expect("with a world");
    let prepared = mission::prepare(&mission, &setup(Some(seed)), Style::PLAIN).expect("the mission loads");
    let options = MissionOptions { run: RunOptions::default(), seed: Some(seed), trace: Trace::Text };
    let mut text = String::new();
    let end = prepared.run(&options, |lines| text.push_str(lines));
    text.push_str(&format!("{}\n{}\n", end.world_line, end.summary.line()));
    (end.summary.status, text)
}

fn check(dir: &str, seed: u64) {
    let (status, trace) = run_mission(dir, seed);
    assert_eq!(status, Status::Success, "{dir} with seed {seed} did not succeed:\n{trace}");
    assert!(!trace.contains("fault:"), "{trace}");
    assert!(!trace.contains("bumps into"), "the robot hit something:\n{trace}");
    let name = format!("{}_seed_{seed}", dir.trim_start_matches("examples/"));
    insta::assert_snapshot!(name, trace);
}

#[test]
fn the_guide_leads_the_visitor_to_the_toilets_and_comes_back_seed_1() {
    check("examples/guide", 1);
}

#[test]
fn the_guide_leads_the_visitor_to_the_toilets_and_comes_back_seed_2() {
    check("examples/guide", 2);
}

#[test]
fn the_tour_visits_three_stops_and_ends_at_home_seed_1() {
    check("examples/tour", 1);
}

#[test]
fn the_tour_visits_three_stops_and_ends_at_home_seed_2() {
    check("examples/tour", 2);
}

#[test]
fn the_corridor_greeter_reads_each_passer_by_seed_1() {
    check("examples/corridor_greeter", 1);
}

#[test]
fn the_station_master_serves_five_visitors_seed_1() {
    check("examples/station_master", 1);
}

#[test]
fn the_station_master_serves_five_visitors_seed_2() {
    check("examples/station_master", 2);
}

/// Every case of the station master's dialogue happens, in order, and the scratch copy of
/// the face database leaves the example's own file as it was.
#[test]
fn the_station_master_covers_every_case_and_leaves_its_face_database_alone() {
    let faces = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/station_master/faces.yaml");
    let before = std::fs::read(&faces).expect("the example's face database");
    let (status, trace) = run_mission("examples/station_master", 1);
    assert_eq!(status, Status::Success, "{trace}");
    let said: Vec<&str> = trace.lines().filter(|l| l.contains(" say \"")).collect();
    let said = said.join("\n");
    let expected = [
        "Hello Alice! How can I help you?",
        "It is 10:40.",
        "I already know you, Alice.",
        "Goodbye, Alice!",
        "Please follow me.",
        "Sorry, I am busy. I will be back in a moment.",
        "Here we are: the toilets are through this door.",
        "This is the ticket office",
        "That was the tour.",
        "What is your name?",
        "Thank you, Dan. I will remember you.",
        "Sorry, I did not understand. Could you say that again?",
        "It is 10:4",
        "Hello Dan! How can I help you?",
    ];
    let mut from = 0;
    for line in expected {
        let at =
            said[from..].find(line).unwrap_or_else(|| panic!("`{line}` is not said after the earlier lines:\n{said}"));
        from += at + line.len();
    }
    assert!(trace.contains("main/go_home RUNNING -> SUCCESS"), "{trace}");
    assert_eq!(std::fs::read(&faces).expect("still there"), before, "the run wrote to the example's database");
}

#[test]
fn a_mission_ends_where_it_says_and_a_guided_visitor_arrives() {
    let (_, trace) = run_mission("examples/guide", 1);
    let last_pose = trace.lines().rfind(|l| l.contains("main/go_home RUNNING -> SUCCESS"));
    let last_pose = last_pose.expect("go_home finished");
    // home is (20, 7), heading 90°
    assert!(last_pose.contains("at (20.0") || last_pose.contains("at (19.9"), "{last_pose}");
    assert!(trace.contains("main/guide RUNNING -> SUCCESS at (38."), "the robot reached the toilets' door:\n{trace}");
    assert!(trace.contains("world vera says \"Thank you very much!\""), "{trace}");
}

/// Halting a running `navigate` (here by a `timeout`) commands a standstill in the same
/// tick, and the simulated robot brakes from the very next physics step until it stands.
#[test]
fn halting_navigate_stops_the_robot_within_one_control_step() {
    use std::sync::{Arc, Mutex};

    use arbor::robot::WorldRobot;
    use skills::robot::Robot as _;

    let world = sim::load::parse_world(
        "size: [20, 10]\nplaces:\n  - {name: home, at: [2, 5], heading: 0}\n  - {name: far, at: [18, 5]}\nrobot: {start: home}\n",
        Path::new("halt.yaml"),
    )
    .expect("the world loads");
    let robot = WorldRobot::new(sim::World::new(world)).expect("a map");
    let (world, shared) = robot.shared();
    let mut registry = runtime::Registry::new();
    skills::register_all(&mut registry);
    skills::register_robot(&mut registry, shared);
    let source = "tree main {\n  timeout(3s) {\n    navigate(to: \"far\")\n  }\n}\n";
    let mut tree = runtime::compile_source("halt.tree", source, &registry, &runtime::CompileOptions::default())
        .expect("the tree compiles");
    tree.set_trace(runtime::TraceMode::On);

    let speed_at_halt = Arc::new(Mutex::new(None::<f64>));
    let options = RunOptions { max_ticks: Some(60), until: None, hz: 10.0 };
    let summary = runtime::run::run_with(
        &mut tree,
        &options,
        |tree, events| {
            let halted = events.iter().any(|e| {
                matches!(e.kind, runtime::EventKind::Status { from: Status::Running, to: Status::Idle })
                    && tree.skill_name(e.node) == Some("navigate")
            });
            if halted {
                let robot = world.lock().unwrap();
                assert_eq!(robot.commanded(), (0.0, 0.0), "the halt commanded a standstill at once");
                *speed_at_halt.lock().unwrap() = Some(robot.velocity().0);
            }
        },
        |next| {
            let mut robot = world.lock().unwrap();
            let halted_at = *speed_at_halt.lock().unwrap();
            let world = robot.world_mut();
            let mut last = world.robot().speed;
            while world.time() < next.as_secs_f64() - world.dt() * 0.5 {
                world.step();
                let speed = world.robot().speed;
                if halted_at.is_some() {
                    assert!(speed < last || speed == 0.0, "braking from {last} to {speed} after the halt");
                }
                last = speed;
            }
        },
    );
    assert_eq!(summary.status, Status::Failure, "the timeout fails after halting navigate");
    let speed = speed_at_halt.lock().unwrap().expect("navigate was halted");
    assert!(speed > 0.3, "the robot was driving when halted ({speed} m/s)");
    // the tree stopped at the timeout; brake the rest of the way and time it
    let mut robot = world.lock().unwrap();
    let limits = robot.limits();
    let world = robot.world_mut();
    let braking_steps = (speed / limits.max_accel / world.dt()).ceil() as u32 + 1;
    for _ in 0..braking_steps {
        world.step();
    }
    assert!(world.robot().speed.abs() < 1e-6, "stopped within {braking_steps} physics steps");
}

/// The pictures in the examples' READMEs are what their commands draw now: a change in
/// what the robot does must come with redrawn pictures.
#[test]
fn the_committed_mission_pictures_are_what_the_readme_commands_draw() {
    for (example, flags) in [
        ("guide", ""),
        ("tour", ""),
        ("station_master", " --intents builtin"),
        ("corridor_greeter", ""),
        ("safe_arm", ""),
    ] {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let readme = std::fs::read_to_string(root.join("examples").join(example).join("README.md")).expect("readme");
        let command = format!("arbor run examples/{example}{flags} --render examples/{example}/run.svg");
        assert!(readme.contains(&command), "{example}/README.md should show `{command}`");
        let dir = root.join("examples").join(example);
        let mission = Mission::find(&dir, None).expect("a mission").expect("with a world");
        let prepared = mission::prepare(&mission, &setup(None), Style::PLAIN).expect("loads");
        let options = MissionOptions { run: RunOptions::default(), seed: None, trace: Trace::Dialogue };
        let end = prepared.run(&options, |_| {});
        let drawn = sim::render::svg(&end.scenario, &end.recording, &sim::render::RenderOptions::default());
        let committed = std::fs::read_to_string(dir.join("run.svg")).expect("committed picture");
        assert!(committed == drawn, "examples/{example}/run.svg is stale: redraw it with `cargo run --release -- run examples/{example}{flags} --render examples/{example}/run.svg`");
    }
}

/// `arbor check` on the station master, as a user sees it (JSON, so that the snapshot does
/// not depend on colours), and its canonical layout, which is the committed file.
#[test]
fn the_station_master_checks_clean_and_is_in_canonical_layout() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_arbor"))
        .args(["check", "--format", "json", "examples/station_master"])
        .current_dir(root)
        .output()
        .expect("arbor runs");
    assert_eq!(output.status.code(), Some(0), "{}", String::from_utf8_lossy(&output.stderr));
    insta::assert_snapshot!("station_master_check", String::from_utf8_lossy(&output.stdout));
    let source = std::fs::read_to_string(root.join("examples/station_master/mission.tree")).expect("the tree");
    let formatted = lang::fmt::format_source(&source).expect("it parses");
    assert_eq!(formatted, source, "`arbor fmt` would change examples/station_master/mission.tree");
    insta::assert_snapshot!("station_master_fmt", formatted);
}
