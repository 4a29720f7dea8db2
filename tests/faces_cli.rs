//! `arbor faces list|show|set` as a user meets them: the people listed, one shown in full,
//! a profile edited and forgotten, and the refusals (bad values, an unknown name with the
//! name meant, a missing or corrupt file), each with exit code 2 and the file untouched.

mod support;

use std::path::Path;

use skills::faces::db::{FaceDb, FACE_DIM};
use support::{arbor_in, temp_dir};

/// A face along axis `axis`.
fn face(axis: usize) -> Vec<f32> {
    let mut e = vec![0.0; FACE_DIM];
    e[axis] = 1.0;
    e
}

/// `dir/faces.yaml` knowing Alice and Bob Stone (enrolled at no recorded time).
fn database(dir: &Path) -> Vec<u8> {
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).expect("an empty database");
    db.insert("Alice", &[face(0), face(0)], "09:42:05").expect("Alice");
    db.insert("Bob Stone", &[face(1)], "").expect("Bob");
    db.save().expect("saved");
    std::fs::read(&path).expect("written")
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let (code, stdout, stderr) = arbor_in(dir, args);
    assert_eq!(code, Some(0), "{args:?}\n{stdout}{stderr}");
    assert_eq!(stderr, "", "{args:?}");
    stdout
}

/// Runs a command that must be refused: its stderr.
fn refused(dir: &Path, args: &[&str]) -> String {
    let (code, stdout, stderr) = arbor_in(dir, args);
    assert_eq!(code, Some(2), "{args:?}\n{stdout}{stderr}");
    assert_eq!(stdout, "", "{args:?}");
    stderr
}

#[test]
fn list_show_and_set_a_profile_then_forget_part_of_it() {
    let dir = temp_dir("faces_set");
    database(&dir);
    assert_eq!(
        ok(&dir, &["faces", "list", "faces.yaml"]),
        "Alice      samples=2 enrolled_at=09:42:05 gender=unknown age=unknown robot_experience=unknown writing_hand=unknown has_pets=unknown\n\
         Bob Stone  samples=1 enrolled_at=unknown gender=unknown age=unknown robot_experience=unknown writing_hand=unknown has_pets=unknown\n"
    );
    let set = ok(
        &dir,
        &["faces", "set", "faces.yaml", "alice", "gender=Female", "age=34", "has_pets=yes", "robot_experience=2"],
    );
    assert_eq!(
        set,
        "Alice  samples=2 enrolled_at=09:42:05 gender=female age=34 robot_experience=2 writing_hand=unknown has_pets=yes\n"
    );
    // a second edit changes only what it names
    ok(&dir, &["faces", "set", "faces.yaml", " ALICE ", "writing_hand=left", "age=unknown"]);
    assert_eq!(
        ok(&dir, &["faces", "show", "faces.yaml", "Alice"]),
        "name: Alice\nsamples: 2\nenrolled_at: 09:42:05\ngender: female\nage: unknown\nrobot_experience: 2\n\
         writing_hand: left\nhas_pets: yes\n"
    );
    let text = std::fs::read_to_string(dir.join("faces.yaml")).expect("the database");
    assert!(
        text.contains(
            "  profile:\n    gender: female\n    robot_experience: 2\n    writing_hand: left\n    has_pets: true\n"
        ),
        "{text}"
    );
    let db = FaceDb::open(dir.join("faces.yaml")).expect("still a database");
    assert!(db.get("Bob Stone").expect("Bob").profile().is_empty());
    assert_eq!(db.get("Alice").expect("Alice").embedding()[0], 1.0);
}

#[test]
fn bad_values_are_all_reported_and_the_file_is_left_byte_for_byte() {
    let dir = temp_dir("faces_bad");
    let before = database(&dir);
    let stderr = refused(
        &dir,
        &["faces", "set", "faces.yaml", "Alice", "age=300", "hand=left", "has_pets", "gender=x", "age=3"],
    );
    assert_eq!(
        stderr,
        "error: `age` cannot be `300`: a whole number of years, 0 to 120\n  = hint: write `unknown` to forget a value\n\
         error: unknown attribute `hand`\n  = hint: the attributes are gender, age, robot_experience, writing_hand, has_pets\n\
         error: `has_pets` is not `attribute=value`\n  = hint: write each change as `age=34`; the attributes are gender, age, robot_experience, writing_hand, has_pets\n\
         error: `gender` cannot be `x`: female, male or other\n  = hint: write `unknown` to forget a value\n"
    );
    let stderr = refused(&dir, &["faces", "set", "faces.yaml", "Alice", "age=3", "age=4"]);
    assert_eq!(stderr, "error: `age` is given more than once\n  = hint: give each attribute once\n");
    // the good change among the bad ones was not written either
    assert_eq!(std::fs::read(dir.join("faces.yaml")).expect("the database"), before);
}

#[test]
fn an_unknown_name_is_refused_with_the_name_meant() {
    let dir = temp_dir("faces_unknown");
    let before = database(&dir);
    let meant = "error: no one called \"alcie\" is in the face database\n  = hint: did you mean \"Alice\"?\n";
    assert_eq!(refused(&dir, &["faces", "show", "faces.yaml", "alcie"]), meant);
    // with a bad value too: both are told
    assert_eq!(
        refused(&dir, &["faces", "set", "faces.yaml", "alcie", "robot_experience=6"]),
        format!(
            "{meant}error: `robot_experience` cannot be `6`: 1 (none) to 5 (works with robots)\n  = hint: write `unknown` to forget a value\n"
        )
    );
    assert_eq!(
        refused(&dir, &["faces", "show", "faces.yaml", "Zed"]),
        "error: no one called \"Zed\" is in the face database\n"
    );
    assert_eq!(std::fs::read(dir.join("faces.yaml")).expect("the database"), before);
}

#[test]
fn an_empty_a_missing_and_a_corrupt_database() {
    let dir = temp_dir("faces_files");
    let path = dir.join("faces.yaml");
    FaceDb::open(&path).expect("an empty database").save().expect("saved");
    assert_eq!(ok(&dir, &["faces", "list", "faces.yaml"]), "no one is in the face database `faces.yaml`\n");
    assert_eq!(
        refused(&dir, &["faces", "list", "other.yaml"]),
        "error: there is no face database at `other.yaml`\n  \
         = hint: `enrol` makes the file when it first stores a face; check the path\n"
    );
    assert!(!dir.join("other.yaml").exists());
    let corrupt = "version: 1\nentries:\n- name: a\n  samples: 1\n  profile: {age: 300}\n  embedding: [1]\ncount: 1\n";
    std::fs::write(&path, corrupt).expect("written");
    for args in [&["faces", "list", "faces.yaml"][..], &["faces", "set", "faces.yaml", "a", "age=30"]] {
        let stderr = refused(&dir, args);
        assert_eq!(
            stderr,
            "error: faces.yaml:5:18: the face database is corrupt: entries[0].profile.age: `age` cannot be `300`: a whole \
             number of years, 0 to 120 (the file is left as it is: fix or remove it)\n",
            "{args:?}"
        );
    }
    assert_eq!(std::fs::read_to_string(&path).expect("still there"), corrupt);
}

#[test]
fn the_example_database_lists_and_is_not_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let example = root.join("examples/station_master/faces.yaml");
    let before = std::fs::read(&example).expect("the example database");
    let listed = ok(root, &["faces", "list", "examples/station_master/faces.yaml"]);
    assert!(listed.starts_with("Alice  samples=5 enrolled_at=10:40:14 gender=unknown "), "{listed}");
    assert_eq!(std::fs::read(&example).expect("the example database"), before);
}
