//! What every fuzz target checks on a text: parse and check never panic, and a program
//! the checker accepts formats, to a fixed point.

use lang::{CheckOptions, Severity};

/// Checks `text` as a file of its own; when it has no errors, formats it and asserts that
/// formatting succeeds and that formatting the result again changes nothing. Texts with
/// semantic errors but valid syntax are formatted too, and must be fixed points as well.
pub fn exercise(text: &str) {
    // the REPL parses what is typed as nodes alone; every span must lie inside the text
    let (_, node_diags) = lang::parser::parse_nodes(lang::FileId(0), text);
    assert!(node_diags.iter().all(|d| d.span.end <= text.len()), "a node diagnostic points outside the text");
    let (_project, diags) = lang::check_source("fuzz.tree", text, lang::catalog::fixture(), &CheckOptions::default());
    let clean = !diags.iter().any(|d| d.severity == Severity::Error);
    let once = match lang::fmt::format_source(text) {
        Ok(once) => once,
        Err(errors) => {
            assert!(!clean, "a program without errors does not format: {errors:?}");
            return;
        }
    };
    match lang::fmt::format_source(&once) {
        Ok(twice) => assert_eq!(once, twice, "fmt is not a fixed point"),
        Err(errors) => panic!("formatted text does not parse: {errors:?}\n--- formatted:\n{once}"),
    }
}

/// Token soup: byte `b` picks token `TOKENS[(b & 0x7f) % TOKENS.len()]`, written after a
/// space unless the high bit is set. An even first byte wraps the soup in
/// `tree main { … }`.
pub fn token_soup(data: &[u8]) -> String {
    let Some((&first, rest)) = data.split_first() else {
        return String::new();
    };
    let mut text = String::new();
    let wrap = first % 2 == 0;
    if wrap {
        text.push_str("tree main {\n");
    }
    for &byte in rest {
        if byte & 0x80 == 0 {
            text.push(' ');
        }
        text.push_str(TOKENS[usize::from(byte & 0x7f) % TOKENS.len()]);
    }
    if wrap {
        text.push_str("\n}\n");
    }
    text
}

/// Checks `text` as a program to run; when it has no errors, compiles it and ticks it
/// for up to 40 ticks at 10 Hz with the trace on, formatting every event, then halts it.
/// Nothing may panic, hang or overflow the stack.
pub fn run(text: &str) {
    let mut registry = runtime::Registry::new();
    skills::register_all(&mut registry);
    let Ok(mut tree) = runtime::compile_source("fuzz.tree", text, &registry, &runtime::CompileOptions::default())
    else {
        return;
    };
    tree.set_trace(runtime::TraceMode::On);
    let mut clock = runtime::SimClock::at_rate(10.0);
    for _ in 0..40 {
        let status = tree.tick(&clock);
        for event in tree.take_events() {
            let _ = tree.format_event(&event);
            let _ = tree.event_json(&event);
        }
        if status != runtime::Status::Running {
            break;
        }
        clock.advance();
    }
    tree.halt(&clock);
    let _ = tree.take_events();
}

const TOKENS: &[&str] = &[
    "tree",
    "main",
    "greet",
    "import",
    "\"lib/a.tree\"",
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "=",
    "\"",
    "\"hi\"",
    "\"hi {x}\"",
    "{x}",
    "check",
    "do",
    "if",
    "else",
    "while",
    "switch",
    "for",
    "in",
    "=>",
    "->",
    "|",
    "_",
    "2s",
    "500ms",
    "30deg",
    "1.2m",
    "1.5min",
    "3",
    "-1",
    "0.5",
    "1e3",
    "true",
    "false",
    "x",
    "face",
    "face.name",
    "global.visits",
    "sequence",
    "fallback",
    "parallel",
    "retry",
    "timeout",
    "invert",
    "force_success",
    "repeat",
    "say",
    "text",
    "detect_face",
    "identify_face",
    "navigate",
    "to",
    "succeed",
    "fail",
    "running",
    "wait",
    "log",
    "\n",
    "// c\n",
    "/* c */",
    "/// doc\n",
    "//! top\n",
    "#{",
    "`",
    "'a'",
    ">",
    "&&",
    "+=",
    ";",
    ".",
    "\\",
    "\\n",
    "\\u{1F600}",
    "\\{",
    "stops: list",
    "pause: duration = 2s",
    "list",
    "duration",
    "person",
    "stop",
    "stops",
    "listen",
    "timeout: 5s",
    "-> answer",
    "answer.text",
    "x + 1",
    "let",
    "fn",
    "#{a: 1}",
    "\"a\" =>",
    "_ =>",
    "{name: \"Ada\"}",
    "[1, 2]",
    "(x)",
    "é",
    "\u{feff}",
    "\r\n",
    "\t",
    "0",
    "99999999999999999999",
    "1.",
    "-",
    "+",
    "*",
    "/",
    "%",
    "!",
    "==",
    "?",
    "??",
    "$",
    "@",
];

