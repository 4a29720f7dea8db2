//! Checks that span several files: imports, cycles, the project root, trees
//! shared between files, and `tree main` for runs.

use arbor_lang::catalog::fixture;
use arbor_lang::{check, sort_diagnostics, CheckOptions, Diagnostic, MemoryLoader, Project};

/// Loads `entry` from `files` and returns `(path:line:col code message)` for every diagnostic.
fn diagnostics(files: &[(&str, &str)], entry: &str, options: CheckOptions) -> Vec<String> {
    let loader = MemoryLoader::new(files.iter().copied());
    let mut project = Project::new("");
    let id = project.load_entry(&loader, entry).expect("the entry file exists");
    let mut diags: Vec<Diagnostic> = project.diagnostics.clone();
    diags.extend(check(&project, id, fixture(), &options));
    sort_diagnostics(&project, &mut diags);
    diags
        .iter()
        .map(|d| {
            let (line, col) = project.sources.line_col(d.file, d.span.start);
            let path = &project.sources.get(d.file).expect("file of a diagnostic").path;
            format!("{path}:{line}:{col} {} {}", d.code, d.message)
        })
        .collect()
}

#[test]
fn imported_trees_are_visible_to_the_importer() {
    let files = [
        ("main.tree", "import \"lib/greet.tree\"\ntree main { greet(name: \"Ada\") }"),
        ("lib/greet.tree", "tree greet(name: string) { say(text: \"Hello {name}!\") }"),
    ];
    assert_eq!(diagnostics(&files, "main.tree", CheckOptions { require_main: true }), Vec::<String>::new());
}

#[test]
fn a_tree_in_a_file_not_imported_is_unknown() {
    let files = [
        ("main.tree", "import \"lib/a.tree\"\ntree main { a() }"),
        ("lib/a.tree", "tree a { b() }"),
        ("lib/b.tree", "tree b { succeed }"),
    ];
    assert_eq!(
        diagnostics(&files, "main.tree", CheckOptions::default()),
        ["lib/a.tree:1:10 unknown-node unknown node `b`"]
    );
}

#[test]
fn import_cycles_are_reported_once() {
    let files = [
        ("main.tree", "import \"a.tree\"\ntree main { succeed }"),
        ("a.tree", "import \"b.tree\"\ntree a { succeed }"),
        ("b.tree", "import \"a.tree\"\ntree b { succeed }"),
    ];
    assert_eq!(
        diagnostics(&files, "main.tree", CheckOptions::default()),
        ["b.tree:1:8 import-cycle import cycle: a.tree → b.tree → a.tree"]
    );
}

#[test]
fn imports_stay_inside_the_root_and_must_exist() {
    let files = [(
        "main.tree",
        "import \"../outside.tree\"\nimport \"/etc/passwd\"\nimport \"missing.tree\"\ntree main { succeed }",
    )];
    assert_eq!(
        diagnostics(&files, "main.tree", CheckOptions::default()),
        [
            "main.tree:1:8 import-outside-root import `../outside.tree` leaves the project root",
            "main.tree:2:8 import-path import path `/etc/passwd` must be relative",
            "main.tree:3:8 import-missing cannot import `missing.tree`: no such file",
        ]
    );
}

#[test]
fn duplicate_trees_across_files_and_missing_main() {
    let files = [
        ("main.tree", "import \"lib.tree\"\ntree helper { succeed }\ntree start { helper() }"),
        ("lib.tree", "tree helper { fail }"),
    ];
    assert_eq!(
        diagnostics(&files, "main.tree", CheckOptions { require_main: true }),
        [
            "lib.tree:1:6 duplicate-tree tree `helper` is defined twice",
            "main.tree:1:1 no-main `main.tree` has no `tree main` to run",
        ]
    );
}

#[test]
fn every_error_of_a_file_is_reported() {
    let body: String = (0..100).map(|i| format!("  unknown_{i}()\n")).collect();
    let text = format!("tree main {{\n  sequence {{\n{body}  }}\n}}\n");
    let diags = diagnostics(&[("main.tree", &text)], "main.tree", CheckOptions::default());
    assert_eq!(diags.len(), 100);
    assert_eq!(diags[99], "main.tree:102:3 unknown-node unknown node `unknown_99`");
}

/// Unreachable children follow each composite's `ends_on`: a `sequence` ends on a child that
/// never finishes, a `parallel` ticks the next child anyway; a decorator's `turns` carry a
/// fixed outcome through it.
#[test]
fn unreachable_children_follow_the_composites_spec() {
    let unreachable = |body: &str| {
        let text = format!("tree main {{ {body} }}");
        diagnostics(&[("main.tree", &text)], "main.tree", CheckOptions::default())
            .into_iter()
            .filter(|d| d.contains("unreachable-child"))
            .count()
    };
    assert_eq!(unreachable("sequence { running log(\"x\") }"), 1);
    assert_eq!(unreachable("parallel(success: 1) { running log(\"x\") }"), 0);
    assert_eq!(unreachable("fallback { force_success { fail } log(\"x\") }"), 1);
    assert_eq!(unreachable("fallback { invert { fail } log(\"x\") }"), 1);
    assert_eq!(unreachable("fallback { invert { log(\"y\") } log(\"x\") }"), 0);
    assert_eq!(unreachable("sequence { force_failure { log(\"y\") } log(\"x\") }"), 1);
}
