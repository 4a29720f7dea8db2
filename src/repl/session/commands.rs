//! The answers to `:` commands: which command a name means, its arguments read.

use std::path::Path;

use runtime::Status;

use super::ticking::Limit;
use super::{Reply, Session};
use crate::repl::{help, input};

impl Session {
    pub(super) fn command(&mut self, name: &str, rest: &str, out: &mut dyn FnMut(&str)) -> Reply {
        let text = match name {
            "quit" | "q" | "exit" => return Reply { text: String::new(), quit: true },
            "help" | "h" | "?" => help::help(rest, &self.registry, self.several_robots()),
            "robot" => self.choose_robot(rest, out),
            "load" | "l" => match rest {
                "" => "error: `:load` needs a file: `:load trees/greet.tree`\n".to_owned(),
                file => self.load(Path::new(file)),
            },
            "reload" => self.reload(out),
            // `:run` alone goes on with a running tree, else starts `main`
            "run" if rest.is_empty() && self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) => {
                self.advance(Limit::Finished, out)
            }
            "run" => self.run_tree(if rest.is_empty() { "main" } else { rest }, out),
            "tick" | "t" => match parse_count(rest) {
                Ok(n) => self.advance(Limit::Ticks(n), out),
                Err(why) => why,
            },
            "until" | "u" => match input::parse_duration(rest) {
                Ok(seconds) => self.advance(Limit::For(seconds), out),
                Err(why) => format!("error: {why}\n  = hint: `:until 5s`, `:until 500ms`, `:until 2min`\n"),
            },
            "step" | "s" => {
                let mut text = self.advance(Limit::Ticks(1), out);
                text.push_str(&self.show_tree());
                text
            }
            "tree" => self.show_tree(),
            "bb" => self.show_blackboard(),
            "set" => self.set(rest),
            "say" => self.say(rest),
            "world" | "w" => self.show_world(),
            "people" | "p" => self.show_people(),
            "tracks" => self.show_tracks(),
            "trace" => match parse_count(if rest.is_empty() { "20" } else { rest }) {
                Ok(n) => {
                    let from = self.trace.len().saturating_sub(n as usize);
                    let mut text: String = self.trace[from..].iter().map(|l| format!("{l}\n")).collect();
                    if text.is_empty() {
                        text = "(nothing has happened yet)\n".to_owned();
                    }
                    text
                }
                Err(why) => why,
            },
            "halt" => self.halt(out),
            "reset" => self.reset(),
            "seed" => match rest.parse::<u64>() {
                Ok(seed) => {
                    self.seed = Some(seed);
                    self.reset()
                }
                Err(_) => format!("error: `:seed` needs a whole number, not `{rest}`\n"),
            },
            "check" => self.check(),
            "fmt" => self.fmt(),
            other => {
                let hint = match lang::diag::did_you_mean(
                    other,
                    help::COMMANDS.iter().chain([&help::ROBOT_COMMAND]).map(|c| c.name),
                ) {
                    Some(near) => format!("did you mean `:{near}`?"),
                    None => "`:help` lists the commands".to_owned(),
                };
                format!("error: no command `:{other}`\n  = hint: {hint}\n")
            }
        };
        Reply::text(text)
    }
}

fn parse_count(text: &str) -> Result<u64, String> {
    match text {
        "" => Ok(1),
        text => match text.parse::<u64>() {
            Ok(n) if n > 0 => Ok(n),
            Ok(_) | Err(_) => Err(format!("error: `{text}` is not a number of ticks (1 or more)\n")),
        },
    }
}
