//! `arbor test DIR`: mission tests without a robot. Every `NAME.tree` under `DIR` with a
//! sibling `NAME.mock.yaml` runs with those mock rules, and its trace is compared with
//! `NAME.expected`; `--bless` writes the expectations instead. Reported like a test
//! runner. Exit codes: 0 all passed, 1 some failed, 2 the folder cannot be read.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use runtime::run::RunOptions;
use runtime::TraceMode;

use crate::mock_rules::MockRulesError;
use crate::output::{eprint_str, print_str, shown};
use crate::program::{self, EntryFile, ProgramError};
use crate::report::Style;

/// Run the mocked tests of a folder and compare their traces with the expectations.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The folder to search (recursively) for `NAME.tree` beside `NAME.mock.yaml`
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,

    /// Write each test's trace into its `NAME.expected` instead of comparing
    #[arg(long)]
    pub bless: bool,

    /// Stop each run after this many ticks [default: when the root finishes, at most 100000]
    #[arg(long, value_name = "N")]
    pub ticks: Option<u64>,
}

/// What one test did.
enum Outcome {
    Passed,
    Blessed,
    /// The expectation differs: the diff.
    Differs(String),
    /// No expectation yet.
    Unexpected,
    /// The rules or the tree are wrong: the report.
    Broken(String),
}

pub fn run(args: &Args) -> ExitCode {
    let mut tests = Vec::new();
    if let Err(why) = find_tests(&args.dir, &mut tests) {
        eprint_str(&format!("error: cannot read `{}`: {why}\n", shown(&args.dir)));
        return ExitCode::from(2);
    }
    tests.sort();
    if tests.is_empty() {
        eprint_str(&format!(
            "error: no tests in `{}`\n  = hint: a test is `NAME.tree` beside `NAME.mock.yaml` (and `NAME.expected`, written by `--bless`)\n",
            shown(&args.dir)
        ));
        return ExitCode::from(2);
    }
    print_str(&format!("running {} test{}\n", tests.len(), if tests.len() == 1 { "" } else { "s" }));
    let (mut passed, mut failed, mut blessed) = (0, 0, 0);
    let mut reports = String::new();
    for tree in &tests {
        let name = shown(tree);
        let outcome = run_one(tree, args);
        let word = match &outcome {
            Outcome::Passed => {
                passed += 1;
                "ok"
            }
            Outcome::Blessed => {
                blessed += 1;
                "blessed"
            }
            Outcome::Differs(diff) => {
                failed += 1;
                reports.push_str(&format!(
                    "---- {name}: the trace differs from {} (- expected, + now) ----\n{diff}\n",
                    shown(&tree.with_extension("expected"))
                ));
                "FAILED"
            }
            Outcome::Unexpected => {
                failed += 1;
                reports.push_str(&format!(
                    "---- {name}: no {} yet ----\n  = hint: run `arbor test {} --bless` to write it, then read it\n\n",
                    shown(&tree.with_extension("expected")),
                    shown(&args.dir)
                ));
                "FAILED"
            }
            Outcome::Broken(report) => {
                failed += 1;
                reports.push_str(&format!("---- {name}: cannot run ----\n{report}\n"));
                "FAILED"
            }
        };
        print_str(&format!("test {name} ... {word}\n"));
    }
    if !reports.is_empty() {
        print_str(&format!("\nfailures:\n\n{reports}"));
    }
    let verdict = if failed == 0 { "ok" } else { "FAILED" };
    let blessed_text = if blessed > 0 { format!("; {blessed} blessed") } else { String::new() };
    print_str(&format!("\ntest result: {verdict}. {passed} passed; {failed} failed{blessed_text}\n"));
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// Every `NAME.tree` under `dir` with a `NAME.mock.yaml` beside it.
fn find_tests(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        let kind = entry.file_type()?;
        if kind.is_dir() {
            find_tests(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "tree") && rules_of(&path).is_file() {
            out.push(path);
        }
    }
    Ok(())
}

/// `NAME.mock.yaml` beside `NAME.tree`.
fn rules_of(tree: &Path) -> PathBuf {
    tree.with_extension("mock.yaml")
}

fn run_one(tree: &Path, args: &Args) -> Outcome {
    let trace = match trace_of(tree, args.ticks) {
        Ok(trace) => trace,
        Err(err) => return Outcome::Broken(err.render()),
    };
    let expected_path = tree.with_extension("expected");
    if args.bless {
        return match stdx::fs::write_atomically(&expected_path, trace.as_bytes()) {
            Ok(()) => Outcome::Blessed,
            Err(err) => Outcome::Broken(format!("error: cannot write `{}`: {err}\n", shown(&expected_path))),
        };
    }
    match std::fs::read_to_string(&expected_path) {
        Ok(expected) if expected == trace => Outcome::Passed,
        Ok(expected) => Outcome::Differs(diff(&expected, &trace)),
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => Outcome::Unexpected,
        Err(err) => Outcome::Broken(format!("error: cannot read `{}`: {err}\n", shown(&expected_path))),
    }
}

/// Why a mission test cannot run.
#[derive(Debug, thiserror::Error)]
pub enum CannotRun {
    #[error(transparent)]
    Rules(#[from] MockRulesError),
    #[error(transparent)]
    Program(#[from] ProgramError),
}

impl CannotRun {
    /// The report under the test's name; plain, as the whole test report is.
    fn render(&self) -> String {
        match self {
            CannotRun::Rules(err) => err.render(),
            CannotRun::Program(err) => err.render(Style::PLAIN),
        }
    }
}

/// The text trace of `tree` run with its rules, then the warnings and the summary line.
pub fn trace_of(tree: &Path, ticks: Option<u64>) -> Result<String, CannotRun> {
    let rules_path = rules_of(tree);
    let rules = crate::mock_rules::load(&rules_path)?;
    let mut registry = program::registry();
    let mocks = Arc::new(runtime::mock::Mocks::new(rules));
    registry.set_mocks(Arc::clone(&mocks));
    let mut compiled = program::prepare(&EntryFile::at(tree), &registry, Style::PLAIN)?;
    compiled.set_trace(TraceMode::On);
    let mut text = String::new();
    for rule in mocks.unmatched() {
        text.push_str(&format!("warning: the mock rule for {} matches no node\n", rule.describe()));
    }
    let options = RunOptions { max_ticks: ticks, ..RunOptions::default() };
    let summary = runtime::run::run(&mut compiled, &options, |tree, events| {
        for event in &events {
            text.push_str(&tree.format_event(event));
            text.push('\n');
        }
    });
    text.push_str(&summary.line());
    text.push('\n');
    Ok(text)
}

/// The lines that differ, `-` expected and `+` now, with two lines of context.
fn diff(expected: &str, now: &str) -> String {
    let diff = similar::TextDiff::from_lines(expected, now);
    let mut out = String::new();
    for group in diff.grouped_ops(2) {
        for op in group {
            for change in diff.iter_changes(&op) {
                let sign = match change.tag() {
                    similar::ChangeTag::Delete => "-",
                    similar::ChangeTag::Insert => "+",
                    similar::ChangeTag::Equal => " ",
                };
                let line = change.value();
                out.push_str(&format!("{sign} {line}"));
                if !line.ends_with('\n') {
                    out.push('\n');
                }
            }
        }
        out.push_str("  …\n");
    }
    out
}
