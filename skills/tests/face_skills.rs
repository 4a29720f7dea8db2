//! The face skills through real trees, on a minimal fake robot whose camera sees a fixed
//! list of people with faces: detecting known and unknown faces, no face, enrolling and
//! then being recognised, refusing a face already known, the profile `enrol` records (and
//! its bad values as faults), a corrupt database as a fault, and a person's name appearing
//! on their track only once their face is recognised.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use arbor_skills::faces::db::{FaceDb, FACE_DIM};
use arbor_skills::motion::costmap::StaticGrid;
use arbor_skills::robot::{
    CameraFrame, Detection, DriveLimits, FaceObservation, Intrinsics, Place, Pose, Robot, SharedRobot, KEYPOINTS,
};
use rhai::{Dynamic, Map};
use runtime::run::{run_with, RunOptions};
use runtime::{CompileOptions, EventKind, Registry, Status, Time, TraceMode};

/// A robot at the origin facing +x whose camera sees `people`, faces and all.
struct FaceRobot {
    time: f64,
    people: Vec<Detection>,
    database: Option<PathBuf>,
    places: Vec<Place>,
    /// The faces leave the camera's view at this time (seconds).
    faces_until: f64,
    /// Between these times (seconds) nobody is in view at all.
    away: (f64, f64),
}

impl Robot for FaceRobot {
    fn time(&self) -> f64 {
        self.time
    }
    fn pose(&self) -> Pose {
        Pose::new(0.0, 0.0, 0.0)
    }
    fn velocity(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn commanded(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn limits(&self) -> DriveLimits {
        DriveLimits {
            radius: 0.3,
            max_speed: 1.0,
            max_reverse: 0.5,
            max_turn_rate: 1.5,
            max_accel: 1.0,
            max_turn_accel: 3.0,
        }
    }
    fn drive(&mut self, _v: f64, _w: f64) {}
    fn places(&self) -> &[Place] {
        &self.places
    }
    fn static_map(&self) -> Arc<StaticGrid> {
        Arc::new(StaticGrid { width: 10, height: 10, resolution: 0.1, cells: vec![false; 100] })
    }
    fn camera(&self) -> CameraFrame {
        let mut people = self.people.clone();
        if (self.away.0..self.away.1).contains(&self.time) {
            people.clear();
        }
        if self.time >= self.faces_until {
            // they turn away: bodies still seen, faces not
            for person in &mut people {
                person.face = None;
            }
        }
        CameraFrame { time: self.time, intrinsics: Intrinsics::default(), detections: people }
    }
    fn time_of_day(&self) -> f64 {
        9.0 * 3600.0 + 42.0 * 60.0 + self.time
    }
    fn face_database(&self) -> Option<PathBuf> {
        self.database.clone()
    }
}

/// A unit embedding along axis `axis`, tilted a little towards axis `axis + 1` by `wobble`.
fn embedding(axis: usize, wobble: f32) -> Vec<f32> {
    let mut e = vec![0.0; FACE_DIM];
    e[axis] = 1.0;
    e[axis + 1] = wobble;
    let norm = (1.0 + wobble * wobble).sqrt();
    e.iter().map(|x| x / norm).collect()
}

/// A person `distance` metres away, a little to the left, whose face (`axis`) the camera
/// finds with `confidence`.
fn seen(axis: usize, confidence: f64, distance: f64) -> Detection {
    Detection {
        range: distance,
        bearing: 0.1,
        confidence: 0.8,
        keypoints: [[0.0; 3]; KEYPOINTS],
        face: Some(FaceObservation { bbox: [300.0, 200.0, 40.0, 50.0], confidence, embedding: embedding(axis, 0.05) }),
    }
}

/// A fresh folder for a database, removed when the test ends (pass or fail).
fn folder(test: &str) -> Folder {
    let dir = std::env::temp_dir().join(format!("arbor-face-skills-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    Folder(dir)
}

struct Folder(PathBuf);

impl std::ops::Deref for Folder {
    type Target = std::path::Path;

    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A database at `dir/faces.yaml` knowing Alice (axis 0).
fn alice_db(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).expect("an empty database");
    db.insert("Alice", &[embedding(0, 0.0)], "09:00:00").expect("Alice");
    db.save().expect("saved");
    path
}

struct Outcome {
    status: Status,
    lines: Vec<String>,
    writes: Vec<(String, Dynamic)>,
}

impl Outcome {
    fn trace(&self) -> String {
        self.lines.join("\n")
    }

    fn record(&self, name: &str) -> Map {
        let value = self.writes.iter().rev().find(|(n, _)| n == name).map(|(_, v)| v.clone());
        value.and_then(|v| v.try_cast::<Map>()).unwrap_or_else(|| panic!("no record {name}\n{}", self.trace()))
    }
}

fn run_tree(robot: FaceRobot, source: &str, seconds: f64) -> Outcome {
    let concrete = Arc::new(Mutex::new(robot));
    let shared: SharedRobot = concrete.clone();
    let mut registry = Registry::new();
    arbor_skills::register_all(&mut registry);
    arbor_skills::register_robot(&mut registry, shared);
    let mut tree = match runtime::compile_source("main.tree", source, &registry, &CompileOptions::default()) {
        Ok(tree) => tree,
        Err(diags) => panic!("{source}\n{diags:#?}"),
    };
    tree.set_trace(TraceMode::On);
    let options = RunOptions { max_ticks: None, until: Some(Time::from_secs_f64(seconds)), hz: 10.0 };
    let (mut lines, mut writes) = (Vec::new(), Vec::new());
    let summary = run_with(
        &mut tree,
        &options,
        |tree, events| {
            for event in &events {
                lines.push(tree.format_event(event));
                if let EventKind::Write { name, value } = &event.kind {
                    writes.push((name.clone(), value.clone()));
                }
            }
        },
        |next| concrete.lock().expect("the robot").time = next.as_secs_f64(),
    );
    Outcome { status: summary.status, lines, writes }
}

fn robot(people: Vec<Detection>, database: Option<PathBuf>) -> FaceRobot {
    FaceRobot { time: 0.0, people, database, places: Vec::new(), faces_until: f64::INFINITY, away: (0.0, 0.0) }
}

fn get<T: Clone + 'static>(map: &Map, key: &str) -> T {
    map.get(key).and_then(|v| v.clone().try_cast::<T>()).unwrap_or_else(|| panic!("no {key} in {map:?}"))
}

#[test]
fn detect_face_names_a_known_face_and_its_person() {
    let dir = folder("known");
    let db = alice_db(&dir);
    let run = run_tree(robot(vec![seen(0, 0.9, 1.2)], Some(db)), "tree main { detect_face() -> face }", 1.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let face = run.record("face");
    assert!(get::<bool>(&face, "present") && get::<bool>(&face, "known"), "{face:?}");
    assert_eq!(get::<String>(&face, "name"), "Alice");
    assert_eq!((get::<f64>(&face, "confidence"), get::<f64>(&face, "distance")), (0.9, 1.2));
    assert_eq!(get::<f64>(&face, "bearing"), 0.1);
    let person: Map = get(&face, "person");
    assert!(get::<String>(&person, "id").starts_with("track_"), "{person:?}");
    assert_eq!(get::<String>(&person, "name"), "Alice");
    assert!(get::<bool>(&person, "known"));
    assert!(get::<f64>(&person, "similarity") > 0.99, "{person:?}");
}

#[test]
fn detect_face_takes_the_most_confident_face_and_leaves_strangers_unknown() {
    let dir = folder("unknown");
    let db = alice_db(&dir);
    // Alice is less sure than the stranger, and a third face is too far away.
    let faces = vec![seen(0, 0.6, 1.0), seen(10, 0.8, 2.0), seen(20, 0.95, 6.0)];
    let run = run_tree(robot(faces, Some(db)), "tree main { detect_face() -> face }", 1.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let face = run.record("face");
    assert!(!get::<bool>(&face, "known"), "{face:?}");
    assert_eq!(get::<String>(&face, "name"), "");
    // the stranger's own track: the one 2 m away
    assert!((get::<f64>(&get::<Map>(&face, "person"), "distance") - 2.0).abs() < 0.05, "{face:?}");
    // With no database nobody is known.
    let run = run_tree(robot(vec![seen(0, 0.9, 1.0)], None), "tree main { detect_face() -> face }", 1.0);
    assert!(!get::<bool>(&run.record("face"), "known"));
}

#[test]
fn no_face_in_view_is_a_failure_with_a_reason() {
    let run = run_tree(robot(Vec::new(), None), "tree main { detect_face() -> face }", 1.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(run.lines.iter().any(|l| l.contains("failed: no face in view")), "{}", run.trace());
    let faint = run_tree(robot(vec![seen(0, 0.3, 1.0)], None), "tree main { detect_face() -> face }", 1.0);
    assert_eq!(faint.status, Status::Failure, "{}", faint.trace());
}

#[test]
fn identify_face_finds_the_face_again_by_its_person() {
    let dir = folder("identify");
    let db = alice_db(&dir);
    let source = "tree main { sequence { detect_face() -> face  identify_face(face: face) -> who } }";
    let run = run_tree(robot(vec![seen(0, 0.9, 1.0)], Some(db)), source, 1.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let who = run.record("who");
    assert!(get::<bool>(&who, "known"));
    assert_eq!(get::<String>(&who, "name"), "Alice");
    assert!(get::<f64>(&who, "similarity") > 0.99, "{who:?}");
}

#[test]
fn identify_face_fails_once_the_face_has_left_the_view() {
    let dir = folder("left");
    let db = alice_db(&dir);
    let source = "tree main { sequence { detect_face() -> face  wait(1s)  identify_face(face: face) -> who } }";
    let mut robot = robot(vec![seen(0, 0.9, 1.0)], Some(db));
    robot.faces_until = 0.5;
    let run = run_tree(robot, source, 3.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(run.lines.iter().any(|l| l.contains("no longer in view")), "{}", run.trace());
}

#[test]
fn enrol_fails_when_the_face_is_lost_during_the_capture() {
    let dir = folder("lost");
    let db = alice_db(&dir);
    let mut robot = robot(vec![seen(5, 0.9, 1.0)], Some(db.clone()));
    robot.faces_until = 0.25;
    let run = run_tree(robot, r#"tree main { enrol(name: "Bob", countdown: 0, frames: 10) }"#, 5.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(run.lines.iter().any(|l| l.contains("lost the face of track_1 after 3 of 10 frames")), "{}", run.trace());
    assert!(!FaceDb::open(&db).expect("the database").contains_name("Bob"));
}

#[test]
fn enrol_counts_down_stores_the_face_and_it_is_known_afterwards() {
    let dir = folder("enrol");
    let db = alice_db(&dir);
    let source = r#"tree main { sequence { enrol(name: "Bob", frames: 4) detect_face() -> face } }"#;
    let run = run_tree(robot(vec![seen(5, 0.9, 1.0)], Some(db.clone())), source, 10.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let said: Vec<&String> = run.lines.iter().filter(|l| l.contains("say")).collect();
    assert_eq!(said.len(), 3, "{}", run.trace());
    let face = run.record("face");
    assert_eq!(get::<String>(&face, "name"), "Bob");
    let stored = FaceDb::open(&db).expect("the database");
    let bob = stored.get("Bob").expect("Bob is stored");
    assert_eq!((bob.samples(), bob.enrolled_at()), (4, "09:42:03"));
    assert!(stored.contains_name("Alice"));
}

#[test]
fn enrol_records_the_profile_its_ports_give() {
    let dir = folder("enrol_profile");
    let db = alice_db(&dir);
    let source =
        r#"tree main { enrol(name: "Bob", countdown: 0, frames: 2, gender: "male", age: "41", has_pets: "no") }"#;
    let run = run_tree(robot(vec![seen(5, 0.9, 1.0)], Some(db.clone())), source, 3.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let stored = FaceDb::open(&db).expect("the database");
    let values = stored.get("Bob").expect("Bob is stored").profile().values().map(|(_, v)| v);
    assert_eq!(values, ["male", "41", "unknown", "unknown", "no"]);
    assert!(stored.get("Alice").expect("Alice stays").profile().is_empty());
}

#[test]
fn a_profile_value_out_of_range_is_a_fault_and_nothing_is_stored() {
    let dir = folder("enrol_bad_profile");
    let db = alice_db(&dir);
    let before = std::fs::read_to_string(&db).expect("the database");
    for (port, message) in [
        (r#"age: "300""#, "`age` cannot be `300`: a whole number of years, 0 to 120"),
        (r#"robot_experience: "0""#, "`robot_experience` cannot be `0`: 1 (none) to 5 (works with robots)"),
        (r#"has_pets: "maybe""#, "`has_pets` cannot be `maybe`: yes or no"),
    ] {
        let source = format!(r#"tree main {{ enrol(name: "Bob", countdown: 0, {port}) }}"#);
        let run = run_tree(robot(vec![seen(5, 0.9, 1.0)], Some(db.clone())), &source, 3.0);
        assert_eq!(run.status, Status::Failure, "{}", run.trace());
        assert!(run.lines.iter().any(|l| l.contains(message)), "{port}\n{}", run.trace());
        assert_eq!(std::fs::read_to_string(&db).expect("the database"), before, "{port}");
    }
}

#[test]
fn enrol_refuses_a_face_already_known() {
    let dir = folder("refuse");
    let db = alice_db(&dir);
    let before = std::fs::read_to_string(&db).expect("the database");
    let source = r#"tree main { enrol(name: "Alicia", countdown: 0) }"#;
    let run = run_tree(robot(vec![seen(0, 0.9, 1.0)], Some(db.clone())), source, 5.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(run.lines.iter().any(|l| l.contains("already known as \"Alice\"")), "{}", run.trace());
    assert_eq!(std::fs::read_to_string(&db).expect("the database"), before);
}

#[test]
fn enrol_without_a_face_fails_once_it_gives_up() {
    let dir = folder("noface");
    let db = alice_db(&dir);
    let run = run_tree(robot(Vec::new(), Some(db)), r#"tree main { enrol(name: "Bob", countdown: 0) }"#, 5.0);
    assert_eq!(run.status, Status::Failure, "{}", run.trace());
    assert!(run.lines.iter().any(|l| l.contains("no face in view")), "{}", run.trace());
}

#[test]
fn a_corrupt_database_is_a_fault_and_is_not_overwritten() {
    let dir = folder("corrupt");
    let db = dir.join("faces.yaml");
    let garbage = "version: 1\ncount: 3\nentries: [ {name: \n";
    std::fs::write(&db, garbage).expect("written");
    for source in [r#"tree main { enrol(name: "Bob", countdown: 0) }"#, "tree main { detect_face() -> face }"] {
        let run = run_tree(robot(vec![seen(5, 0.9, 1.0)], Some(db.clone())), source, 3.0);
        assert_eq!(run.status, Status::Failure, "{}", run.trace());
        assert!(run.lines.iter().any(|l| l.contains("corrupt")), "{}", run.trace());
        assert_eq!(std::fs::read_to_string(&db).expect("still there"), garbage);
    }
}

#[test]
fn a_person_is_named_only_once_their_face_is_recognised_and_keeps_the_name() {
    let dir = folder("named");
    let db = alice_db(&dir);
    let source = "tree main { sequence {
        wait_for_person(timeout: 5s) -> before
        detect_face() -> face
        wait(1s)
        wait_for_person(timeout: 5s) -> after
    } }";
    let mut robot = robot(vec![seen(0, 0.9, 1.2)], Some(db));
    // the face turns away after the recognition; the track keeps the name
    robot.faces_until = 1.0;
    let run = run_tree(robot, source, 5.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let (before, after) = (run.record("before"), run.record("after"));
    assert_eq!((get::<String>(&before, "name"), get::<bool>(&before, "known")), (String::new(), false), "{before:?}");
    assert_eq!(get::<String>(&after, "id"), get::<String>(&before, "id"));
    assert_eq!((get::<String>(&after, "name"), get::<bool>(&after, "known")), ("Alice".to_owned(), true), "{after:?}");
    assert!(get::<f64>(&after, "identified_at") >= 0.0, "{after:?}");
}

#[test]
fn a_stranger_stays_nameless_and_unknown() {
    let dir = folder("stranger");
    let db = alice_db(&dir);
    let source = "tree main { sequence { detect_face() -> face  wait_for_person(timeout: 5s) -> visitor } }";
    let run = run_tree(robot(vec![seen(7, 0.9, 1.2)], Some(db)), source, 3.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let visitor = run.record("visitor");
    assert_eq!(
        (get::<String>(&visitor, "name"), get::<bool>(&visitor, "known")),
        (String::new(), false),
        "{visitor:?}"
    );
    assert!(get::<String>(&visitor, "id").starts_with("track_"), "{visitor:?}");
}

#[test]
fn a_lost_track_loses_its_name() {
    let dir = folder("lost_name");
    let db = alice_db(&dir);
    // recognised at once, then out of view for 3 s: the tracker drops the track, and the
    // person who comes back is a new, nameless track
    let source = "tree main { sequence {
        detect_face() -> face
        wait(5s)
        wait_for_person(timeout: 5s) -> back
    } }";
    let mut robot = robot(vec![seen(0, 0.9, 1.2)], Some(db));
    robot.faces_until = 1.0;
    robot.away = (1.0, 4.0);
    let run = run_tree(robot, source, 12.0);
    assert_eq!(run.status, Status::Success, "{}", run.trace());
    let face = run.record("face");
    let back = run.record("back");
    assert_eq!(get::<String>(&get::<Map>(&face, "person"), "name"), "Alice");
    assert_ne!(get::<String>(&back, "id"), get::<String>(&get::<Map>(&face, "person"), "id"), "{back:?}");
    assert_eq!((get::<String>(&back, "name"), get::<bool>(&back, "known")), (String::new(), false), "{back:?}");
}
