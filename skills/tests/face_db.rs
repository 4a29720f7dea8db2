//! The face database: round trips, corrupt files refused and left alone, enrolment's
//! refusals, profiles stored and edited, matching noisy faces, and the file surviving
//! killed writers, concurrent writers and a lock whose holder dies (child processes: this
//! test binary run again in a child mode).

#![allow(clippy::unwrap_used, reason = "the helpers and the child mode are test code: a panic is a failed test")]

use arbor_skills::faces::db::{FaceDb, FaceDbError, FACE_DIM};
use arbor_skills::faces::profile::{Gender, Hand, Profile};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

// ---------------------------------------------------------------------------------------
// Helpers.

/// Seeded faces and noise (`rand_pcg`), so that every run draws the same.
struct Rng(rand_pcg::Pcg64Mcg);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }

    fn gaussian(&mut self) -> f64 {
        rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut self.0)
    }

    /// A random unit face.
    fn face(&mut self) -> Vec<f32> {
        let raw: Vec<f64> = (0..FACE_DIM).map(|_| self.gaussian()).collect();
        let norm = raw.iter().map(|x| x * x).sum::<f64>().sqrt();
        raw.iter().map(|x| (x / norm) as f32).collect()
    }

    /// `face` with gaussian noise of about `noise` in length, as the camera adds.
    fn noisy(&mut self, face: &[f32], noise: f64) -> Vec<f32> {
        let sigma = noise / (FACE_DIM as f64).sqrt();
        face.iter().map(|&x| (f64::from(x) + sigma * self.gaussian()) as f32).collect()
    }

    /// Three frames of a new face.
    fn someone(&mut self) -> Vec<Vec<f32>> {
        let face = self.face();
        self.frames(&face, 3, 0.2)
    }

    fn frames(&mut self, face: &[f32], n: usize, noise: f64) -> Vec<Vec<f32>> {
        (0..n).map(|_| self.noisy(face, noise)).collect()
    }
}

/// An empty folder of its own for one test.
fn folder(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("face_db").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A database of `n` people from `seed`, in memory (not saved).
fn people(db: &mut FaceDb, seed: u64, n: usize, prefix: &str) {
    let mut rng = Rng::new(seed);
    for i in 0..n {
        let face = rng.face();
        let frames = rng.frames(&face, 3, 0.3);
        db.insert(&format!("{prefix}{i}"), &frames, "09:00:00").unwrap();
    }
}

fn names(db: &FaceDb) -> Vec<String> {
    db.entries().iter().map(|e| e.name().to_string()).collect()
}

/// What is in `dir` besides the database and its lock file (which stays: see `db/lock.rs`).
fn leftovers(dir: &Path) -> Vec<String> {
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "faces.yaml" && n != "faces.yaml.lock")
        .collect();
    found.sort();
    found
}

/// The writers' temporary files in `dir`.
fn temps(dir: &Path) -> Vec<String> {
    leftovers(dir).into_iter().filter(|n| n.starts_with(".faces.yaml.") && n.ends_with(".tmp")).collect()
}

// ---------------------------------------------------------------------------------------
// The child process: this binary run again with `--exact child_process`.

const CHILD: &str = "FACE_DB_CHILD";
const MARK_SAVING: &str = "FACE_DB_CHILD_SAVING";

/// Does nothing in a normal run; in a child, what `FACE_DB_CHILD` says.
#[test]
fn child_process() {
    let Ok(mode) = std::env::var(CHILD) else { return };
    let path = PathBuf::from(std::env::var("FACE_DB_PATH").unwrap());
    match mode.as_str() {
        "exit" => {}
        // Adds many people to a large database and saves it; the parent kills it meanwhile.
        "save_big" => {
            let mut db = FaceDb::open(&path).unwrap();
            people(&mut db, 2, BIG, "new");
            println!("{MARK_SAVING}");
            db.save().unwrap();
        }
        // Takes the writers' lock as a writer would, says so, and holds it until killed.
        "hold_lock" => {
            let file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(true)
                .open(path.with_file_name("faces.yaml.lock"))
                .unwrap();
            let mut lock = fd_lock::RwLock::new(file);
            let mut guard = lock.write().unwrap();
            use std::io::Write as _;
            writeln!(guard, "{}", std::process::id()).unwrap();
            println!("{MARK_SAVING}");
            loop {
                std::thread::sleep(Duration::from_secs(1));
            }
        }
        // Waits for the start file, then enrols each name, one transaction each.
        "enrol" => {
            let go = path.with_file_name("go");
            for _ in 0..10_000 {
                if go.exists() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            let mut db = FaceDb::open(&path).unwrap();
            for name in std::env::var("FACE_DB_NAMES").unwrap().split(',') {
                let mut rng = Rng::new(name.bytes().fold(7u64, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b))));
                let face = rng.face();
                db.enrol(name, &rng.frames(&face, 4, 0.3), "10:00:00", 0.7).unwrap();
            }
        }
        other => panic!("unknown child mode {other}"),
    }
}

fn child(mode: &str, path: &Path, names: &str) -> Command {
    let mut cmd = Command::new(std::env::current_exe().unwrap());
    cmd.args(["--exact", "child_process", "--nocapture", "--test-threads=1"])
        .env(CHILD, mode)
        .env("FACE_DB_PATH", path)
        .env("FACE_DB_NAMES", names)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd
}

/// Reads the child's output until the marker line, then drains the rest meanwhile so that
/// the child never writes to a closed pipe.
fn wait_for_mark(child: &mut Child) {
    let out = child.stdout.take().unwrap();
    let mut lines = BufReader::new(out).lines();
    loop {
        match lines.next() {
            Some(line) => {
                if line.unwrap().contains(MARK_SAVING) {
                    std::thread::spawn(move || lines.for_each(drop));
                    return;
                }
            }
            None => panic!("the child ended before saving"),
        }
    }
}

/// The process id of a process that has ended.
fn dead_pid(dir: &Path) -> u32 {
    let mut c = child("exit", &dir.join("faces.yaml"), "").spawn().unwrap();
    let pid = c.id();
    assert!(c.wait().unwrap().success());
    pid
}

// ---------------------------------------------------------------------------------------
// The file.

#[test]
fn a_missing_file_is_an_empty_database_and_nothing_is_written_by_opening() {
    let dir = folder("missing");
    let db = FaceDb::open(dir.join("faces.yaml")).unwrap();
    assert!(db.is_empty());
    assert_eq!(db.best_match(&Rng::new(1).face()), None);
    assert_eq!(leftovers(&dir), Vec::<String>::new());
    assert!(!dir.join("faces.yaml").exists());
    assert!(!dir.join("faces.yaml.lock").exists(), "opening is reading: it takes no lock");
}

#[test]
fn a_save_and_an_open_give_back_exactly_the_same_database() {
    let dir = folder("round_trip");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).unwrap();
    people(&mut db, 11, 6, "p");
    // Names YAML would misread unquoted, and components far from 1/√128.
    let mut rng = Rng::new(12);
    for name in ["O\"Brien: the \\ one", "- Zoë 😀 #1", "yes", "null", "  spaced  "] {
        db.insert(name, &rng.someone(), "").unwrap();
    }
    let mut spiky = vec![1e-30f32; FACE_DIM];
    spiky[0] = 1.0;
    spiky[1] = -3.5e-12;
    db.insert("spiky", &[spiky], "23:59:59").unwrap();
    db.save().unwrap();

    let again = FaceDb::open(&path).unwrap();
    assert_eq!(again.entries(), db.entries());
    assert_eq!(names(&again)[6..], ["O\"Brien: the \\ one", "- Zoë 😀 #1", "yes", "null", "spaced", "spiky"]);
    let spiky = again.get("SPIKY").unwrap();
    assert_eq!((spiky.samples(), spiky.enrolled_at()), (1, "23:59:59"));
    assert_eq!(spiky.embedding()[2], f64::from(1e-30f32));
    for e in again.entries() {
        let norm = e.embedding().iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "{} has norm {norm}", e.name());
    }

    // Writing what was read is a fixed point, byte for byte; nothing is left beside it.
    let first = std::fs::read(&path).unwrap();
    let mut again = again;
    again.save().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), first);
    assert_eq!(leftovers(&dir), Vec::<String>::new());
}

#[test]
fn the_written_file_is_the_documented_format() {
    let dir = folder("format");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).unwrap();
    db.save().unwrap();
    let header = "# Arbor face database: names and 128-d face embeddings (skills/src/faces/db/file.rs)\n";
    assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{header}version: 1\nentries: []\ncount: 0\n"));
    let mut face = vec![0f32; FACE_DIM];
    face[0] = 3.0;
    face[1] = 4.0;
    db.enrol("Alice", &[face], "09:42:05", 0.6).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let zeros = "  - 0.0\n".repeat(FACE_DIM - 2);
    assert_eq!(
        text,
        format!(
            "{header}version: 1\nentries:\n- name: Alice\n  samples: 1\n  enrolled_at: 09:42:05\n  \
             embedding:\n  - 0.6\n  - 0.8\n{zeros}count: 1\n"
        )
    );
}

/// A valid database text whose entries are written by hand: `entries` is the YAML after
/// `entries:`.
fn hand_written(count: usize, entries: &str) -> String {
    format!("version: 1\ncount: {count}\nentries:\n{entries}")
}

fn numbers(n: usize, last: &str) -> String {
    let mut v: Vec<String> = (0..n.saturating_sub(1)).map(|i| format!("{}", (i % 7) as f64 * 0.1 + 0.01)).collect();
    if n > 0 {
        v.push(last.to_string());
    }
    format!("[{}]", v.join(", "))
}

#[test]
fn corrupt_files_are_clear_errors_and_are_never_overwritten() {
    let dir = folder("corrupt");
    let path = dir.join("faces.yaml");
    let ok = numbers(FACE_DIM, "0.5");
    let p = path.display().to_string();
    let tail = "(the file is left as it is: fix or remove it)";
    let cases: Vec<(&str, Vec<u8>, String)> = vec![
        ("empty", b"".to_vec(), format!("{p}: the face database is corrupt: the file is empty {tail}")),
        ("comments only", b"# nothing\n\n".to_vec(), format!("{p}: the face database is corrupt: the file is empty {tail}")),
        (
            "garbage",
            b"\x00\x01garbage \xff\xfe".to_vec(),
            format!("{p}:1: the face database is corrupt: the file is not UTF-8 text (byte 10) {tail}"),
        ),
        (
            "not a mapping",
            b"just some words\n".to_vec(),
            format!("{p}:1:1: the face database is corrupt: invalid type: string \"just some words\", expected struct FaceDatabase {tail}"),
        ),
        (
            "unbalanced",
            b"version: 1\ncount: 1\nentries: [{name: \"a\", samples: 1, embedding: [0.1, 0.2\n".to_vec(),
            format!("{p}:4:1: the face database is corrupt: did not find expected ',' or ']' {tail}"),
        ),
        (
            "newer version",
            b"version: 2\nfaces: {}\n".to_vec(),
            format!(
                "{p}: the face database is corrupt: format version 2 is newer than this arbor reads (1); use a newer arbor {tail}"
            ),
        ),
        (
            "version zero",
            hand_written(0, "  []\n").replace("version: 1", "version: 0").into_bytes(),
            format!("{p}: the face database is corrupt: unknown format version (this arbor reads 1) {tail}"),
        ),
        (
            "no version",
            b"count: 0\nentries: []\n".to_vec(),
            format!("{p}:1:1: the face database is corrupt: missing field `version` {tail}"),
        ),
        (
            "wrong dimension",
            hand_written(
                2,
                &format!(
                    "  - name: a\n    samples: 1\n    embedding: {ok}\n  - name: bob\n    samples: 2\n    embedding: {}\n",
                    numbers(FACE_DIM - 1, "0.5")
                ),
            )
            .into_bytes(),
            format!("{p}:7: the face database is corrupt: entry 2 (\"bob\"): the embedding has 127 numbers, not 128 {tail}"),
        ),
        (
            "nan",
            hand_written(1, &format!("  - name: a\n    samples: 1\n    embedding: {}\n", numbers(FACE_DIM, ".nan")))
                .into_bytes(),
            format!("{p}:4: the face database is corrupt: entry 1 (\"a\"): embedding number 128 is not finite {tail}"),
        ),
        (
            "infinity",
            hand_written(1, &format!("  - name: a\n    samples: 1\n    embedding: {}\n", numbers(FACE_DIM, "-.inf")))
                .into_bytes(),
            format!("{p}:4: the face database is corrupt: entry 1 (\"a\"): embedding number 128 is not finite {tail}"),
        ),
        (
            "all zeros",
            hand_written(1, &format!("  - name: a\n    samples: 1\n    embedding: [{}]\n", vec!["0"; FACE_DIM].join(", ")))
                .into_bytes(),
            format!("{p}:4: the face database is corrupt: entry 1 (\"a\"): the embedding is all zeros {tail}"),
        ),
        (
            "duplicate names",
            hand_written(
                3,
                &format!(
                    "  - name: Alice\n    samples: 1\n    embedding: {ok}\n  - name: Bob\n    samples: 1\n    embedding: {ok}\n  \
                     - name: \" alice\"\n    samples: 1\n    embedding: {ok}\n"
                ),
            )
            .into_bytes(),
            format!("{p}:10: the face database is corrupt: entry 3 (\" alice\"): the name is also entry 1's {tail}"),
        ),
        (
            "blank name",
            hand_written(1, &format!("  - name: \"  \"\n    samples: 1\n    embedding: {ok}\n")).into_bytes(),
            format!("{p}:4: the face database is corrupt: entry 1 (\"  \"): the name is blank {tail}"),
        ),
        (
            "zero samples",
            hand_written(1, &format!("  - name: a\n    samples: 0\n    embedding: {ok}\n")).into_bytes(),
            format!("{p}:4: the face database is corrupt: entry 1 (\"a\"): samples is 0 {tail}"),
        ),
        (
            "count too high",
            hand_written(2, &format!("  - name: a\n    samples: 1\n    embedding: {ok}\n")).into_bytes(),
            format!(
                "{p}: the face database is corrupt: the file says it holds 2 entries but holds 1: was it cut short? {tail}"
            ),
        ),
        (
            "misspelt field",
            hand_written(1, &format!("  - name: a\n    samples: 1\n    embeding: {ok}\n")).into_bytes(),
            format!(
                "{p}:6:5: the face database is corrupt: entries[0]: unknown field `embeding`, expected one of \
                 `name`, `samples`, `enrolled_at`, `profile`, `embedding` {tail}"
            ),
        ),
        (
            "age out of range",
            hand_written(1, &format!("  - name: a\n    samples: 1\n    profile: {{age: 300}}\n    embedding: {ok}\n"))
                .into_bytes(),
            format!(
                "{p}:6:20: the face database is corrupt: entries[0].profile.age: `age` cannot be `300`: a whole \
                 number of years, 0 to 120 {tail}"
            ),
        ),
        (
            "gender a number",
            hand_written(
                1,
                &format!("  - name: a\n    samples: 1\n    profile:\n      gender: 7\n    embedding: {ok}\n"),
            )
            .into_bytes(),
            format!(
                "{p}:7:15: the face database is corrupt: entries[0].profile.gender: `gender` cannot be `7`: female, \
                 male or other {tail}"
            ),
        ),
    ];

    for (what, bytes, message) in cases {
        // A handle that read a good file, then finds it corrupt when it comes to write.
        std::fs::write(&path, hand_written(1, &format!("  - name: keep\n    samples: 1\n    embedding: {ok}\n")))
            .unwrap();
        let mut earlier = FaceDb::open(&path).unwrap();
        std::fs::write(&path, &bytes).unwrap();

        let err = FaceDb::open(&path).unwrap_err();
        assert!(matches!(err, FaceDbError::Corrupt { .. }), "{what}: {err:?}");
        assert_eq!(err.to_string(), message, "{what}");

        let mut rng = Rng::new(5);
        let face = rng.face();
        let refused = earlier.enrol("new", &rng.frames(&face, 3, 0.2), "", 0.7).unwrap_err();
        assert_eq!(refused.to_string(), message, "{what}: enrol");
        assert_eq!(earlier.save().unwrap_err().to_string(), message, "{what}: save");
        assert_eq!(std::fs::read(&path).unwrap(), bytes, "{what}: the bytes changed");

        // Mended meanwhile, the file is still never written by the handle that saw it corrupt.
        let mended = hand_written(0, "  []\n");
        std::fs::write(&path, &mended).unwrap();
        assert_eq!(earlier.enrol("new", &rng.frames(&face, 3, 0.2), "", 0.7).unwrap_err().to_string(), message);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), mended, "{what}: the mended file changed");
        assert_eq!(leftovers(&dir), Vec::<String>::new(), "{what}");
    }
}

#[test]
fn a_file_cut_short_anywhere_is_corrupt() {
    let dir = folder("cut");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).unwrap();
    people(&mut db, 21, 2, "someone ");
    db.save().unwrap();
    let whole = std::fs::read(&path).unwrap();
    assert_eq!(whole.last(), Some(&b'\n'));
    // Every cut near a line's end or start, where the structure is, and every 13th inside
    // the long embedding lines; not the last newline's, which changes no value.
    let newlines: Vec<usize> = whole.iter().enumerate().filter(|(_, &b)| b == b'\n').map(|(i, _)| i).collect();
    let near_newline = |i: usize| newlines.iter().any(|&n| n.abs_diff(i) <= 40);
    let cuts: Vec<usize> = (0..whole.len() - 1).filter(|&i| near_newline(i) || i % 13 == 0).collect();
    assert!(cuts.len() > 600, "{} cuts", cuts.len());
    for cut in cuts {
        std::fs::write(&path, &whole[..cut]).unwrap();
        match FaceDb::open(&path) {
            Err(FaceDbError::Corrupt { .. }) => {}
            other => panic!("cut at {cut} of {}: {other:?}", whole.len()),
        }
    }
}

#[test]
fn the_example_databases_still_load() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut found = 0;
    for mission in std::fs::read_dir(&examples).unwrap() {
        let mission = mission.unwrap().path();
        let Ok(files) = std::fs::read_dir(&mission) else { continue };
        for file in files {
            let path = file.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            if text.starts_with("# Arbor face database") {
                let db = FaceDb::open(&path).unwrap_or_else(|e| panic!("{e}"));
                assert!(!db.is_empty() && db.entries().iter().all(|e| e.profile().is_empty()), "{}", path.display());
                found += 1;
            }
        }
    }
    assert!(found > 0, "no example face database under {}", examples.display());
}

// ---------------------------------------------------------------------------------------
// Profiles.

fn alice_profile() -> Profile {
    Profile {
        gender: Some(Gender::Female),
        age: Some(34),
        robot_experience: Some(2),
        writing_hand: Some(Hand::Left),
        has_pets: Some(true),
    }
}

#[test]
fn a_profile_is_stored_with_the_enrolment_and_set_later_and_both_read_back() {
    let dir = folder("profiles");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).unwrap();
    let mut rng = Rng::new(81);
    db.enrol_with_profile("Alice", &rng.someone(), "09:00:00", alice_profile(), 0.7).unwrap();
    db.enrol("Bob", &rng.someone(), "09:01:00", 0.7).unwrap();
    let again = FaceDb::open(&path).unwrap();
    assert_eq!(*again.get("alice").unwrap().profile(), alice_profile());
    assert!(again.get("Bob").unwrap().profile().is_empty());
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("  profile:\n    gender: female\n    age: 34\n"), "{text}");
    assert_eq!(text.matches("profile:").count(), 1, "Bob's unknown profile is not written: {text}");

    let bob = Profile { writing_hand: Some(Hand::Right), ..Profile::default() };
    db.set_profile(" BOB ", bob).unwrap();
    assert_eq!(*db.get("Bob").unwrap().profile(), bob);
    let again = FaceDb::open(&path).unwrap();
    assert_eq!(*again.get("Bob").unwrap().profile(), bob);
    assert_eq!(again.get("Alice").unwrap().embedding(), db.get("Alice").unwrap().embedding());
    // Forgetting everything removes the mapping again.
    db.set_profile("Alice", Profile::default()).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap().matches("profile:").count(), 1);
    assert_eq!(leftovers(&dir), Vec::<String>::new());
}

#[test]
fn a_profile_for_no_one_or_out_of_range_is_refused_and_nothing_is_written() {
    let dir = folder("profile_refusals");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).unwrap();
    let mut rng = Rng::new(82);
    db.enrol("Alice", &rng.someone(), "", 0.7).unwrap();
    let saved = std::fs::read(&path).unwrap();
    match db.set_profile("Alcie", alice_profile()) {
        Err(err @ FaceDbError::UnknownName { .. }) => {
            assert_eq!(err.to_string(), "no one called \"Alcie\" is in the face database");
            assert_eq!(err.hint().as_deref(), Some("did you mean \"Alice\"?"));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(db.set_profile("Zed", alice_profile()), Err(FaceDbError::UnknownName { suggestion: None, .. })));
    let old = Profile { age: Some(300), ..Profile::default() };
    match db.set_profile("Alice", old) {
        Err(err @ FaceDbError::InvalidProfile(_)) => assert_eq!(
            err.to_string(),
            "cannot store this profile: `age` cannot be `300`: a whole number of years, 0 to 120"
        ),
        other => panic!("{other:?}"),
    }
    let bad_level = Profile { robot_experience: Some(9), ..Profile::default() };
    assert!(matches!(
        db.enrol_with_profile("Bob", &rng.someone(), "", bad_level, 0.7),
        Err(FaceDbError::InvalidProfile(_))
    ));
    assert_eq!(std::fs::read(&path).unwrap(), saved, "a refusal wrote the file");
    assert!(db.get("Alice").unwrap().profile().is_empty());
}

#[test]
fn profiles_edited_by_other_handles_are_kept_by_every_write() {
    let dir = folder("profile_merge");
    let path = dir.join("faces.yaml");
    let mut rng = Rng::new(83);
    let mut a = FaceDb::open(&path).unwrap();
    a.enrol("Alice", &rng.someone(), "", 0.7).unwrap();
    // b read the file before the profiles were set; its writes keep them.
    let mut b = FaceDb::open(&path).unwrap();
    let mut c = FaceDb::open(&path).unwrap();
    a.update_profile("Alice", |p| p.set("age", "34")).unwrap();
    // c changes another attribute, on the profile as the file holds it now
    let stored = c.update_profile("alice", |p| p.set("has_pets", "no")).unwrap();
    assert_eq!((stored.age, stored.has_pets), (Some(34), Some(false)));
    b.enrol("Bob", &rng.someone(), "", 0.7).unwrap();
    b.insert("Carol", &rng.someone(), "").unwrap();
    b.save().unwrap();
    let now = FaceDb::open(&path).unwrap();
    assert_eq!(names(&now), ["Alice", "Bob", "Carol"]);
    assert_eq!(*now.get("Alice").unwrap().profile(), stored);
    assert_eq!(*b.get("Alice").unwrap().profile(), stored, "b's handle now holds the file's profile");
    // A change that fails is refused whole: the age set before the bad value is not kept.
    let before = std::fs::read(&path).unwrap();
    let refused = a.update_profile("Alice", |p| {
        p.set("age", "50")?;
        p.set("robot_experience", "9")
    });
    assert!(matches!(refused, Err(FaceDbError::InvalidProfile(_))), "{refused:?}");
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

// ---------------------------------------------------------------------------------------
// Enrolment and matching.

#[test]
fn enrolment_refuses_a_known_face_a_taken_name_and_bad_input() {
    let dir = folder("refusals");
    let path = dir.join("faces.yaml");
    let mut db = FaceDb::open(&path).unwrap();
    let mut rng = Rng::new(31);
    let alice = rng.face();
    let bob = rng.face();
    let first = db.enrol("Alice", &rng.frames(&alice, 5, 0.3), "09:00:00", 0.7).unwrap();
    assert_eq!((first.name.as_str(), first.samples, first.nearest.clone()), ("Alice", 5, None));
    assert!(first.frame_agreement > 0.9, "{first:?}");
    let saved = std::fs::read(&path).unwrap();

    // Alice again, under another name: refused, with who she is.
    match db.enrol("Alicia", &rng.frames(&alice, 5, 0.3), "09:01:00", 0.7) {
        Err(FaceDbError::AlreadyKnown { name, similarity }) => {
            assert_eq!(name, "Alice");
            assert!(similarity > 0.9, "{similarity}");
        }
        other => panic!("{other:?}"),
    }
    // Alice again, under her own name: the face is what is refused.
    assert!(matches!(db.enrol("Alice", &rng.frames(&alice, 5, 0.3), "", 0.7), Err(FaceDbError::AlreadyKnown { .. })));
    // Bob, under Alice's name, in another case and with spaces.
    match db.enrol("  aLICE ", &rng.frames(&bob, 5, 0.3), "", 0.7) {
        Err(FaceDbError::NameTaken { name }) => assert_eq!(name, "Alice"),
        other => panic!("{other:?}"),
    }
    for (name, why) in
        [("", "the name is blank"), ("   ", "the name is blank"), ("Bob\n", "the name holds a control character")]
    {
        match db.enrol(name, &rng.frames(&bob, 5, 0.3), "", 0.7) {
            Err(FaceDbError::InvalidName { name: n, why: w }) => assert_eq!((n.as_str(), w), (name, why)),
            other => panic!("{name:?}: {other:?}"),
        }
    }
    let no_frames: [Vec<f32>; 0] = [];
    let short = vec![0.1f32; FACE_DIM - 1];
    let mut nan = bob.clone();
    nan[3] = f32::NAN;
    let zero = vec![0f32; FACE_DIM];
    let opposite: Vec<f32> = bob.iter().map(|x| -x).collect();
    for (frames, why) in [
        (no_frames.to_vec(), "no frames".to_string()),
        (vec![bob.clone(), short], "frame 2 is not 128 finite numbers, not all zero (127 numbers)".to_string()),
        (vec![nan], "frame 1 is not 128 finite numbers, not all zero (128 numbers)".to_string()),
        (vec![zero], "frame 1 is not 128 finite numbers, not all zero (128 numbers)".to_string()),
        (vec![bob.clone(), opposite], "the frames cancel out: their average is zero".to_string()),
    ] {
        match db.enrol("Bob", &frames, "", 0.7) {
            Err(FaceDbError::InvalidEmbedding { why: w }) => assert_eq!(w, why),
            other => panic!("{why}: {other:?}"),
        }
    }
    assert_eq!(std::fs::read(&path).unwrap(), saved, "a refusal wrote the file");

    // Bob, properly: stored, with Alice as the nearest (far) face.
    let ok = db.enrol(" Bob ", &rng.frames(&bob, 5, 0.3), "09:05:00", 0.7).unwrap();
    assert_eq!(ok.name, "Bob");
    let (nearest, similarity) = ok.nearest.unwrap();
    assert_eq!(nearest, "Alice");
    assert!(similarity < 0.4, "{similarity}");
    assert_eq!(names(&FaceDb::open(&path).unwrap()), ["Alice", "Bob"]);
    assert!(db.contains_name("bob") && db.contains_name(" ALICE") && !db.contains_name("Carol"));
}

#[test]
fn frames_with_someone_else_among_them_show_in_the_agreement() {
    let mut db = FaceDb::open(folder("agreement").join("faces.yaml")).unwrap();
    let mut rng = Rng::new(41);
    let (alice, bob) = (rng.face(), rng.face());
    let mut frames = rng.frames(&alice, 4, 0.2);
    frames.push(bob);
    let mixed = db.insert("Alice", &frames, "").unwrap();
    assert!(mixed.frame_agreement < 0.5, "{mixed:?}");
}

#[test]
fn the_best_match_is_the_right_person_among_many_noisy_faces() {
    let mut db = FaceDb::open(folder("match").join("faces.yaml")).unwrap();
    let mut rng = Rng::new(51);
    let faces: Vec<Vec<f32>> = (0..20).map(|_| rng.face()).collect();
    for (i, face) in faces.iter().enumerate() {
        db.insert(&format!("person {i}"), &rng.frames(face, 5, 0.5), "").unwrap();
    }
    let stranger = rng.face();
    let mut worst_known = 1f32;
    for round in 0..10 {
        for (i, face) in faces.iter().enumerate() {
            let probe = rng.noisy(face, 0.5);
            let best = db.best_match(&probe).unwrap();
            assert_eq!(best.name, format!("person {i}"), "round {round}");
            worst_known = worst_known.min(best.similarity);
        }
    }
    let best_stranger = db.best_match(&rng.noisy(&stranger, 0.5)).unwrap().similarity;
    assert!(worst_known > 0.75 && best_stranger < 0.45, "known ≥ {worst_known}, stranger {best_stranger}");
    // Scale does not matter; a vector of the wrong length or not finite matches no one.
    let loud: Vec<f32> = faces[3].iter().map(|x| x * 40.0).collect();
    assert_eq!(db.best_match(&loud).unwrap().name, "person 3");
    assert_eq!(db.best_match(&faces[3][..FACE_DIM - 1]), None);
    assert_eq!(db.best_match(&[f32::NAN; FACE_DIM]), None);
    assert_eq!(db.best_match(&[0.0; FACE_DIM]), None);
}

#[test]
fn two_handles_in_one_process_keep_each_others_people() {
    let dir = folder("two_handles");
    let path = dir.join("faces.yaml");
    let mut a = FaceDb::open(&path).unwrap();
    let mut b = FaceDb::open(&path).unwrap();
    let mut rng = Rng::new(61);
    a.enrol("Xavier", &rng.someone(), "", 0.7).unwrap();
    // b has not seen Xavier; its enrolment reads the file again under the lock.
    b.enrol("Yvonne", &rng.someone(), "", 0.7).unwrap();
    assert_eq!(names(&b), ["Xavier", "Yvonne"]);
    // a inserts without writing, then saves: Yvonne stays.
    a.insert("Zack", &rng.someone(), "").unwrap();
    a.save().unwrap();
    assert_eq!(names(&FaceDb::open(&path).unwrap()), ["Xavier", "Yvonne", "Zack"]);
    // b enrols a face already enrolled by a; it is refused though b never read it.
    let mut b_again = FaceDb::open(&path).unwrap();
    let mut c = FaceDb::open(&path).unwrap();
    let walt = rng.face();
    c.enrol("Walt", &rng.frames(&walt, 3, 0.2), "", 0.7).unwrap();
    assert!(matches!(
        b_again.enrol("Walter", &rng.frames(&walt, 3, 0.2), "", 0.7),
        Err(FaceDbError::AlreadyKnown { .. })
    ));
    // The same name with another face in two handles: the save that meets it writes nothing.
    let mut d = FaceDb::open(&path).unwrap();
    let mut e = FaceDb::open(&path).unwrap();
    d.insert("Vera", &rng.someone(), "").unwrap();
    e.insert("Vera", &rng.someone(), "").unwrap();
    d.save().unwrap();
    let before = std::fs::read(&path).unwrap();
    assert!(matches!(e.save(), Err(FaceDbError::NameTaken { name }) if name == "Vera"));
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(leftovers(&dir), Vec::<String>::new());
}

// ---------------------------------------------------------------------------------------
// Killed writers, concurrent writers, stale locks.

/// People in the large database, before and added.
const BIG: usize = 400;

/// When the parent kills a writer: microseconds after its temporary file appears, or
/// milliseconds after it says it starts saving.
#[derive(Debug, Clone, Copy)]
enum Kill {
    Mark(u64),
    Temp(u64),
}

#[test]
fn a_writer_killed_at_any_moment_leaves_the_old_or_the_new_database() {
    let dir = folder("killed");
    let path = dir.join("faces.yaml");
    let mut old = FaceDb::open(&path).unwrap();
    people(&mut old, 1, BIG, "old");
    old.save().unwrap();
    let old_bytes = std::fs::read(&path).unwrap();
    let old = FaceDb::open(&path).unwrap();
    let mut new = FaceDb::open(&path).unwrap();
    people(&mut new, 2, BIG, "new");

    // Kills timed from the child's mark land in its open and its re-reading under the
    // lock; kills timed from its temporary file's appearing land in the write, the fsync
    // and the rename.
    let plans = [Kill::Mark(0), Kill::Mark(3), Kill::Mark(10), Kill::Mark(30), Kill::Mark(60), Kill::Mark(120)]
        .into_iter()
        .chain([0, 0, 50, 200, 500, 1000, 2000, 4000, 8000, 16000, 32000].map(Kill::Temp));
    let (mut olds, mut news, mut mid_write) = (0, 0, 0);
    for plan in plans {
        std::fs::write(&path, &old_bytes).unwrap();
        // a killed writer's temporary file stays until the next writer removes it; this
        // child's is one that was not there before
        let before = temps(&dir);
        let written = || temps(&dir).iter().any(|t| !before.contains(t));
        let mut c = child("save_big", &path, "").spawn().unwrap();
        wait_for_mark(&mut c);
        match plan {
            Kill::Mark(ms) => std::thread::sleep(Duration::from_millis(ms)),
            Kill::Temp(us) => {
                for _ in 0..2_000_000 {
                    if written() || c.try_wait().unwrap().is_some() {
                        break;
                    }
                    std::thread::sleep(Duration::from_micros(10));
                }
                std::thread::sleep(Duration::from_micros(us));
            }
        }
        let _ = c.kill();
        c.wait().unwrap();
        if written() {
            mid_write += 1;
        }
        let after = FaceDb::open(&path).unwrap_or_else(|e| panic!("{plan:?}: {e}"));
        if after.entries() == old.entries() {
            olds += 1;
        } else if after.entries() == new.entries() {
            news += 1;
        } else {
            panic!("{plan:?}: {} entries, neither version", after.len());
        }
    }
    eprintln!("killed writers: {olds} left the old database, {news} the new; {mid_write} were killed mid-write");
    assert!(mid_write > 0, "no kill landed while the temporary file was being written");

    // Not killed, the child writes the new version.
    std::fs::write(&path, &old_bytes).unwrap();
    let mut c = child("save_big", &path, "").spawn().unwrap();
    wait_for_mark(&mut c);
    assert!(c.wait().unwrap().success());
    assert_eq!(FaceDb::open(&path).unwrap().entries(), new.entries());

    // Whatever the killed ones left (a lock, a temporary file) does not stop the next write.
    let mut rng = Rng::new(71);
    let mut db = FaceDb::open(&path).unwrap();
    db.enrol("after", &rng.someone(), "", 0.7).unwrap();
    assert_eq!(FaceDb::open(&path).unwrap().len(), 2 * BIG + 1);
    assert_eq!(leftovers(&dir), Vec::<String>::new());
}

#[test]
fn processes_enrolling_at_once_lose_no_one() {
    for round in 0..4 {
        let dir = folder(&format!("concurrent_{round}"));
        let path = dir.join("faces.yaml");
        let writers = 2 + round % 3;
        let lists: Vec<Vec<String>> =
            (0..writers).map(|w| (0..5).map(|i| format!("r{round}w{w}n{i}")).collect()).collect();
        let mut children: Vec<Child> =
            lists.iter().map(|names| child("enrol", &path, &names.join(",")).spawn().unwrap()).collect();
        std::fs::write(dir.join("go"), "").unwrap();
        for c in children.drain(..) {
            let out = c.wait_with_output().unwrap();
            assert!(out.status.success(), "round {round}: {}", String::from_utf8_lossy(&out.stderr));
        }
        let mut found = names(&FaceDb::open(&path).unwrap());
        found.sort();
        let mut expected: Vec<String> = lists.concat();
        expected.sort();
        assert_eq!(found, expected, "round {round}");
        assert_eq!(leftovers(&dir), ["go"]);
    }
}

#[test]
fn a_lock_is_waited_for_while_its_holder_lives_and_gone_when_it_dies() {
    let dir = folder("held_lock");
    let path = dir.join("faces.yaml");
    let lock = dir.join("faces.yaml.lock");
    let mut rng = Rng::new(91);
    let mut db = FaceDb::open(&path).unwrap();
    db.set_lock_wait(Duration::from_millis(200));

    // A lock file is not a lock: one left naming a process that has ended blocks nothing.
    let dead = dead_pid(&dir);
    std::fs::write(&lock, format!("{dead}\n")).unwrap();
    db.enrol("first", &rng.someone(), "", 0.7).unwrap();

    // Another process holding it: a bounded wait, then an error naming it.
    let mut holder = child("hold_lock", &path, "").spawn().unwrap();
    wait_for_mark(&mut holder);
    let before = std::fs::read(&path).unwrap();
    match db.enrol("second", &rng.someone(), "", 0.7) {
        Err(FaceDbError::Locked { lock: l, holder: pid }) => assert_eq!((l, pid), (lock.clone(), Some(holder.id()))),
        other => panic!("{other:?}"),
    }
    assert_eq!(std::fs::read(&path).unwrap(), before);

    // Killed, it holds nothing: the next write goes ahead at once.
    holder.kill().unwrap();
    holder.wait().unwrap();
    db.enrol("third", &rng.someone(), "", 0.7).unwrap();
    assert_eq!(names(&FaceDb::open(&path).unwrap()), ["first", "third"]);
    assert_eq!(leftovers(&dir), Vec::<String>::new());
}
