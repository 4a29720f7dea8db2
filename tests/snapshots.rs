//! Snapshots over the fixtures of `tests/cases/{parse,check,fmt}/*.tree`; adding a case is
//! adding a file. Each snapshot's description holds the input, the body holds the output:
//!
//! - `parse`: the AST without spans, or the syntax errors and what survived them;
//! - `check`: the diagnostics of checking the file with the built-in catalog;
//! - `fmt`: the formatted text (which must format to itself), or why it was refused;
//! - `run`: the trace of `arbor run` on the file (10 Hz, at most 1,000 ticks) and its summary.
//!
//! Diagnostics are rendered by `arbor::report` without colour, exactly as `arbor check`
//! prints them. A stage whose folder holds no case fails (`insta::glob!` matches nothing)
//! rather than passing with nothing checked. Review changes with `cargo insta review`.

use std::fs;
use std::path::Path;

use arbor::report::render_plain;
use lang::{CheckOptions, FileId, Sources};

/// The fixture's text, and its name as diagnostics show it: `parse/empty.tree`.
fn read_case(stage: &str, path: &Path) -> (String, String) {
    let input = fs::read_to_string(path).unwrap_or_else(|err| panic!("{}: {err}", path.display()));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    (input, format!("{stage}/{name}"))
}

/// `{:#?}` of a value with every `…span: Span { … }` field taken out.
fn debug_without_spans(value: &impl std::fmt::Debug) -> String {
    let text = format!("{value:#?}");
    let mut out = String::new();
    let mut skipping: Option<usize> = None;
    for line in text.lines() {
        let indent = line.len() - line.trim_start().len();
        if let Some(depth) = skipping {
            if indent == depth && line.trim() == "}," {
                skipping = None;
            }
            continue;
        }
        let trimmed = line.trim_start();
        if trimmed.starts_with("span: Span {") || trimmed.contains("_span: Span {") {
            if !trimmed.ends_with("},") {
                skipping = Some(indent);
            }
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// Asserts the snapshot `<stage>@<file>.snap` (glob! adds the `@<file>`).
fn snapshot(stage: &str, input: &str, output: &str) {
    insta::with_settings!({ description => input, omit_expression => true, prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(stage, output);
    });
}

#[test]
fn parse() {
    insta::glob!("cases/parse/*.tree", |path| {
        let (input, name) = read_case("parse", path);
        let (ast, diags) = lang::parse(FileId(0), &input);
        let output = if diags.is_empty() {
            debug_without_spans(&ast)
        } else {
            let mut sources = Sources::new();
            sources.add(name, input.clone());
            let trees: Vec<&str> = ast.trees.iter().map(|t| t.name.name.as_str()).collect();
            format!("{}trees that parsed: {trees:?}\n", render_plain(&sources, &diags))
        };
        snapshot("parse", &input, &output);
    });
}

#[test]
fn check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases/check");
    insta::glob!("cases/check/*.tree", |path| {
        let (input, name) = read_case("check", path);
        let rel = name.trim_start_matches("check/");
        // Loaded from disk, so that a fixture may import another.
        let (checked, _) = arbor::commands::check::check_file(&root, "check", rel, &CheckOptions::default())
            .unwrap_or_else(|why| panic!("{name}: {why}"));
        let output = if checked.diagnostics.is_empty() {
            "no diagnostics\n".to_owned()
        } else {
            render_plain(&checked.project.sources, &checked.diagnostics)
        };
        snapshot("check", &input, &output);
    });
}

#[test]
fn fmt() {
    let mut not_fixed_points = Vec::new();
    insta::glob!("cases/fmt/*.tree", |path| {
        let (input, name) = read_case("fmt", path);
        let output = match arbor::commands::fmt::format_source(&input) {
            Ok(formatted) => {
                if arbor::commands::fmt::format_source(&formatted).as_ref() != Ok(&formatted) {
                    not_fixed_points.push(name.clone());
                }
                formatted
            }
            Err(diags) => {
                let mut sources = Sources::new();
                sources.add(name, input.clone());
                format!("refused:\n{}", render_plain(&sources, &diags))
            }
        };
        snapshot("fmt", &input, &output);
    });
    assert!(not_fixed_points.is_empty(), "fmt(fmt(x)) != fmt(x) for {not_fixed_points:?}");
}

#[test]
fn run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases/run");
    insta::glob!("cases/run/*.tree", |path| {
        let (input, name) = read_case("run", path);
        let rel = name.trim_start_matches("run/");
        let registry = arbor::program::registry();
        let entry = arbor::program::EntryFile { root: root.clone(), root_shown: "run".to_owned(), rel: rel.to_owned() };
        let style = arbor::report::Style::PLAIN;
        let output = match arbor::program::prepare(&entry, &registry, style) {
            Err(err) => format!("not run:\n{}", err.render(style)),
            Ok(mut tree) => {
                tree.set_trace(runtime::TraceMode::On);
                let options = runtime::run::RunOptions { max_ticks: Some(1000), ..Default::default() };
                let mut lines = String::new();
                let summary = runtime::run::run(&mut tree, &options, |tree, events| {
                    for event in &events {
                        lines.push_str(&tree.format_event(event));
                        lines.push('\n');
                    }
                });
                format!("{lines}{}\n", summary.line())
            }
        };
        snapshot("run", &input, &output);
    });
}
