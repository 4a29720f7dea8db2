//! Cheap passes over the text before YAML parsing: characters that have no place in a
//! world file, and how deeply flow brackets nest.
//!
//! libyaml refuses control characters too, but without saying where; and it counts a lone
//! carriage return, NEL and the Unicode line and paragraph separators as line breaks,
//! which would make its line numbers disagree with every editor that breaks lines at
//! `\n` only. Refusing them here keeps one meaning of "line 12".
//!
//! On nesting: libyaml keeps one pending "simple key" per open flow collection and looks at all of
//! them for every token, so text like `[[[[…` costs time in proportion to its length
//! times its depth: 100,000 brackets took a minute. No world file nests more than a few
//! levels, so a depth far beyond that is refused here, before libyaml sees it.
//!
//! The scan knows just enough YAML not to count brackets inside comments and quoted
//! scalars. It errs on the side of counting: a quote mark only opens a quoted scalar
//! where a scalar may start, and quoting ends at the end of the line, so no text can
//! hide deep brackets from it.

/// The byte offset of the first character a world file may not hold, with a message and
/// a hint. Tab, `\n` and `\r\n` are the only control characters allowed.
pub fn odd_character(text: &str) -> Option<(usize, String, &'static str)> {
    let mut chars = text.char_indices().peekable();
    while let Some((at, c)) = chars.next() {
        let found = match c {
            '\t' | '\n' => None,
            '\r' if chars.peek().is_some_and(|&(_, next)| next == '\n') => None,
            '\r' | '\u{85}' | '\u{2028}' | '\u{2029}' => Some((
                format!("the file holds a line break other than `\\n` or `\\r\\n` (U+{:04X})", u32::from(c)),
                "save it with Unix (LF) or Windows (CRLF) line endings",
            )),
            '\0' => Some(("the file holds a NUL byte".to_string(), "it looks like a binary file, not YAML")),
            c if c.is_control() || matches!(c, '\u{FFFE}' | '\u{FFFF}') => Some((
                format!("the file holds the control character U+{:04X}", u32::from(c)),
                "it looks like a binary file, not YAML",
            )),
            _ => None,
        };
        if let Some((message, hint)) = found {
            return Some((at, message, hint));
        }
    }
    None
}

/// Deepest flow nesting (`[` and `{`) accepted. The format itself needs six.
pub const MAX_FLOW_DEPTH: usize = 32;

/// The byte offset of the first bracket that opens a level beyond `MAX_FLOW_DEPTH`.
pub fn too_deep(text: &str) -> Option<usize> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mode {
        Plain,
        Single,
        Double,
        Comment,
    }
    let bytes = text.as_bytes();
    let mut mode = Mode::Plain;
    let mut depth = 0usize;
    // The last byte that was not a space or tab on this line, outside quotes.
    let mut before: Option<u8> = None;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'\n' {
            mode = Mode::Plain;
            before = None;
            i += 1;
            continue;
        }
        match mode {
            Mode::Comment => {}
            Mode::Single => {
                if b == b'\'' {
                    if bytes.get(i + 1) == Some(&b'\'') {
                        i += 1;
                    } else {
                        mode = Mode::Plain;
                        before = Some(b);
                    }
                }
            }
            Mode::Double => match b {
                b'\\' => i += 1,
                b'"' => {
                    mode = Mode::Plain;
                    before = Some(b);
                }
                _ => {}
            },
            Mode::Plain => match b {
                b' ' | b'\t' | b'\r' => {}
                b'#' if i == 0 || matches!(bytes[i - 1], b' ' | b'\t') => mode = Mode::Comment,
                b'\'' | b'"' if before.is_none_or(|p| b"[{,:-?".contains(&p)) => {
                    mode = if b == b'"' { Mode::Double } else { Mode::Single };
                }
                b'[' | b'{' => {
                    depth += 1;
                    if depth > MAX_FLOW_DEPTH {
                        return Some(i);
                    }
                    before = Some(b);
                }
                b']' | b'}' => {
                    depth = depth.saturating_sub(1);
                    before = Some(b);
                }
                _ => before = Some(b),
            },
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_characters() {
        assert_eq!(odd_character("a: 1\r\nb:\t2\n"), None);
        let at = |text: &str| odd_character(text).map(|(at, message, _)| (at, message));
        assert_eq!(
            at("a: 1\rb: 2"),
            Some((4, "the file holds a line break other than `\\n` or `\\r\\n` (U+000D)".into()))
        );
        assert_eq!(
            at("é\u{2028}"),
            Some((2, "the file holds a line break other than `\\n` or `\\r\\n` (U+2028)".into()))
        );
        assert_eq!(at("a\u{1b}[0m"), Some((1, "the file holds the control character U+001B".into())));
        assert_eq!(at("a\0"), Some((1, "the file holds a NUL byte".into())));
    }

    #[test]
    fn counts_brackets_outside_quotes_and_comments() {
        let deep = "[".repeat(MAX_FLOW_DEPTH + 1);
        assert_eq!(too_deep(&format!("a: {deep}")), Some(3 + MAX_FLOW_DEPTH));
        assert_eq!(too_deep(&"[".repeat(MAX_FLOW_DEPTH)), None);
        assert_eq!(too_deep(&format!("a: '{deep}'")), None);
        assert_eq!(too_deep(&format!("a: \"\\\"{deep}\"")), None);
        assert_eq!(too_deep(&format!("a: 1 # {deep}")), None);
        assert_eq!(too_deep(&format!("a: 'it''s {deep}'")), None);
    }

    #[test]
    fn cannot_be_hidden() {
        let deep = "[".repeat(MAX_FLOW_DEPTH + 1);
        // An apostrophe inside a plain scalar does not start a quote…
        assert!(too_deep(&format!("a: [it's {deep}")).is_some());
        // …and a quote left open ends with its line.
        assert!(too_deep(&format!("a: 'open\n{deep}")).is_some());
        // Closers in a string bring the count to zero at most.
        assert!(too_deep(&format!("a: ]]]]]]]]]]]]]]]]] {deep}")).is_some());
    }
}
