//! The database's file: its serde form, reading it with every rule checked and each
//! problem located, and writing it.

use std::fs;
use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{name_key, name_problem, FaceDbError, FaceEntry, FACE_DIM, FORMAT_VERSION};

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
    embedding: Vec<f64>,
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
}
