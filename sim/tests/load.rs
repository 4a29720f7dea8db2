//! The world-file loader: good files load with their defaults and units, and every kind of
//! bad input becomes located diagnostics, never a panic or a hang.
//!
//! - `fixtures/worlds/good/*.yaml` must load;
//! - `fixtures/worlds/bad/*.yaml` are snapshotted (`world_bad@<file>.snap`): the description holds
//!   the input, the body every diagnostic as `Display` shows it, each followed by its
//!   source line and a caret under the column, so a wrong place shows in review;
//! - inputs that cannot live in a text fixture (huge, binary, not UTF-8, generated) are
//!   tests of their own below, comparing whole diagnostics.
//!
//! Review snapshot changes with `cargo insta review`.

use arbor_sim::geometry::{Point2, Pose, Vector2};
use arbor_sim::load::{
    load_world, parse_world, parse_world_bytes, LoadError, WorldDiagnostic, MAX_DIAGNOSTICS, MAX_FILE_BYTES,
};
use arbor_sim::rng::hash_name;
use arbor_sim::scenario::{
    ArmMotion, ArmSpec, ArmSweep, Behaviour, CameraSpec, Command, Facing, Follow, GridSpec, Interaction, JointNoise,
    LinkSpec, RobotSpec, ScanSpec, Scenario, Shape, SpeechTrigger, TouchKind,
};
use std::f64::consts::PI;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/worlds").join(rel)
}

fn load_ok(rel: &str) -> Scenario {
    let path = fixture(rel);
    load_world(&path).unwrap_or_else(|e| panic!("{rel} should load:\n{e}"))
}

/// Every diagnostic, each followed by the line it points at and a caret under the column.
fn render(text: &str, err: &LoadError) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    for d in &err.diagnostics {
        out.push_str(&d.to_string());
        out.push('\n');
        if let Some(source) = d.line.checked_sub(1).and_then(|i| lines.get(i)) {
            out.push_str(&format!("  | {source}\n"));
            if d.column > 0 {
                out.push_str(&format!("  | {}^\n", " ".repeat(d.column - 1)));
            }
        }
        out.push('\n');
    }
    out
}

/// A temporary file that deletes itself, named so parallel tests do not collide.
struct TempFile(PathBuf);

impl TempFile {
    fn new(name: &str) -> TempFile {
        let unique = format!("arbor-sim-load-{}-{name}", std::process::id());
        TempFile(std::env::temp_dir().join(unique))
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.0);
    }
}

fn diag(file: &Path, line: usize, column: usize, path: &str, message: &str, hint: Option<&str>) -> WorldDiagnostic {
    WorldDiagnostic {
        file: file.to_path_buf(),
        line,
        column,
        path: path.to_string(),
        message: message.to_string(),
        hint: hint.map(str::to_string),
    }
}

/// Runs `f` and says how long it took: these tests bound the loader's time on hostile
/// input. (The loader itself never reads the clock.)
#[allow(clippy::disallowed_methods, reason = "a time limit needs wall time")]
fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let started = Instant::now();
    let value = f();
    (value, started.elapsed())
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

// ---- bad files: snapshots ------------------------------------------------------------

#[test]
fn bad_files() {
    insta::glob!("fixtures/worlds/bad/*.yaml", |path| {
        let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let name = format!("bad/{}", path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default());
        let (result, took) = timed(|| parse_world(&text, Path::new(&name)));
        assert!(took < Duration::from_secs(5), "{name} took {took:?}");
        let output = match result {
            Ok(_) => "loaded without error\n".to_string(),
            Err(e) => {
                assert!(!e.diagnostics.is_empty(), "{name}: an error with no diagnostic");
                render(&text, &e)
            }
        };
        insta::with_settings!({ description => text, omit_expression => true, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("world_bad", output);
        });
    });
}

// ---- good files ----------------------------------------------------------------------

#[test]
fn good_files_load() {
    let dir = fixture("good");
    let mut count = 0;
    for entry in fs::read_dir(&dir).expect("fixtures/worlds/good") {
        let path = entry.expect("a directory entry").path();
        if path.extension().is_some_and(|e| e == "yaml") {
            load_world(&path).unwrap_or_else(|e| panic!("{} should load:\n{e}", path.display()));
            count += 1;
        }
    }
    assert!(count >= 4, "only {count} good fixtures");
}

#[test]
fn the_docs_example_loads() {
    let doc =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/WORLD.md")).expect("docs/WORLD.md");
    let start = doc.find("```yaml\n").expect("a yaml block in docs/WORLD.md") + "```yaml\n".len();
    let end = start + doc[start..].find("```").expect("the block's end");
    let world = parse_world(&doc[start..end], Path::new("docs/WORLD.md")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(world.name, "station");
    assert_eq!(world.people.len(), 5);
    assert_eq!(world.people[2].follows.as_ref().map(|f| f.distance), Some(1.2));
    let goodbye = world.people[0].speech.last().and_then(|line| line.then.as_ref());
    assert!(matches!(goodbye, Some(Behaviour::Waypoints { leave_at_end: true, .. })), "{goodbye:?}");
}

/// Each ```yaml block of docs/WORLD.md that a ```text block of diagnostics follows must
/// give exactly those diagnostics, loaded as `world.yaml`.
#[test]
fn the_docs_error_examples_are_real() {
    let doc =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/WORLD.md")).expect("docs/WORLD.md");
    let blocks: Vec<(&str, &str)> =
        doc.split("```").skip(1).step_by(2).filter_map(|block| block.split_once('\n')).collect();
    let mut checked = 0;
    for pair in blocks.windows(2) {
        let [(lang, yaml), (next, expected)] = pair else { continue };
        if *lang == "yaml" && *next == "text" && expected.starts_with("error:") {
            let err = parse_world(yaml, Path::new("world.yaml")).expect_err("the example has errors");
            assert_eq!(format!("{err}\n"), *expected);
            checked += 1;
        }
    }
    assert_eq!(checked, 2);
}

#[test]
fn a_minimal_world_takes_every_default() {
    let world = load_ok("good/minimal.yaml");
    let expected = Scenario {
        name: "minimal".to_string(),
        size: Vector2::new(10.0, 10.0),
        seed: 0,
        clock_start: 9.0 * 3600.0,
        physics_hz: 50.0,
        face_db: None,
        walls: vec![],
        obstacles: vec![],
        places: vec![],
        // No place `home`: the map's centre, facing +x.
        robot: RobotSpec { start: Pose::new(5.0, 5.0, 0.0), ..RobotSpec::default() },
        people: vec![],
        other_robots: vec![],
        people_ignore_robot: false,
        reshaping: Default::default(),
        commands: vec![],
    };
    assert_eq!(world, expected);
}

#[test]
fn empty_lists_and_nulls_mean_none() {
    let world = load_ok("good/empty_lists.yaml");
    assert!(world.walls.is_empty() && world.places.is_empty() && world.people.is_empty());
    assert_eq!(world.robot, RobotSpec { start: Pose::new(6.0, 4.0, 0.0), ..RobotSpec::default() });
}

#[test]
fn names_default_to_the_file_or_its_folder() {
    let path = Path::new("examples/station/world.yaml");
    assert_eq!(parse_world("size: [1, 1]", path).map(|w| w.name), Ok("station".to_string()));
    let path = Path::new("worlds/hall.yaml");
    assert_eq!(parse_world("size: [1, 1]", path).map(|w| w.name), Ok("hall".to_string()));
}

#[test]
fn the_station_fixture_converts_units_and_applies_defaults() {
    let w = load_ok("good/station.yaml");
    let deg = |d: f64| d.to_radians();

    assert_eq!(w.name, "station");
    assert_eq!(w.size, Vector2::new(40.0, 25.0));
    assert_eq!(w.seed, 7);
    assert_eq!(w.clock_start, 9.0 * 3600.0 + 30.0);
    assert_eq!(w.physics_hz, 100.0);
    assert_eq!(w.face_db, Some(fixture("good/faces.yaml")));

    assert_eq!(w.walls.len(), 2);
    assert!(w.walls[0].closed && w.walls[0].thickness == 0.2 && w.walls[0].segments().count() == 4);
    assert!(!w.walls[1].closed && w.walls[1].thickness == 0.1 && w.walls[1].segments().count() == 1);

    assert_eq!(w.obstacles[0].name.as_deref(), Some("ticket_office"));
    assert_eq!(
        w.obstacles[0].shape,
        Shape::Box { center: Point2::new(5.0, 20.0), half_extents: Vector2::new(2.0, 1.0), angle: deg(30.0) }
    );
    assert_eq!(w.obstacles[1].shape, Shape::Circle { center: Point2::new(20.0, 12.0), radius: 0.4 });

    let home = w.place("home").expect("home");
    assert_eq!((home.at, home.heading, home.radius), (Point2::new(20.0, 5.0), Some(PI / 2.0), 0.5));
    let cafe = w.place("cafe").expect("cafe");
    assert_eq!((cafe.heading, cafe.radius), (None, 1.0));

    let r = &w.robot;
    assert_eq!(r.start, Pose::new(20.0, 5.0, PI / 2.0), "starts at home, with its heading");
    assert_eq!((r.radius, r.max_speed, r.max_accel, r.earshot), (0.35, 0.8, 0.5, 4.0));
    assert!(close(r.max_turn_rate, PI / 2.0) && close(r.max_turn_accel, PI));
    assert_eq!(
        r.camera,
        CameraSpec {
            fov: deg(70.0),
            range: 6.0,
            height: 1.1,
            tilt: deg(12.0),
            width_px: 640,
            height_px: 480,
            pixel_noise: 2.0,
            embedding_noise: 0.1,
            max_face_angle: deg(50.0),
        }
    );
    assert_eq!(r.scan, ScanSpec { rays: 361, fov: PI, range: 10.0, noise: 0.02 });
    assert_eq!(r.grid, GridSpec { cells: 32, resolution: 0.1, noise: 0.02 });
    assert_eq!(
        r.arm,
        ArmSpec {
            mount: Vector2::new(0.1, -0.25),
            links: vec![LinkSpec {
                length: 0.5,
                min_angle: deg(-45.0),
                max_angle: deg(60.0),
                max_velocity: deg(45.0),
                max_accel: deg(90.0),
                start_angle: deg(10.0),
                mass: 1.5,
                ..LinkSpec::default()
            }],
            motion: Some(ArmMotion::Sweep(ArmSweep { from: deg(-30.0), to: deg(30.0), period: 4.0 })),
            noise: JointNoise { angle: deg(0.2), velocity: deg(2.0), torque: 0.1 },
        }
    );

    let alice = &w.people[0];
    assert_eq!((alice.name.as_str(), alice.height, alice.radius, alice.face_seed), ("alice", 1.65, 0.25, 12));
    assert_eq!(alice.start, Pose::new(2.0, 12.0, 0.0), "a place without a heading starts at 0");
    assert_eq!((alice.appear, alice.leave, alice.speed), (2.0, Some(60.0), 1.2));
    assert_eq!(
        alice.behaviour,
        Behaviour::Waypoints {
            points: vec![Point2::new(5.0, 5.0), Point2::new(30.0, 18.0), Point2::new(8.0, 2.0)],
            repeat: true,
            pause: 1.0,
            leave_at_end: false,
        }
    );
    let whens: Vec<&SpeechTrigger> = alice.speech.iter().map(|s| &s.when).collect();
    assert_eq!(
        whens,
        [
            &SpeechTrigger::At(3.0),
            &SpeechTrigger::RobotWithin(2.0),
            &SpeechTrigger::RobotSaid("hello".into()),
            &SpeechTrigger::After(2.0)
        ]
    );
    assert_eq!(alice.speech.iter().map(|s| s.repeat).collect::<Vec<_>>(), [false, true, false, false]);
    let out = Behaviour::Waypoints {
        points: vec![Point2::new(36.0, 3.0), Point2::new(2.0, 12.0)],
        repeat: false,
        pause: 0.0,
        leave_at_end: true,
    };
    assert_eq!(alice.speech.iter().map(|s| s.then.as_ref()).collect::<Vec<_>>(), [None, None, None, Some(&out)]);
    assert_eq!(alice.touch.map(|t| (t.at, t.kind)), Some((10.0, TouchKind::Feint)));

    let bob = &w.people[1];
    assert_eq!((bob.height, bob.radius, bob.speed, bob.appear, bob.leave), (1.7, 0.3, 1.34, 0.0, None));
    assert_eq!(bob.face_seed, hash_name("bob"));
    assert_eq!(bob.start, Pose::new(25.0, 20.0, -PI / 2.0));
    assert_eq!(bob.behaviour, Behaviour::GoTo { place: "toilets".into(), at: Point2::new(36.0, 3.0) });
    assert!(bob.speech.is_empty() && bob.touch.is_none());

    assert_eq!(w.people[2].behaviour, Behaviour::Stand { facing: Facing::Heading(PI) });
    assert_eq!(
        w.people[3].behaviour,
        Behaviour::Wander { area: Some((Point2::new(12.0, 12.0), Point2::new(18.0, 18.0))), pause: 3.0 }
    );
    let erin = &w.people[4];
    assert_eq!(erin.behaviour, Behaviour::Interaction { scenario: Interaction::CrossLeft, distance: 3.0 });
    assert_eq!(erin.start, r.start, "an interaction without `start` takes the robot's pose");
    assert_eq!(
        w.people[5].behaviour,
        Behaviour::Stand { facing: Facing::Place { name: "cafe".into(), at: Point2::new(30.0, 18.0) } }
    );

    let commands: Vec<(f64, &Command)> = w.commands.iter().map(|c| (c.at, &c.command)).collect();
    assert_eq!(
        commands,
        [
            (0.0, &Command::Drive { v: 0.5, w: deg(10.0) }),
            (4.0, &Command::Stop),
            (5.0, &Command::ArmTo { angles: vec![deg(45.0)], pace: 1.0 }),
            (6.0, &Command::ArmVelocity(vec![deg(30.0)])),
            (7.0, &Command::ArmSweep(ArmSweep { from: deg(-30.0), to: deg(30.0), period: 4.0 })),
            (8.0, &Command::Say("Hello, welcome to the station".into())),
        ]
    );
}

#[test]
fn follows_takes_its_defaults_and_any_plain_behaviour_after() {
    let text = r#"
size: [20, 10]
places:
  - {name: toilets, at: [15, 5]}
people:
  - name: vera
    start: {at: [3, 5]}
    follows:
      when_robot_says: "follow me"
      distance: 1.5
      until_robot_says: "here we are"
      then: {kind: go_to, place: toilets}
  - name: walt
    start: {at: [3, 8]}
    follows: {when_robot_says: "Come with me"}
  - name: xena
    start: {at: [8, 8]}
    radius: 0.5
    follows: {when_robot_says: "come"}
"#;
    let w = parse_world(text, Path::new("world.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let expected = Follow {
        when_robot_says: "follow me".into(),
        distance: 1.5,
        until_robot_says: Some("here we are".into()),
        then: Behaviour::GoTo { place: "toilets".into(), at: Point2::new(15.0, 5.0) },
    };
    assert_eq!(w.people[0].follows, Some(expected));
    // Left out: 1.2 m, follow for good, then stand facing the robot; the phrase as written
    // (matching ignores case).
    let walt = Follow {
        when_robot_says: "Come with me".into(),
        distance: 1.2,
        until_robot_says: None,
        then: Behaviour::Stand { facing: Facing::Robot },
    };
    assert_eq!(w.people[1].follows, Some(walt));
    // A wider body keeps the usual 0.6 m between the two bodies.
    assert_eq!(w.people[2].follows.as_ref().map(|f| f.distance), Some(0.5 + 0.3 + 0.6));
    assert_eq!(w.people[0].behaviour, Behaviour::Stand { facing: Facing::Robot });
}

#[test]
fn a_line_may_change_what_comes_next_and_a_walk_may_end_by_leaving() {
    let text = r#"
size: [20, 10]
places:
  - {name: entrance, at: [1, 5]}
  - {name: cafe, at: [15, 5]}
people:
  - name: vera
    start: {at: [8, 5]}
    behaviour: {kind: waypoints, points: [cafe, [12, 8]], pause: 1, leave_at_end: true}
    says:
      - {when_robot_within: 2.5, text: "Hello!"}
      - {when_robot_says: "goodbye", text: "Bye!", then: {kind: waypoints, points: [entrance], leave_at_end: true}}
      - {after: 1, text: "Coffee first", then: {kind: go_to, place: cafe}, repeat: true}
  - name: walt
    start: {at: [3, 8]}
    follows: {when_robot_says: "follow me", then: {kind: waypoints, points: [entrance], leave_at_end: false}}
"#;
    let w = parse_world(text, Path::new("world.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let vera = &w.people[0];
    assert_eq!(
        vera.behaviour,
        Behaviour::Waypoints {
            points: vec![Point2::new(15.0, 5.0), Point2::new(12.0, 8.0)],
            repeat: false,
            pause: 1.0,
            leave_at_end: true,
        }
    );
    let thens: Vec<Option<&Behaviour>> = vera.speech.iter().map(|s| s.then.as_ref()).collect();
    let out =
        Behaviour::Waypoints { points: vec![Point2::new(1.0, 5.0)], repeat: false, pause: 0.0, leave_at_end: true };
    let cafe = Behaviour::GoTo { place: "cafe".into(), at: Point2::new(15.0, 5.0) };
    assert_eq!(thens, [None, Some(&out), Some(&cafe)]);
    assert_eq!(vera.speech[2].when, SpeechTrigger::After(1.0));
    assert!(vera.speech[2].repeat);
    let walt = w.people[1].follows.as_ref().map(|f| &f.then);
    let back =
        Behaviour::Waypoints { points: vec![Point2::new(1.0, 5.0)], repeat: false, pause: 0.0, leave_at_end: false };
    assert_eq!(walt, Some(&back));
}

#[test]
fn every_interaction_scenario_has_its_name() {
    for scenario in Interaction::ALL {
        // 20 m square: every layout, 4 m out from the robot in the middle, fits.
        let text = format!("size: [20, 20]\npeople:\n  - {{name: p, behaviour: {{kind: {}}}}}\n", scenario.name());
        let world = parse_world(&text, Path::new("w.yaml")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(world.people[0].behaviour, Behaviour::Interaction { scenario, distance: 4.0 });
    }
}

#[test]
fn unicode_and_anchors() {
    let w = load_ok("good/anchors.yaml");
    assert_eq!(w.people[0].start.position, Point2::new(5.0, 5.0));
    assert_eq!(w.people[1].name, "O'Brien");
    assert_eq!(w.people[1].speech[0].text, "Grüß Gott — hello");
    assert_eq!(w.robot.start, Pose::new(10.0, 5.0, PI / 2.0));
}

// ---- bad input that is not a text fixture --------------------------------------------

#[test]
fn a_100_mb_file_is_refused_before_it_is_read() {
    let file = TempFile::new("huge.yaml");
    {
        // A sparse file: 100 MB long, almost nothing written to the disk.
        let f = fs::File::create(&file.0).expect("create a temp file");
        f.set_len(100 * 1000 * 1000).expect("set its length");
    }
    let (result, took) = timed(|| load_world(&file.0));
    let err = result.expect_err("a 100 MB file");
    assert!(took < Duration::from_secs(1), "took {took:?}");
    assert_eq!(
        err.diagnostics,
        [diag(&file.0, 0, 0, "", "the world file is too large (95.4 MiB)", Some("a world file may be at most 16 MiB"))]
    );
}

#[test]
fn text_over_the_limit_is_refused_by_parse_world_too() {
    let text = " ".repeat(usize::try_from(MAX_FILE_BYTES).expect("fits") + 1);
    let err = parse_world(&text, Path::new("big.yaml")).expect_err("too large");
    let path = Path::new("big.yaml");
    assert_eq!(
        err.diagnostics,
        [diag(path, 0, 0, "", "the world file is too large (16.0 MiB)", Some("a world file may be at most 16 MiB"))]
    );
}

#[test]
fn invalid_utf8_is_located() {
    let file = TempFile::new("latin1.yaml");
    fs::write(&file.0, b"size: [10, 10]\nname: caf\xe9\n").expect("write");
    let err = load_world(&file.0).expect_err("not UTF-8");
    let hint = "found the byte 0xe9; a world file is YAML, saved as UTF-8";
    assert_eq!(err.diagnostics, [diag(&file.0, 2, 10, "", "the file is not UTF-8 text", Some(hint))]);
}

#[test]
fn binary_garbage_is_refused() {
    let file = TempFile::new("garbage.yaml");
    // A PNG header: bytes that are not UTF-8 from the first one.
    fs::write(&file.0, b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR").expect("write");
    let err = load_world(&file.0).expect_err("binary");
    let hint = "found the byte 0x89; a world file is YAML, saved as UTF-8";
    assert_eq!(err.diagnostics, [diag(&file.0, 1, 1, "", "the file is not UTF-8 text", Some(hint))]);

    // Valid UTF-8, but with NUL bytes: binary all the same.
    let path = Path::new("nul.yaml");
    let err = parse_world("size: [1, 1]\nname: a\0b\n", path).expect_err("NUL");
    let hint = "it looks like a binary file, not YAML";
    assert_eq!(err.diagnostics, [diag(path, 2, 8, "", "the file holds a NUL byte", Some(hint))]);

    // Other control characters likewise, by their code.
    let err = parse_world("size: [1, 1]\nname: é\x07\x08\n", path).expect_err("control characters");
    let message = "the file holds the control character U+0007";
    assert_eq!(err.diagnostics, [diag(path, 2, 8, "", message, Some(hint))]);
}

#[test]
fn line_breaks_and_byte_order_marks() {
    let path = Path::new("w.yaml");
    // Windows line endings count one line each, as in any editor.
    let err = parse_world("size: [1, 1]\r\nseed: x\r\n", path).expect_err("a string seed");
    let message = "expected a whole number from 0 to 18446744073709551615, found the text \"x\"";
    assert_eq!(err.diagnostics, [diag(path, 2, 7, "seed", message, None)]);
    // Old Mac line endings, and Unicode's line separator, would count lines differently
    // in libyaml and in editors: refused.
    let err = parse_world("size: [1, 1]\rseed: 1\r", path).expect_err("a lone CR");
    let message = "the file holds a line break other than `\\n` or `\\r\\n` (U+000D)";
    let hint = Some("save it with Unix (LF) or Windows (CRLF) line endings");
    assert_eq!(err.diagnostics, [diag(path, 1, 13, "", message, hint)]);
    // A byte-order mark is skipped, and columns on the first line do not count it.
    let err = parse_world("\u{FEFF}size: [1, x]\n", path).expect_err("a string size");
    assert_eq!(err.diagnostics, [diag(path, 1, 11, "size[1]", "expected a number, found the text \"x\"", None)]);
    assert!(parse_world("\u{FEFF}size: [1, 1]\n", path).is_ok());
}

#[test]
fn a_missing_file_and_a_folder() {
    let path = fixture("no_such_world.yaml");
    let err = load_world(&path).expect_err("missing");
    let message = "cannot read the world file: no such file or directory";
    assert_eq!(err.diagnostics, [diag(&path, 0, 0, "", message, Some("check the path"))]);

    let path = fixture("good");
    let err = load_world(&path).expect_err("a folder");
    let hint = "give the YAML file inside it, like `world.yaml`";
    assert_eq!(err.diagnostics, [diag(&path, 0, 0, "", "the world file is a folder", Some(hint))]);
}

#[test]
fn deep_nesting_is_refused_quickly() {
    let path = Path::new("deep.yaml");
    let hint = Some("this bracket opens level 33; a world file never needs more than 32");
    for depth in [33, 1_000, 1_000_000] {
        let text = format!("size: [10, 10]\nwalls: {}{}\n", "[".repeat(depth), "]".repeat(depth));
        let (result, took) = timed(|| parse_world(&text, path));
        let err = result.expect_err("too deep");
        assert!(took < Duration::from_secs(2), "{depth}: {took:?}");
        assert_eq!(err.diagnostics, [diag(path, 2, 40, "", "the YAML nests too deeply", hint)]);
    }
    // Block nesting costs libyaml nothing unusual, and serde_yaml stops it at 128 levels.
    let mut text = String::from("size: [10, 10]\nrobot:\n");
    for level in 1..=200 {
        text.push_str(&format!("{}camera:\n", " ".repeat(2 * level)));
    }
    let err = parse_world(&text, path).expect_err("deep blocks");
    assert_eq!(
        err.diagnostics,
        [diag(
            path,
            4,
            5,
            "robot.camera",
            "unknown field `camera`",
            Some(
                "expected one of `fov`, `range`, `height`, `tilt`, `pixel_noise`, `embedding_noise`, `max_face_angle`"
            )
        )]
    );
}

#[test]
fn a_big_alias_bomb_ends_quickly() {
    // Nine levels of ten: a billion points if expanded. It fails at the first point that is
    // a list where a number should be: the anchor's first item.
    let mut text = String::from("size: [10, 10]\nwalls:\n  - points: &a0 [[1, 1], [2, 2]]\n");
    for level in 1..=9 {
        let items = vec![format!("*a{}", level - 1); 10].join(", ");
        text.push_str(&format!("  - points: &a{level} [{items}]\n"));
    }
    let (result, took) = timed(|| parse_world(&text, Path::new("bomb.yaml")));
    let err = result.expect_err("a bomb");
    assert!(took < Duration::from_secs(2), "took {took:?}");
    let expected =
        diag(Path::new("bomb.yaml"), 3, 18, "walls[1].points[0][0]", "expected a number, found a list", None);
    assert_eq!(err.diagnostics, [expected]);
}

#[test]
fn many_problems_are_capped_and_still_located() {
    let mut text = String::from("size: [100, 100]\npeople:\n");
    let n = MAX_DIAGNOSTICS + 20;
    for i in 0..n {
        text.push_str(&format!("  - {{name: p{i}, start: {{at: [5, 5]}}, speed: -1}}\n"));
    }
    let err = parse_world(&text, Path::new("crowd.yaml")).expect_err("negative speeds");
    assert_eq!(err.diagnostics.len(), MAX_DIAGNOSTICS + 1);
    for (i, d) in err.diagnostics[..MAX_DIAGNOSTICS].iter().enumerate() {
        let want = diag(
            Path::new("crowd.yaml"),
            i + 3,
            43 + i.to_string().len(),
            &format!("people[{i}].speed"),
            "`speed` must be greater than 0, found -1",
            None,
        );
        assert_eq!(d, &want);
    }
    let last = &err.diagnostics[MAX_DIAGNOSTICS];
    assert_eq!(last.message, "20 more problems not shown");
}

#[test]
fn a_large_valid_world_loads_in_reasonable_time() {
    // About 2.5 MB: far beyond any real world, well inside the size limit.
    // 40,000 people 0.9 m apart, none overlapping another or the robot in its corner.
    let mut text = String::from("size: [200, 200]\nrobot: {start: {at: [195, 195]}}\npeople:\n");
    for i in 0..40_000 {
        let (x, y) = (5.0 + f64::from(i % 200) * 0.9, 5.0 + f64::from(i / 200) * 0.9);
        text.push_str(&format!("  - {{name: p{i}, start: {{at: [{x:.1}, {y:.1}]}}, speed: 1}}\n"));
    }
    let (result, took) = timed(|| parse_world(&text, Path::new("crowd.yaml")));
    let world = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(world.people.len(), 40_000);
    assert!(took < Duration::from_secs(20), "took {took:?}");
}

/// Inputs the fuzzer found (`fuzz/regressions/world-*`, kept here too so that `cargo test`
/// replays them).
#[test]
fn fuzz_regressions() {
    // libyaml saw a second document without any `---` line, so the line of one could not
    // be found: the place was (0, 1), a column without a line.
    let path = Path::new("fuzz.yaml");
    let bytes = fs::read(fixture("fuzz/second_document_without_marker.bin")).expect("the fixture");
    let err = parse_world_bytes(&bytes, path).expect_err("two documents");
    assert_eq!(err.diagnostics, [diag(path, 0, 0, "", "the file holds more than one YAML document", None)]);
}

#[test]
fn display_matches_the_language_diagnostics() {
    let d = diag(
        Path::new("examples/station/world.yaml"),
        12,
        7,
        "people[2]",
        "unknown field `hieght`",
        Some("did you mean `height`?"),
    );
    assert_eq!(
        d.to_string(),
        "error: unknown field `hieght`\n --> examples/station/world.yaml:12:7\n  = at: people[2]\n  = hint: did you mean `height`?"
    );
    let whole = diag(Path::new("w.yaml"), 0, 0, "", "the world file is too large (20.0 MiB)", None);
    assert_eq!(whole.to_string(), "error: the world file is too large (20.0 MiB)\n --> w.yaml");
    let two = LoadError { diagnostics: vec![whole.clone(), whole] };
    assert_eq!(two.to_string().matches("error: ").count(), 2);
}

#[test]
fn people_ignore_the_robot_only_when_the_file_says_so() {
    let path = Path::new("w.yaml");
    assert_eq!(parse_world("size: [1, 1]\n", path).map(|w| w.people_ignore_robot), Ok(false));
    let world = parse_world("size: [1, 1]\npeople_ignore_robot: true\n", path);
    assert_eq!(world.map(|w| w.people_ignore_robot), Ok(true));
    let err = parse_world("size: [1, 1]\npeople_ignore_robot: 1\n", path).expect_err("a number");
    assert_eq!(
        err.diagnostics,
        [diag(path, 2, 22, "people_ignore_robot", "expected a boolean, found the number `1`", None)]
    );
}
