//! The face database: the names and face embeddings of the people the robot knows, and
//! what each said about themselves (their profile), in a YAML file that `enrol` writes
//! safely while other runs may be writing it too.
//!
//! A world file names it (`faces: faces.yaml`); `detect_face` and `identify_face` compare
//! what the camera sees with it by cosine similarity, `enrol` adds to it, and `arbor faces`
//! lists it, shows one person and edits their profile ([`FaceDb::update_profile`]).
//!
//! # The file
//!
//! ```yaml
//! # Arbor face database: names and 128-d face embeddings (skills/src/faces/db/file.rs)
//! version: 1
//! entries:
//! - name: Alice
//!   samples: 5
//!   enrolled_at: 09:42:05
//!   profile:
//!     gender: female
//!     age: 34
//!     robot_experience: 2
//!     writing_hand: left
//!     has_pets: true
//!   embedding:
//!   - 0.08734260153722584
//!   - -0.11260443916127086
//!   …                               # 128 numbers
//! - name: Bob
//!   samples: 3
//!   enrolled_at: ''
//!   embedding:
//!   - -0.0213019023010531
//!   …
//! count: 2
//! ```
//!
//! It is what `serde_yaml` writes of the structs in `file.rs`, and any YAML of the same
//! shape reads (the fields in any order, lists in flow style, strings quoted or not): the
//! files of earlier versions, written by hand with `count` first and each embedding on one
//! line, read unchanged.
//!
//! - `version`: the format, 1. A file of a newer version is refused rather than misread.
//! - `entries`, each with `name` (not blank, no control characters, unique ignoring case),
//!   `samples` (how many camera frames were averaged, at least 1), `enrolled_at` (the
//!   simulated time of day of the enrolment as the caller wrote it; may be left out),
//!   `profile` (may be left out: see below) and `embedding` (128 finite numbers, not all
//!   zero: the average of the frames' unit embeddings, normalised to length 1).
//! - `count`: how many entries there are, written last: a file cut short anywhere is still
//!   often valid YAML, but then it lacks the count or disagrees with it.
//!
//! Numbers are written in Rust's shortest form that reads back to the same `f64`, and read
//! with Rust's own parser, so a save and an open give back exactly the same embeddings.
//!
//! A `profile` holds only the attributes known (`crate::faces::profile`): `gender`
//! (female, male or other), `age` (whole years, 0 to 120), `robot_experience` (1 to 5),
//! `writing_hand` (left or right) and `has_pets` (true or false). An attribute left out is
//! unknown, and an entry with nothing known has no `profile`, so files from before profiles
//! read unchanged and are written as they were (the format is still version 1). Reading
//! takes the words `arbor faces set` takes (`has_pets: yes`, `gender: unknown`), and
//! `null`; a value outside its range or of another kind (`age: 300`, `age: 34.5`,
//! `gender: 7`) makes the file corrupt, located at the value.
//!
//! # Safety of the file
//!
//! - **A corrupt file is an error, never overwritten.** Anything that does not parse or
//!   breaks a rule above is [`FaceDbError::Corrupt`] with the line and column where known.
//!   A handle that has once seen the file corrupt refuses to write it again.
//! - **Writes are atomic** (`stdx::fs::write_atomically`): a temporary file in the same
//!   folder, `fsync`, `rename` over the database, `fsync` of the folder. Killed at any
//!   moment, the file is the old or the new version, never a mixture.
//! - **Two runs lose nothing.** A handle only reads when it opens; each `enrol`,
//!   `set_profile` or `save` takes an exclusive advisory lock on `<database>.lock`
//!   (`lock.rs`), reads the file again under it and merges the new entries into what is
//!   there, so two `arbor` runs enrolling into one database at once both survive, one
//!   write after the other. A profile is changed on the file's copy under the lock, and a
//!   merge keeps the file's profile, so an edit is never undone by a handle that read the
//!   file before it. A run
//!   waits for another's write at most [`FaceDb::set_lock_wait`] (10 s by default), then
//!   it is [`FaceDbError::Locked`].
//! - **A killed run does not block.** The operating system releases a lock when its holder
//!   exits, however it exits; the next writer removes the temporary file a killed one left.
//! - **Nothing is dropped.** A save keeps every entry in the file; removing a person is
//!   editing the file while no run is using it.
//!
//! ```
//! use arbor_skills::faces::db::{FaceDb, FACE_DIM};
//!
//! let dir = std::env::temp_dir().join(format!("arbor-face-db-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("faces.yaml");
//! # let _ = std::fs::remove_file(&path);
//! let mut db = FaceDb::open(&path).unwrap(); // no file yet: an empty database
//! let mut alice = vec![0.0f32; FACE_DIM];
//! alice[0] = 1.0;
//! db.enrol("Alice", &[&alice[..]], "09:42:05", 0.6).unwrap();
//!
//! let again = FaceDb::open(&path).unwrap();
//! let best = again.best_match(&alice).unwrap();
//! assert_eq!((best.name, best.similarity), ("Alice", 1.0));
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod file;
mod lock;

use std::fmt;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::time::Duration;

use file::{read_entries, Corruption, ReadError};

use super::profile::{Profile, ProfileError};

/// Length of a face embedding (the simulator's `sim::state::FACE_DIM`).
pub const FACE_DIM: usize = 128;

/// The format version this code reads and writes.
pub const FORMAT_VERSION: u64 = 1;

/// How long a writer waits for another run's lock by default.
const DEFAULT_LOCK_WAIT: Duration = Duration::from_secs(10);

/// One person the robot knows.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceEntry {
    name: String,
    embedding: Vec<f64>,
    samples: u32,
    enrolled_at: String,
    profile: Profile,
}

impl FaceEntry {
    /// The name, as enrolled (trimmed).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The unit embedding, [`FACE_DIM`] numbers.
    pub fn embedding(&self) -> &[f64] {
        &self.embedding
    }

    /// How many frames were averaged.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// When the person was enrolled, in the caller's words (the simulated time of day).
    pub fn enrolled_at(&self) -> &str {
        &self.enrolled_at
    }

    /// What is known about the person beyond their face; every attribute unknown when the
    /// file holds no profile for them.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Whether `other` is the same enrolment: everything but the profile alike.
    fn same_enrolment(&self, other: &FaceEntry) -> bool {
        self.name == other.name
            && self.embedding == other.embedding
            && self.samples == other.samples
            && self.enrolled_at == other.enrolled_at
    }

    /// Cosine similarity of this face and `embedding` (any length-`FACE_DIM` vector).
    fn similarity(&self, embedding: &[f64]) -> f64 {
        cosine(&self.embedding, embedding)
    }
}

/// The person most like a face, and how alike (cosine similarity, 1 = the same direction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match<'a> {
    pub name: &'a str,
    pub similarity: f32,
}

/// What an enrolment stored.
#[derive(Debug, Clone, PartialEq)]
pub struct Enrolled {
    /// The name as stored (trimmed).
    pub name: String,
    /// How many frames were averaged.
    pub samples: u32,
    /// The most similar person already known, below the refusal threshold, if any.
    pub nearest: Option<(String, f32)>,
    /// The lowest cosine between one frame and the average: near 1 when every frame shows
    /// the same face, low when someone else's face was among them.
    pub frame_agreement: f32,
}

/// Why the database could not be read or changed.
#[derive(Debug)]
pub enum FaceDbError {
    /// The file exists but is not a valid face database. It is left as it is.
    Corrupt { path: PathBuf, line: Option<usize>, column: Option<usize>, why: String },
    /// `enrol` refused a face that is already known as `name`.
    AlreadyKnown { name: String, similarity: f32 },
    /// The name is already used (names are compared ignoring case and outer spaces).
    NameTaken { name: String },
    /// The name is blank or holds a control character.
    InvalidName { name: String, why: &'static str },
    /// The frames given are unusable: none, the wrong length, not finite, or all zero.
    InvalidEmbedding { why: String },
    /// A profile to store holds a value the file may not: an age of 300.
    InvalidProfile(ProfileError),
    /// No one in the file has the name (ignoring case and outer spaces); the most similar
    /// name there, if one is close.
    UnknownName { name: String, suggestion: Option<String> },
    /// Another process held the lock for longer than the lock wait.
    Locked { lock: PathBuf, holder: Option<u32> },
    /// Reading or writing failed.
    Io { path: PathBuf, action: &'static str, source: io::Error },
}

impl fmt::Display for FaceDbError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FaceDbError::Corrupt { path, line, column, why } => {
                write!(f, "{}", path.display())?;
                if let Some(line) = line {
                    write!(f, ":{line}")?;
                    if let Some(column) = column {
                        write!(f, ":{column}")?;
                    }
                }
                write!(f, ": the face database is corrupt: {why} (the file is left as it is: fix or remove it)")
            }
            FaceDbError::AlreadyKnown { name, similarity } => {
                write!(f, "this face is already known as {name:?} (similarity {similarity:.3})")
            }
            FaceDbError::NameTaken { name } => write!(f, "the name {name:?} is already enrolled"),
            FaceDbError::InvalidName { name, why } => write!(f, "cannot enrol the name {name:?}: {why}"),
            FaceDbError::InvalidEmbedding { why } => write!(f, "cannot enrol these frames: {why}"),
            FaceDbError::InvalidProfile(why) => write!(f, "cannot store this profile: {why}"),
            FaceDbError::UnknownName { name, .. } => write!(f, "no one called {name:?} is in the face database"),
            FaceDbError::Locked { lock, holder } => {
                write!(f, "the face database is locked by ")?;
                match holder {
                    Some(pid) => write!(f, "process {pid}")?,
                    None => write!(f, "an unknown process")?,
                }
                write!(f, " ({}); remove the lock if no arbor run is using it", lock.display())
            }
            FaceDbError::Io { path, action, source } => write!(f, "cannot {action} {}: {source}", path.display()),
        }
    }
}

impl std::error::Error for FaceDbError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            FaceDbError::Io { source, .. } => Some(source),
            FaceDbError::Corrupt { .. }
            | FaceDbError::AlreadyKnown { .. }
            | FaceDbError::NameTaken { .. }
            | FaceDbError::InvalidName { .. }
            | FaceDbError::InvalidEmbedding { .. }
            | FaceDbError::InvalidProfile(_)
            | FaceDbError::UnknownName { .. }
            | FaceDbError::Locked { .. } => None,
        }
    }
}

impl FaceDbError {
    /// What to do about it, for a `hint` under the error, when there is more to say than
    /// the message does: the name meant, or how to write the value.
    pub fn hint(&self) -> Option<String> {
        match self {
            FaceDbError::UnknownName { suggestion: Some(name), .. } => Some(format!("did you mean {name:?}?")),
            FaceDbError::InvalidProfile(why) => Some(why.hint()),
            FaceDbError::Corrupt { .. }
            | FaceDbError::AlreadyKnown { .. }
            | FaceDbError::NameTaken { .. }
            | FaceDbError::InvalidName { .. }
            | FaceDbError::InvalidEmbedding { .. }
            | FaceDbError::UnknownName { suggestion: None, .. }
            | FaceDbError::Locked { .. }
            | FaceDbError::Io { .. } => None,
        }
    }
}

/// The face database behind one file, as this handle last read or wrote it.
#[derive(Debug)]
pub struct FaceDb {
    path: PathBuf,
    entries: Vec<FaceEntry>,
    corrupt: Option<Corruption>,
    lock_wait: Duration,
}

impl FaceDb {
    /// Reads the database at `path`. A missing file is an empty database (created by the
    /// first `enrol` or `save`); a file that is not a valid database is
    /// [`FaceDbError::Corrupt`].
    pub fn open(path: impl AsRef<Path>) -> Result<FaceDb, FaceDbError> {
        let path = path.as_ref().to_path_buf();
        let entries = read_entries(&path).map_err(|e| e.into_error(&path))?;
        Ok(FaceDb { path, entries, corrupt: None, lock_wait: DEFAULT_LOCK_WAIT })
    }

    /// The file this database lives in.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Everyone known, in the order they were enrolled.
    pub fn entries(&self) -> &[FaceEntry] {
        &self.entries
    }

    /// How many people are known.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no one is known.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Whether `name` is taken, ignoring case and outer spaces.
    pub fn contains_name(&self, name: &str) -> bool {
        self.get(name).is_some()
    }

    /// The entry called `name`, ignoring case and outer spaces.
    pub fn get(&self, name: &str) -> Option<&FaceEntry> {
        let key = name_key(name);
        self.entries.iter().find(|e| name_key(&e.name) == key)
    }

    /// The known person most like `embedding`, by cosine similarity. `None` when no one is
    /// known, or `embedding` is not [`FACE_DIM`] finite numbers, not all zero. Whether the
    /// match is good enough is the caller's threshold.
    pub fn best_match(&self, embedding: &[f32]) -> Option<Match<'_>> {
        let query = query_vector(embedding)?;
        self.best_of(&query).map(|(e, s)| Match { name: &e.name, similarity: s as f32 })
    }

    /// How long a write waits for another process's lock before [`FaceDbError::Locked`].
    pub fn set_lock_wait(&mut self, wait: Duration) {
        self.lock_wait = wait;
    }

    /// Adds a person to this handle only, checking the name and the frames but not whether
    /// the face is known; [`FaceDb::save`] writes it. For importing and tests: a skill uses
    /// [`FaceDb::enrol`], which checks against the file and writes at once.
    pub fn insert<F: AsRef<[f32]>>(
        &mut self,
        name: &str,
        frames: &[F],
        enrolled_at: &str,
    ) -> Result<Enrolled, FaceDbError> {
        let (entry, frame_agreement) = new_entry(name, frames, enrolled_at, Profile::default())?;
        if self.contains_name(&entry.name) {
            return Err(FaceDbError::NameTaken { name: entry.name });
        }
        let enrolled = Enrolled {
            name: entry.name.clone(),
            samples: entry.samples,
            nearest: self.best_of(&entry.embedding).map(|(e, s)| (e.name.clone(), s as f32)),
            frame_agreement,
        };
        self.entries.push(entry);
        Ok(enrolled)
    }

    /// Enrols a person and writes the database, as one step under the lock: averages the
    /// frames' unit embeddings and normalises the average; refuses a face whose similarity
    /// to someone in the file is `known_above` or more ([`FaceDbError::AlreadyKnown`]), a
    /// name already in the file ([`FaceDbError::NameTaken`]) and a blank name; keeps every
    /// entry other runs have written meanwhile. `enrolled_at` is stored as given (the
    /// simulated time of day). The person's profile is unknown:
    /// [`FaceDb::enrol_with_profile`] stores one in the same write.
    pub fn enrol<F: AsRef<[f32]>>(
        &mut self,
        name: &str,
        frames: &[F],
        enrolled_at: &str,
        known_above: f32,
    ) -> Result<Enrolled, FaceDbError> {
        self.enrol_with_profile(name, frames, enrolled_at, Profile::default(), known_above)
    }

    /// [`FaceDb::enrol`], storing `profile` with the face in the same write; a profile
    /// with a value the file may not hold is [`FaceDbError::InvalidProfile`], and nothing
    /// is written.
    pub fn enrol_with_profile<F: AsRef<[f32]>>(
        &mut self,
        name: &str,
        frames: &[F],
        enrolled_at: &str,
        profile: Profile,
        known_above: f32,
    ) -> Result<Enrolled, FaceDbError> {
        let (entry, frame_agreement) = new_entry(name, frames, enrolled_at, profile)?;
        self.refuse_if_corrupt()?;
        lock::with_lock(&lock::lock_path(&self.path), self.lock_wait, || {
            let mut merged = self.merged_with_file()?;
            let known = best_of(&merged, &entry.embedding);
            if let Some((e, s)) = known {
                if s >= f64::from(known_above) {
                    return Err(FaceDbError::AlreadyKnown { name: e.name.clone(), similarity: s as f32 });
                }
            }
            let key = name_key(&entry.name);
            if let Some(e) = merged.iter().find(|e| name_key(&e.name) == key) {
                return Err(FaceDbError::NameTaken { name: e.name.clone() });
            }
            let enrolled = Enrolled {
                name: entry.name.clone(),
                samples: entry.samples,
                nearest: known.map(|(e, s)| (e.name.clone(), s as f32)),
                frame_agreement,
            };
            merged.push(entry);
            self.write(&merged)?;
            self.entries = merged;
            Ok(enrolled)
        })
    }

    /// Replaces the profile of the person called `name` (ignoring case and outer spaces)
    /// and writes the database, as one step under the lock, keeping every entry other runs
    /// have written meanwhile. A name not in the file is [`FaceDbError::UnknownName`]
    /// (with the closest name there), a profile the file may not hold is
    /// [`FaceDbError::InvalidProfile`]; then nothing is written.
    pub fn set_profile(&mut self, name: &str, profile: Profile) -> Result<(), FaceDbError> {
        self.update_profile(name, |p| {
            *p = profile;
            Ok(())
        })
        .map(|_| ())
    }

    /// Changes the profile of the person called `name` as `change` says (`|p| p.set("age",
    /// "34")`), on the profile as the file holds it under the lock, so that two runs
    /// changing different attributes both keep theirs, and writes the database; the profile
    /// stored. An error from `change` is [`FaceDbError::InvalidProfile`]; otherwise refused
    /// as [`FaceDb::set_profile`] is. Nothing is written when it is refused.
    pub fn update_profile(
        &mut self,
        name: &str,
        change: impl FnOnce(&mut Profile) -> Result<(), ProfileError>,
    ) -> Result<Profile, FaceDbError> {
        self.refuse_if_corrupt()?;
        lock::with_lock(&lock::lock_path(&self.path), self.lock_wait, || {
            let mut merged = self.merged_with_file()?;
            let key = name_key(name);
            let Some(entry) = merged.iter_mut().find(|e| name_key(&e.name) == key) else {
                return Err(unknown_name(name, &merged));
            };
            change(&mut entry.profile).and_then(|()| entry.profile.check()).map_err(FaceDbError::InvalidProfile)?;
            let profile = entry.profile;
            self.write(&merged)?;
            self.entries = merged;
            Ok(profile)
        })
    }

    /// [`FaceDbError::UnknownName`] for `name` in this handle's entries, with the closest
    /// name, as [`FaceDb::set_profile`] would refuse it; for callers that check names
    /// before they write.
    pub fn unknown_name(&self, name: &str) -> FaceDbError {
        unknown_name(name, &self.entries)
    }

    /// Writes this handle's entries, merged under the lock with any that other runs have
    /// added to the file since it was read: nothing in the file is lost. A name in both
    /// with different faces is [`FaceDbError::NameTaken`], and nothing is written.
    pub fn save(&mut self) -> Result<(), FaceDbError> {
        self.refuse_if_corrupt()?;
        lock::with_lock(&lock::lock_path(&self.path), self.lock_wait, || {
            let merged = self.merged_with_file()?;
            self.write(&merged)?;
            self.entries = merged;
            Ok(())
        })
    }

    fn best_of(&self, query: &[f64]) -> Option<(&FaceEntry, f64)> {
        best_of(&self.entries, query)
    }

    fn refuse_if_corrupt(&self) -> Result<(), FaceDbError> {
        match &self.corrupt {
            Some(c) => Err(c.error(&self.path)),
            None => Ok(()),
        }
    }

    /// Under the lock: the file as it is now, with this handle's entries that it lacks.
    /// A corrupt file marks the handle so that it never writes. Where both hold the same
    /// enrolment, the file's profile is kept: a profile changes only in a write under the
    /// lock, so the file's is never older than this handle's.
    fn merged_with_file(&mut self) -> Result<Vec<FaceEntry>, FaceDbError> {
        let mut merged = match read_entries(&self.path) {
            Ok(entries) => entries,
            Err(ReadError::Corrupt(c)) => {
                let err = c.error(&self.path);
                self.corrupt = Some(c);
                return Err(err);
            }
            Err(e @ ReadError::Io(_)) => return Err(e.into_error(&self.path)),
        };
        for mine in &self.entries {
            let key = name_key(&mine.name);
            match merged.iter().find(|e| name_key(&e.name) == key) {
                Some(theirs) if theirs.same_enrolment(mine) => {}
                Some(theirs) => return Err(FaceDbError::NameTaken { name: theirs.name.clone() }),
                None => merged.push(mine.clone()),
            }
        }
        Ok(merged)
    }

    /// Writes `entries` atomically; the caller holds the lock, so no other writer of this
    /// database is writing a temporary file now, and any there is a killed writer's.
    fn write(&self, entries: &[FaceEntry]) -> Result<(), FaceDbError> {
        let io = |source| FaceDbError::Io { path: self.path.clone(), action: "write", source };
        remove_stale_temps(&self.path);
        let text = file::render(entries).map_err(|e| io(io::Error::other(e)))?;
        stdx::fs::write_atomically(&self.path, text.as_bytes()).map_err(io)
    }
}

/// Removes the temporary files writers of `database` that were killed left behind:
/// `.<name>.<random>.tmp` beside it (`stdx::fs::write_atomically`'s names). Only called
/// under the lock.
fn remove_stale_temps(database: &Path) {
    let Some(name) = database.file_name() else { return };
    let prefix = format!(".{}.", name.to_string_lossy());
    let dir = match database.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        Some(_) | None => Path::new("."),
    };
    let Ok(listing) = fs::read_dir(dir) else { return };
    for item in listing.flatten() {
        let name = item.file_name();
        let name = name.to_string_lossy();
        if name.strip_prefix(&prefix).is_some_and(|rest| rest.ends_with(".tmp")) {
            let _ = fs::remove_file(item.path());
        }
    }
}

/// No one called `name` among `entries`, and the closest name among them.
fn unknown_name(name: &str, entries: &[FaceEntry]) -> FaceDbError {
    let keys: Vec<String> = entries.iter().map(|e| name_key(&e.name)).collect();
    let suggestion = stdx::suggest::did_you_mean(&name_key(name), keys.iter().map(String::as_str))
        .and_then(|key| entries.iter().find(|e| name_key(&e.name) == key))
        .map(|e| e.name.clone());
    FaceDbError::UnknownName { name: name.to_string(), suggestion }
}

/// The comparison key of a name: trimmed, lower-case.
fn name_key(name: &str) -> String {
    name.trim().to_lowercase()
}

/// Why a name cannot be enrolled, if it cannot.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.trim().is_empty() {
        Some("the name is blank")
    } else if name.chars().any(char::is_control) {
        Some("the name holds a control character")
    } else {
        None
    }
}

/// A validated entry from frames, and how well the frames agree.
fn new_entry<F: AsRef<[f32]>>(
    name: &str,
    frames: &[F],
    enrolled_at: &str,
    profile: Profile,
) -> Result<(FaceEntry, f32), FaceDbError> {
    if let Some(why) = name_problem(name) {
        return Err(FaceDbError::InvalidName { name: name.to_string(), why });
    }
    profile.check().map_err(FaceDbError::InvalidProfile)?;
    if frames.is_empty() {
        return Err(FaceDbError::InvalidEmbedding { why: "no frames".to_string() });
    }
    let mut units = Vec::with_capacity(frames.len());
    for (i, frame) in frames.iter().enumerate() {
        let unit = query_vector(frame.as_ref()).ok_or_else(|| FaceDbError::InvalidEmbedding {
            why: format!(
                "frame {} is not {FACE_DIM} finite numbers, not all zero ({} numbers)",
                i + 1,
                frame.as_ref().len()
            ),
        })?;
        units.push(unit);
    }
    let mut mean = vec![0f64; FACE_DIM];
    for unit in &units {
        for (m, x) in mean.iter_mut().zip(unit) {
            *m += x;
        }
    }
    // Frames pointing in opposite directions can cancel out.
    let mean = normalised(&mean).ok_or_else(|| FaceDbError::InvalidEmbedding {
        why: "the frames cancel out: their average is zero".to_string(),
    })?;
    let agreement = units.iter().map(|u| cosine(u, &mean)).fold(1f64, f64::min);
    let samples = u32::try_from(frames.len()).unwrap_or(u32::MAX);
    let entry = FaceEntry {
        name: name.trim().to_string(),
        embedding: mean,
        samples,
        enrolled_at: enrolled_at.to_string(),
        profile,
    };
    Ok((entry, agreement as f32))
}

/// `embedding` as a unit f64 vector, if it is `FACE_DIM` finite numbers, not all zero.
fn query_vector(embedding: &[f32]) -> Option<Vec<f64>> {
    if embedding.len() != FACE_DIM || !embedding.iter().all(|x| x.is_finite()) {
        return None;
    }
    let wide: Vec<f64> = embedding.iter().map(|&x| f64::from(x)).collect();
    normalised(&wide)
}

fn normalised(v: &[f64]) -> Option<Vec<f64>> {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    (norm > 0.0 && norm.is_finite()).then(|| v.iter().map(|x| x / norm).collect())
}

/// Cosine similarity; 0 when either vector is zero.
fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let (mut dot, mut aa, mut bb) = (0f64, 0f64, 0f64);
    for (&x, &y) in a.iter().zip(b) {
        dot += x * y;
        aa += x * x;
        bb += y * y;
    }
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    dot / (aa.sqrt() * bb.sqrt())
}

fn best_of<'a>(entries: &'a [FaceEntry], query: &[f64]) -> Option<(&'a FaceEntry, f64)> {
    let mut best: Option<(&FaceEntry, f64)> = None;
    for entry in entries {
        let s = entry.similarity(query);
        if best.is_none_or(|(_, b)| s > b) {
            best = Some((entry, s));
        }
    }
    best
}
