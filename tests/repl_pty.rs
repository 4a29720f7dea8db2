//! Runs `arbor repl` on a pseudo-terminal, where it is interactive (rustyline's prompt):
//! TAB completes commands and names, Ctrl-C halts what runs and leaves the prompt
//! working, Ctrl-D quits with success, and what was typed lands in the history file.
//!
//! Every run works on `examples/station_master` with the built-in intent model, without
//! colour, and with `ARBOR_HISTORY` in a scratch folder. Each expectation waits at most
//! [`TIMEOUT_MS`]; a REPL that hangs fails the test, and dropping the session kills it.
#![cfg(unix)]

mod support;

use std::path::Path;
use std::process::Command;
use std::thread;
use std::time::Duration;

use rexpect::process::WaitStatus;
use rexpect::session::PtySession;

/// How long one expectation may wait. Generous: the machine may be slow and busy, and a
/// debug build of the REPL takes a while to open the mission.
const TIMEOUT_MS: u64 = 30_000;

const PROMPT: &str = "arbor> ";

/// `arbor repl examples/station_master` on a fresh terminal, at its first prompt.
fn start(history: &Path) -> PtySession {
    let mut command = Command::new(env!("CARGO_BIN_EXE_arbor"));
    command
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["repl", "examples/station_master", "--intents", "builtin"])
        .env("NO_COLOR", "1")
        // rustyline edits lines only on a terminal it knows; under `dumb` there is no TAB
        .env("TERM", "xterm")
        .env("ARBOR_HISTORY", history);
    let mut repl = rexpect::session::spawn_command(command, Some(TIMEOUT_MS)).expect("arbor repl starts on a pty");
    repl.exp_string("world: station master").expect("the world is opened");
    repl.exp_string("loaded examples/station_master/mission.tree").expect("the mission is loaded");
    repl.exp_string(PROMPT).expect("the first prompt");
    repl
}

/// Types `keys` as they are (no Enter).
fn type_keys(repl: &mut PtySession, keys: &str) {
    repl.send(keys).expect("write to the pty");
    repl.flush().expect("flush the pty");
}

/// Types `line` and Enter, as a terminal sends it (`\r`).
fn enter(repl: &mut PtySession, line: &str) {
    type_keys(repl, &format!("{line}\r"));
}

/// Waits for `text` in the output, then for the next prompt.
fn expect_reply(repl: &mut PtySession, text: &str) -> String {
    let before = repl.exp_string(text).unwrap_or_else(|err| panic!("expected {text:?}: {err}"));
    repl.exp_string(PROMPT).unwrap_or_else(|err| panic!("expected the prompt after {text:?}: {err}"));
    before
}

/// Ctrl-D at an empty prompt: the REPL ends, with success.
fn quit(mut repl: PtySession) {
    repl.send_control('d').expect("send Ctrl-D");
    repl.exp_eof().expect("the REPL ends after Ctrl-D");
    // the pty reports EOF once the process has closed it; give it time to be reaped
    let mut status = None;
    for _ in 0..(TIMEOUT_MS / 100) {
        match repl.process().status() {
            Some(WaitStatus::StillAlive) => thread::sleep(Duration::from_millis(100)),
            other => {
                status = other;
                break;
            }
        }
    }
    assert!(matches!(status, Some(WaitStatus::Exited(_, 0))), "the REPL should exit with 0, got {status:?}");
}

#[test]
fn tab_completes_commands_and_names() {
    let dir = support::temp_dir("repl-pty-tab");
    let mut repl = start(&dir.join("history"));

    // `:ti` is only `:tick`: completed in the line
    type_keys(&mut repl, ":ti\t");
    repl.exp_string(":tick").expect("`:ti` TAB shows `:tick`");
    enter(&mut repl, " 2");
    expect_reply(&mut repl, "no active tree: type a node, or `:run TREE`");

    // `wait_for_per` is only the skill `wait_for_person`
    type_keys(&mut repl, "wait_for_per\t");
    repl.exp_string("wait_for_person").expect("`wait_for_per` TAB shows `wait_for_person`");
    enter(&mut repl, "(within: 0.1m)");
    expect_reply(&mut repl, "input 1: RUNNING after 1 tick, t=0.10s");

    quit(repl);
}

#[test]
fn ctrl_c_halts_a_long_run_and_the_prompt_goes_on() {
    let dir = support::temp_dir("repl-pty-ctrl-c");
    let history = dir.join("history");
    let mut repl = start(&history);

    // nobody comes within 0.1 m of the docked robot, and the timeout (30 s by default,
    // which would end the run) is far off: a debug build takes hours to get there
    enter(&mut repl, "wait_for_person(timeout: 10000000s, within: 0.1m)");
    expect_reply(&mut repl, "input 1: RUNNING after 1 tick");
    enter(&mut repl, ":until 10000000s");
    // the line is taken and rustyline has given the terminal back (Ctrl-C is a signal
    // again) before the first world event; then let it run a while
    repl.exp_string("world Alice appears").expect("the world runs");
    thread::sleep(Duration::from_secs(1));
    repl.send_control('c').expect("send Ctrl-C");
    repl.exp_string("interrupted").expect("Ctrl-C interrupts `:until`");
    repl.exp_regex(r"halted input 1\r?\n").expect("and halts the active tree");
    repl.exp_string(PROMPT).expect("the prompt after the interruption");

    // the prompt still answers
    enter(&mut repl, "1 + 2");
    repl.exp_regex(r"\n3\r?\n").expect("`1 + 2` is 3");
    repl.exp_string(PROMPT).expect("the prompt after `1 + 2`");

    // Ctrl-C at the prompt, with nothing running, only says how to leave
    repl.send_control('c').expect("send Ctrl-C");
    expect_reply(&mut repl, "(Ctrl-D or `:quit` leaves)");

    quit(repl);

    // what was typed is in the history, one entry a line, in order
    let saved = std::fs::read_to_string(&history).expect("the history file is written");
    let lines: Vec<&str> = saved.lines().filter(|l| !l.starts_with("#V")).collect();
    assert_eq!(lines, ["wait_for_person(timeout: 10000000s, within: 0.1m)", ":until 10000000s", "1 + 2"], "{saved:?}");
}

#[test]
fn history_is_kept_across_sessions() {
    let dir = support::temp_dir("repl-pty-history");
    let history = dir.join("history");

    let mut repl = start(&history);
    enter(&mut repl, "1 + 2");
    repl.exp_regex(r"\n3\r?\n").expect("`1 + 2` is 3");
    repl.exp_string(PROMPT).expect("the prompt after `1 + 2`");
    quit(repl);
    let saved = std::fs::read_to_string(&history).expect("the history file is written");
    assert!(saved.lines().any(|l| l == "1 + 2"), "{saved:?}");

    // a new session recalls it with the up arrow
    let mut repl = start(&history);
    type_keys(&mut repl, "\x1b[A");
    repl.exp_string("1 + 2").expect("Up recalls `1 + 2`");
    enter(&mut repl, "");
    repl.exp_regex(r"\n3\r?\n").expect("the recalled `1 + 2` is 3");
    repl.exp_string(PROMPT).expect("the prompt after the recalled line");
    quit(repl);
}
