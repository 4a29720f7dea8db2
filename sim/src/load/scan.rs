//! A cheap pass over the text before YAML parsing: how deeply flow brackets nest.
//!
//! libyaml keeps one pending "simple key" per open flow collection and looks at all of
//! them for every token, so text like `[[[[…` costs time in proportion to its length
//! times its depth: 100,000 brackets took a minute. No world file nests more than a few
//! levels, so a depth far beyond that is refused here, before libyaml sees it.
//!
//! The scan knows just enough YAML not to count brackets inside comments and quoted
//! scalars. It errs on the side of counting: a quote mark only opens a quoted scalar
//! where a scalar may start, and quoting ends at the end of the line, so no text can
//! hide deep brackets from it.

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
