//! The only place diagnostics are rendered: for people through ariadne, for tools as JSON lines.
//!
//! Each diagnostic is drawn from a small window of its file (the lines its labels touch), so
//! a diagnostic near the end of a 5 MB file costs no more than one near the start, and the
//! header `path:line:col` always agrees with [`lang::diag::line_col`]: lines end at `\n`
//! only, columns count characters. Control characters, other line separators and bidi
//! overrides in the source are shown as `�` or a blank (one character each), so a file of
//! binary garbage cannot move the terminal's cursor or recolour it.
//!
//! ariadne is driven with `IndexType::Char` and offsets converted here from our byte spans:
//! in `IndexType::Byte` mode ariadne 0.6 reads the character offset of a second source's
//! first label as a byte offset, which gives a wrong header and can panic on multi-byte
//! text (see the test `a_note_in_another_file_after_multibyte_text`).

use std::collections::HashMap;
use std::fmt;
use std::io::IsTerminal as _;
use std::ops::Range;

use ariadne::{Cache, Color, Config, IndexType, Label, Report, ReportKind, Source};
use lang::diag::{line_col, Diagnostic, FileId, Severity, SourceFile, Sources};
use lang::Span;
use stdx::suggest::plural;

/// How many diagnostics of one file are drawn before `... and M more`.
pub const PER_FILE_LIMIT: usize = 50;

/// A window grows to cover another label of the same file when all of it fits in this many lines.
const WINDOW_LINES: usize = 12;

/// A label spanning more lines than this is cut to its first line, so that a span over a whole
/// tree does not print the tree.
const MAX_LABEL_LINES: usize = 6;

/// A line longer than this many bytes is shown only around its labels.
const LONG_LINE: usize = 240;

/// How many characters of a long line are shown on each side of its labels.
const CONTEXT_CHARS: usize = 40;

/// How diagnostics are drawn for people.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    /// ANSI colours.
    pub color: bool,
    /// Draw at most this many diagnostics per file, then `... and M more`.
    pub per_file_limit: Option<usize>,
}

impl Style {
    /// No colour and no limit: for snapshots and tests.
    pub const PLAIN: Style = Style { color: false, per_file_limit: None };

    /// What `arbor` uses on stderr: colour only on a terminal and when `NO_COLOR` is unset
    /// (or empty, as <https://no-color.org> says), and the per-file limit.
    pub fn for_stderr() -> Style {
        let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
        Style { color: !no_color && std::io::stderr().is_terminal(), per_file_limit: Some(PER_FILE_LIMIT) }
    }
}

/// Renders `diags` (sorted, as [`lang::sort_diagnostics`] leaves them) for people, with
/// `... and M more in path` after the first [`Style::per_file_limit`] of a file.
pub fn render(sources: &Sources, diags: &[Diagnostic], style: Style) -> String {
    let mut out = String::new();
    let mut lines = LineIndex::default();
    let mut shown: HashMap<FileId, usize> = HashMap::new();
    let mut hidden: Vec<(FileId, usize)> = Vec::new();
    for diag in diags {
        let count = shown.entry(diag.file).or_insert(0);
        if style.per_file_limit.is_some_and(|limit| *count >= limit) {
            match hidden.iter_mut().find(|(file, _)| *file == diag.file) {
                Some((_, n)) => *n += 1,
                None => hidden.push((diag.file, 1)),
            }
            continue;
        }
        *count += 1;
        // The files are sorted, so a file's overflow is told once the next file begins.
        flush_hidden(&mut out, sources, &mut hidden, Some(diag.file));
        out.push_str(&render_one(sources, &mut lines, diag, style.color));
    }
    flush_hidden(&mut out, sources, &mut hidden, None);
    out
}

/// [`render`] with [`Style::PLAIN`]: what snapshot tests compare.
pub fn render_plain(sources: &Sources, diags: &[Diagnostic]) -> String {
    render(sources, diags, Style::PLAIN)
}

fn flush_hidden(out: &mut String, sources: &Sources, hidden: &mut Vec<(FileId, usize)>, keep: Option<FileId>) {
    hidden.retain(|&(file, n)| {
        if Some(file) == keep {
            return true;
        }
        let noun = if n == 1 { "diagnostic" } else { "diagnostics" };
        out.push_str(&format!("... and {n} more {noun} in {}\n\n", shown_path(sources, file)));
        false
    });
}

fn shown_path(sources: &Sources, file: FileId) -> String {
    sources.get(file).map_or_else(|| "<unknown file>".to_owned(), |f| printable(&f.path, false))
}

/// One diagnostic as a JSON object on one line: `severity`, `code`, `message`, `file`,
/// `line`, `column`, `end_line`, `end_column` (1-based; columns count characters) and `hints`.
pub fn json_line(sources: &Sources, diag: &Diagnostic) -> String {
    let mut lines = LineIndex::default();
    json_line_with(sources, &mut lines, diag)
}

/// [`json_line`] for every diagnostic, each line ending in `\n`.
pub fn render_json(sources: &Sources, diags: &[Diagnostic]) -> String {
    let mut lines = LineIndex::default();
    let mut out = String::new();
    for diag in diags {
        out.push_str(&json_line_with(sources, &mut lines, diag));
        out.push('\n');
    }
    out
}

/// The fields of a JSON diagnostic, in this order.
#[derive(serde::Serialize)]
struct JsonDiagnostic<'a> {
    severity: &'static str,
    code: &'static str,
    message: &'a str,
    file: &'a str,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
    hints: &'a [String],
}

fn json_line_with(sources: &Sources, lines: &mut LineIndex, diag: &Diagnostic) -> String {
    let (file, (line, column), (end_line, end_column)) = match sources.get(diag.file) {
        Some(source) => {
            let span = shown_span(&source.text, diag.span);
            (
                source.path.as_str(),
                lines.line_col(diag.file, source, span.start),
                lines.line_col(diag.file, source, span.end),
            )
        }
        None => ("", (1, 1), (1, 1)),
    };
    let json = JsonDiagnostic {
        severity: diag.severity.name(),
        code: diag.code,
        message: &diag.message,
        file,
        line,
        column,
        end_line,
        end_column,
        hints: &diag.hints,
    };
    // Serialising plain strings and numbers cannot fail; say so rather than panic if it ever does.
    serde_json::to_string(&json)
        .unwrap_or_else(|err| format!(r#"{{"severity":"error","code":"internal","message":"cannot encode: {err}"}}"#))
}

/// How many errors and warnings a run found, for the summary line.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    pub errors: usize,
    pub warnings: usize,
    /// Files with at least one diagnostic.
    pub files_with_diagnostics: usize,
    /// Files read and checked, imports included.
    pub files_checked: usize,
}

impl Tally {
    /// Counts `diags` into the tally.
    pub fn add(&mut self, diags: &[Diagnostic]) {
        let mut files: Vec<FileId> = Vec::new();
        for diag in diags {
            match diag.severity {
                Severity::Error => self.errors += 1,
                Severity::Warning => self.warnings += 1,
            }
            if !files.contains(&diag.file) {
                files.push(diag.file);
            }
        }
        self.files_with_diagnostics += files.len();
    }

    /// `error: 3 errors, 1 warning in 2 files`, `checked 5 files: no errors, 1 warning`, or
    /// `checked 5 files: no errors`.
    pub fn summary(&self) -> String {
        let (warnings, errors) = (self.warnings, self.errors);
        let warnings = format!("{warnings} {}", plural(warnings, "warning", "warnings"));
        if self.errors > 0 {
            let files = self.files_with_diagnostics;
            let files = format!("{files} {}", plural(files, "file", "files"));
            let errors = format!("{errors} {}", plural(errors, "error", "errors"));
            if self.warnings > 0 {
                format!("error: {errors}, {warnings} in {files}")
            } else {
                format!("error: {errors} in {files}")
            }
        } else {
            let checked = self.files_checked;
            let checked = format!("checked {checked} {}", plural(checked, "file", "files"));
            if self.warnings > 0 {
                format!("{checked}: no errors, {warnings}")
            } else {
                format!("{checked}: no errors")
            }
        }
    }
}

/// Line starts of the files seen so far, so that finding a line is a binary search.
#[derive(Default)]
struct LineIndex {
    starts: HashMap<FileId, Vec<usize>>,
}

impl LineIndex {
    fn starts(&mut self, id: FileId, file: &SourceFile) -> &[usize] {
        self.starts
            .entry(id)
            .or_insert_with(|| std::iter::once(0).chain(file.text.match_indices('\n').map(|(i, _)| i + 1)).collect())
    }

    /// The 0-based line of `offset` and the byte where that line starts.
    fn line_of(&mut self, id: FileId, file: &SourceFile, offset: usize) -> (usize, usize) {
        let starts = self.starts(id, file);
        let line = starts.partition_point(|&start| start <= offset).saturating_sub(1);
        (line, starts.get(line).copied().unwrap_or(0))
    }

    /// 1-based line and column, as [`lang::diag::line_col`] counts them.
    fn line_col(&mut self, id: FileId, file: &SourceFile, offset: usize) -> (usize, usize) {
        let (line, start) = self.line_of(id, file, offset);
        let (_, col) = line_col(&file.text[start..], offset - start);
        (line + 1, col)
    }

    /// The byte range of line `line` (0-based), without its `\n`.
    fn line_range(&mut self, id: FileId, file: &SourceFile, line: usize) -> Range<usize> {
        let starts = self.starts(id, file);
        let start = starts.get(line).copied().unwrap_or(file.text.len());
        let end = starts.get(line + 1).map_or(file.text.len(), |next| next - 1);
        start..end.max(start)
    }
}

/// The part of `span` worth pointing at: on character boundaries inside `text`, never
/// reversed, without trailing blanks (a node's span may run on to the next line's indent).
fn shown_span(text: &str, span: Span) -> Span {
    let span = clamp(text, span);
    let inside = &text[span.start..span.end];
    let trimmed = inside.trim_end();
    if trimmed.is_empty() {
        span
    } else {
        Span::new(span.start, span.start + trimmed.len())
    }
}

/// The span moved onto character boundaries inside `text`, never reversed.
fn clamp(text: &str, span: Span) -> Span {
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut end = span.end.clamp(start, text.len());
    while !text.is_char_boundary(end) {
        end += 1;
    }
    Span::new(start, end)
}

/// The byte `n` characters before `at` (or the start).
fn back_chars(text: &str, at: usize, n: usize) -> usize {
    text[..at].char_indices().rev().nth(n.saturating_sub(1)).map_or(0, |(i, _)| i)
}

/// The byte `n` characters after `at` (or the end).
fn forward_chars(text: &str, at: usize, n: usize) -> usize {
    text[at..].char_indices().nth(n).map_or(text.len(), |(i, _)| at + i)
}

/// A label before drawing: which file, which bytes, what it says.
struct Mark {
    file: FileId,
    span: Span,
    message: Option<String>,
    primary: bool,
}

/// A run of whole lines of one file that ariadne draws as its own source.
struct Window {
    file: FileId,
    name: String,
    first_line: usize,
    last_line: usize,
    /// What is shown: whole lines, or part of one very long line.
    bytes: Range<usize>,
    /// Where the (first) line starts, when part of a long line is shown after a `…`.
    cropped_from: Option<usize>,
    /// Whether a `…` follows the part of a long line.
    cropped_tail: bool,
}

/// The sources ariadne reads: one per window, named by its file's path.
struct Windows {
    sources: Vec<(String, Source<String>)>,
}

impl Cache<usize> for Windows {
    type Storage = String;

    fn fetch(&mut self, id: &usize) -> Result<&Source<String>, impl fmt::Debug> {
        self.sources.get(*id).map(|(_, source)| source).ok_or("no such window")
    }

    fn display<'a>(&self, id: &'a usize) -> Option<impl fmt::Display + 'a> {
        self.sources.get(*id).map(|(name, _)| name.clone())
    }
}

fn render_one(sources: &Sources, lines: &mut LineIndex, diag: &Diagnostic, color: bool) -> String {
    let kind_name = match diag.severity {
        Severity::Error => format!("error[{}]", diag.code),
        Severity::Warning => format!("warning[{}]", diag.code),
    };
    let (kind_color, label_color) = match diag.severity {
        Severity::Error => (Color::Red, Color::Red),
        Severity::Warning => (Color::Yellow, Color::Yellow),
    };
    let message = printable(&diag.message, false);
    let hints: Vec<String> = diag.hints.iter().map(|h| printable(h, true)).collect();

    let mut marks = vec![Mark { file: diag.file, span: diag.span, message: None, primary: true }];
    for (file, span, note) in &diag.notes {
        marks.push(Mark { file: *file, span: *span, message: Some(printable(note, false)), primary: false });
    }

    // Place every mark in a window, growing a window of the same file when the result stays small.
    let mut windows: Vec<Window> = Vec::new();
    let mut placed: Vec<Option<(usize, Span)>> = Vec::new();
    for mark in &marks {
        let Some(file) = sources.get(mark.file) else {
            placed.push(None);
            continue;
        };
        let mut span = shown_span(&file.text, mark.span);
        let (first, _) = lines.line_of(mark.file, file, span.start);
        let (mut last, _) = lines.line_of(mark.file, file, span.end.saturating_sub(1).max(span.start));
        if last > first + MAX_LABEL_LINES {
            last = first;
            span.end = lines.line_range(mark.file, file, first).end.max(span.start);
        }
        let grown = windows
            .iter()
            .position(|w| w.file == mark.file && w.last_line.max(last) - w.first_line.min(first) < WINDOW_LINES);
        let index = match grown {
            Some(index) => {
                let w = &mut windows[index];
                w.first_line = w.first_line.min(first);
                w.last_line = w.last_line.max(last);
                index
            }
            None => {
                windows.push(Window {
                    file: mark.file,
                    name: printable(&file.path, false),
                    first_line: first,
                    last_line: last,
                    bytes: 0..0,
                    cropped_from: None,
                    cropped_tail: false,
                });
                windows.len() - 1
            }
        };
        placed.push(Some((index, span)));
    }
    let mut cache = Windows { sources: Vec::with_capacity(windows.len()) };
    for (index, w) in windows.iter_mut().enumerate() {
        let Some(file) = sources.get(w.file) else { continue };
        let start = lines.line_range(w.file, file, w.first_line).start;
        let end = lines.line_range(w.file, file, w.last_line).end;
        w.bytes = start..end;
        if w.first_line == w.last_line && end - start > LONG_LINE {
            // Minified or binary text: show the part of the line around the labels.
            let in_window = placed.iter().flatten().filter(|(i, _)| *i == index).map(|(_, span)| *span);
            let from = in_window.clone().map(|span| span.start).min().unwrap_or(start);
            let to = in_window.map(|span| span.end).max().unwrap_or(start).max(from);
            let crop_start = back_chars(&file.text, from, CONTEXT_CHARS).max(start);
            let crop_end = forward_chars(&file.text, to, CONTEXT_CHARS)
                .min(forward_chars(&file.text, from, 4 * CONTEXT_CHARS))
                .min(end);
            w.bytes = crop_start..crop_end.max(crop_start);
            w.cropped_from = (crop_start > start).then_some(start);
            w.cropped_tail = crop_end < end;
        }
        // ariadne 0.6 numbers the gutter without `with_display_line_offset`, so the window is
        // pushed down to its real line with blank lines instead; they are never drawn.
        let mut text = "\n".repeat(w.first_line);
        if w.cropped_from.is_some() {
            text.push('…');
        }
        text.push_str(&printable_source(&file.text[w.bytes.clone()]));
        if w.cropped_tail {
            text.push('…');
        }
        cache.sources.push((w.name.clone(), Source::from(text)));
    }

    // ariadne gets character offsets inside each window: they are what it counts columns in.
    let mut labels = Vec::new();
    let mut primary_span = None;
    let mut lost_notes = Vec::new();
    let mut header_fixes: Vec<(usize, usize, (String, String))> = Vec::new();
    for (mark, place) in marks.iter().zip(&placed) {
        let (Some((index, span)), Some(file)) = (*place, sources.get(mark.file)) else {
            lost_notes.extend(mark.message.clone());
            continue;
        };
        let Some(w) = windows.get(index) else { continue };
        let window_text = &file.text[w.bytes.clone()];
        let local = Span::new(span.start.saturating_sub(w.bytes.start), span.end.saturating_sub(w.bytes.start));
        let local = clamp(window_text, local);
        let local_start = window_text[..local.start].chars().count() + usize::from(w.cropped_from.is_some());
        let start = w.first_line + local_start;
        let end = start + window_text[local.start..local.end].chars().count();
        // ariadne starts a new section whenever a label lies above the one before it, so
        // labels go in window and line order; a label without a message gets no marker.
        let order = i32::try_from(index * 100_000 + local_start.min(99_999)).unwrap_or(i32::MAX);
        let label = Label::new((index, start..end))
            .with_order(order)
            .with_message(mark.message.as_deref().unwrap_or(message.as_str()));
        let label = if !color { label } else { label.with_color(if mark.primary { label_color } else { Color::Blue }) };
        if mark.primary {
            primary_span = Some((index, start..end));
        }
        if let Some(line_start) = w.cropped_from {
            // ariadne counts the header's column from the `…`; the real one counts from the
            // line. A window's header names the primary label, else its first label.
            let shown_col = local_start + 1;
            let real_col = file.text[line_start..span.start].chars().count() + 1;
            let line = w.first_line + 1;
            let header = (format!("{}:{line}:{shown_col} ]", w.name), format!("{}:{line}:{real_col} ]", w.name));
            let rank = if mark.primary { 0 } else { span.start + 1 };
            match header_fixes.iter_mut().find(|(i, _, _)| *i == index) {
                Some(fix) if rank < fix.1 => *fix = (index, rank, header),
                Some(_) => {}
                None => header_fixes.push((index, rank, header)),
            }
        }
        labels.push(label);
    }

    let Some(primary_span) = primary_span else {
        // The diagnostic points into no known file: say what it says, without a source line.
        let mut out = format!("{kind_name}: {message}\n");
        for hint in &hints {
            out.push_str(&format!("  = hint: {hint}\n"));
        }
        out.push('\n');
        return if color { out } else { strip_ansi(&out) };
    };

    let config = Config::new().with_color(color).with_index_type(IndexType::Char);
    let mut builder = Report::build(ReportKind::Custom(&kind_name, kind_color), primary_span)
        .with_config(config)
        .with_message(&message)
        .with_labels(labels);
    builder.with_helps(hints);
    builder.with_notes(lost_notes);
    let mut buf = Vec::new();
    let written = builder.finish().write(&mut cache, &mut buf);
    let mut out = String::from_utf8_lossy(&buf).into_owned();
    for (_, _, (shown, real)) in &header_fixes {
        out = out.replacen(shown.as_str(), real, 1);
    }
    if written.is_err() {
        out.push_str(&format!("{kind_name}: {message}\n"));
    }
    out.push('\n');
    if color {
        out
    } else {
        // ariadne colours a custom report kind even without colour; take that off.
        strip_ansi(&out)
    }
}

/// Renders the problems of a world file (`sim::load`) like the diagnostics of a program:
/// `path:line:col`, the source line with a caret under the place, the field path and a hint.
///
/// `read` gives the text of a file named in a diagnostic; a problem without a place (an
/// unreadable or oversized file, line 0) or in a file `read` cannot give is told without a
/// source line. The field path is told first among the hints, as `at people[2].start`.
pub fn render_world(
    diags: &[sim::load::WorldDiagnostic],
    read: &mut dyn FnMut(&std::path::Path) -> Option<String>,
    style: Style,
) -> String {
    let mut out = String::new();
    let mut sources = Sources::new();
    let mut files: Vec<(std::path::PathBuf, Option<FileId>)> = Vec::new();
    let mut located = Vec::new();
    for diag in diags {
        let file = match files.iter().find(|(path, _)| *path == diag.file) {
            Some((_, file)) => *file,
            None => {
                let file = read(&diag.file).map(|text| sources.add(shown_world_path(&diag.file), text));
                files.push((diag.file.clone(), file));
                file
            }
        };
        // The field path, unless the message already names it (`people[0].speed` must …).
        let at =
            (!diag.path.is_empty() && !diag.message.contains(diag.path.as_str())).then(|| format!("at {}", diag.path));
        let hints: Vec<String> = diag.hint.iter().cloned().collect();
        let text = file.and_then(|f| sources.get(f)).map(|f| f.text.as_str());
        match (file, text) {
            (Some(file), Some(text)) if diag.line > 0 => {
                let span = world_span(text, diag.line, diag.column);
                let mut d = Diagnostic::error("world", file, span, diag.message.clone());
                if let Some(at) = &at {
                    d = d.with_note(file, span, at.clone());
                }
                d.hints = hints;
                located.push(d);
            }
            (Some(_), Some(_)) | (Some(_), None) | (None, _) => {
                // Nothing to point at: the message, the file (and place if known), the hints.
                let name = printable(&shown_world_path(&diag.file), false);
                let place = match (diag.line, diag.column) {
                    (0, _) => name,
                    (line, 0) => format!("{name}:{line}"),
                    (line, column) => format!("{name}:{line}:{column}"),
                };
                out.push_str(&format!("error[world]: {}\n --> {place}\n", printable(&diag.message, false)));
                if let Some(at) = &at {
                    out.push_str(&format!("  = {}\n", printable(at, false)));
                }
                for hint in &hints {
                    out.push_str(&format!("  = hint: {}\n", printable(hint, true)));
                }
                out.push('\n');
            }
        }
    }
    out.push_str(&render(&sources, &located, style));
    out
}

fn shown_world_path(path: &std::path::Path) -> String {
    path.to_string_lossy().replace('\\', "/")
}

/// The bytes of the token at 1-based `line` and `column` (characters): up to the next blank
/// or YAML punctuation, at least one character, so the caret covers the value or key at fault.
fn world_span(text: &str, line: usize, column: usize) -> Span {
    let line_start =
        if line <= 1 { 0 } else { text.match_indices('\n').nth(line - 2).map_or(text.len(), |(i, _)| i + 1) };
    let line_end = text[line_start..].find('\n').map_or(text.len(), |i| line_start + i);
    let line_text = &text[line_start..line_end];
    let start = line_start + line_text.char_indices().nth(column.saturating_sub(1)).map_or(line_text.len(), |(i, _)| i);
    let rest = &text[start..line_end];
    let len = rest
        .char_indices()
        .find(|&(i, c)| i > 0 && (c.is_whitespace() || matches!(c, ',' | ']' | '}' | ':' | '#')))
        .map_or(rest.len(), |(i, _)| i);
    let len = if len == 0 { rest.chars().next().map_or(0, char::len_utf8) } else { len };
    Span::new(start, start + len.max(usize::from(start < text.len())))
}

/// `text` with control characters escaped (`\u{1b}`), for messages, hints and paths. Line
/// breaks are kept when `multiline`.
fn printable(text: &str, multiline: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if (c == '\n' && multiline) || !is_dangerous(c) {
            out.push(c);
        } else {
            out.extend(c.escape_unicode());
        }
    }
    out
}

/// Source text safe to print, with the same number of characters: tabs and `\n` stay, other
/// line separators and `\r` become blanks, other control and bidi characters become `�`.
fn printable_source(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\n' | '\t' => c,
            '\r' | '\u{0b}' | '\u{0c}' | '\u{85}' | '\u{2028}' | '\u{2029}' => ' ',
            c if is_dangerous(c) => '\u{fffd}',
            c => c,
        })
        .collect()
}

/// Control characters, line separators and bidi controls: what could move or recolour a terminal.
fn is_dangerous(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{2028}' | '\u{2029}' | '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// Removes ANSI `ESC [ … m` sequences.
fn strip_ansi(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for c in chars.by_ref() {
                if c.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_file(text: &str) -> Sources {
        let mut sources = Sources::new();
        sources.add("t.tree", text);
        sources
    }

    #[test]
    fn header_names_path_line_and_column() {
        let sources = one_file("tree main {\n  détect_fase()\n}\n");
        let diag = Diagnostic::error("unknown-node", FileId(0), Span::new(14, 26), "unknown skill `détect_fase`")
            .with_hint("did you mean `detect_face`?");
        let out = render_plain(&sources, &[diag]);
        assert!(out.contains("t.tree:2:3"), "{out}");
        assert!(out.contains("error[unknown-node]: unknown skill"), "{out}");
        assert!(out.contains("did you mean `detect_face`?"), "{out}");
        assert!(!out.contains('\u{1b}'), "{out}");
    }

    #[test]
    fn spans_off_boundaries_or_past_the_end_do_not_panic() {
        let text = "tree \u{fffd}\u{fffd} {\n";
        let sources = one_file(text);
        for (start, end) in [(6, 7), (0, 500), (500, 600), (text.len(), text.len() + 1), (3, 1)] {
            let diag = Diagnostic::error("x", FileId(0), Span::new(start, end), "m")
                .with_note(FileId(0), Span::new(end, start), "n")
                .with_note(FileId(7), Span::new(0, 1), "elsewhere");
            let out = render_plain(&sources, std::slice::from_ref(&diag));
            assert!(out.contains("t.tree:"), "{out}");
            let json: serde_json::Value = serde_json::from_str(&json_line(&sources, &diag)).expect("json");
            assert!(json["line"].as_u64().is_some());
        }
    }

    #[test]
    fn a_far_note_in_a_multibyte_file_gets_its_own_window() {
        let mut text = String::from("tree ä {\n  ü()\n}\n");
        text.push_str(&"// ö\n".repeat(40));
        text.push_str("tree ä {\n  ü()\n}\n");
        let second = text.rfind("tree").unwrap_or(0);
        let sources = one_file(&text);
        let diag = Diagnostic::error("duplicate-tree", FileId(0), Span::new(second + 5, second + 7), "duplicate")
            .with_note(FileId(0), Span::new(5, 7), "first defined here");
        let out = render_plain(&sources, &[diag]);
        assert!(out.contains("t.tree:44:6"), "{out}");
        assert!(out.contains("t.tree:1:6"), "{out}");
    }

    #[test]
    fn a_note_in_another_file_after_multibyte_text() {
        // ariadne 0.6 in `IndexType::Byte` mode panics here (write.rs:267): it reads the
        // character offset of another source's first label as a byte offset.
        let mut sources = Sources::new();
        sources.add("a.tree", "tree main { x }\n");
        let b = sources.add("b.tree", "aéééé ö\n");
        let diag = Diagnostic::error("duplicate-tree", FileId(0), Span::new(12, 13), "duplicate").with_note(
            b,
            Span::new(10, 12),
            "first defined here",
        );
        let out = render_plain(&sources, &[diag]);
        assert!(out.contains("a.tree:1:13"), "{out}");
        assert!(out.contains("b.tree:1:7"), "{out}");
    }

    #[test]
    fn control_characters_never_reach_the_terminal() {
        let sources = one_file("tree \u{1b}[31m main\r\n");
        let diag = Diagnostic::error("syntax", FileId(0), Span::new(5, 6), "unexpected `\u{1b}`");
        let out = render(&sources, &[diag], Style { color: false, per_file_limit: None });
        assert!(!out.contains('\u{1b}'), "{out}");
        assert!(out.contains("\\u{1b}"), "{out}");
    }

    #[test]
    fn limits_each_file() {
        let sources = one_file(&"x\n".repeat(60));
        let diags: Vec<_> =
            (0..60).map(|i| Diagnostic::error("x", FileId(0), Span::new(2 * i, 2 * i + 1), "bad")).collect();
        let out = render(&sources, &diags, Style { color: false, per_file_limit: Some(50) });
        assert!(out.contains("... and 10 more diagnostics in t.tree"), "{out}");
        assert!(out.contains("t.tree:50:1"), "{out}");
        assert!(!out.contains("t.tree:51:1"), "{out}");
    }

    #[test]
    fn trailing_blanks_of_a_span_are_not_marked() {
        let sources = one_file("tree main {\n  invert\n  succeed\n}\n");
        let diag = Diagnostic::error("child-count", FileId(0), Span::new(14, 23), "`invert` takes one child");
        let out = render_plain(&sources, std::slice::from_ref(&diag));
        assert!(!out.contains(" 3 │"), "{out}");
        let json: serde_json::Value = serde_json::from_str(&json_line(&sources, &diag)).expect("json");
        assert_eq!((json["end_line"].as_u64(), json["end_column"].as_u64()), (Some(2), Some(9)));
    }

    #[test]
    fn world_problems_point_at_their_token() {
        let text = "size: [10, 10]\npeople:\n  - name: ann\n    hieght: 1.7\n";
        let diag = sim::load::WorldDiagnostic {
            file: "w/world.yaml".into(),
            line: 4,
            column: 5,
            path: "people[0]".to_owned(),
            message: "unknown field `hieght`".to_owned(),
            hint: Some("did you mean `height`?".to_owned()),
        };
        let whole = sim::load::WorldDiagnostic {
            line: 0,
            column: 0,
            path: String::new(),
            message: "the world file is too large".to_owned(),
            hint: None,
            ..diag.clone()
        };
        let mut read = |_: &std::path::Path| Some(text.to_owned());
        let out = render_world(&[diag, whole], &mut read, Style::PLAIN);
        assert!(out.contains("error[world]: unknown field `hieght`"), "{out}");
        assert!(out.contains("w/world.yaml:4:5"), "{out}");
        assert!(out.contains("hieght: 1.7"), "{out}");
        assert!(out.contains("at people[0]"), "{out}");
        assert!(out.contains("did you mean `height`?"), "{out}");
        assert!(out.contains("error[world]: the world file is too large\n --> w/world.yaml\n"), "{out}");
        assert_eq!(world_span(text, 4, 5), Span::new(41, 47));
        assert_eq!(world_span(text, 9, 1), Span::new(text.len(), text.len()));
    }

    #[test]
    fn summaries() {
        let tally = Tally { errors: 3, warnings: 1, files_with_diagnostics: 2, files_checked: 5 };
        assert_eq!(tally.summary(), "error: 3 errors, 1 warning in 2 files");
        let tally = Tally { errors: 0, warnings: 0, files_with_diagnostics: 0, files_checked: 5 };
        assert_eq!(tally.summary(), "checked 5 files: no errors");
    }
}
