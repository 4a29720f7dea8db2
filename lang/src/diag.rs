//! Diagnostics are data: a severity, a stable code, a lower-case message, the span
//! it points at, and hints. Only the `arbor` binary renders them.

use crate::ast::Span;

/// Which source file a span belongs to: an index into [`Sources`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FileId(pub u32);

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn name(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One problem found in a program.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Diagnostic {
    pub severity: Severity,
    /// Stable and kebab-case, e.g. `unknown-node`; tools match on it.
    pub code: &'static str,
    /// Lower-case, no full stop: "unknown skill `detect_fase`".
    pub message: String,
    pub file: FileId,
    pub span: Span,
    /// Secondary places: "first defined here".
    pub notes: Vec<(FileId, Span, String)>,
    /// "did you mean `detect_face`?"
    pub hints: Vec<String>,
}

impl Diagnostic {
    pub fn error(code: &'static str, file: FileId, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            file,
            span,
            notes: Vec::new(),
            hints: Vec::new(),
        }
    }

    pub fn warning(code: &'static str, file: FileId, span: Span, message: impl Into<String>) -> Self {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(code, file, span, message) }
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    pub fn with_note(mut self, file: FileId, span: Span, note: impl Into<String>) -> Self {
        self.notes.push((file, span, note.into()));
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A source file as loaded: the path to show and the text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    /// The path shown in diagnostics, e.g. `trees/greet.tree`.
    pub path: String,
    /// The text; invalid UTF-8 is replaced, and reported as a diagnostic.
    pub text: String,
}

/// Every file of a run, so that diagnostics can name and show them.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    files: Vec<SourceFile>,
}

impl Sources {
    pub fn new() -> Sources {
        Sources::default()
    }

    pub fn add(&mut self, path: impl Into<String>, text: impl Into<String>) -> FileId {
        let id = FileId(u32::try_from(self.files.len()).unwrap_or(u32::MAX));
        self.files.push(SourceFile { path: path.into(), text: text.into() });
        id
    }

    pub fn get(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.0 as usize)
    }

    pub fn iter(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files.iter().enumerate().map(|(i, f)| (FileId(u32::try_from(i).unwrap_or(u32::MAX)), f))
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, id: FileId, offset: usize) -> (usize, usize) {
        match self.get(id) {
            Some(file) => line_col(&file.text, offset),
            None => (1, 1),
        }
    }
}

pub use stdx::text::line_col;

// The one name-suggestion helper lives in stdx; re-exported so that `lang::diag` stays the
// place a checker's author looks for what a diagnostic needs.
pub use stdx::suggest::did_you_mean;
