//! Looking at the session: the active tree's statuses, the blackboard, and expressions
//! evaluated against the session's names (`:set`).

use std::collections::BTreeMap;

use rhai::Dynamic;
use runtime::trace::show_value;
use runtime::{Status, Tree};

use super::Session;
use crate::mission;
use crate::repl::input;

impl Session {
    /// The active tree, each node with its status; the children of an idle node are
    /// folded into `{ … }`.
    pub(super) fn show_tree(&self) -> String {
        let Some(active) = &self.active else { return "no active tree\n".to_owned() };
        let mut text = format!("{} at t={}:\n", active.name(), self.now);
        let nodes = active.tree.statuses();
        // ids are in pre-order: a node's parent is the last node one level up
        let mut open: Vec<Status> = Vec::new();
        for (i, (_, path, status)) in nodes.iter().enumerate() {
            let depth = path.matches('/').count();
            open.truncate(depth);
            let shown = open.iter().all(|s| *s != Status::Idle);
            open.push(*status);
            if !shown {
                continue;
            }
            let segment = path.rsplit('/').next().unwrap_or(path);
            let has_children = nodes.get(i + 1).is_some_and(|(_, next, _)| next.matches('/').count() > depth);
            let folded = if *status == Status::Idle && has_children { " { … }" } else { "" };
            let mark = match status {
                Status::Idle => String::new(),
                Status::Running | Status::Success | Status::Failure => format!("  {status}"),
            };
            text.push_str(&format!("{}{segment}{folded}{mark}\n", "  ".repeat(depth + 1)));
        }
        text
    }

    /// The names an expression or a typed node sees: the session's, then the active tree's
    /// root call's over them.
    pub(super) fn visible_vars(&self) -> BTreeMap<String, Dynamic> {
        let mut vars = self.vars.clone();
        if let Some(active) = &self.active {
            vars.extend(root_variables(&active.tree));
        }
        vars
    }

    pub(super) fn show_blackboard(&self) -> String {
        let mut text = String::new();
        if let Some(active) = &self.active {
            let variables = active.tree.variables();
            if !variables.is_empty() {
                text.push_str(&format!("{}:\n", active.name()));
                for (call, name, value) in variables {
                    let depth = call.matches('/').count();
                    let prefix = if depth == 0 { String::new() } else { format!("{call}: ") };
                    text.push_str(&format!("  {prefix}{name} = {}\n", show_value(&value)));
                }
            }
            let global = active.tree.global_map();
            if !global.is_empty() {
                text.push_str("global:\n");
                for (name, value) in global {
                    text.push_str(&format!("  global.{name} = {}\n", show_value(&value)));
                }
            }
        }
        let active_names: Vec<String> = self
            .active
            .as_ref()
            .map(|a| root_variables(&a.tree).into_iter().map(|(n, _)| n).collect())
            .unwrap_or_default();
        let earlier: Vec<(&String, &Dynamic)> = self.vars.iter().filter(|(n, _)| !active_names.contains(n)).collect();
        if !earlier.is_empty() {
            text.push_str("session (`:set`, and names bound by earlier trees):\n");
            for (name, value) in earlier {
                text.push_str(&format!("  {name} = {}\n", show_value(value)));
            }
        }
        if text.is_empty() {
            text.push_str("(the blackboard is empty)\n");
        }
        text
    }

    /// `:set name = expr`.
    pub(super) fn set(&mut self, rest: &str) -> String {
        let Some((name, expr)) = rest.split_once('=') else {
            return "error: `:set` takes `name = expression`: `:set visitor = \"Ada\"`\n".to_owned();
        };
        let name = name.trim();
        if !input::is_identifier(name) {
            return format!("error: `{name}` is not a name: a letter or `_`, then letters, digits and `_`\n");
        }
        match self.eval_text(expr.trim()) {
            Ok(value) => {
                let text = format!("{name} = {}\n", show_value(&value));
                self.vars.insert(name.to_owned(), value);
                text
            }
            Err(why) => why,
        }
    }

    pub(super) fn evaluate(&self, text: &str) -> String {
        match self.eval_text(text.trim()) {
            Ok(value) => format!("{}\n", show_value(&value)),
            Err(why) => why,
        }
    }

    /// Evaluates a rhai expression in the session's sandbox, against its names, `global`
    /// and `clock`.
    fn eval_text(&self, text: &str) -> Result<Dynamic, String> {
        let engine = runtime::expr::sandboxed_engine(&runtime::expr::Limits::default());
        let mut scope = rhai::Scope::new();
        let mut names = self.visible_vars();
        // an expression also sees what the subtree calls bound (`visitor` of `serve`)
        if let Some(active) = &self.active {
            for (_, name, value) in active.tree.variables() {
                names.entry(name).or_insert(value);
            }
        }
        for (name, value) in names {
            scope.push_dynamic(name, value);
        }
        let global = self.active.as_ref().map(|a| a.tree.global_map()).unwrap_or_default();
        scope.push_dynamic("global", Dynamic::from_map(global));
        scope.push_dynamic("clock", self.clock_value());
        engine.eval_expression_with_scope::<Dynamic>(&mut scope, text).map_err(|err| {
            let message = err.to_string();
            let message = message.split(" (line ").next().unwrap_or(&message).to_owned();
            format!("error: {message}\n")
        })
    }

    fn clock_value(&self) -> Dynamic {
        let seconds = self.now.as_secs_f64();
        let of_day = self.world.as_ref().map_or(seconds, |w| mission::lock(&w.world).world().time_of_day());
        let of_day = of_day.rem_euclid(86_400.0) as u64;
        let (h, m, sec) = (of_day / 3600, of_day / 60 % 60, of_day % 60);
        let mut map = rhai::Map::new();
        map.insert("seconds".into(), Dynamic::from_float(seconds));
        map.insert("hh_mm".into(), Dynamic::from(format!("{h:02}:{m:02}")));
        map.insert("hh_mm_ss".into(), Dynamic::from(format!("{h:02}:{m:02}:{sec:02}")));
        Dynamic::from_map(map)
    }
}

/// The names bound in the root call of `tree`.
pub(super) fn root_variables(tree: &Tree) -> Vec<(String, Dynamic)> {
    tree.variables().into_iter().filter(|(call, _, _)| !call.contains('/')).map(|(_, n, v)| (n, v)).collect()
}
