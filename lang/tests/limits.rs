//! Nesting and size limits: the recursive parser, checker and formatter must fit in a
//! 2 MiB stack (a test thread's default) for every program the scanner lets through, a
//! program nested deeper than `lang::scan::MAX_NESTING` is one clean "too-deep" error,
//! and one mistake near the end of a 5 MB file is reported on its line.
//!
//! Each deep program runs in a child process of this test binary (see [`child_case`]),
//! on a thread of exactly 2 MiB, in whatever profile the tests are built in (the debug
//! build takes the most stack): a stack overflow then fails the one test that found it,
//! with its message, instead of aborting every test in the file.

use std::process::Command;

use arbor_lang as lang;
use lang::scan::MAX_NESTING;
use lang::testgen::{large_program, with_error_near_end, ERROR_LINE};
use lang::{CheckOptions, Diagnostic, FileId};

/// The stack of a test thread, and of the thread each case runs on.
const STACK: usize = 2 << 20;

/// Tells [`child_case`] which case to run: `name:depth`.
const CASE_ENV: &str = "ARBOR_LIMITS_CASE";

/// What one deep program gave: the codes of the parse and of the check diagnostics, and
/// the line of the first parse diagnostic.
#[derive(Debug, PartialEq)]
struct Outcome {
    parsed: Vec<String>,
    checked: Vec<String>,
    line: usize,
}

/// Runs case `name` at `depth` in a child process; a crash fails here with its stderr.
fn run_case(name: &str, depth: usize) -> Outcome {
    try_case(name, depth).unwrap_or_else(|crash| panic!("{crash}"))
}

/// [`run_case`], with a crash of the child as an `Err` that says how it ended.
fn try_case(name: &str, depth: usize) -> Result<Outcome, String> {
    let exe = std::env::current_exe().expect("the test binary");
    let output = Command::new(exe)
        .args(["--exact", "child_case", "--nocapture", "--test-threads=1"])
        .env(CASE_ENV, format!("{name}:{depth}"))
        .output()
        .expect("run the test binary");
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr.lines().filter(|l| !l.trim().is_empty()).take(2).collect::<Vec<_>>().join(" / ");
        return Err(format!("{name} at depth {depth}: the child ended with {}: {last}", output.status));
    }
    // libtest prints `test child_case ... ` first, on the same line
    let line = stdout.lines().find_map(|l| l.split_once("OUTCOME ")).expect("the child prints its outcome").1;
    let mut parts = line.split('|');
    let list = |part: Option<&str>| -> Vec<String> {
        part.unwrap_or("").split(',').filter(|c| !c.is_empty()).map(str::to_owned).collect()
    };
    let parsed = list(parts.next());
    let checked = list(parts.next());
    let line = parts.next().and_then(|l| l.parse().ok()).unwrap_or(0);
    Ok(Outcome { parsed, checked, line })
}

/// The child's side of [`run_case`]: builds the program, parses, checks and formats it
/// on a 2 MiB thread and prints `OUTCOME parsed|checked|line`. Without `CASE_ENV` (a
/// normal test run) it does nothing.
#[test]
fn child_case() {
    let Ok(case) = std::env::var(CASE_ENV) else {
        return;
    };
    let (name, depth) = case.split_once(':').expect("name:depth");
    let depth: usize = depth.parse().expect("a depth");
    let text = if name == "else_if" {
        else_if(depth)
    } else {
        let &(_, nest) = NESTS.iter().find(|(n, _)| *n == name).expect("a known case");
        nest(depth)
    };
    let thread = std::thread::Builder::new().name(case.clone()).stack_size(STACK);
    let handle = thread
        .spawn(move || {
            let (_, parsed) = lang::parse(FileId(0), &text);
            let (_, checked) =
                lang::check_source("deep.tree", &text, lang::catalog::fixture(), &CheckOptions::default());
            if let Ok(once) = lang::fmt::format_source(&text) {
                assert!(lang::fmt::format_source(&once).is_ok(), "the formatted text does not parse");
            }
            let line = parsed.first().map_or(0, |d| lang::diag::line_col(&text, d.span.start).0);
            (codes(&parsed).join(","), codes(&checked).join(","), line)
        })
        .expect("spawn a thread");
    let (parsed, checked, line) = handle.join().expect("parse, check and fmt do not panic");
    println!("OUTCOME {parsed}|{checked}|{line}");
}

fn codes(diags: &[Diagnostic]) -> Vec<&'static str> {
    diags.iter().map(|d| d.code).collect()
}

/// Builds a program nested `depth` levels deep, counting the tree's own `{` and every
/// bracket, block and string the scanner counts.
type Nest = fn(usize) -> String;

/// `tree main { sequence { … succeed … } }`
fn blocks(depth: usize) -> String {
    format!("tree main {{\n{}succeed{}\n}}\n", "sequence {\n".repeat(depth - 1), "\n}".repeat(depth - 1))
}

/// `tree main { invert { invert { … } } }`: decorators, one child each.
fn decorators(depth: usize) -> String {
    format!("tree main {{ {}succeed{} }}\n", "invert { ".repeat(depth - 1), " }".repeat(depth - 1))
}

/// `tree main { if global.a { if global.a { … } } }`
fn ifs(depth: usize) -> String {
    format!("tree main {{\n{}succeed{}\n}}\n", "if global.a {\n".repeat(depth - 1), "\n}".repeat(depth - 1))
}

/// `tree main { switch global.a { _ => switch global.a { … } } }`
fn switches(depth: usize) -> String {
    format!("tree main {{\n{}succeed{}\n}}\n", "switch global.a { _ => ".repeat(depth - 1), " }".repeat(depth - 1))
}

/// `tree main { estimate_goal(goals: [[[…]]]) }`: the tree's `{`, the `(`, then lists.
fn lists(depth: usize) -> String {
    format!("tree main {{ estimate_goal(goals: {}1{}) }}\n", "[".repeat(depth - 2), "]".repeat(depth - 2))
}

/// `tree main(m: any = {a: {a: …}}) { log("{m}") }`: the `(`, then maps.
fn maps(depth: usize) -> String {
    format!("tree main(m: any = {}1{}) {{ log(\"{{m}}\") }}\n", "{a: ".repeat(depth - 1), "}".repeat(depth - 1))
}

/// `tree main { check ((((true)))) }`: parentheses in a rhai expression.
fn parens(depth: usize) -> String {
    format!("tree main {{\ncheck {}true{}\n}}\n", "(".repeat(depth - 1), ")".repeat(depth - 1))
}

/// `tree main { log(((((1))))) }`: the `(` of the arguments, then those of a value.
fn value_parens(depth: usize) -> String {
    format!("tree main {{ log({}1{}) }}\n", "(".repeat(depth - 2), ")".repeat(depth - 2))
}

/// `tree main { say(text: "a{ "a{ …}"}") }`: strings interpolating strings; each level is
/// a `"` and a `{`.
fn interpolations(depth: usize) -> String {
    let mut s = "x".to_owned();
    for _ in 0..(depth - 2) / 2 {
        // a blank after `{`: the scanner reads `{"` in a string as a rhai `"{"`, not a level
        s = format!("\"a{{ {s}}}\"");
    }
    // an odd depth nests one more `{…}` block inside the innermost interpolation
    if depth % 2 == 1 {
        s = s.replacen('x', "{x}", 1);
    }
    format!("tree main {{ say(text: {s}) }}\n")
}

/// `tree main { say(text: "{ { { x } } }") }`: rhai blocks inside one interpolation.
fn interpolated_blocks(depth: usize) -> String {
    format!("tree main {{ say(text: \"{}x{}\") }}\n", "{ ".repeat(depth - 3), " }".repeat(depth - 3))
}

/// `tree main { do { { { … } } } }`: rhai blocks in a script.
fn scripts(depth: usize) -> String {
    format!("tree main {{ do {{ {}global.a = 1;{} }} }}\n", "{ ".repeat(depth - 2), " }".repeat(depth - 2))
}

const NESTS: &[(&str, Nest)] = &[
    ("blocks", blocks),
    ("decorators", decorators),
    ("ifs", ifs),
    ("switches", switches),
    ("lists", lists),
    ("maps", maps),
    ("parens", parens),
    ("value_parens", value_parens),
    ("interpolations", interpolations),
    ("interpolated_blocks", interpolated_blocks),
    ("scripts", scripts),
];

/// `if … { succeed } else if … { succeed } … else { fail }`: `depth` branches. `else if`
/// nests in the grammar and the AST but adds no bracket, so the scanner does not count it.
fn else_if(depth: usize) -> String {
    format!("tree main {{\n{}{{ fail }}\n}}\n", "if global.a == 1 { succeed } else ".repeat(depth))
}

fn strings(codes: &[&str]) -> Vec<String> {
    codes.iter().map(|c| (*c).to_owned()).collect()
}

#[test]
fn every_nesting_at_the_limit_parses_cleanly_in_2_mib() {
    for &(name, _) in NESTS {
        let outcome = run_case(name, MAX_NESTING);
        assert_eq!(outcome.parsed, strings(&[]), "{name}");
        assert!(!outcome.checked.iter().any(|c| c == "too-deep" || c == "internal"), "{name}: {outcome:?}");
    }
}

#[test]
fn one_level_more_is_one_too_deep_error() {
    for &(name, _) in NESTS {
        let outcome = run_case(name, MAX_NESTING + 1);
        assert_eq!(outcome.parsed, strings(&["too-deep"]), "{name}");
        assert_eq!(outcome.checked, strings(&["too-deep"]), "{name}");
    }
}

#[test]
fn twenty_thousand_levels_are_one_too_deep_error() {
    for &(name, _) in NESTS {
        let outcome = run_case(name, 20_000);
        assert_eq!(outcome.parsed, strings(&["too-deep"]), "{name}");
        assert_eq!(outcome.checked, strings(&["too-deep"]), "{name}");
        // at the 101st level, not somewhere later in the file
        assert!((1..=MAX_NESTING + 1).contains(&outcome.line), "{name}: line {}", outcome.line);
    }
}

#[test]
fn the_builders_nest_as_deep_as_asked() {
    for &(name, nest) in NESTS {
        let (_, diags) = lang::parse(FileId(0), &nest(MAX_NESTING));
        assert!(!codes(&diags).contains(&"too-deep"), "{name}");
        let (_, diags) = lang::parse(FileId(0), &nest(MAX_NESTING + 1));
        assert_eq!(codes(&diags), ["too-deep"], "{name}");
    }
}

#[test]
fn long_else_if_chains_parse_or_fail_cleanly_in_2_mib() {
    // Each length must parse cleanly or be one "too-deep" error; anything else is listed.
    let mut wrong = Vec::new();
    for length in [MAX_NESTING, 1_000, 2_000, 5_000, 20_000] {
        match try_case("else_if", length) {
            Ok(outcome) => {
                let clean = |codes: &[String]| codes.is_empty() || codes == ["too-deep"];
                if !clean(&outcome.parsed) || !clean(&outcome.checked) {
                    wrong.push(format!("{length} branches: {outcome:?}"));
                }
            }
            Err(crash) => wrong.push(crash),
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn one_error_near_the_end_of_5_mb_is_reported_on_its_line() {
    let text = with_error_near_end(large_program(5 << 20, 5));
    assert!(text.len() >= 5 << 20);
    let expected = text.lines().position(|l| l.trim() == ERROR_LINE).map(|i| i + 1);
    let (project, diags) = lang::check_source("big.tree", &text, lang::catalog::fixture(), &CheckOptions::default());
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0].code, "syntax");
    let (line, column) = project.sources.line_col(diags[0].file, diags[0].span.start);
    assert_eq!(Some(line), expected);
    assert_eq!(column, "  say(text ".len() + 1);
}

/// Found by the fuzzer (issue 2): an import path whose interpolation opens dozens of `[`
/// that never close. `expr_group` let an opener be read both as the start of a group and
/// as a plain character, so pest tried 2^n ways (over 30 s for this input). Openers are
/// now never plain characters inside rhai code (`opener` in the grammar).
#[test]
fn unclosed_openers_in_an_interpolation_do_not_backtrack() {
    let bytes = include_bytes!("fixtures/backtracking_brackets.bin");
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let (text, _) = lang::scan::decode(FileId(0), bytes);
        let (_, diags) = lang::check_source("fuzz.tree", &text, lang::catalog::fixture(), &CheckOptions::default());
        let _ = done.send(diags.iter().any(Diagnostic::is_error));
    });
    let had_errors = finished.recv_timeout(std::time::Duration::from_secs(10)).expect("checked within 10 s");
    assert!(had_errors);
}

/// Openers that close are still groups, in scripts and in interpolations alike.
#[test]
fn balanced_groups_in_scripts_and_strings_still_parse() {
    let text = "tree main {\n  do { let a = [1, (2 + 3), #{k: [4]}]; global.n = a.len(); }\n  log(\"{[1, (2)].len()} {\"x\"}\")\n}\n";
    let (_, diags) = lang::check_source("ok.tree", text, lang::catalog::fixture(), &CheckOptions::default());
    assert!(diags.is_empty(), "{diags:#?}");
}
