//! What a line typed at the prompt is, and whether it is complete.

/// The kinds of input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Input {
    Empty,
    /// `:name rest`.
    Command(String, String),
    /// `tree name { … }`, or an `import`.
    Definition,
    /// Nodes to run: `say(text: "hi")`, `sequence { … }`, `if x { … }`.
    Nodes,
    /// A rhai expression: `1 + 2`, `face.name`.
    Expression,
}

/// The words that start a special form.
const FORMS: [&str; 6] = ["check", "do", "if", "while", "switch", "for"];

/// What `text` is. A name alone is a node when `is_node` knows it (`succeed`, a tree of
/// the session), else an expression (a name on the blackboard); a name followed by `(`,
/// `{`, a label or `->` is a node.
pub fn classify(text: &str, is_node: &dyn Fn(&str) -> bool) -> Input {
    let text = text.trim();
    if text.is_empty() {
        return Input::Empty;
    }
    if let Some(command) = text.strip_prefix(':') {
        let (name, rest) = command.split_once(char::is_whitespace).unwrap_or((command, ""));
        return Input::Command(name.to_owned(), rest.to_owned());
    }
    let word_end = text.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(text.len());
    let (word, after) = text.split_at(word_end);
    let after = after.trim_start();
    if word.is_empty() || word.starts_with(|c: char| c.is_ascii_digit()) {
        return Input::Expression;
    }
    if (word == "tree" || word == "import") && !after.is_empty() && !after.starts_with(['.', '=', '+', '-', '*', '/']) {
        return Input::Definition;
    }
    if FORMS.contains(&word) && !after.starts_with(['.', '=', '(']) {
        return Input::Nodes;
    }
    match after.chars().next() {
        None => {
            if is_node(word) {
                Input::Nodes
            } else {
                Input::Expression
            }
        }
        Some('(' | '{' | '"') => Input::Nodes,
        Some('-') if after.starts_with("->") => Input::Nodes,
        Some(_) if is_node(word) && after.starts_with(|c: char| c.is_ascii_alphabetic()) => Input::Nodes,
        Some(_) => Input::Expression,
    }
}

/// Whether `text` may be run as it is: every `{` closed, no string or block comment left
/// open. The prompt asks for more lines until it is. Only braces carry input over to the
/// next line: an unclosed `(` is a mistake to show at once, not a reason to wait.
pub fn is_complete(text: &str) -> bool {
    let mut depth = 0i64;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' | '`' => {
                let quote = c;
                let mut closed = false;
                while let Some(c) = chars.next() {
                    if c == '\\' {
                        chars.next();
                    } else if c == quote {
                        closed = true;
                        break;
                    }
                }
                if !closed {
                    return false;
                }
            }
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                chars.next();
                let mut closed = false;
                while let Some(c) = chars.next() {
                    if c == '*' && chars.peek() == Some(&'/') {
                        chars.next();
                        closed = true;
                        break;
                    }
                }
                if !closed {
                    return false;
                }
            }
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
    }
    // more closers than openers is complete: the parser says what is wrong
    depth <= 0
}

/// A name as the language writes it: a letter or `_`, then letters, digits and `_`.
pub fn is_identifier(text: &str) -> bool {
    let mut chars = text.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// `5s`, `500ms`, `2min` in seconds.
pub fn parse_duration(text: &str) -> Result<f64, String> {
    if text.is_empty() {
        return Err("`:until` needs a duration".to_owned());
    }
    crate::arg_values::parse_duration(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind(text: &str) -> Input {
        classify(text, &|name| ["succeed", "say", "greet"].contains(&name))
    }

    #[test]
    fn commands_definitions_nodes_and_expressions_are_told_apart() {
        assert_eq!(kind(":tick 3"), Input::Command("tick".into(), "3".into()));
        assert_eq!(kind(":bb"), Input::Command("bb".into(), String::new()));
        assert_eq!(kind("tree greet { say(text: \"hi\") }"), Input::Definition);
        assert_eq!(kind("say(text: \"hi\")"), Input::Nodes);
        assert_eq!(kind("sequence { succeed }"), Input::Nodes);
        assert_eq!(kind("if x > 1 { succeed }"), Input::Nodes);
        assert_eq!(kind("succeed"), Input::Nodes);
        assert_eq!(kind("greet"), Input::Nodes);
        assert_eq!(kind("detect_face() -> face"), Input::Nodes);
        assert_eq!(kind("face.name"), Input::Expression);
        assert_eq!(kind("face"), Input::Expression);
        assert_eq!(kind("1 + 2"), Input::Expression);
        assert_eq!(kind("tree_count + 1"), Input::Expression);
        assert_eq!(kind("   "), Input::Empty);
    }

    #[test]
    fn input_is_complete_when_brackets_strings_and_comments_are_closed() {
        assert!(is_complete("say(text: \"hi\")"));
        assert!(!is_complete("sequence {"));
        assert!(!is_complete("sequence {\n  say(text: \"}\")"));
        assert!(is_complete("sequence {\n  say(text: \"}\")\n}"));
        assert!(!is_complete("say(text: \"unclosed"));
        assert!(is_complete("succeed // a { in a comment"));
        assert!(!is_complete("succeed /* open"));
        assert!(is_complete("}"));
        assert!(is_complete("sequence { say(text: \"hi\" }"));
    }
}
