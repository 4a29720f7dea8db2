//! Token soup: every input byte picks a token of the language, so that the fuzzer builds
//! near-programs and reaches deep grammar paths (nested blocks, switch arms, bindings,
//! interpolations) that random bytes rarely do. Then the same checks as `parse_check`.
//!
//! Byte `b`: token `TOKENS[(b & 0x7f) % TOKENS.len()]`, written after a space unless the
//! high bit is set. An even first byte wraps the soup in `tree main { … }`.
#![no_main]

use libfuzzer_sys::fuzz_target;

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

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else {
        return;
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
    arbor_fuzz::exercise(&text);
});
