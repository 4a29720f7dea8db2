//! The database's file: its serde form, reading it with every rule checked and each
//! problem located, and writing it.

use std::fmt;
use std::fs;
use std::io;
use std::path::Path;

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use super::{name_key, name_problem, FaceDbError, FaceEntry, FACE_DIM, FORMAT_VERSION};
use crate::faces::profile::{Gender, Hand, Profile};

/// The first line of every file written, so that someone who opens one knows what it is.
const HEADER: &str = "# Arbor face database: names and 128-d face embeddings (skills/src/faces/db/file.rs)\n";

/// The file as serde reads and writes it. The fields are written in this order: `count`
/// last, so that a file cut short anywhere lacks it or disagrees with it.
#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FaceDatabase {
    version: u64,
    entries: Vec<FileEntry>,
    count: usize,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct FileEntry {
    name: String,
    samples: u32,
    #[serde(default)]
    enrolled_at: String,
    /// Left out when nothing is known, so that files without profiles are written as before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    profile: Option<FileProfile>,
    embedding: Vec<f64>,
}

/// A profile as the file holds it: only the known attributes are written, the numbers as
/// numbers and `has_pets` as `true` or `false`. Reading takes what `arbor faces set` takes
/// (`Profile::set`: `has_pets: yes`, `age: "34"`, `gender: unknown` read too) and `null`
/// for unknown; each value is checked as it is read, so that a bad one is located at its
/// line and column.
#[derive(Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields, expecting = "a mapping of the known attributes")]
struct FileProfile {
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "as_text", deserialize_with = "gender")]
    gender: Option<Gender>,
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "age")]
    age: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "robot_experience")]
    robot_experience: Option<u8>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "as_text",
        deserialize_with = "writing_hand"
    )]
    writing_hand: Option<Hand>,
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "has_pets")]
    has_pets: Option<bool>,
}

impl FileProfile {
    fn of(profile: &Profile) -> Option<FileProfile> {
        let Profile { gender, age, robot_experience, writing_hand, has_pets } = *profile;
        (!profile.is_empty()).then_some(FileProfile { gender, age, robot_experience, writing_hand, has_pets })
    }

    fn profile(&self) -> Profile {
        let FileProfile { gender, age, robot_experience, writing_hand, has_pets } = *self;
        Profile { gender, age, robot_experience, writing_hand, has_pets }
    }
}

fn as_text<T: fmt::Display, S: Serializer>(value: &Option<T>, serializer: S) -> Result<S::Ok, S::Error> {
    match value {
        Some(value) => serializer.collect_str(value),
        None => serializer.serialize_none(),
    }
}

/// One attribute's value, checked by [`Profile::set`] inside the visitor: serde_yaml gives
/// an error raised there the value's own line and column.
struct AttributeValue(&'static str);

impl AttributeValue {
    fn read<E: de::Error>(&self, text: &str) -> Result<Profile, E> {
        let mut profile = Profile::default();
        profile.set(self.0, text).map_err(E::custom)?;
        Ok(profile)
    }
}

impl<'de> Visitor<'de> for AttributeValue {
    type Value = Profile;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a value for `{}`", self.0)
    }

    fn visit_str<E: de::Error>(self, value: &str) -> Result<Profile, E> {
        self.read(value)
    }

    fn visit_u64<E: de::Error>(self, value: u64) -> Result<Profile, E> {
        self.read(&value.to_string())
    }

    fn visit_i64<E: de::Error>(self, value: i64) -> Result<Profile, E> {
        self.read(&value.to_string())
    }

    // `{:?}` keeps the point (`34.0`): an age is a whole number, not a float that is one.
    fn visit_f64<E: de::Error>(self, value: f64) -> Result<Profile, E> {
        self.read(&format!("{value:?}"))
    }

    fn visit_bool<E: de::Error>(self, value: bool) -> Result<Profile, E> {
        self.read(if value { "true" } else { "false" })
    }

    fn visit_unit<E: de::Error>(self) -> Result<Profile, E> {
        Ok(Profile::default())
    }
}

fn attribute<'de, D: Deserializer<'de>>(deserializer: D, name: &'static str) -> Result<Profile, D::Error> {
    deserializer.deserialize_any(AttributeValue(name))
}

fn gender<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Gender>, D::Error> {
    attribute(d, "gender").map(|p| p.gender)
}

fn age<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u32>, D::Error> {
    attribute(d, "age").map(|p| p.age)
}

fn robot_experience<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u8>, D::Error> {
    attribute(d, "robot_experience").map(|p| p.robot_experience)
}

fn writing_hand<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Hand>, D::Error> {
    attribute(d, "writing_hand").map(|p| p.writing_hand)
}

fn has_pets<'de, D: Deserializer<'de>>(d: D) -> Result<Option<bool>, D::Error> {
    attribute(d, "has_pets").map(|p| p.has_pets)
}

/// Only the version, read when the file does not parse, to tell a newer file from a broken
/// one.
#[derive(Deserialize)]
struct Header {
    version: serde_yaml::Value,
}

/// Where a corrupt file is wrong; kept by a handle that has seen it, to refuse writing.
#[derive(Debug, Clone)]
pub(super) struct Corruption {
    pub(super) line: Option<usize>,
    pub(super) column: Option<usize>,
    pub(super) why: String,
}

impl Corruption {
    pub(super) fn error(&self, path: &Path) -> FaceDbError {
        FaceDbError::Corrupt { path: path.to_path_buf(), line: self.line, column: self.column, why: self.why.clone() }
    }
}

pub(super) enum ReadError {
    Corrupt(Corruption),
    Io(io::Error),
}

impl ReadError {
    pub(super) fn into_error(self, path: &Path) -> FaceDbError {
        match self {
            ReadError::Corrupt(c) => c.error(path),
            ReadError::Io(source) => FaceDbError::Io { path: path.to_path_buf(), action: "read", source },
        }
    }
}

fn corrupt(line: Option<usize>, why: impl Into<String>) -> ReadError {
    ReadError::Corrupt(Corruption { line, column: None, why: why.into() })
}

/// The entries in the file at `path`; none if there is no file.
pub(super) fn read_entries(path: &Path) -> Result<Vec<FaceEntry>, ReadError> {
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

/// The file's text: the header line, then what serde_yaml makes of the entries. Numbers
/// are written in the shortest form that reads back to the same `f64`, so a save and an
/// open give back exactly the same embeddings.
pub(super) fn render(entries: &[FaceEntry]) -> Result<String, serde_yaml::Error> {
    let file = FaceDatabase {
        version: FORMAT_VERSION,
        entries: entries
            .iter()
            .map(|e| FileEntry {
                name: e.name.clone(),
                samples: e.samples,
                enrolled_at: e.enrolled_at.clone(),
                profile: FileProfile::of(&e.profile),
                embedding: e.embedding.clone(),
            })
            .collect(),
        count: entries.len(),
    };
    Ok(format!("{HEADER}{}", serde_yaml::to_string(&file)?))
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
            profile: e.profile.as_ref().map(FileProfile::profile).unwrap_or_default(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_lines_are_found_in_block_lists_indented_or_not() {
        let text = "version: 1\ncount: 2\nentries:\n  # one\n  - name: a\n    embedding: [1]\n  - name: b\n";
        assert_eq!(entry_lines(text), vec![5, 7]);
        let text = "version: 1\nentries:\n- name: a\n  embedding:\n  - 1.0\n- name: b\ncount: 2\n";
        assert_eq!(entry_lines(text), vec![3, 6]);
        assert_eq!(entry_lines("version: 1\nentries: [{name: a}]\n"), Vec::<usize>::new());
    }

    fn entry(name: &str, profile: Profile) -> FaceEntry {
        let mut embedding = vec![0.0; FACE_DIM];
        embedding[0] = 1.0;
        FaceEntry { name: name.to_string(), embedding, samples: 2, enrolled_at: "09:00:00".to_string(), profile }
    }

    /// One entry whose `profile:` line is `profile` (which may be several lines).
    fn with_profile(profile: &str) -> String {
        let embedding = format!("[1{}]", ", 0".repeat(FACE_DIM - 1));
        format!("version: 1\nentries:\n- name: a\n  samples: 1\n  {profile}\n  embedding: {embedding}\ncount: 1\n")
    }

    fn corruption(text: &str) -> (Option<usize>, Option<usize>, String) {
        match parse(text) {
            Err(ReadError::Corrupt(c)) => (c.line, c.column, c.why),
            Err(ReadError::Io(e)) => panic!("{e}"),
            Ok(_) => panic!("read: {text}"),
        }
    }

    #[test]
    fn profiles_round_trip_and_an_unknown_profile_is_not_written() {
        let full = Profile {
            gender: Some(Gender::Female),
            age: Some(34),
            robot_experience: Some(2),
            writing_hand: Some(Hand::Left),
            has_pets: Some(true),
        };
        let some = Profile { age: Some(0), has_pets: Some(false), ..Profile::default() };
        let entries = vec![entry("a", full), entry("b", Profile::default()), entry("c", some)];
        let text = render(&entries).unwrap();
        assert!(text.contains(
            "  profile:\n    gender: female\n    age: 34\n    robot_experience: 2\n    writing_hand: left\n    has_pets: true\n  embedding:"
        ), "{text}");
        assert!(text.contains("- name: b\n  samples: 2\n  enrolled_at: 09:00:00\n  embedding:"), "{text}");
        assert!(text.contains("  profile:\n    age: 0\n    has_pets: false\n"), "{text}");
        let again = parse(&text).ok().unwrap();
        assert_eq!(again, entries);
        assert_eq!(render(&again).unwrap(), text);
    }

    #[test]
    fn a_profile_reads_in_flow_style_with_the_words_arbor_faces_set_takes() {
        let read = |profile: &str| match parse(&with_profile(profile)) {
            Ok(entries) => entries[0].profile,
            Err(ReadError::Corrupt(c)) => panic!("{profile}: {}", c.why),
            Err(ReadError::Io(e)) => panic!("{e}"),
        };
        let p = read("profile: {gender: female, age: 34, robot_experience: 2, writing_hand: left, has_pets: true}");
        assert_eq!(p.values().map(|(_, v)| v), ["female", "34", "2", "left", "yes"]);
        let p = read("profile: {gender: M, age: \"7\", has_pets: yes, writing_hand: unknown, robot_experience: ~}");
        assert_eq!(p.values().map(|(_, v)| v), ["male", "7", "unknown", "unknown", "yes"]);
        assert!(read("profile: {}").is_empty());
        assert!(read("profile:").is_empty());
    }

    #[test]
    fn a_bad_profile_value_is_corrupt_at_its_line_and_column() {
        let cases = [
            ("profile: {age: 300}", 5, 18, "entries[0].profile.age: `age` cannot be `300`: a whole number of years, 0 to 120"),
            ("profile: {age: 34.0}", 5, 18, "entries[0].profile.age: `age` cannot be `34.0`: a whole number of years, 0 to 120"),
            ("profile: {age: -1}", 5, 18, "entries[0].profile.age: `age` cannot be `-1`: a whole number of years, 0 to 120"),
            ("profile:\n    gender: 7", 6, 13, "entries[0].profile.gender: `gender` cannot be `7`: female, male or other"),
            (
                "profile: {robot_experience: 6}",
                5,
                31,
                "entries[0].profile.robot_experience: `robot_experience` cannot be `6`: 1 (none) to 5 (works with robots)",
            ),
            ("profile: {writing_hand: both}", 5, 27, "entries[0].profile.writing_hand: `writing_hand` cannot be `both`: left or right"),
            ("profile: {has_pets: 2}", 5, 23, "entries[0].profile.has_pets: `has_pets` cannot be `2`: yes or no"),
            (
                "profile: {age: [1]}",
                5,
                18,
                "entries[0].profile.age: invalid type: sequence, expected a value for `age`",
            ),
            (
                "profile: {pets: true}",
                5,
                13,
                "entries[0].profile: unknown field `pets`, expected one of `gender`, `age`, `robot_experience`, `writing_hand`, `has_pets`",
            ),
            ("profile: female", 5, 12, "entries[0].profile: invalid type: string \"female\", expected a mapping of the known attributes"),
        ];
        for (profile, line, column, why) in cases {
            assert_eq!(corruption(&with_profile(profile)), (Some(line), Some(column), why.to_string()), "{profile}");
        }
    }
}
