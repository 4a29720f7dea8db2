//! What a world file did wrong: located diagnostics, and serde's messages put into words.

use std::fmt;
use std::path::{Path, PathBuf};

/// Everything wrong with one world file; never empty.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadError {
    pub diagnostics: Vec<WorldDiagnostic>,
}

/// One problem in a world file, with its place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorldDiagnostic {
    pub file: PathBuf,
    /// 1-based, lines ending at `\n` (the loader refuses other line breaks); 0 when the
    /// problem has no place in the text (an unreadable file).
    pub line: usize,
    /// 1-based, in characters; 0 when unknown.
    pub column: usize,
    /// The field path, like `people[2].behaviour.kind`; empty for the whole file.
    pub path: String,
    /// Lower-case, no full stop.
    pub message: String,
    pub hint: Option<String>,
}

impl WorldDiagnostic {
    /// A diagnostic about the whole file (it cannot be read, it is too large).
    pub(crate) fn whole_file(file: &Path, message: impl Into<String>, hint: Option<String>) -> WorldDiagnostic {
        WorldDiagnostic {
            file: file.to_path_buf(),
            line: 0,
            column: 0,
            path: String::new(),
            message: message.into(),
            hint,
        }
    }
}

impl LoadError {
    pub(crate) fn one(diagnostic: WorldDiagnostic) -> LoadError {
        LoadError { diagnostics: vec![diagnostic] }
    }
}

impl fmt::Display for WorldDiagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        let file = self.file.display();
        match (self.line, self.column) {
            (0, _) => write!(f, " --> {file}")?,
            (line, 0) => write!(f, " --> {file}:{line}")?,
            (line, column) => write!(f, " --> {file}:{line}:{column}")?,
        }
        if !self.path.is_empty() {
            write!(f, "\n  = at: {}", self.path)?;
        }
        if let Some(hint) = &self.hint {
            write!(f, "\n  = hint: {hint}")?;
        }
        Ok(())
    }
}

impl fmt::Display for LoadError {
    /// The diagnostics one after another, a blank line between them.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                f.write_str("\n\n")?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for LoadError {}

/// A hint naming the closest candidate, else listing them all.
pub(crate) fn suggest(name: &str, candidates: &[&str]) -> Option<String> {
    match stdx::suggest::did_you_mean(name, candidates.iter().copied()) {
        Some(best) => Some(format!("did you mean `{best}`?")),
        None if candidates.is_empty() => None,
        None => Some(format!("expected {}", one_of(candidates))),
    }
}

/// "`a`", "`a` or `b`", "one of `a`, `b`, `c`".
pub(crate) fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [one] => one.clone(),
        [a, b] => format!("{a} or {b}"),
        many => format!("one of {}", many.join(", ")),
    }
}

/// A serde or YAML error message split into ours: the message, and a hint.
///
/// serde words its errors for programmers ("invalid type: string \"x\", expected f64",
/// "unknown field `hieght`, expected one of `name`, …"); these are reworded for someone
/// writing a world file, and the expected names become a "did you mean".
pub(crate) fn reword(raw: &str) -> (String, Option<String>) {
    for (lead, what) in [("unknown field `", "field"), ("unknown variant `", "value")] {
        if let Some(rest) = raw.strip_prefix(lead) {
            if let Some((name, tail)) = rest.split_once('`') {
                let expected = backticked(tail);
                let hint = suggest(name, &expected);
                let message =
                    if what == "field" { format!("unknown field `{name}`") } else { format!("unknown value `{name}`") };
                return (message, hint);
            }
        }
    }
    if let Some(rest) = raw.strip_prefix("invalid type: ") {
        if let Some((found, expected)) = rest.split_once(", expected ") {
            return (format!("expected {}, found {}", expected_words(expected), found_words(found)), None);
        }
    }
    if let Some(rest) = raw.strip_prefix("invalid length ") {
        if let Some((n, expected)) = rest.split_once(", expected ") {
            let items = if n == "1" { "item" } else { "items" };
            return (format!("expected {}, found {n} {items}", expected_words(expected)), None);
        }
    }
    if let Some(rest) = raw.strip_prefix("invalid value: ") {
        if let Some((found, expected)) = rest.split_once(", expected ") {
            return (format!("expected {}, found {}", expected_words(expected), found_words(found)), None);
        }
    }
    let message = match raw {
        "EOF while parsing a value" => "the file holds no world".to_string(),
        "recursion limit exceeded" => "the YAML nests too deeply (more than 128 levels)".to_string(),
        "repetition limit exceeded" => "aliases expand too far (an alias bomb?)".to_string(),
        "deserializing from YAML containing more than one document is not supported" => {
            "the file holds more than one YAML document".to_string()
        }
        other => lower_first(other),
    };
    (message, None)
}

/// The names between backticks in serde's "expected one of `a`, `b`" tail.
fn backticked(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// serde's names for what it expected, in the file's words.
fn expected_words(expected: &str) -> String {
    match expected {
        "f64" | "f32" => "a number".to_string(),
        "u64" => format!("a whole number from 0 to {}", u64::MAX),
        "u32" => format!("a whole number from 0 to {}", u32::MAX),
        "i64" | "i32" => "a whole number".to_string(),
        "a boolean" | "a string" => expected.to_string(),
        "an array of length 2" => "a pair `[x, y]`".to_string(),
        "a tuple of size 2" => "two corners `[[x0, y0], [x1, y1]]`".to_string(),
        "field identifier" => "a field name".to_string(),
        other => match other.strip_prefix("struct ") {
            Some(name) => format!("a mapping ({})", struct_words(name)),
            None => match other.strip_prefix("a sequence") {
                Some(_) => "a list".to_string(),
                None => other.to_string(),
            },
        },
    }
}

/// What a serde "invalid type" says it found, in the file's words.
fn found_words(found: &str) -> String {
    for (serde, ours) in [("integer ", "the number "), ("floating point ", "the number "), ("string ", "the text ")] {
        if let Some(value) = found.strip_prefix(serde) {
            return format!("{ours}{value}");
        }
    }
    match found {
        "sequence" => "a list".to_string(),
        "map" => "a mapping".to_string(),
        "unit value" | "null" => "nothing".to_string(),
        other => match other.strip_prefix("boolean ") {
            Some(value) => value.to_string(),
            None => other.to_string(),
        },
    }
}

/// The file-format structs by what they hold, for "expected a mapping (…)".
fn struct_words(name: &str) -> &str {
    match name {
        "WorldFile" => "a world",
        "WallFile" => "a wall",
        "ObstacleFile" => "an obstacle",
        "BoxFile" => "a box",
        "CircleFile" => "a circle",
        "PlaceFile" => "a place",
        "RobotFile" => "the robot",
        "CameraFile" => "a camera",
        "ScanFile" => "a range scanner",
        "GridFile" => "a grid",
        "ArmFile" => "an arm",
        "LinkFile" => "an arm link",
        "JointNoiseFile" => "the joints' noise",
        "SweepFile" => "an arm sweep",
        "PersonFile" => "a person",
        "BehaviourFile" => "a behaviour",
        "SayFile" => "a line of speech",
        "TouchFile" => "a touch",
        "CommandFile" => "a command",
        "DriveFile" => "a drive command",
        "PoseFile" => "a pose",
        other => other,
    }
}

fn lower_first(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}
