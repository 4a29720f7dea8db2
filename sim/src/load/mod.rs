//! Reads a world file (YAML) into a [`Scenario`]: metres, seconds and radians, defaults applied.
//!
//! Reading goes in three steps, each of which can only fail with located diagnostics,
//! never a panic:
//!
//! 1. bytes to text: the size guard, UTF-8, no control characters, a nesting limit;
//! 2. text to the file structs of [`file`] through serde (`deny_unknown_fields`), which
//!    stops at the first malformed or misspelt thing and says where;
//! 3. [`validate`]: every semantic check at once (sizes, limits, places, overlaps, names),
//!    each problem located afterwards by [`locate`].
//!
//! The format is documented field by field in `docs/WORLD.md`.

mod error;
mod file;
pub mod locate;
mod scan;
mod validate;

pub use error::{LoadError, WorldDiagnostic};
pub use validate::{
    parse_clock, MAX_GRID_CELLS, MAX_MAGNITUDE, MAX_MAP_SIDE, MAX_PERSON_SPEED, MAX_PHYSICS_HZ, MAX_SCAN_RAYS,
};

use crate::scenario::Scenario;
use file::WorldFile;
use std::io::Read;
use std::path::Path;

/// Largest world file read, bytes (16 MiB): a world is a few kilobytes, and anything this
/// large is a mistake that should not cost a long YAML parse.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Most problems reported for one file; past this, one more diagnostic says how many were
/// left out.
pub const MAX_DIAGNOSTICS: usize = 100;

/// Reads and checks the world file at `path`.
///
/// The size is checked before anything is read, so a huge file is refused at once.
pub fn load_world(path: &Path) -> Result<Scenario, LoadError> {
    let unreadable = |e: std::io::Error| {
        let hint = (e.kind() == std::io::ErrorKind::NotFound).then(|| "check the path".to_string());
        LoadError::one(WorldDiagnostic::whole_file(path, format!("cannot read the world file: {}", io_words(&e)), hint))
    };
    let file = std::fs::File::open(path).map_err(unreadable)?;
    if let Ok(meta) = file.metadata() {
        if meta.is_dir() {
            return Err(LoadError::one(WorldDiagnostic::whole_file(
                path,
                "the world file is a folder",
                Some("give the YAML file inside it, like `world.yaml`".into()),
            )));
        }
        if meta.len() > MAX_FILE_BYTES {
            return Err(too_large(path, meta.len()));
        }
    }
    // The metadata may not know the size (a pipe) or the file may grow while read: read at
    // most one byte past the limit either way.
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(unreadable)?;
    parse_world_bytes(&bytes, path)
}

/// Checks a world file's bytes, as read: refuses what is too large or not UTF-8 text, then
/// does what `parse_world` does.
pub fn parse_world_bytes(bytes: &[u8], path: &Path) -> Result<Scenario, LoadError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(path, bytes.len() as u64));
    }
    match std::str::from_utf8(bytes) {
        Ok(text) => parse_world(text, path),
        Err(e) => {
            let at = e.valid_up_to();
            // The bytes before `at` are valid UTF-8 (that is what `valid_up_to` says).
            let bad = bytes.get(at).copied().unwrap_or(0);
            Err(LoadError::one(text_diagnostic(
                path,
                std::str::from_utf8(&bytes[..at]).unwrap_or(""),
                at,
                "the file is not UTF-8 text".to_string(),
                format!("found the byte 0x{bad:02x}; a world file is YAML, saved as UTF-8"),
            )))
        }
    }
}

/// Checks world-file text; `path` names it in diagnostics and is where `faces` is resolved
/// from (its folder).
pub fn parse_world(text: &str, path: &Path) -> Result<Scenario, LoadError> {
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(path, text.len() as u64));
    }
    // A byte-order mark is no part of the text: libyaml skips it without counting it.
    let text = text.strip_prefix('\u{FEFF}').unwrap_or(text);
    if let Some((at, message, hint)) = scan::odd_character(text) {
        return Err(LoadError::one(text_diagnostic(path, text, at, message, hint.to_string())));
    }
    if text.lines().all(|l| l.trim().is_empty() || l.trim_start().starts_with('#')) {
        return Err(LoadError::one(text_diagnostic(
            path,
            text,
            0,
            "the world file is empty".to_string(),
            "a world needs at least `size: [width, height]`".to_string(),
        )));
    }
    if let Some(at) = scan::too_deep(text) {
        let hint = format!(
            "this bracket opens level {}; a world file never needs more than {}",
            scan::MAX_FLOW_DEPTH + 1,
            scan::MAX_FLOW_DEPTH
        );
        return Err(LoadError::one(text_diagnostic(path, text, at, "the YAML nests too deeply".to_string(), hint)));
    }
    let parsed: Result<WorldFile, _> = serde_path_to_error::deserialize(serde_yaml::Deserializer::from_str(text));
    let world = match parsed {
        Ok(world) => world,
        Err(e) => {
            let field = e.path().to_string();
            let mut diagnostic = from_yaml(path, field, e.inner());
            if diagnostic.line == 0 && diagnostic.message == MORE_THAN_ONE_DOCUMENT {
                let line = second_document(text);
                (diagnostic.line, diagnostic.column) = (line, usize::from(line > 0));
            }
            return Err(LoadError::one(diagnostic));
        }
    };
    validate::validate(world, path).map_err(|problems| located(text, path, problems))
}

/// What `error::reword` makes of serde_yaml's message for `---` between two documents.
const MORE_THAN_ONE_DOCUMENT: &str = "the file holds more than one YAML document";

/// The line of the `---` that starts the second document: serde_yaml does not say where
/// it is. (0 when no such line is found.)
fn second_document(text: &str) -> usize {
    let mut content = false;
    for (i, line) in text.lines().enumerate() {
        if line.starts_with("---") && content {
            return i + 1;
        }
        let t = line.trim();
        if line.starts_with("---") {
            // The first document's own start marker may carry content after it.
            content = !t.trim_start_matches('-').trim().is_empty();
        } else if !t.is_empty() && !t.starts_with('#') && !t.starts_with('%') {
            content = true;
        }
    }
    0
}

/// The diagnostic for a serde or YAML syntax error.
fn from_yaml(file: &Path, field: String, e: &serde_yaml::Error) -> WorldDiagnostic {
    let (line, column) = e.location().map_or((0, 0), |l| (l.line(), l.column()));
    let raw = bare_message(e);
    let (message, hint) = match yaml_syntax(&raw) {
        Some((message, hint)) => (message.to_string(), hint.map(str::to_string)),
        None => error::reword(&raw),
    };
    // serde_path_to_error ends the path with the unknown key; the diagnostic points at the
    // key already, and names the item it is in. "?" stands for a key that is not text.
    let field = match (&*field, message.starts_with("unknown field")) {
        (".", _) => String::new(),
        (f, _) if f.contains('?') => String::new(),
        (f, true) => match f.rfind('.') {
            Some(i) => f[..i].to_string(),
            None => String::new(),
        },
        (_, false) => field,
    };
    WorldDiagnostic { file: file.to_path_buf(), line, column, path: field, message, hint }
}

/// serde_yaml's message without the place it appends (" at line 3 column 5", which we
/// keep as numbers) and the field path it puts in front (which we keep separately).
fn bare_message(e: &serde_yaml::Error) -> String {
    let mut text = e.to_string();
    if let Some(l) = e.location() {
        let place = format!(" at line {} column {}", l.line(), l.column());
        if let Some(i) = text.find(&place) {
            text.truncate(i);
        }
    }
    if let Some(i) = text.find(" at position ") {
        text.truncate(i);
    }
    // A path is field names, indices and dots: no spaces, unlike any message's first words.
    match text.split_once(": ") {
        Some((head, rest)) if !head.is_empty() && !head.contains(char::is_whitespace) => rest.to_string(),
        Some(_) | None => text,
    }
}

/// libyaml's syntax errors in the words of someone writing a world file.
fn yaml_syntax(raw: &str) -> Option<(&'static str, Option<&'static str>)> {
    Some(match raw {
        "did not find expected key" => {
            ("this line does not fit the mapping around it", Some("check its indentation against the line above"))
        }
        "mapping values are not allowed in this context" => (
            "a `:` where a value cannot start a mapping",
            Some("indent the nested fields, or quote text that contains `: `"),
        ),
        "found character that cannot start any token" => (
            "a character that cannot start a YAML value",
            Some("YAML is indented with spaces, not tabs; quote text that starts with `@` or a backquote"),
        ),
        "control characters are not allowed" => {
            ("the file holds control characters", Some("it looks like a binary file, not YAML"))
        }
        "found unexpected end of stream" => {
            ("the file ends inside a value", Some("close the quote or bracket that is still open"))
        }
        "did not find expected ',' or ']'" => ("expected `,` or `]` in this list", None),
        "did not find expected ',' or '}'" => ("expected `,` or `}` in this mapping", None),
        "could not find expected ':'" => ("expected `:` after a key", None),
        "did not find expected node content" => ("expected a value here", None),
        "did not find expected '-' indicator" => {
            ("this line does not fit the list around it", Some("check its indentation against the items above"))
        }
        "found undefined tag handle" => ("an unknown YAML tag (`!`)", None),
        "unknown anchor" => ("an alias (`*name`) to an anchor that is not defined above it", None),
        _ => return None,
    })
}

/// Locates the problems (the first `MAX_DIAGNOSTICS`, in one reading of the text) and
/// orders them by place.
fn located(text: &str, file: &Path, mut problems: Vec<validate::Problem>) -> LoadError {
    let total = problems.len();
    problems.truncate(MAX_DIAGNOSTICS);
    let targets: Vec<(&locate::FieldPath, locate::Aim)> = problems.iter().map(|p| (&p.path, p.aim)).collect();
    let marks = locate::locate_all(text, &targets);
    let mut diagnostics: Vec<WorldDiagnostic> = problems
        .into_iter()
        .zip(marks)
        .map(|(p, mark)| {
            let (line, column) = mark.unwrap_or((0, 0));
            WorldDiagnostic {
                file: file.to_path_buf(),
                line,
                column,
                path: p.path.to_string(),
                message: p.message,
                hint: p.hint,
            }
        })
        .collect();
    diagnostics.sort_by_key(|d| (d.line, d.column));
    if total > MAX_DIAGNOSTICS {
        diagnostics.push(WorldDiagnostic::whole_file(
            file,
            format!("{} more problems not shown", total - MAX_DIAGNOSTICS),
            Some("fix the ones above and load the file again".into()),
        ));
    }
    LoadError { diagnostics }
}

fn too_large(path: &Path, bytes: u64) -> LoadError {
    let mib = bytes as f64 / (1024.0 * 1024.0);
    LoadError::one(WorldDiagnostic::whole_file(
        path,
        format!("the world file is too large ({mib:.1} MiB)"),
        Some(format!("a world file may be at most {} MiB", MAX_FILE_BYTES / (1024 * 1024))),
    ))
}

/// An I/O error in our words: lower-case, without the "(os error 2)".
fn io_words(e: &std::io::Error) -> String {
    let text = e.to_string();
    let text = match text.find(" (os error") {
        Some(i) => &text[..i],
        None => &text,
    };
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// A problem found in the raw text, before YAML: placed at byte `offset` of `text`, with
/// no field path.
fn text_diagnostic(path: &Path, text: &str, offset: usize, message: String, hint: String) -> WorldDiagnostic {
    let (line, column) = stdx::text::line_col(text, offset);
    WorldDiagnostic { file: path.to_path_buf(), line, column, path: String::new(), message, hint: Some(hint) }
}
