//! The face database: the names and face embeddings of the people the robot knows, in a YAML
//! file that `enrol` writes safely while other runs may be writing it too.
//!
//! A world file names it (`faces: faces.yaml`); `detect_face` and `identify_face` compare
//! what the camera sees with it by cosine similarity, and `enrol` adds to it.
//!
//! # The file
//!
//! ```yaml
//! # Arbor face database: names and 128-d face embeddings (skills/src/faces/db.rs)
//! version: 1
//! count: 2
//! entries:
//!   - name: "Alice"
//!     samples: 5
//!     enrolled_at: "09:42:05"
//!     embedding: [0.08734260153722584, -0.11260443916127086, …]   # 128 numbers
//!   - name: "Bob"
//!     samples: 3
//!     enrolled_at: ""
//!     embedding: [-0.0213019023010531, 0.0040193729348151675, …]
//! ```
//!
//! - `version`: the format, 1. A file of a newer version is refused rather than misread.
//! - `count`: how many entries follow. A file cut short at the end of an entry is still
//!   valid YAML; the count is what shows it is incomplete.
//! - `entries`, each with `name` (not blank, no control characters, unique ignoring case),
//!   `samples` (how many camera frames were averaged, at least 1), `enrolled_at` (the
//!   simulated time of day of the enrolment as the caller wrote it; may be left out) and
//!   `embedding` (128 finite numbers, not all zero: the average of the frames' unit
//!   embeddings, normalised to length 1).
//!
//! Numbers are written in Rust's shortest form that reads back to the same `f64`, and read
//! with Rust's own parser, so a save and an open give back exactly the same embeddings.
//!
//! # Safety of the file
//!
//! - **A corrupt file is an error, never overwritten.** Anything that does not parse or
//!   breaks a rule above is [`FaceDbError::Corrupt`] with the line and column where known.
//!   A handle that has once seen the file corrupt refuses to write it again.
//! - **Writes are atomic**: a temporary file in the same folder, `fsync`, `rename` over the
//!   database, `fsync` of the folder (on unix). Killed at any moment, the file is the old
//!   or the new version, never a mixture.
//! - **Two runs lose nothing.** Writing takes an exclusive lock, `<database>.lock`, which
//!   names its holder's process id. Under the lock the file is read again and the new
//!   entries are merged into what is there, so two runs enrolling at once both survive.
//! - **A stale lock does not block.** A lock whose process no longer exists is broken (on
//!   Linux, where `/proc` tells; elsewhere only the bounded wait applies). A lock held
//!   longer than [`FaceDb::set_lock_wait`] (10 s by default) is [`FaceDbError::Locked`].
//!   A lock that names no process (an empty file after a machine crashed) is broken once
//!   it has stayed so for about half a second. A process id reused by another process, or
//!   seen from another pid namespace, looks alive: that lock is only waited for.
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

use serde::Deserialize;
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// Length of a face embedding (the simulator's `sim::state::FACE_DIM`).
pub const FACE_DIM: usize = 128;

/// The format version this code reads and writes.
pub const FORMAT_VERSION: u64 = 1;

/// How long a writer waits for another run's lock by default.
const DEFAULT_LOCK_WAIT: Duration = Duration::from_secs(10);

/// A lock whose text is not a process id (a foreign file, or one left by a crashed machine)
/// is broken once it has stayed so for this many tries (about half a second).
const UNREADABLE_LOCK_TRIES: u32 = 50;

/// One person the robot knows.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceEntry {
    name: String,
    embedding: Vec<f64>,
    samples: u32,
    enrolled_at: String,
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
            | FaceDbError::Locked { .. } => None,
        }
    }
}

/// Where a corrupt file is wrong; kept by a handle that has seen it, to refuse writing.
#[derive(Debug, Clone)]
struct Corruption {
    line: Option<usize>,
    column: Option<usize>,
    why: String,
}

/// A test hook: where a save stops the process.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrashPoint {
    /// `std::process::abort()` once the temporary file is written and synced, before the
    /// rename: the lock and the temporary file are left behind.
    BeforeRename,
}

/// The face database behind one file, as this handle last read or wrote it.
#[derive(Debug)]
pub struct FaceDb {
    path: PathBuf,
    entries: Vec<FaceEntry>,
    corrupt: Option<Corruption>,
    lock_wait: Duration,
    crash: Option<CrashPoint>,
}

impl FaceDb {
    /// Reads the database at `path`. A missing file is an empty database (created by the
    /// first `enrol` or `save`); a file that is not a valid database is
    /// [`FaceDbError::Corrupt`].
    pub fn open(path: impl AsRef<Path>) -> Result<FaceDb, FaceDbError> {
        let path = path.as_ref().to_path_buf();
        let entries = read_entries(&path).map_err(|e| e.into_error(&path))?;
        Ok(FaceDb { path, entries, corrupt: None, lock_wait: DEFAULT_LOCK_WAIT, crash: None })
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
        let (entry, frame_agreement) = new_entry(name, frames, enrolled_at)?;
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
    /// simulated time of day).
    pub fn enrol<F: AsRef<[f32]>>(
        &mut self,
        name: &str,
        frames: &[F],
        enrolled_at: &str,
        known_above: f32,
    ) -> Result<Enrolled, FaceDbError> {
        let (entry, frame_agreement) = new_entry(name, frames, enrolled_at)?;
        self.refuse_if_corrupt()?;
        let lock = self.lock()?;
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
        self.write(&merged, &lock)?;
        self.entries = merged;
        Ok(enrolled)
    }

    /// Writes this handle's entries, merged under the lock with any that other runs have
    /// added to the file since it was read: nothing in the file is lost. A name in both
    /// with different faces is [`FaceDbError::NameTaken`], and nothing is written.
    pub fn save(&mut self) -> Result<(), FaceDbError> {
        self.refuse_if_corrupt()?;
        let lock = self.lock()?;
        let merged = self.merged_with_file()?;
        self.write(&merged, &lock)?;
        self.entries = merged;
        Ok(())
    }

    /// A test hook: makes this handle's next write stop the process at `point`.
    #[doc(hidden)]
    pub fn crash_for_test(&mut self, point: CrashPoint) {
        self.crash = Some(point);
    }

    fn best_of(&self, query: &[f64]) -> Option<(&FaceEntry, f64)> {
        best_of(&self.entries, query)
    }

    fn refuse_if_corrupt(&self) -> Result<(), FaceDbError> {
        match &self.corrupt {
            Some(c) => Err(FaceDbError::Corrupt {
                path: self.path.clone(),
                line: c.line,
                column: c.column,
                why: c.why.clone(),
            }),
            None => Ok(()),
        }
    }

    fn lock(&self) -> Result<LockGuard, FaceDbError> {
        LockGuard::acquire(lock_path(&self.path), self.lock_wait)
    }

    /// Under the lock: the file as it is now, with this handle's entries that it lacks.
    /// A corrupt file marks the handle so that it never writes.
    fn merged_with_file(&mut self) -> Result<Vec<FaceEntry>, FaceDbError> {
        let mut merged = match read_entries(&self.path) {
            Ok(entries) => entries,
            Err(ReadError::Corrupt(c)) => {
                self.corrupt = Some(c.clone());
                return Err(ReadError::Corrupt(c).into_error(&self.path));
            }
            Err(e @ ReadError::Io(_)) => return Err(e.into_error(&self.path)),
        };
        for mine in &self.entries {
            let key = name_key(&mine.name);
            match merged.iter().find(|e| name_key(&e.name) == key) {
                Some(theirs) if theirs == mine => {}
                Some(theirs) => return Err(FaceDbError::NameTaken { name: theirs.name.clone() }),
                None => merged.push(mine.clone()),
            }
        }
        Ok(merged)
    }

    /// Writes `entries` atomically; the caller holds the lock.
    fn write(&self, entries: &[FaceEntry], _lock: &LockGuard) -> Result<(), FaceDbError> {
        let io = |action: &'static str, path: &Path| {
            let path = path.to_path_buf();
            move |source| FaceDbError::Io { path, action, source }
        };
        let dir = folder_of(&self.path);
        let file_name = file_name_of(&self.path);
        remove_stale_temps(dir, &file_name);
        let temp = dir.join(format!(".{file_name}.{}.tmp", std::process::id()));
        let text = render(entries);
        let written = (|| {
            let mut file = File::create(&temp)?;
            file.write_all(text.as_bytes())?;
            if let Ok(meta) = fs::metadata(&self.path) {
                file.set_permissions(meta.permissions())?;
            }
            file.sync_all()
        })();
        if let Err(e) = written {
            let _ = fs::remove_file(&temp);
            return Err(io("write", &temp)(e));
        }
        match self.crash {
            Some(CrashPoint::BeforeRename) => std::process::abort(),
            None => {}
        }
        if let Err(e) = fs::rename(&temp, &self.path) {
            let _ = fs::remove_file(&temp);
            return Err(io("replace", &self.path)(e));
        }
        sync_folder(dir).map_err(io("sync the folder", dir))
    }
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
fn new_entry<F: AsRef<[f32]>>(name: &str, frames: &[F], enrolled_at: &str) -> Result<(FaceEntry, f32), FaceDbError> {
    if let Some(why) = name_problem(name) {
        return Err(FaceDbError::InvalidName { name: name.to_string(), why });
    }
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
    let entry =
        FaceEntry { name: name.trim().to_string(), embedding: mean, samples, enrolled_at: enrolled_at.to_string() };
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

// ---------------------------------------------------------------------------------------
// Reading and writing the text.

/// The file as serde reads it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FaceDatabase {
    version: u64,
    count: usize,
    entries: Vec<FileEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileEntry {
    name: String,
    samples: u32,
    #[serde(default)]
    enrolled_at: String,
    embedding: Vec<f64>,
}

/// Only the version, read when the file does not parse, to tell a newer file from a broken
/// one.
#[derive(Deserialize)]
struct Header {
    version: serde_yaml::Value,
}

enum ReadError {
    Corrupt(Corruption),
    Io(io::Error),
}

impl ReadError {
    fn into_error(self, path: &Path) -> FaceDbError {
        match self {
            ReadError::Corrupt(c) => {
                FaceDbError::Corrupt { path: path.to_path_buf(), line: c.line, column: c.column, why: c.why }
            }
            ReadError::Io(source) => FaceDbError::Io { path: path.to_path_buf(), action: "read", source },
        }
    }
}

fn corrupt(line: Option<usize>, why: impl Into<String>) -> ReadError {
    ReadError::Corrupt(Corruption { line, column: None, why: why.into() })
}

/// The entries in the file at `path`; none if there is no file.
fn read_entries(path: &Path) -> Result<Vec<FaceEntry>, ReadError> {
    let bytes = match fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(ReadError::Io(e)),
    };
    let text = match std::str::from_utf8(&bytes) {
        Ok(text) => text,
        Err(e) => {
            let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
            return Err(corrupt(Some(line), format!("the file is not UTF-8 text (byte {})", e.valid_up_to())));
        }
    };
    parse(text)
}

fn yaml_error(e: &serde_yaml::Error) -> ReadError {
    let mut why = e.to_string();
    let (line, column) = match e.location() {
        Some(l) => {
            if let Some(i) = why.find(&format!(" at line {} column {}", l.line(), l.column())) {
                why.truncate(i);
            }
            (Some(l.line()), Some(l.column()))
        }
        None => (None, None),
    };
    ReadError::Corrupt(Corruption { line, column, why })
}

fn check_version(version: Option<u64>) -> Result<(), ReadError> {
    match version {
        Some(FORMAT_VERSION) => Ok(()),
        Some(v) if v > FORMAT_VERSION => Err(corrupt(
            None,
            format!("format version {v} is newer than this arbor reads ({FORMAT_VERSION}); use a newer arbor"),
        )),
        Some(_) | None => Err(corrupt(None, format!("unknown format version (this arbor reads {FORMAT_VERSION})"))),
    }
}

/// Parses and checks a database's text.
fn parse(text: &str) -> Result<Vec<FaceEntry>, ReadError> {
    if text.lines().all(|l| l.trim().is_empty() || l.trim_start().starts_with('#')) {
        return Err(corrupt(None, "the file is empty"));
    }
    let file: FaceDatabase = match serde_yaml::from_str(text) {
        Ok(file) => file,
        Err(e) => {
            // A newer file is refused for its version, not for a field this code does not know.
            if let Ok(header) = serde_yaml::from_str::<Header>(text) {
                check_version(header.version.as_u64())?;
            }
            return Err(yaml_error(&e));
        }
    };
    check_version(Some(file.version))?;
    let lines = entry_lines(text);
    let at = |i: usize| lines.get(i).copied();
    let mut entries: Vec<FaceEntry> = Vec::with_capacity(file.entries.len());
    for (i, e) in file.entries.into_iter().enumerate() {
        let which = format!("entry {} ({:?})", i + 1, e.name);
        if let Some(why) = name_problem(&e.name) {
            return Err(corrupt(at(i), format!("{which}: {why}")));
        }
        let key = name_key(&e.name);
        if let Some(j) = entries.iter().position(|o| name_key(&o.name) == key) {
            return Err(corrupt(at(i), format!("{which}: the name is also entry {}'s", j + 1)));
        }
        if e.embedding.len() != FACE_DIM {
            let n = e.embedding.len();
            return Err(corrupt(at(i), format!("{which}: the embedding has {n} numbers, not {FACE_DIM}")));
        }
        if let Some(k) = e.embedding.iter().position(|x| !x.is_finite()) {
            return Err(corrupt(at(i), format!("{which}: embedding number {} is not finite", k + 1)));
        }
        if e.embedding.iter().all(|&x| x == 0.0) {
            return Err(corrupt(at(i), format!("{which}: the embedding is all zeros")));
        }
        if e.samples == 0 {
            return Err(corrupt(at(i), format!("{which}: samples is 0")));
        }
        entries.push(FaceEntry {
            name: e.name.trim().to_string(),
            embedding: e.embedding,
            samples: e.samples,
            enrolled_at: e.enrolled_at,
        });
    }
    if entries.len() != file.count {
        return Err(corrupt(
            None,
            format!("the file says it holds {} entries but holds {}: was it cut short?", file.count, entries.len()),
        ));
    }
    Ok(entries)
}

/// The 1-based line of each entry's `- ` in a block list under `entries:`, best effort (an
/// entry list written in flow style gives none).
fn entry_lines(text: &str) -> Vec<usize> {
    let mut lines = Vec::new();
    let mut inside = false;
    let mut indent = None;
    for (n, line) in text.lines().enumerate() {
        let content = line.trim_start();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let col = line.len() - content.len();
        if !inside {
            inside = col == 0 && content.trim_end() == "entries:";
            continue;
        }
        if col == 0 && !content.starts_with('-') {
            break;
        }
        let item = content == "-" || content.starts_with("- ");
        if item && *indent.get_or_insert(col) == col {
            lines.push(n + 1);
        }
    }
    lines
}

/// The file's text: one entry's embedding on one line.
fn render(entries: &[FaceEntry]) -> String {
    let mut out = String::with_capacity(64 + entries.len() * (FACE_DIM * 22 + 96));
    out.push_str("# Arbor face database: names and 128-d face embeddings (skills/src/faces/db.rs)\n");
    out.push_str(&format!("version: {FORMAT_VERSION}\ncount: {}\n", entries.len()));
    if entries.is_empty() {
        out.push_str("entries: []\n");
        return out;
    }
    out.push_str("entries:\n");
    for e in entries {
        out.push_str("  - name: ");
        quote(&mut out, &e.name);
        out.push_str(&format!("\n    samples: {}\n    enrolled_at: ", e.samples));
        quote(&mut out, &e.enrolled_at);
        out.push_str("\n    embedding: [");
        for (i, x) in e.embedding.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            // `{:?}` is the shortest text that parses back to the same f64 ("0.5", "1e-7").
            out.push_str(&format!("{x:?}"));
        }
        out.push_str("]\n");
    }
    out
}

/// `s` as a YAML double-quoted scalar.
fn quote(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            // Control characters, and what YAML does not allow in a stream even quoted.
            c if c.is_control() || matches!(c, '\u{feff}' | '\u{fffe}' | '\u{ffff}') => {
                out.push_str(&format!("\\u{:04x}", u32::from(c)))
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

// ---------------------------------------------------------------------------------------
// The file system: folders, temporary files, the lock.

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        Some(_) | None => Path::new("."),
    }
}

fn file_name_of(path: &Path) -> String {
    path.file_name().map_or_else(|| "faces".to_string(), |n| n.to_string_lossy().into_owned())
}

fn lock_path(path: &Path) -> PathBuf {
    folder_of(path).join(format!("{}.lock", file_name_of(path)))
}

/// Removes what writers that died left behind: their temporary databases (any: this is
/// only called under the lock, when no one else can be writing one) and the private files
/// they make a lock from (only a dead process's: a live one may be making its lock now).
fn remove_stale_temps(dir: &Path, file_name: &str) {
    let temp = format!(".{file_name}.");
    let lock = format!("{file_name}.lock.");
    let Ok(listing) = fs::read_dir(dir) else { return };
    for item in listing.flatten() {
        let name = item.file_name();
        let name = name.to_string_lossy();
        let stale = if let Some(rest) = name.strip_prefix(&temp) {
            rest.ends_with(".tmp")
        } else if let Some(rest) = name.strip_prefix(&lock) {
            // `<pid>-<n>.new`, or `break.<pid>-<n>.new` for the break lock.
            let rest = rest.strip_prefix("break.").unwrap_or(rest);
            let pid = rest.strip_suffix(".new").and_then(|r| r.split_once('-')).map(|(pid, _)| pid.parse::<u32>());
            matches!(pid, Some(Ok(pid)) if process_alive(pid) == Alive::No)
        } else {
            false
        };
        if stale {
            let _ = fs::remove_file(item.path());
        }
    }
}

#[cfg(unix)]
fn sync_folder(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

#[cfg(not(unix))]
fn sync_folder(_dir: &Path) -> io::Result<()> {
    Ok(())
}

/// The exclusive lock: a file `<database>.lock` holding the holder's process id. Removed
/// when dropped.
struct LockGuard {
    path: PathBuf,
}

/// What a lock file says about its holder.
#[derive(Debug, PartialEq, Eq)]
enum Holder {
    Gone,
    Pid(u32),
    Unreadable(String),
}

/// Whether a process exists.
#[derive(Debug, PartialEq, Eq)]
enum Alive {
    Yes,
    No,
    Unknown,
}

impl LockGuard {
    fn acquire(path: PathBuf, wait: Duration) -> Result<LockGuard, FaceDbError> {
        let me = std::process::id();
        let mut waited = Duration::ZERO;
        let mut pause = Duration::from_millis(1);
        let mut unreadable = (String::new(), 0u32);
        loop {
            match create_with_pid(&path, me) {
                Ok(()) => return Ok(LockGuard { path }),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
                Err(source) => return Err(FaceDbError::Io { path, action: "create the lock", source }),
            }
            let holder = match read_holder(&path) {
                Holder::Gone => continue,
                Holder::Pid(pid) => {
                    if process_alive(pid) == Alive::No {
                        break_stale(&path, &pid.to_string())?;
                        continue;
                    }
                    Some(pid)
                }
                Holder::Unreadable(text) => {
                    if unreadable.0 == text {
                        unreadable.1 += 1;
                    } else {
                        unreadable = (text, 1);
                    }
                    if unreadable.1 >= UNREADABLE_LOCK_TRIES {
                        break_stale(&path, &unreadable.0)?;
                        unreadable.1 = 0;
                        continue;
                    }
                    None
                }
            };
            if waited >= wait {
                return Err(FaceDbError::Locked { lock: path, holder });
            }
            std::thread::sleep(pause);
            waited += pause;
            pause = (pause * 2).min(Duration::from_millis(10));
        }
    }
}

impl Drop for LockGuard {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// Creates `path` holding `pid`, failing with `AlreadyExists` if it exists. The text is
/// written to a private file first and hard-linked into place, so a lock file always
/// names its holder; where hard links are not supported, `create_new` and a write.
fn create_with_pid(path: &Path, pid: u32) -> io::Result<()> {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let text = format!("{pid}\n");
    let private =
        folder_of(path).join(format!("{}.{pid}-{}.new", file_name_of(path), NEXT.fetch_add(1, Ordering::Relaxed)));
    fs::write(&private, &text)?;
    let linked = fs::hard_link(&private, path);
    let _ = fs::remove_file(&private);
    match linked {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => Err(e),
        Err(_) => {
            let mut file = OpenOptions::new().write(true).create_new(true).open(path)?;
            file.write_all(text.as_bytes())
        }
    }
}

fn read_holder(path: &Path) -> Holder {
    match fs::read_to_string(path) {
        Ok(text) => match text.trim().parse::<u32>() {
            Ok(pid) => Holder::Pid(pid),
            Err(_) => Holder::Unreadable(text),
        },
        Err(e) if e.kind() == io::ErrorKind::NotFound => Holder::Gone,
        Err(e) => Holder::Unreadable(e.to_string()),
    }
}

/// Removes the lock at `path` if it still says `seen`. A second lock, `<lock>.break`,
/// makes sure two processes breaking the same stale lock cannot remove a fresh one: only
/// its holder looks and removes, and the stale lock can change only by being removed.
fn break_stale(path: &Path, seen: &str) -> Result<(), FaceDbError> {
    let breaker = path.with_extension("lock.break");
    match create_with_pid(&breaker, std::process::id()) {
        Ok(()) => {
            let still = match read_holder(path) {
                Holder::Pid(pid) => pid.to_string() == seen,
                Holder::Unreadable(text) => text == seen,
                Holder::Gone => false,
            };
            if still {
                let _ = fs::remove_file(path);
            }
            let _ = fs::remove_file(&breaker);
            Ok(())
        }
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
            // Someone else is breaking it; if they died doing so, their break lock goes.
            if let Holder::Pid(pid) = read_holder(&breaker) {
                if process_alive(pid) == Alive::No {
                    let _ = fs::remove_file(&breaker);
                }
            }
            std::thread::sleep(Duration::from_millis(1));
            Ok(())
        }
        Err(source) => Err(FaceDbError::Io { path: breaker, action: "create the lock", source }),
    }
}

/// Whether process `pid` exists (a zombie counts as gone). Linux reads `/proc`; elsewhere
/// it cannot tell, and a lock is only ever waited for.
fn process_alive(pid: u32) -> Alive {
    if cfg!(target_os = "linux") {
        if !Path::new("/proc/self").exists() {
            return Alive::Unknown;
        }
        match fs::read_to_string(format!("/proc/{pid}/stat")) {
            // The state follows the command name, which is in parentheses and may hold any.
            Ok(stat) => match stat.rsplit_once(')').and_then(|(_, rest)| rest.trim_start().chars().next()) {
                Some('Z' | 'X') => Alive::No,
                Some(_) => Alive::Yes,
                None => Alive::Unknown,
            },
            Err(e) if e.kind() == io::ErrorKind::NotFound => Alive::No,
            Err(_) => Alive::Unknown,
        }
    } else {
        Alive::Unknown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_reads_back() {
        for name in
            ["Alice", "O\"Brien", "back\\slash", "tab\there", "Zoë 😀", "\u{feff}bom", "#not a comment", "- dash"]
        {
            let mut out = String::new();
            quote(&mut out, name);
            let back: String = serde_yaml::from_str(&out).unwrap();
            assert_eq!(back, name);
        }
    }

    #[test]
    fn entry_lines_are_found_in_block_lists() {
        let text = "version: 1\ncount: 2\nentries:\n  # one\n  - name: a\n    embedding: [1]\n  - name: b\n";
        assert_eq!(entry_lines(text), vec![5, 7]);
        assert_eq!(entry_lines("version: 1\nentries: [{name: a}]\n"), Vec::<usize>::new());
    }

    #[test]
    fn this_process_is_alive_and_a_huge_pid_is_not() {
        if cfg!(target_os = "linux") {
            assert_eq!(process_alive(std::process::id()), Alive::Yes);
            assert_eq!(process_alive(u32::MAX), Alive::No);
        }
    }
}
