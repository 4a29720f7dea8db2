//! `arbor repl`: write, tick and inspect trees against a live world.
//!
//! On a terminal the prompt is rustyline's: history in a file, completion of commands,
//! node kinds, skills, trees and names, more lines while a `{` is open, colour unless
//! `NO_COLOR` is set. Ctrl-C halts what runs (at the prompt, the active tree), Ctrl-D
//! leaves. When stdin is not a terminal, lines are read as they come and the session is
//! printed as a plain transcript, each input after the prompt, so sessions can be scripted.

mod help;
mod helper;
mod input;
pub mod session;

use std::io::{BufRead as _, IsTerminal as _};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use rustyline::error::ReadlineError;

use crate::output::{eprint_str, print_str};
use crate::report::Style;
use session::{OpenError, Opening, Session};

/// The prompt of a continued line (the prompt itself is `Session::prompt`, which names
/// the robot typed nodes drive in a world of several).
const MORE: &str = "  ...> ";

/// Write, tick and inspect trees against a live world.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// A mission folder (its `world.yaml`, and `mission.tree` loaded), a world file, and
    /// `.tree` files to load
    #[arg(value_name = "MISSION_DIR|WORLD.yaml|FILE.tree")]
    pub paths: Vec<PathBuf>,

    /// Seed for the world, instead of its own
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,

    /// The model behind `classify_intent` [default: the sentence encoder when installed,
    /// else the built-in one]
    #[arg(long, value_enum)]
    pub intents: Option<crate::arg_values::BackendArg>,
}

pub fn run(args: &Args) -> ExitCode {
    let opening = match opening(args) {
        Ok(opening) => opening,
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    };
    let interactive = std::io::stdin().is_terminal() && std::io::stdout().is_terminal();
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    let style = if interactive && !no_color { Style { color: true, per_file_limit: Some(10) } } else { Style::PLAIN };
    let interrupt = Arc::new(AtomicBool::new(false));
    if interactive {
        let interrupt = Arc::clone(&interrupt);
        // Ctrl-C while a tree runs; at the prompt rustyline reads it as a key instead. A
        // scripted session keeps the default: Ctrl-C ends it.
        let _ = ctrlc::set_handler(move || interrupt.store(true, Ordering::SeqCst));
    }
    let (mut session, opened) = match Session::open(&opening, style, Arc::clone(&interrupt)) {
        Ok(opened) => opened,
        Err(err) => {
            eprint_str(&err.render());
            return ExitCode::from(2);
        }
    };
    if interactive {
        print_str(&format!("arbor repl: `:help` for help, Ctrl-D to leave\n{opened}"));
        interactive_loop(&mut session, &interrupt, style.color)
    } else {
        print_str(&opened);
        scripted_loop(&mut session)
    }
}

fn opening(args: &Args) -> Result<Opening, OpenError> {
    let mut opening = Opening {
        seed: args.seed,
        intents: args.intents.map(crate::arg_values::BackendArg::backend),
        ..Opening::default()
    };
    for path in &args.paths {
        let is_tree = path.extension().is_some_and(|e| e == "tree");
        if is_tree {
            opening.files.push(path.clone());
        } else if opening.target.is_none() {
            opening.target = Some(path.clone());
        } else {
            return Err(OpenError::SecondTarget(path.clone()));
        }
    }
    Ok(opening)
}

/// stdin is not a terminal: every input is echoed after the prompt, then answered.
fn scripted_loop(session: &mut Session) -> ExitCode {
    let stdin = std::io::stdin();
    let mut pending = String::new();
    let mut lines = stdin.lock().lines();
    loop {
        let line = match lines.next() {
            Some(Ok(line)) => line,
            Some(Err(err)) => {
                eprint_str(&format!("error: cannot read stdin: {err}\n"));
                return ExitCode::from(2);
            }
            None => break,
        };
        let prompt = if pending.is_empty() { session.prompt() } else { MORE.to_owned() };
        print_str(&format!("{prompt}{line}\n"));
        if !pending.is_empty() {
            pending.push('\n');
        }
        pending.push_str(&line);
        if !input::is_complete(&pending) {
            continue;
        }
        let text = std::mem::take(&mut pending);
        let reply = session.handle(&text, &mut |t| {
            print_str(t);
        });
        print_str(&reply.text);
        if reply.quit {
            return ExitCode::SUCCESS;
        }
    }
    if !pending.trim().is_empty() {
        print_str("error: the input ended inside an open `{`, string or comment\n");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

fn interactive_loop(session: &mut Session, interrupt: &AtomicBool, color: bool) -> ExitCode {
    let names = Arc::new(Mutex::new(session.names()));
    let trees = Arc::new(Mutex::new(session.tree_names()));
    let config = rustyline::Config::builder()
        .auto_add_history(true)
        .completion_type(rustyline::CompletionType::List)
        .max_history_size(5000)
        .map(rustyline::config::Builder::build);
    let mut editor = match config.and_then(rustyline::Editor::with_config) {
        Ok(editor) => editor,
        Err(err) => {
            eprint_str(&format!("error: cannot set up the terminal: {err}\n"));
            return ExitCode::from(2);
        }
    };
    editor.set_helper(Some(helper::ReplHelper::new(Arc::clone(&names), Arc::clone(&trees), color)));
    let history = history_file();
    if let Some(file) = &history {
        let _ = editor.load_history(file);
        if let Some(dir) = file.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
    }
    loop {
        match editor.readline(&session.prompt()) {
            Ok(line) => {
                interrupt.store(false, Ordering::SeqCst);
                let reply = session.handle(&line, &mut |t| {
                    print_str(t);
                });
                print_str(&reply.text);
                // kept after every input, so a session that is killed loses nothing typed
                if let Some(file) = &history {
                    let _ = editor.save_history(file);
                }
                if reply.quit {
                    break;
                }
                if let Ok(mut names) = names.lock() {
                    *names = session.names();
                }
                if let Ok(mut trees) = trees.lock() {
                    *trees = session.tree_names();
                }
            }
            Err(ReadlineError::Interrupted) => {
                let reply = session.handle(":halt", &mut |t| {
                    print_str(t);
                });
                if reply.text.starts_with("halted") {
                    print_str(&reply.text);
                } else {
                    print_str("(Ctrl-D or `:quit` leaves)\n");
                }
            }
            Err(ReadlineError::Eof) => break,
            Err(err) => {
                eprint_str(&format!("error: cannot read the terminal: {err}\n"));
                break;
            }
        }
    }
    if let Some(file) = &history {
        let _ = editor.save_history(file);
    }
    ExitCode::SUCCESS
}

/// `$ARBOR_HISTORY`, else `$XDG_DATA_HOME/arbor/repl_history`, else
/// `~/.local/share/arbor/repl_history`; none when even `HOME` is unset.
fn history_file() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(file) = var("ARBOR_HISTORY") {
        return Some(file);
    }
    let data = var("XDG_DATA_HOME").or_else(|| var("HOME").map(|home| home.join(".local").join("share")))?;
    Some(data.join("arbor").join("repl_history"))
}
