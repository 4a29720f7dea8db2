//! The intent sentences: the project's own data in `skills/data/intents/`, and the reader
//! of any TSV file of labelled sentences.
//!
//! A file is UTF-8 text, one row a line, fields separated by tabs, with a header line
//! that names the columns `text` and `intent` (or `label`) in any order; other columns
//! are ignored. There is no quoting: a text cannot hold a tab. Blank lines are skipped,
//! a byte-order mark and `\r\n` line ends are tolerated. Every problem in a file is
//! reported at once, each at its line.

use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// The intents, in the fixed order the classifier's outputs follow.
pub const INTENTS: [&str; 6] = ["greeting", "goodbye", "bathroom", "tour", "time", "add_to_db"];

/// The label of a sentence that is none of the intents.
pub const UNKNOWN: &str = "unknown";

/// The names of the shipped files, for [`builtin_split`].
pub const SPLITS: [&str; 7] = [
    "train",
    "extra_train",
    "validation",
    "test",
    "out_of_scope_train",
    "out_of_scope_validation",
    "out_of_scope_test",
];

/// The files a model learns from, in the order they are read: the original's shape (25
/// sentences an intent), the out-of-scope sentences, and the further sentences written
/// for training (both kinds).
pub const TRAINING_SPLITS: [&str; 3] = ["train", "out_of_scope_train", "extra_train"];

/// The files hyper-parameters and the `unknown` threshold are chosen on.
pub const VALIDATION_SPLITS: [&str; 2] = ["validation", "out_of_scope_validation"];

/// The shipped files kept for testing: spent, read only on purpose (docs/SKILLS.md logs
/// each read).
pub const TEST_SPLITS: [&str; 2] = ["test", "out_of_scope_test"];

/// One labelled sentence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Example {
    /// As written, surrounding spaces trimmed.
    pub text: String,
    /// One of [`INTENTS`] or [`UNKNOWN`].
    pub label: String,
}

/// Everything wrong with one file; never empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DataError {
    /// Where the text came from: a path, or a name like `skills/data/intents/train.tsv`.
    pub origin: String,
    pub problems: Vec<Problem>,
}

/// One problem in a file, with its place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// 1-based; 0 when the problem has no line (the file cannot be read).
    pub line: usize,
    /// Lower-case, no full stop.
    pub message: String,
    pub hint: Option<String>,
}

impl DataError {
    fn one(origin: &str, line: usize, message: impl Into<String>, hint: Option<String>) -> DataError {
        DataError { origin: origin.to_string(), problems: vec![Problem { line, message: message.into(), hint }] }
    }
}

impl fmt::Display for DataError {
    /// One problem a line: `origin:line: message`, a hint after it in parentheses.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.problems.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            match p.line {
                0 => write!(f, "{}: {}", self.origin, p.message)?,
                line => write!(f, "{}:{line}: {}", self.origin, p.message)?,
            }
            if let Some(hint) = &p.hint {
                write!(f, " ({hint})")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for DataError {}

/// `text` lower-cased, apostrophes dropped (`what's` → `whats`), every other character
/// that is not a letter or a digit made a space, and runs of spaces collapsed.
///
/// Two sentences are the same sentence when their `normalise`d forms are equal: the
/// duplicate check uses it, and so does the classifier.
pub fn normalise(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut space = false;
    for c in text.chars() {
        if c == '\'' || c == '\u{2019}' {
            continue;
        }
        if c.is_alphanumeric() {
            if space && !out.is_empty() {
                out.push(' ');
            }
            space = false;
            out.extend(c.to_lowercase());
        } else {
            space = true;
        }
    }
    out
}

/// Reads a TSV file of labelled sentences (see the module's documentation); `origin`
/// names it in errors.
pub fn read_tsv(text: &str, origin: &str) -> Result<Vec<Example>, DataError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l)).enumerate();
    let Some((header_index, header)) = lines.by_ref().find(|(_, l)| !l.trim().is_empty()) else {
        return Err(DataError::one(
            origin,
            1,
            "no header line",
            Some("the first line names the columns: `text<TAB>label`".to_string()),
        ));
    };
    let columns =
        Columns::find(header).map_err(|(message, hint)| DataError::one(origin, header_index + 1, message, hint))?;
    let labels: Vec<&str> = INTENTS.iter().copied().chain([UNKNOWN]).collect();
    let mut examples = Vec::new();
    let mut problems = Vec::new();
    let mut first_seen: HashMap<String, usize> = HashMap::new();
    for (index, line) in lines {
        let number = index + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() < columns.needed() {
            problems.push(Problem {
                line: number,
                message: format!("{} field(s), the header names {}", fields.len(), columns.needed()),
                hint: Some("fields are separated by tabs".to_string()),
            });
            continue;
        }
        let sentence = fields[columns.text].trim();
        let label = fields[columns.label].trim();
        if sentence.is_empty() {
            problems.push(Problem { line: number, message: "empty text".to_string(), hint: None });
            continue;
        }
        if label.is_empty() {
            problems.push(Problem { line: number, message: "empty label".to_string(), hint: None });
            continue;
        }
        if !labels.contains(&label) {
            let hint = match lang::diag::did_you_mean(label, labels.iter().copied()) {
                Some(near) => format!("did you mean `{near}`?"),
                None => {
                    format!("the labels are {}", labels.iter().map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", "))
                }
            };
            problems.push(Problem { line: number, message: format!("unknown label `{label}`"), hint: Some(hint) });
            continue;
        }
        match first_seen.entry(normalise(sentence)) {
            Entry::Occupied(first) => problems.push(Problem {
                line: number,
                message: format!("the sentence `{sentence}` is already on line {}", first.get()),
                hint: None,
            }),
            Entry::Vacant(slot) => {
                slot.insert(number);
                examples.push(Example { text: sentence.to_string(), label: label.to_string() });
            }
        }
    }
    if problems.is_empty() {
        Ok(examples)
    } else {
        Err(DataError { origin: origin.to_string(), problems })
    }
}

/// Reads the TSV file at `path` (see [`read_tsv`]).
pub fn read_file(path: impl AsRef<Path>) -> Result<Vec<Example>, DataError> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| DataError::one(&origin, 0, format!("cannot read the file: {}", describe_io_error(&e)), None))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        DataError::one(&origin, line, "not UTF-8 text", Some("save the file as UTF-8".to_string()))
    })?;
    read_tsv(&text, &origin)
}

/// An I/O error in words: lower-case, no OS error number (as the root crate's loader says
/// it).
#[allow(clippy::wildcard_enum_match_arm, reason = "`io::ErrorKind` is std's and non-exhaustive")]
fn describe_io_error(err: &std::io::Error) -> String {
    match err.kind() {
        std::io::ErrorKind::NotFound => "no such file or folder".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        std::io::ErrorKind::IsADirectory => "it is a folder".to_string(),
        std::io::ErrorKind::NotADirectory => "a part of the path is not a folder".to_string(),
        _ => {
            let text = err.to_string();
            let text = text.split(" (os error").next().unwrap_or(&text).to_string();
            let mut chars = text.chars();
            match chars.next() {
                Some(first) => first.to_lowercase().chain(chars).collect(),
                None => "unknown I/O error".to_string(),
            }
        }
    }
}

/// A shipped file, by its name in [`SPLITS`]: `train`, `validation`, `test` (the six
/// intents), `out_of_scope_train`, `out_of_scope_validation`, `out_of_scope_test` (all
/// `unknown`) or `extra_train` (both). The files
/// are compiled in, so this works from any folder.
pub fn builtin_split(name: &str) -> Result<Vec<Example>, DataError> {
    let text = match name {
        "train" => include_str!("../../data/intents/train.tsv"),
        "extra_train" => include_str!("../../data/intents/extra_train.tsv"),
        "validation" => include_str!("../../data/intents/validation.tsv"),
        "test" => include_str!("../../data/intents/test.tsv"),
        "out_of_scope_train" => include_str!("../../data/intents/out_of_scope_train.tsv"),
        "out_of_scope_validation" => include_str!("../../data/intents/out_of_scope_validation.tsv"),
        "out_of_scope_test" => include_str!("../../data/intents/out_of_scope_test.tsv"),
        _ => {
            let hint = match lang::diag::did_you_mean(name, SPLITS) {
                Some(near) => format!("did you mean `{near}`?"),
                None => format!("the splits are {}", SPLITS.join(", ")),
            };
            return Err(DataError::one("skills/data/intents", 0, format!("no split `{name}`"), Some(hint)));
        }
    };
    read_tsv(text, &format!("skills/data/intents/{name}.tsv"))
}

/// Which fields of a row hold the text and the label.
struct Columns {
    text: usize,
    label: usize,
}

impl Columns {
    /// The columns named by `header`, or what is wrong with it (a message and a hint).
    fn find(header: &str) -> Result<Columns, (String, Option<String>)> {
        let names: Vec<String> = header.split('\t').map(|n| n.trim().to_lowercase()).collect();
        let only = |wanted: &str| -> Result<Option<usize>, (String, Option<String>)> {
            let at: Vec<usize> = names.iter().enumerate().filter(|(_, n)| *n == wanted).map(|(i, _)| i).collect();
            match at[..] {
                [] => Ok(None),
                [one] => Ok(Some(one)),
                _ => Err((format!("the header names the column `{wanted}` twice"), None)),
            }
        };
        let text = only("text")?;
        let label = match (only("intent")?, only("label")?) {
            (Some(_), Some(_)) => {
                return Err((
                    "the header names both `intent` and `label`".to_string(),
                    Some("keep one of them: it is the column of labels".to_string()),
                ))
            }
            (intent, label) => intent.or(label),
        };
        let hint = Some("the header is `text<TAB>label` (or `intent` for `label`), columns in any order".to_string());
        match (text, label) {
            (Some(text), Some(label)) => Ok(Columns { text, label }),
            (None, Some(_)) => Err(("the header has no column `text`".to_string(), hint)),
            (Some(_), None) => Err(("the header has no column `intent` or `label`".to_string(), hint)),
            (None, None) => Err(("the header has no columns `text` and `intent` or `label`".to_string(), hint)),
        }
    }

    /// How many fields a row needs to hold both columns.
    fn needed(&self) -> usize {
        self.text.max(self.label) + 1
    }
}

/// The shipped files named by `names`, one after another.
pub fn builtin_splits(names: &[&str]) -> Result<Vec<Example>, DataError> {
    let mut examples = Vec::new();
    for name in names {
        examples.extend(builtin_split(name)?);
    }
    Ok(examples)
}

/// Where the shipped copy of CLINC150's training split is, from a checkout's root.
pub const CLINC_TRAIN_PATH: &str = "skills/data/clinc150/train.tsv";

/// The shipped copy of CLINC150's training split (`skills/data/clinc150/`, CC BY 3.0), read
/// as [`read_extra_file`] reads it: the MiniLM head learns from it, so held-out sentences
/// are checked against it. Compiled in, so this works from any folder.
pub fn builtin_clinc_train() -> Result<Vec<Example>, DataError> {
    let (kept, _) = without_repeats(include_str!("../../data/clinc150/train.tsv"));
    read_tsv(&kept, CLINC_TRAIN_PATH)
}

/// Reads a TSV file from elsewhere (such as CLINC150's training split) to train on: as
/// [`read_file`], except that a sentence repeating an earlier one (once [`normalise`]d) is
/// left out instead of being an error. Returns the sentences and how many were left out.
pub fn read_extra_file(path: impl AsRef<Path>) -> Result<(Vec<Example>, usize), DataError> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let text = std::fs::read(path)
        .map_err(|e| DataError::one(&origin, 0, format!("cannot read the file: {}", describe_io_error(&e)), None))
        .and_then(|bytes| {
            String::from_utf8(bytes)
                .map_err(|_| DataError::one(&origin, 0, "not UTF-8 text", Some("save the file as UTF-8".to_string())))
        })?;
    let (kept, dropped) = without_repeats(&text);
    Ok((read_tsv(&kept, &origin)?, dropped))
}

/// `text` with each line whose sentence repeats an earlier one (normalised) made blank,
/// so that the reader skips it and the other lines keep their numbers; and how many were.
/// A text whose header cannot be read is returned as it is, for the reader to report.
fn without_repeats(text: &str) -> (String, usize) {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<&str> = text.split('\n').collect();
    let Some(header) = lines.iter().position(|l| !l.trim().is_empty()) else {
        return (text.to_string(), 0);
    };
    let Ok(columns) = Columns::find(lines[header].strip_suffix('\r').unwrap_or(lines[header])) else {
        return (text.to_string(), 0);
    };
    let mut seen = std::collections::HashSet::new();
    let mut dropped = 0;
    let kept: Vec<&str> = lines
        .iter()
        .enumerate()
        .map(|(index, line)| {
            let sentence = normalise(line.split('\t').nth(columns.text).unwrap_or(""));
            if index <= header || sentence.is_empty() || seen.insert(sentence) {
                *line
            } else {
                dropped += 1;
                ""
            }
        })
        .collect();
    (kept.join("\n"), dropped)
}
