//! Runs the built `arbor` binary on bad input and checks that it reports, never crashes:
//! exit code 1, a `path:line:col` location, no panic, and an answer: a watchdog kills a
//! run that hangs.
//!
//! The small corpus lives in `tests/cases/bad/`, each file listed in [`CORPUS`] with where
//! its first diagnostic points; big inputs (deep nesting, 5 MB) are generated here.

mod support;
use std::fs;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::thread;
use std::time::{Duration, Instant};
use support::temp_dir;

/// How long one run of `arbor` may take before it counts as hung. Generous: this catches
/// hangs, not slowness (benches measure speed), and CI runs the test binaries side by side
/// on two cores, where a 5 MB check in a debug build took over 5 s.
const TIMEOUT: Duration = Duration::from_secs(30);

/// Each corpus file and the `line:col` of its first diagnostic.
const CORPUS: &[(&str, usize, usize)] = &[
    ("bidi_and_escape.tree", 4, 1),
    ("binary_garbage.tree", 1, 1),
    // a form feed is whitespace; the mistake is the `=`
    ("crlf_form_feed.tree", 6, 12),
    ("empty.tree", 1, 1),
    ("hundred_syntax_errors.tree", 2, 12),
    ("hundred_unknown_nodes.tree", 3, 3),
    ("invalid_utf8.tree", 2, 17),
    ("keyword_as_name.tree", 5, 6),
    ("long_non_ascii_name.tree", 1, 13),
    ("mismatched_bracket.tree", 4, 3),
    ("missing_tree_name.tree", 2, 6),
    ("nul_bytes.tree", 2, 15),
    ("stray_closer.tree", 4, 1),
    ("syntax_equals.tree", 2, 12),
    ("unknown_skill.tree", 2, 3),
    ("unterminated_brace.tree", 2, 12),
    ("unterminated_comment.tree", 5, 1),
    ("unterminated_interpolation.tree", 2, 6),
    ("unterminated_list.tree", 3, 1),
    ("unterminated_paren.tree", 2, 8),
    ("unterminated_string.tree", 3, 15),
];

/// What a run of `arbor` left behind.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    took: Duration,
}

/// Runs `arbor args…` in `dir`, killing it (and failing) after [`TIMEOUT`].
#[allow(clippy::disallowed_methods, reason = "a watchdog needs wall time to kill a hung child")]
fn arbor_in(dir: &Path, args: &[&str]) -> Run {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_arbor"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("arbor starts");
    // Drain both pipes on their own threads so that a chatty child cannot block on a full pipe.
    let mut out_pipe = child.stdout.take().expect("stdout piped");
    let mut err_pipe = child.stderr.take().expect("stderr piped");
    let out_reader = thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = out_pipe.read_to_end(&mut buf);
        buf
    });
    let err_reader = thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = err_pipe.read_to_end(&mut buf);
        buf
    });
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for arbor") {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("`arbor {}` did not finish within {TIMEOUT:?}; killed", args.join(" "));
        }
        thread::sleep(Duration::from_millis(5));
    };
    let took = start.elapsed();
    let stdout = String::from_utf8_lossy(&out_reader.join().expect("stdout reader")).into_owned();
    let stderr = String::from_utf8_lossy(&err_reader.join().expect("stderr reader")).into_owned();
    Run { code: status.code(), stdout, stderr, took }
}

fn cases_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases")
}

/// Asserts that a run reported errors the way a user should see them.
fn assert_reported(run: &Run, what: &str, location: &str) {
    assert!(!run.stderr.contains("panicked") && run.code != Some(101), "{what}: arbor panicked\n{}", run.stderr);
    assert_eq!(run.code, Some(1), "{what}: exit code (None means a signal)\nstderr:\n{}", run.stderr);
    assert!(run.stderr.contains(location), "{what}: expected `{location}` in stderr:\n{}", run.stderr);
}

#[test]
fn every_corpus_file_is_listed() {
    let mut files: Vec<String> = fs::read_dir(cases_dir().join("bad"))
        .expect("tests/cases/bad")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let listed: Vec<String> = CORPUS.iter().map(|(name, _, _)| (*name).to_owned()).collect();
    assert_eq!(files, listed, "tests/cases/bad and CORPUS must list the same files, in order");
}

#[test]
fn bad_corpus_is_reported_with_a_location() {
    let dir = cases_dir().join("bad");
    let mut failures = Vec::new();
    for &(name, line, col) in CORPUS {
        let run = arbor_in(&dir, &["check", name]);
        let location = format!("{name}:{line}:{col}");
        let ok = run.code == Some(1) && run.stderr.contains(&location) && !run.stderr.contains("panicked");
        if !ok {
            failures.push(format!("{name}: exit {:?}, wanted `{location}`; stderr:\n{}", run.code, run.stderr));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} corpus files misreported:\n\n{}",
        failures.len(),
        CORPUS.len(),
        failures.join("\n")
    );
}

#[test]
fn invalid_utf8_names_the_byte() {
    let run = arbor_in(&cases_dir().join("bad"), &["check", "invalid_utf8.tree", "binary_garbage.tree"]);
    assert_reported(&run, "invalid UTF-8", "invalid_utf8.tree:2:17");
    assert!(run.stderr.contains("invalid UTF-8 at byte 28"), "{}", run.stderr);
    assert!(run.stderr.contains("invalid UTF-8 at byte 0"), "{}", run.stderr);
}

#[test]
fn terminal_escapes_in_the_source_are_not_echoed() {
    let run = arbor_in(&cases_dir().join("bad"), &["check", "bidi_and_escape.tree", "binary_garbage.tree"]);
    assert_eq!(run.code, Some(1));
    assert!(!run.stderr.contains('\u{1b}'), "an escape character reached stderr:\n{}", run.stderr);
    assert!(!run.stderr.contains('\u{202e}'), "a bidi override reached stderr:\n{}", run.stderr);
}

#[test]
fn hundred_errors_are_counted_and_cut_at_fifty() {
    let run = arbor_in(&cases_dir().join("bad"), &["check", "hundred_syntax_errors.tree"]);
    assert_reported(&run, "100 syntax errors", "hundred_syntax_errors.tree:2:12");
    // the 50th tree's error is shown, the 51st is not
    assert!(run.stderr.contains("hundred_syntax_errors.tree:149:12"), "{}", run.stderr);
    assert!(!run.stderr.contains("hundred_syntax_errors.tree:152:12"), "{}", run.stderr);
    assert!(run.stderr.contains("... and 50 more diagnostics in hundred_syntax_errors.tree"), "{}", run.stderr);
    assert!(run.stderr.contains("error: 100 errors in 1 file"), "{}", run.stderr);

    let run = arbor_in(&cases_dir().join("bad"), &["check", "hundred_unknown_nodes.tree"]);
    assert_reported(&run, "100 unknown nodes", "hundred_unknown_nodes.tree:3:3");
    assert!(run.stderr.contains("error: 100 errors in 1 file"), "{}", run.stderr);
}

/// The byte offset of the `n`-th (1-based) bracket, brace or quote of `text`: where the
/// lexer gives up when they all open before any closes.
fn nth_opener(text: &str, n: usize) -> usize {
    text.bytes().enumerate().filter(|(_, b)| b"{([\"".contains(b)).nth(n - 1).map_or(text.len(), |(i, _)| i)
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    const LEVELS: usize = 20_000;
    let limit = lang::scan::MAX_NESTING;
    let variants: Vec<(&str, String)> = vec![
        (
            "braces_one_line",
            format!("tree main {{ {}succeed {}}}\n", "sequence { ".repeat(LEVELS), "} ".repeat(LEVELS)),
        ),
        (
            "braces_lines",
            format!("tree main {{\n{}succeed\n{}}}\n", "sequence {\n".repeat(LEVELS), "}\n".repeat(LEVELS)),
        ),
        ("parens", format!("tree main {{\n  check {}1{}\n}}\n", "(".repeat(LEVELS), ")".repeat(LEVELS))),
        ("brackets", format!("tree main {{\n  say(text: {}{})\n}}\n", "[".repeat(LEVELS), "]".repeat(LEVELS))),
        ("maps", format!("tree main {{\n  say(text: {}1{})\n}}\n", "{a: ".repeat(LEVELS), "}".repeat(LEVELS))),
        (
            "interpolation",
            format!("tree main {{\n  say(text: {}x{})\n}}\n", "\"{x + ".repeat(LEVELS), "}\"".repeat(LEVELS)),
        ),
        ("unclosed", format!("tree main {{\n{}", "[{(".repeat(LEVELS))),
    ];
    let dir = temp_dir("deep");
    for (name, text) in variants {
        let file = format!("{name}.tree");
        fs::write(dir.join(&file), &text).expect("write");
        let (line, col) = lang::diag::line_col(&text, nth_opener(&text, limit + 1));
        let run = arbor_in(&dir, &["check", &file]);
        assert_reported(&run, name, &format!("{file}:{line}:{col}"));
        assert!(run.stderr.contains("nested too deeply"), "{name}: {}", run.stderr);
    }
}

#[test]
fn five_megabytes_with_one_error_near_the_end() {
    let mut text = String::with_capacity(5_300_000);
    let mut trees = 0;
    while text.len() < 5_000_000 {
        text.push_str(&format!(
            "/// tree number {trees}\ntree t{trees} {{\n  sequence \"step {trees}\" {{\n    wait(2s)\n    succeed\n  }}\n}}\n\n"
        ));
        trees += 1;
    }
    let error_at = text.len();
    text.push_str("tree broken {\n  wait(duration = 2s)\n}\n\n");
    text.push_str("tree last {\n  succeed\n}\n");
    let (line, _) = lang::diag::line_col(&text, error_at);
    let dir = temp_dir("big");
    fs::write(dir.join("big.tree"), &text).expect("write");
    let run = arbor_in(&dir, &["check", "big.tree"]);
    assert_reported(&run, "5 MB", &format!("big.tree:{}:17", line + 1));
    assert!(run.stderr.contains("error: 1 error in 1 file"), "{}", run.stderr);
    eprintln!("5 MB file ({} bytes, {trees} trees) checked in {:?} (debug build)", text.len(), run.took);
}

#[test]
fn missing_file_is_an_io_error() {
    let dir = temp_dir("missing");
    let run = arbor_in(&dir, &["check", "nope.tree"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(run.stderr.contains("error: cannot read `nope.tree`: "), "{}", run.stderr);
    let run = arbor_in(&dir, &["fmt", "nope.tree"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    let run = arbor_in(&dir, &["tree", "nope.tree"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
}

#[test]
fn usage_errors_exit_with_2() {
    let dir = temp_dir("usage");
    for args in [&["check"][..], &["frobnicate"], &["check", "--format", "xml", "a.tree"], &[]] {
        let run = arbor_in(&dir, args);
        assert_eq!(run.code, Some(2), "arbor {args:?}: {}", run.stderr);
    }
    let run = arbor_in(&dir, &["--version"]);
    assert_eq!(run.code, Some(0));
    assert!(run.stdout.starts_with("arbor "), "{}", run.stdout);
    let run = arbor_in(&dir, &["help"]);
    assert_eq!(run.code, Some(0));
    for command in ["check", "fmt", "tree"] {
        assert!(run.stdout.contains(command), "help lists `{command}`:\n{}", run.stdout);
    }
}

#[test]
fn json_output_is_one_object_per_line() {
    let run = arbor_in(
        &cases_dir().join("bad"),
        &["check", "--format", "json", "hundred_syntax_errors.tree", "invalid_utf8.tree"],
    );
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines.len(), 101, "every diagnostic, none cut:\n{}", run.stdout);
    for line in &lines {
        let value: serde_json::Value = serde_json::from_str(line).expect("each line is JSON");
        for field in ["severity", "code", "message", "file"] {
            assert!(value[field].is_string(), "`{field}` in {line}");
        }
        for field in ["line", "column", "end_line", "end_column"] {
            assert!(value[field].as_u64().is_some_and(|n| n >= 1), "`{field}` in {line}");
        }
        assert!(value["hints"].is_array(), "`hints` in {line}");
    }
    let first: serde_json::Value = serde_json::from_str(lines[0]).expect("json");
    assert_eq!(first["file"], "hundred_syntax_errors.tree");
    assert_eq!((first["line"].as_u64(), first["column"].as_u64()), (Some(2), Some(12)));
    assert_eq!(first["severity"], "error");
    assert_eq!(first["code"], "syntax");
    let last: serde_json::Value = serde_json::from_str(lines[100]).expect("json");
    assert_eq!(last["message"], "invalid UTF-8 at byte 28");
    assert_eq!((last["line"].as_u64(), last["column"].as_u64()), (Some(2), Some(17)));
}

#[test]
fn a_folder_is_searched_for_tree_files() {
    let dir = temp_dir("folder");
    fs::create_dir_all(dir.join("trees/lib")).expect("mkdir");
    fs::write(dir.join("trees/good.tree"), "import \"lib/util.tree\"\n\ntree main {\n  util()\n}\n").expect("write");
    fs::write(dir.join("trees/lib/util.tree"), "tree util {\n  succeed\n}\n").expect("write");
    fs::write(dir.join("trees/notes.txt"), "not a tree {").expect("write");
    let run = arbor_in(&dir, &["check", "trees"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("checked 2 files: no errors"), "{}", run.stderr);

    fs::write(dir.join("trees/lib/bad.tree"), "tree bad {\n  wait(duration = 2s)\n}\n").expect("write");
    let run = arbor_in(&dir, &["check", "trees"]);
    assert_reported(&run, "folder", "trees/lib/bad.tree:2:17");
}

#[test]
fn imports_may_not_leave_the_root() {
    let dir = temp_dir("root");
    fs::create_dir_all(dir.join("app")).expect("mkdir");
    fs::write(dir.join("shared.tree"), "tree shared {\n  succeed\n}\n").expect("write");
    fs::write(dir.join("app/main.tree"), "import \"../shared.tree\"\n\ntree main {\n  shared()\n}\n").expect("write");
    let run = arbor_in(&dir, &["check", "app/main.tree"]);
    assert_reported(&run, "import above the root", "app/main.tree:1:8");
    let run = arbor_in(&dir, &["check", "--root", ".", "app/main.tree"]);
    assert_eq!(run.code, Some(0), "with --root the import is inside:\n{}", run.stderr);
    let run = arbor_in(&dir, &["check", "--root", "app", "shared.tree"]);
    assert_eq!(run.code, Some(2), "a FILE outside --root is a usage error:\n{}", run.stderr);
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("shared.tree"), dir.join("app/link.tree")).expect("symlink");
        fs::write(dir.join("app/uses_link.tree"), "import \"link.tree\"\n\ntree main {\n  shared()\n}\n")
            .expect("write");
        let run = arbor_in(&dir, &["check", "app/uses_link.tree"]);
        assert_reported(&run, "import through a symlink", "app/uses_link.tree:1:8");
        assert!(run.stderr.contains("outside the project root"), "{}", run.stderr);
    }
}

#[test]
fn fmt_check_then_fmt_then_check_again() {
    let dir = temp_dir("fmt");
    let messy = "tree main {   \n        sequence {\n   succeed\n      wait(2s)   }\n}\n\n\n";
    fs::write(dir.join("messy.tree"), messy).expect("write");
    let run = arbor_in(&dir, &["fmt", "--check", "messy.tree"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stdout.contains("would reformat: messy.tree"), "{}", run.stdout);
    assert_eq!(fs::read_to_string(dir.join("messy.tree")).expect("read"), messy, "--check writes nothing");

    let run = arbor_in(&dir, &["fmt", "messy.tree"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let formatted = fs::read_to_string(dir.join("messy.tree")).expect("read");
    assert_ne!(formatted, messy);
    let run = arbor_in(&dir, &["fmt", "--check", "messy.tree"]);
    assert_eq!(run.code, Some(0), "formatting is a fixed point:\n{formatted}\n{}", run.stdout);
    assert!(run.stdout.is_empty(), "{}", run.stdout);
    let run = arbor_in(&dir, &["fmt", "."]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(fs::read_to_string(dir.join("messy.tree")).expect("read"), formatted);
    let leftovers: Vec<_> = fs::read_dir(&dir).expect("dir").map(|e| e.expect("entry").file_name()).collect();
    assert_eq!(leftovers.len(), 1, "no temporary files left: {leftovers:?}");
}

#[test]
fn fmt_refuses_a_broken_file_and_leaves_it_alone() {
    let dir = temp_dir("fmt-broken");
    let broken: &[u8] = b"tree main {\n    say(text = \"hi\")\n}\n";
    fs::write(dir.join("broken.tree"), broken).expect("write");
    let invalid: &[u8] = b"tree main {\n  say(text: \"caf\xe9\")\n}\n";
    fs::write(dir.join("latin1.tree"), invalid).expect("write");
    for check in [false, true] {
        let args: Vec<&str> = if check { vec!["fmt", "--check", "."] } else { vec!["fmt", "."] };
        let run = arbor_in(&dir, &args);
        assert_reported(&run, "fmt broken", "broken.tree:2:14");
        assert!(run.stderr.contains("latin1.tree:2:17"), "{}", run.stderr);
        assert_eq!(fs::read(dir.join("broken.tree")).expect("read"), broken, "byte-identical");
        assert_eq!(fs::read(dir.join("latin1.tree")).expect("read"), invalid, "byte-identical");
    }
}

#[test]
fn tree_draws_a_good_file_and_reports_a_bad_one() {
    let dir = temp_dir("draw");
    fs::write(dir.join("good.tree"), "tree main {\n  sequence \"greet\" {\n    wait(2s)\n    succeed\n  }\n}\n")
        .expect("write");
    // each drawing whole: the tree, its sequence's label and both children, in order
    for format in ["unicode", "dot", "mermaid"] {
        let run = arbor_in(&dir, &["tree", "good.tree", "--format", format]);
        assert_eq!(run.code, Some(0), "{format}: {}", run.stderr);
        insta::assert_snapshot!(format!("tree_{format}"), run.stdout);
    }
    let run = arbor_in(&cases_dir().join("bad"), &["tree", "syntax_equals.tree"]);
    assert_reported(&run, "tree on a broken file", "syntax_equals.tree:2:12");
    assert!(run.stdout.is_empty(), "{}", run.stdout);
}

/// Writes `text` as `main.tree` in a fresh folder and runs `arbor run main.tree args…` there.
fn run_tree(name: &str, text: &str, args: &[&str]) -> Run {
    let dir = temp_dir(name);
    fs::write(dir.join("main.tree"), text).expect("write main.tree");
    let mut all = vec!["run", "main.tree"];
    all.extend_from_slice(args);
    // the full trace, unless the test asks for another
    if !args.contains(&"--trace") {
        all.extend_from_slice(&["--trace", "text"]);
    }
    arbor_in(&dir, &all)
}

#[test]
fn run_exit_codes_say_how_main_ended() {
    let success = run_tree("ok", "tree main { wait(200ms) }\n", &[]);
    assert_eq!(success.code, Some(0), "{}", success.stderr);
    assert_eq!(success.stdout.lines().last(), Some("ticks=3 status=SUCCESS time=0.20s faults=0"));

    let failure = run_tree("fail", "tree main { fail }\n", &["--trace", "none"]);
    assert_eq!((failure.code, failure.stdout.as_str()), (Some(1), "ticks=1 status=FAILURE time=0.00s faults=0\n"));

    let running = run_tree("running", "tree main { running }\n", &["--ticks", "5"]);
    assert_eq!(running.code, Some(3), "{}", running.stderr);
    assert!(running.stdout.ends_with("t=0.40s #1 main/running RUNNING -> IDLE (halted)\nt=0.40s #0 main RUNNING -> IDLE (halted)\nticks=5 status=RUNNING time=0.40s faults=0\n"), "{}", running.stdout);
    assert_eq!(
        running.stderr,
        "note: `main` is still RUNNING after 5 ticks (0.40s); stopped by --ticks 5, and everything running was halted\n"
    );

    let until = run_tree("until", "tree main { running }\n", &["--until", "1s", "--hz", "20", "--trace", "none"]);
    assert_eq!((until.code, until.stdout.as_str()), (Some(3), "ticks=21 status=RUNNING time=1.00s faults=0\n"));

    let fault = run_tree("fault", "tree main {\n  do { loop {} }\n}\n", &["--trace", "none"]);
    assert_eq!(fault.code, Some(2));
    assert!(fault.stderr.contains("fault: main/do at main.tree:2:3: the script ran too long"), "{}", fault.stderr);

    let broken = run_tree("broken", "tree main { sequnce { succeed } }\n", &[]);
    assert_eq!(broken.code, Some(2));
    assert!(broken.stderr.contains("main.tree:1:13"), "{}", broken.stderr);
}

#[test]
fn run_prints_json_lines() {
    let run = run_tree("json", "tree main {\n  say(text: \"Hello!\", blocking: false)\n}\n", &["--trace", "json"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let lines: Vec<serde_json::Value> =
        run.stdout.lines().map(|l| serde_json::from_str(l).expect("each line is JSON")).collect();
    assert_eq!(
        lines[0],
        serde_json::json!({"t": 0.0, "node": 1, "path": "main/say", "event": "say", "text": "Hello!"})
    );
    assert_eq!(
        lines[1],
        serde_json::json!({"t": 0.0, "node": 1, "path": "main/say", "event": "status", "from": "IDLE", "to": "SUCCESS"})
    );
    assert_eq!(
        lines.last(),
        Some(&serde_json::json!({"summary": {"ticks": 1, "status": "SUCCESS", "time": 0.0, "faults": 0}}))
    );
}

#[test]
fn run_of_trees_that_need_no_simulator() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = arbor_in(root, &["run", "trees/announcements.tree", "--trace", "none"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(run.stdout.lines().next(), Some("robot: Good morning. It is 00:00."));
    assert_eq!(run.stdout.lines().last(), Some("ticks=357 status=SUCCESS time=35.60s faults=0"));
}
