//! The prompt's helper for rustyline: completion, more lines while a bracket is open,
//! and a coloured prompt.

use std::borrow::Cow;
use std::sync::{Arc, Mutex};

use rustyline::completion::{Completer, Pair};
use rustyline::highlight::Highlighter;
use rustyline::hint::Hinter;
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Context, Helper};

use super::help::COMMANDS;
use super::input;

pub struct ReplHelper {
    /// Node kinds, skills, trees and names, kept current by the loop.
    names: Arc<Mutex<Vec<String>>>,
    trees: Arc<Mutex<Vec<String>>>,
    color: bool,
}

impl ReplHelper {
    pub fn new(names: Arc<Mutex<Vec<String>>>, trees: Arc<Mutex<Vec<String>>>, color: bool) -> ReplHelper {
        ReplHelper { names, trees, color }
    }
}

/// The candidates for the word before `pos` in `line`: where the word starts, and them.
pub fn candidates(line: &str, pos: usize, names: &[String], trees: &[String]) -> (usize, Vec<String>) {
    let before = &line[..pos];
    let start = before.rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')).map_or(0, |i| i + 1);
    let word = &before[start..];
    let pick = |options: &mut dyn Iterator<Item = String>| -> Vec<String> {
        let mut found: Vec<String> = options.filter(|o| o.starts_with(word)).collect();
        found.sort();
        found.dedup();
        found
    };
    if start == 0 && word.starts_with(':') {
        return (0, pick(&mut COMMANDS.iter().map(|c| format!(":{}", c.name))));
    }
    let command = before.split_whitespace().next().unwrap_or("");
    match command {
        ":help" | ":h" => (start, pick(&mut COMMANDS.iter().map(|c| c.name.to_owned()).chain(names.iter().cloned()))),
        ":run" => (start, pick(&mut trees.iter().cloned())),
        ":load" | ":l" => files(before),
        _ => (start, pick(&mut names.iter().cloned())),
    }
}

/// `.tree` files and folders for `:load`.
fn files(before: &str) -> (usize, Vec<String>) {
    let start = before.rfind(char::is_whitespace).map_or(0, |i| i + 1);
    let typed = &before[start..];
    let (dir, prefix) = match typed.rfind('/') {
        Some(i) => (&typed[..=i], &typed[i + 1..]),
        None => ("", typed),
    };
    let Ok(entries) = std::fs::read_dir(if dir.is_empty() { "." } else { dir }) else { return (start, Vec::new()) };
    let mut found: Vec<String> = entries
        .flatten()
        .filter_map(|entry| {
            let name = entry.file_name().to_string_lossy().into_owned();
            let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
            let fits = name.starts_with(prefix) && !name.starts_with('.');
            match (fits, is_dir) {
                (true, true) => Some(format!("{dir}{name}/")),
                (true, false) if name.ends_with(".tree") => Some(format!("{dir}{name}")),
                (true, false) | (false, _) => None,
            }
        })
        .collect();
    found.sort();
    (start, found)
}

impl Completer for ReplHelper {
    type Candidate = Pair;

    fn complete(&self, line: &str, pos: usize, _ctx: &Context<'_>) -> rustyline::Result<(usize, Vec<Pair>)> {
        let names = self.names.lock().map(|n| n.clone()).unwrap_or_default();
        let trees = self.trees.lock().map(|t| t.clone()).unwrap_or_default();
        let (start, found) = candidates(line, pos, &names, &trees);
        Ok((start, found.into_iter().map(|c| Pair { display: c.clone(), replacement: c }).collect()))
    }
}

impl Hinter for ReplHelper {
    type Hint = String;
}

impl Validator for ReplHelper {
    fn validate(&self, ctx: &mut ValidationContext<'_>) -> rustyline::Result<ValidationResult> {
        if input::is_complete(ctx.input()) {
            Ok(ValidationResult::Valid(None))
        } else {
            Ok(ValidationResult::Incomplete)
        }
    }
}

impl Highlighter for ReplHelper {
    fn highlight_prompt<'b, 's: 'b, 'p: 'b>(&'s self, prompt: &'p str, default: bool) -> Cow<'b, str> {
        match (self.color, default) {
            (true, true) => Cow::Owned(format!("\x1b[1;32m{prompt}\x1b[0m")),
            (true, false) | (false, _) => Cow::Borrowed(prompt),
        }
    }
}

impl Helper for ReplHelper {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_names_and_trees_complete_from_what_is_typed() {
        let names = vec!["say".to_owned(), "sequence".to_owned(), "face".to_owned()];
        let trees = vec!["main".to_owned(), "greet".to_owned()];
        assert_eq!(candidates(":ti", 3, &names, &trees), (0, vec![":tick".to_owned()]));
        assert_eq!(candidates(":s", 2, &names, &trees).1, [":say", ":seed", ":set", ":step"]);
        assert_eq!(candidates("se", 2, &names, &trees), (0, vec!["sequence".to_owned()]));
        assert_eq!(candidates("sequence { sa", 13, &names, &trees), (11, vec!["say".to_owned()]));
        assert_eq!(candidates(":run gr", 7, &names, &trees), (5, vec!["greet".to_owned()]));
        assert_eq!(
            candidates(":help se", 8, &names, &trees),
            (6, vec!["seed".to_owned(), "sequence".to_owned(), "set".to_owned()])
        );
    }
}
