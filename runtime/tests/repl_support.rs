//! What the REPL needs of the runtime: nodes typed without a tree, compiled as the body of
//! a tree that imports a file's trees; any tree as the root; the names a tree has bound.

use arbor_runtime::run::FixedClock;
use arbor_runtime::{compile_root, CompileOptions, Registry, Status, Time};
use lang::{CheckOptions, MemoryLoader, Project};

const LIBRARY: &str = "tree twice(text: string) {\n  log(text: text)\n  log(text: text)\n}\n\ntree main(n: int = 2) {\n  do { global.n = n; }\n  twice(text: \"x\")\n  wait(1s)\n}\n";

fn typed_project(typed: &str) -> (Project, lang::FileId) {
    let loader = MemoryLoader::new([("lib.tree", LIBRARY)]);
    let mut project = Project::new("");
    let entry = project.add_nodes(&loader, "<input>", typed, "prompt", Vec::new(), &["lib.tree".to_owned()]);
    (project, entry)
}

#[test]
fn typed_nodes_call_the_imported_trees_and_their_spans_point_into_what_was_typed() {
    let (project, entry) = typed_project("twice(text: \"hi\")\nlog(text: \"done\") -> nothing");
    let registry = Registry::new();
    let mut diags = project.diagnostics.clone();
    diags.extend(lang::check(&project, entry, &registry, &CheckOptions { require_main: false }));
    let errors: Vec<_> = diags.iter().filter(|d| d.is_error()).collect();
    // `log` binds nothing: the one error is at `-> nothing`, on line 2 of the input
    assert_eq!(errors.len(), 1, "{diags:?}");
    let span = errors[0].span;
    assert_eq!(&"twice(text: \"hi\")\nlog(text: \"done\") -> nothing"[span.start..span.end].trim(), &"nothing");

    let (project, entry) = typed_project("twice(text: \"hi\")");
    let mut tree = compile_root(&project, entry, "prompt", &registry, &CompileOptions::default()).expect("compiles");
    tree.set_trace(arbor_runtime::TraceMode::On);
    assert_eq!(tree.tick(&FixedClock(Time::ZERO)), Status::Success);
    let logs: Vec<String> =
        tree.take_events().iter().map(|e| tree.format_event(e)).filter(|l| l.contains(" log ")).collect();
    assert_eq!(logs, ["t=0.00s #3 log \"hi\"", "t=0.00s #4 log \"hi\""]);
}

#[test]
fn a_syntax_error_in_typed_nodes_is_located_in_them() {
    let (project, _) = typed_project("sequence {\n  say(text: \"hi\" }\n}");
    let error = project.diagnostics.iter().find(|d| d.is_error()).expect("a syntax error");
    let line = "sequence {\n  say(text: \"hi\" }\n}"[..error.span.start].matches('\n').count() + 1;
    assert_eq!(line, 2, "{error:?}");
}

#[test]
fn any_tree_compiles_as_the_root_and_a_missing_one_is_named() {
    let (project, entry) = typed_project("succeed");
    let registry = Registry::new();
    let mut tree = compile_root(&project, entry, "main", &registry, &CompileOptions::default()).expect("compiles");
    assert_eq!(tree.tick(&FixedClock(Time::ZERO)), Status::Running);
    assert_eq!(tree.global("n").and_then(|v| v.as_int().ok()), Some(2));
    // the names bound, by call: `main`'s parameter, and that of the `twice` it called
    let names: Vec<(String, String)> = tree.variables().into_iter().map(|(call, name, _)| (call, name)).collect();
    assert_eq!(names, [("main".to_owned(), "n".to_owned()), ("main/twice".to_owned(), "text".to_owned())]);
    assert_eq!(tree.tick(&FixedClock(Time::from_secs_f64(1.5))), Status::Success);

    let Err(diags) = compile_root(&project, entry, "thrice", &registry, &CompileOptions::default()) else {
        panic!("there is no tree `thrice`");
    };
    assert_eq!(diags[0].code, "no-tree");
    assert!(diags[0].hints.iter().any(|h| h.contains("main, prompt, twice")), "{diags:?}");
}
