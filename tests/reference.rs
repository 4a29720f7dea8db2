//! `docs/REFERENCE.md` is what the specs give: `arbor docs --check` passes on the committed
//! file, and fails, naming the line, on a stale one; `arbor docs` writes it.

mod support;

use std::fs;
use std::path::Path;

use support::{arbor_in, temp_dir};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_committed_reference_is_what_the_specs_give() {
    let (code, stdout, stderr) = arbor_in(root(), &["docs", "--check"]);
    assert_eq!(code, Some(0), "run `arbor docs` and commit docs/REFERENCE.md\n{stdout}{stderr}");
}

#[test]
fn a_stale_reference_is_named_by_its_first_differing_line_and_rewritten_by_docs() {
    let dir = temp_dir("reference");
    let committed = fs::read_to_string(root().join("docs/REFERENCE.md")).expect("docs/REFERENCE.md");
    let stale = committed.replacen("#### `retry`", "#### `retry_forever`", 1);
    assert_ne!(stale, committed);
    let line = committed.lines().position(|l| l == "#### `retry`").expect("retry has an entry") + 1;
    fs::write(dir.join("REFERENCE.md"), &stale).expect("write");
    let (code, stdout, _) = arbor_in(&dir, &["docs", "--check", "--out", "REFERENCE.md"]);
    assert_eq!(code, Some(1), "{stdout}");
    assert_eq!(stdout, format!("stale: REFERENCE.md differs from the specs at line {line}; run `arbor docs`\n"));
    assert_eq!(fs::read_to_string(dir.join("REFERENCE.md")).expect("read"), stale, "--check writes nothing");
    let (code, stdout, _) = arbor_in(&dir, &["docs", "--out", "REFERENCE.md"]);
    assert_eq!((code, stdout.as_str()), (Some(0), "wrote: REFERENCE.md\n"));
    assert_eq!(fs::read_to_string(dir.join("REFERENCE.md")).expect("read"), committed);
}

#[test]
fn a_missing_reference_is_an_error_for_check() {
    let dir = temp_dir("reference-missing");
    let (code, _, stderr) = arbor_in(&dir, &["docs", "--check", "--out", "nowhere/REFERENCE.md"]);
    assert_eq!(code, Some(2));
    assert!(stderr.starts_with("error: cannot read `nowhere/REFERENCE.md`"), "{stderr}");
}
