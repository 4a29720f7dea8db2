//! A lexical pre-pass run before pest: it finds what a PEG parser reports badly or
//! not at all — invalid UTF-8, NUL bytes, unterminated strings and comments,
//! unbalanced brackets — and refuses nesting deeper than [`MAX_NESTING`], so that
//! the recursive parser, checker and formatter can never overflow the stack.

use crate::ast::Span;
use crate::diag::{Diagnostic, FileId};

/// How deeply brackets, blocks and string interpolations may nest.
pub const MAX_NESTING: usize = 100;

/// Turns the bytes of a file into text. Invalid UTF-8 is replaced, and reported
/// at the first bad byte.
pub fn decode(file: FileId, bytes: &[u8]) -> (String, Option<Diagnostic>) {
    match std::str::from_utf8(bytes) {
        Ok(text) => (text.to_owned(), None),
        Err(err) => {
            let at = err.valid_up_to();
            let text = String::from_utf8_lossy(bytes).into_owned();
            let diag = Diagnostic::error(
                "invalid-utf8",
                file,
                Span::new(at, at + char::REPLACEMENT_CHARACTER.len_utf8()),
                format!("invalid UTF-8 at byte {at}"),
            )
            .with_hint("`.tree` files must be UTF-8 text; is this a binary file or another encoding?");
            (text, Some(diag))
        }
    }
}

/// What an open bracket or string was.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Open {
    Brace,
    Paren,
    Bracket,
    /// a `"…"` string; its `{…}` parts nest as braces
    Str,
}

impl Open {
    fn closer(self) -> char {
        match self {
            Open::Brace => '}',
            Open::Paren => ')',
            Open::Bracket => ']',
            Open::Str => '"',
        }
    }

    fn opener(self) -> char {
        match self {
            Open::Brace => '{',
            Open::Paren => '(',
            Open::Bracket => '[',
            Open::Str => '"',
        }
    }
}

/// Checks the lexical shape of `text`. An empty result means pest may parse it.
pub fn scan(file: FileId, text: &str) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    if let Some(at) = text.find('\0') {
        diags.push(
            Diagnostic::error("nul-byte", file, Span::new(at, at + 1), "file contains a NUL byte")
                .with_hint("`.tree` files are text; is this a binary file?"),
        );
        return diags;
    }
    let bytes = text.as_bytes();
    let mut stack: Vec<(Open, usize)> = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let in_string = matches!(stack.last(), Some((Open::Str, _)));
        let c = bytes[i];
        if in_string {
            match c {
                b'\\' => i += 1,
                b'"' => {
                    stack.pop();
                }
                // `"{"` is a rhai string holding a brace (`check c == "{"`), not an interpolation
                b'{' if bytes.get(i + 1) == Some(&b'"') => {}
                b'{' => {
                    if let Some(d) = push(&mut stack, Open::Brace, i, file) {
                        diags.push(d);
                        return diags;
                    }
                }
                b'\n' => {
                    let (_, at) = stack.pop().unwrap_or((Open::Str, i));
                    diags.push(unterminated_string(file, at, i));
                }
                _ => {}
            }
            i += 1;
            continue;
        }
        match c {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => match text[i + 2..].find("*/") {
                Some(n) => {
                    i += n + 4;
                    continue;
                }
                None => {
                    diags.push(
                        Diagnostic::error(
                            "unterminated-comment",
                            file,
                            Span::new(i, i + 2),
                            "unterminated block comment",
                        )
                        .with_hint("close it with `*/`"),
                    );
                    return diags;
                }
            },
            b'`' => match text[i + 1..].find('`') {
                Some(n) => {
                    i += n + 2;
                    continue;
                }
                None => {
                    diags.push(Diagnostic::error(
                        "unterminated-string",
                        file,
                        Span::new(i, i + 1),
                        "unterminated rhai string",
                    ));
                    return diags;
                }
            },
            b'\'' => {
                // a rhai character literal such as 'a' or '\n'; a lone quote is left to the parser
                let len = if bytes.get(i + 1) == Some(&b'\\') { 3 } else { 2 };
                if text[i + 1..].chars().next().is_some_and(|ch| ch != '\'' && ch != '\n') {
                    let first = text[i + 1..].chars().next().map_or(1, char::len_utf8);
                    let end = i + 1 + if len == 3 { 2 } else { first };
                    if bytes.get(end) == Some(&b'\'') {
                        i = end + 1;
                        continue;
                    }
                }
            }
            b'"' => {
                if let Some(d) = push(&mut stack, Open::Str, i, file) {
                    diags.push(d);
                    return diags;
                }
            }
            b'{' | b'(' | b'[' => {
                let open = match c {
                    b'{' => Open::Brace,
                    b'(' => Open::Paren,
                    _ => Open::Bracket,
                };
                if let Some(d) = push(&mut stack, open, i, file) {
                    diags.push(d);
                    return diags;
                }
            }
            b'}' | b')' | b']' => {
                let ch = c as char;
                match stack.last().copied() {
                    Some((open, _)) if open.closer() == ch => {
                        stack.pop();
                    }
                    Some((open, at)) => {
                        diags.push(
                            Diagnostic::error(
                                "unbalanced",
                                file,
                                Span::new(i, i + 1),
                                format!("mismatched `{ch}`: `{}` is still open", open.opener()),
                            )
                            .with_note(file, Span::new(at, at + 1), format!("this `{}` is not closed", open.opener()))
                            .with_hint(format!("close it with `{}` first", open.closer())),
                        );
                        return diags;
                    }
                    None => {
                        diags.push(
                            Diagnostic::error("unbalanced", file, Span::new(i, i + 1), format!("unexpected `{ch}`"))
                                .with_hint("nothing is open here; remove it or add its opening bracket"),
                        );
                        return diags;
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    if let Some(&(open, at)) = stack.last() {
        let diag = match open {
            Open::Str => unterminated_string(file, at, bytes.len()),
            Open::Brace | Open::Paren | Open::Bracket => {
                Diagnostic::error("unbalanced", file, Span::new(at, at + 1), format!("unclosed `{}`", open.opener()))
                    .with_hint(format!("add a `{}` to close it", open.closer()))
            }
        };
        diags.push(diag);
    }
    diags
}

fn push(stack: &mut Vec<(Open, usize)>, open: Open, at: usize, file: FileId) -> Option<Diagnostic> {
    stack.push((open, at));
    (stack.len() > MAX_NESTING).then(|| {
        Diagnostic::error("too-deep", file, Span::new(at, at + 1), "nested too deeply").with_hint(format!(
            "at most {MAX_NESTING} levels of blocks, brackets and strings may nest; split the tree into subtrees"
        ))
    })
}

fn unterminated_string(file: FileId, start: usize, end: usize) -> Diagnostic {
    Diagnostic::error("unterminated-string", file, Span::new(start, end.max(start + 1)), "unterminated string")
        .with_hint("close it with `\"` on the same line; write `\\n` for a line break")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn codes(text: &str) -> Vec<&'static str> {
        scan(FileId(0), text).into_iter().map(|d| d.code).collect()
    }

    #[test]
    fn balanced_text_passes() {
        assert!(codes("tree main { say(text: \"hi {name ?? \"x\"} }\") // }\n}").is_empty());
        assert!(codes("tree main { do { let s = `{`; let c = '}'; } }").is_empty());
    }

    #[test]
    fn finds_lexical_errors() {
        assert_eq!(codes("tree main {"), ["unbalanced"]);
        assert_eq!(codes("tree main { ) }"), ["unbalanced"]);
        assert_eq!(codes("tree main { say(text: \"hi) }\n}"), ["unterminated-string", "unbalanced"]);
        assert_eq!(codes("/* open"), ["unterminated-comment"]);
        assert_eq!(codes("a\0b"), ["nul-byte"]);
        assert_eq!(codes(&"{".repeat(20_000)), ["too-deep"]);
    }

    #[test]
    fn decode_names_the_bad_byte() {
        let (_, diag) = decode(FileId(0), b"tree \xff main");
        let diag = diag.expect("an error");
        assert_eq!(diag.message, "invalid UTF-8 at byte 5");
    }
}
