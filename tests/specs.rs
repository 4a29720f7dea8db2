//! Every example users read must check clean: the ```tree blocks of `docs/LANGUAGE.md` and
//! `README.md`, every `.tree` file under `trees/` (as a real multi-file project, so that its
//! imports resolve), and the `example` of every node kind and skill in the catalog.
//!
//! "Clean" means no parse or load diagnostic at all, and no error from the checker
//! (warnings are allowed). A failure prints the example and every diagnostic, with the
//! place in the document it came from; all failures of a test are reported together.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use lang::{CheckOptions, Diagnostic, Loader, Project};

/// The repository root.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A ```tree block of a Markdown file: its first line (1-based) and its text.
struct Block {
    line: usize,
    text: String,
}

/// The fenced blocks whose info string is `tree`. Fences are "```" at the start of a line
/// (after blanks); an unclosed block runs to the end of the file.
fn tree_blocks(markdown: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<(bool, Block)> = None;
    for (index, line) in markdown.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut open, fence) {
            (None, Some(info)) => {
                let is_tree = info.trim() == "tree";
                open = Some((is_tree, Block { line: index + 2, text: String::new() }));
            }
            (Some(_), Some(_)) => {
                if let Some((true, block)) = open.take() {
                    blocks.push(block);
                }
            }
            (Some((_, block)), None) => {
                block.text.push_str(line);
                block.text.push('\n');
            }
            (None, None) => {}
        }
    }
    if let Some((true, block)) = open {
        blocks.push(block);
    }
    blocks
}

/// Every fence's info string, to catch a block that was meant to be checked but is not
/// labelled `tree` (a typo such as ```tre, or no label at all).
fn fence_labels(markdown: &str) -> Vec<(usize, String)> {
    let mut labels = Vec::new();
    let mut inside = false;
    for (index, line) in markdown.lines().enumerate() {
        if let Some(info) = line.trim_start().strip_prefix("```") {
            if !inside {
                labels.push((index + 1, info.trim().to_owned()));
            }
            inside = !inside;
        }
    }
    labels
}

/// `path:line:col: severity[code]: message`, hints and notes indented below.
fn render(project: &Project, diags: &[Diagnostic]) -> String {
    let mut out = String::new();
    for diag in diags {
        let path = project.sources.get(diag.file).map_or("?", |f| f.path.as_str());
        let (line, col) = project.sources.line_col(diag.file, diag.span.start);
        let _ = writeln!(out, "  {path}:{line}:{col}: {}[{}]: {}", diag.severity.name(), diag.code, diag.message);
        for (file, span, note) in &diag.notes {
            let (line, col) = project.sources.line_col(*file, span.start);
            let _ = writeln!(out, "      note at {line}:{col}: {note}");
        }
        for hint in &diag.hints {
            let _ = writeln!(out, "      hint: {hint}");
        }
    }
    out
}

/// The program text with line numbers, for failure messages.
fn numbered(text: &str) -> String {
    text.lines().enumerate().map(|(i, line)| format!("  {:>3} | {line}\n", i + 1)).collect()
}

/// Checks `text` as a single-file program; on failure, describes it under `what`.
fn check_text(what: &str, path: &str, text: &str) -> Option<String> {
    let (project, diags) = lang::check_source(path, text, skills::catalog(), &CheckOptions::default());
    let parse_clean = project.diagnostics.is_empty();
    let no_errors = !diags.iter().any(Diagnostic::is_error);
    if parse_clean && no_errors {
        return None;
    }
    Some(format!("{what} does not check clean:\n{}diagnostics:\n{}", numbered(text), render(&project, &diags)))
}

/// Checks every ```tree block of a Markdown file of the repository; returns the failures.
fn check_markdown(rel: &str, at_least: usize) -> Vec<String> {
    let path = root().join(rel);
    let markdown = fs::read_to_string(&path).unwrap_or_else(|err| panic!("{}: {err}", path.display()));
    let mut failures = Vec::new();
    for (line, label) in fence_labels(&markdown) {
        if label.is_empty() || (label.starts_with("tre") && label != "tree") {
            failures
                .push(format!("{rel}:{line}: a code block labelled `{label}`: label it `tree` (checked) or `text`"));
        }
    }
    let blocks = tree_blocks(&markdown);
    if blocks.len() < at_least {
        failures.push(format!("{rel}: expected at least {at_least} ```tree blocks, found {}", blocks.len()));
    }
    for block in &blocks {
        let name = format!("{}:{}", rel.replace('/', "_"), block.line);
        if let Some(failure) = check_text(&format!("the block at {rel}:{}", block.line), &name, &block.text) {
            failures.push(failure);
        }
    }
    failures
}

fn assert_no_failures(failures: &[String]) {
    assert!(failures.is_empty(), "{} failure(s):\n\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn language_reference_examples_check_clean() {
    assert_no_failures(&check_markdown("docs/LANGUAGE.md", 15));
}

#[test]
fn readme_examples_check_clean() {
    assert_no_failures(&check_markdown("README.md", 1));
}

/// Reads the files of `trees/` by their path relative to that folder.
struct TreesLoader {
    dir: PathBuf,
}

impl Loader for TreesLoader {
    fn read(&self, path: &str) -> Result<Vec<u8>, String> {
        fs::read(self.dir.join(path)).map_err(|err| err.to_string())
    }
}

/// The `.tree` files under `dir`, as `/`-separated paths relative to it, sorted.
fn tree_files(dir: &Path) -> Vec<String> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) {
        let Ok(entries) = fs::read_dir(dir) else { return };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let rel = if prefix.is_empty() { name.clone() } else { format!("{prefix}/{name}") };
            let path = entry.path();
            if path.is_dir() {
                walk(&path, &rel, out);
            } else if name.ends_with(".tree") {
                out.push(rel);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out);
    out.sort();
    out
}

#[test]
fn trees_check_clean() {
    let loader = TreesLoader { dir: root().join("trees") };
    let files = tree_files(&loader.dir);
    assert!(files.len() >= 5, "expected the example trees under trees/, found {files:?}");
    let mut failures = Vec::new();
    for rel in &files {
        let mut project = Project::new("trees");
        let entry = match project.load_entry(&loader, rel) {
            Ok(entry) => entry,
            Err(err) => {
                failures.push(format!("trees/{rel}: cannot load: {err}"));
                continue;
            }
        };
        // The station master is the mission a later issue runs: it must have `tree main`.
        let options = CheckOptions { require_main: rel == "station_master.tree" };
        let mut diags = project.diagnostics.clone();
        diags.extend(lang::check(&project, entry, skills::catalog(), &options));
        lang::sort_diagnostics(&project, &mut diags);
        if !project.diagnostics.is_empty() || diags.iter().any(Diagnostic::is_error) {
            failures.push(format!("trees/{rel} does not check clean:\n{}", render(&project, &diags)));
        }
    }
    assert_no_failures(&failures);
}

#[test]
fn catalog_examples_check_clean() {
    let mut failures = Vec::new();
    let mut count = 0;
    for spec in skills::catalog().specs() {
        count += 1;
        let text = format!("tree main {{ {} }}\n", spec.example);
        let what = format!("the example of `{}` ({})", spec.name, spec.category.name());
        if let Some(failure) = check_text(&what, &format!("{}.tree", spec.name), &text) {
            failures.push(failure);
        }
    }
    assert_eq!(count, lang::catalog::nodes::ALL.len() + skills::SKILLS.len(), "every node kind and skill");
    assert_no_failures(&failures);
}

/// The block extractor itself: labels, line numbers, and blocks that are not `tree`.
#[test]
fn tree_blocks_are_extracted_with_their_lines() {
    let markdown = "# t\n```tree\ntree main { succeed }\n```\n\n```text\ntree main { nope }\n```\n```tree\ntree a {\n  fail\n}\n```\n";
    let blocks = tree_blocks(markdown);
    let found: Vec<(usize, &str)> = blocks.iter().map(|b| (b.line, b.text.as_str())).collect();
    assert_eq!(found, [(3, "tree main { succeed }\n"), (10, "tree a {\n  fail\n}\n")]);
    let labels = fence_labels(markdown);
    assert_eq!(labels, [(2, "tree".to_owned()), (6, "text".to_owned()), (9, "tree".to_owned())]);
}
