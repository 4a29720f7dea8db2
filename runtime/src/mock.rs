//! Test doubles for skills: rules that replace a skill, or the skills at some paths, by a
//! leaf that answers scripted statuses and records every call.
//!
//! A rule matches nodes by skill name or by a glob over the node's path (`main/serve/*`,
//! `*` any run of characters, `?` one); the first matching rule wins. Each node it matches
//! gets its own double, which answers the rule's `statuses` one per tick, in order, then
//! (`then`) keeps answering the last or starts over. A fresh activation (after a halt or a
//! finish) goes on along the list unless `restart`. On SUCCESS the double outputs `writes`
//! as a map, so a `-> name` binding gets it; with `fault`, every tick is a skill error.
//! Every tick and every halt is in the trace as a `mock` event, changed status or not.
//!
//! A rule for a skill name that nothing declares declares it for the run: no inputs, and
//! an output record with the fields `writes` names. A `tree` rule replaces every call of
//! that tree, whole, by a double (as BehaviorTree.CPP's substitution rules replace a
//! subtree node); path globs replace skill nodes only, so that `main/serve/*` reaches the
//! leaves inside the trees that `serve` calls.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use lang::catalog::{NodeSpec, PortType};
use rhai::Dynamic;

use crate::skill::{Inputs, Skill, SkillContext, SkillError};
use crate::status::Status;
use crate::trace::{EventKind, MockCall};

/// Which nodes a rule replaces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Matcher {
    /// Every node that calls this skill.
    Skill(String),
    /// Every skill node whose path (`main/serve/detect_face`) fits this glob.
    Path(String),
    /// Every call of this tree: the call is a double, and the tree's body is not compiled
    /// for it.
    Tree(String),
}

/// What happens after the last status of the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Then {
    /// Keep answering the last status.
    #[default]
    Last,
    /// Start the list over.
    Cycle,
}

/// One rule.
#[derive(Debug, Clone, PartialEq)]
pub struct MockRule {
    pub matcher: Matcher,
    /// One per tick; never empty, never IDLE (the loader checks). Empty means SUCCESS.
    pub statuses: Vec<Status>,
    pub then: Then,
    /// A fresh activation starts the list again.
    pub restart: bool,
    /// The output on SUCCESS, as a map (JSON values: a rule is shared between threads,
    /// which rhai's values cannot be).
    pub writes: Vec<(String, serde_json::Value)>,
    /// Every tick is this skill error.
    pub fault: Option<String>,
}

impl MockRule {
    /// A rule answering SUCCESS on every tick.
    pub fn new(matcher: Matcher) -> MockRule {
        MockRule {
            matcher,
            statuses: vec![Status::Success],
            then: Then::Last,
            restart: false,
            writes: Vec::new(),
            fault: None,
        }
    }

    pub fn statuses(mut self, statuses: &[Status]) -> MockRule {
        self.statuses = statuses.to_vec();
        self
    }

    pub fn then(mut self, then: Then) -> MockRule {
        self.then = then;
        self
    }

    pub fn restart(mut self, restart: bool) -> MockRule {
        self.restart = restart;
        self
    }

    pub fn writes(mut self, writes: Vec<(String, serde_json::Value)>) -> MockRule {
        self.writes = writes;
        self
    }

    pub fn fault(mut self, message: impl Into<String>) -> MockRule {
        self.fault = Some(message.into());
        self
    }

    /// Whether the rule replaces the node at `path` calling `skill`.
    pub fn matches(&self, skill: &str, path: &str) -> bool {
        match &self.matcher {
            Matcher::Skill(name) => name == skill,
            Matcher::Path(glob) => glob_matches(glob, path),
            Matcher::Tree(_) => false,
        }
    }

    /// How the rule is shown in messages: `skill detect_face`, `path main/serve/*`.
    pub fn describe(&self) -> String {
        match &self.matcher {
            Matcher::Skill(name) => format!("skill `{name}`"),
            Matcher::Path(glob) => format!("path `{glob}`"),
            Matcher::Tree(name) => format!("tree `{name}`"),
        }
    }
}

/// The rules of a run, in order, with how many nodes each replaced.
#[derive(Debug, Default)]
pub struct Mocks {
    rules: Vec<(Arc<MockRule>, AtomicUsize)>,
    /// The leaf spec a double of each `tree` rule's tree runs as (made once: specs are
    /// leaked, and a REPL compiles many times).
    tree_specs: Vec<(String, &'static NodeSpec)>,
}

impl Mocks {
    pub fn new(rules: Vec<MockRule>) -> Mocks {
        let tree_specs = rules
            .iter()
            .filter_map(|rule| match &rule.matcher {
                Matcher::Tree(name) => Some((name.clone(), declared_spec(name, &rule.writes))),
                Matcher::Skill(_) | Matcher::Path(_) => None,
            })
            .collect();
        Mocks { rules: rules.into_iter().map(|r| (Arc::new(r), AtomicUsize::new(0))).collect(), tree_specs }
    }

    /// The double for a call of the tree `tree`, and the spec it runs as: the first
    /// `tree` rule's for it.
    pub(crate) fn double_for_tree(&self, tree: &str) -> Option<(&'static NodeSpec, MockSkill)> {
        let (rule, count) = self.rules.iter().find(|(rule, _)| rule.matcher == Matcher::Tree(tree.to_owned()))?;
        let spec = self.tree_specs.iter().find(|(name, _)| name == tree).map(|(_, spec)| *spec)?;
        count.fetch_add(1, Ordering::Relaxed);
        Some((spec, MockSkill { rule: Arc::clone(rule), next: 0 }))
    }

    pub fn rules(&self) -> impl Iterator<Item = &MockRule> {
        self.rules.iter().map(|(rule, _)| rule.as_ref())
    }

    /// The double for the node at `path` calling `skill`: the first matching rule's.
    pub(crate) fn double_for(&self, skill: &str, path: &str) -> Option<MockSkill> {
        let (rule, count) = self.rules.iter().find(|(rule, _)| rule.matches(skill, path))?;
        count.fetch_add(1, Ordering::Relaxed);
        Some(MockSkill { rule: Arc::clone(rule), next: 0 })
    }

    /// Whether a rule may replace some node calling `skill` (by name, or by a path glob).
    pub(crate) fn may_replace(&self, skill: &str) -> bool {
        self.rules.iter().any(|(rule, _)| match &rule.matcher {
            Matcher::Skill(name) => name == skill,
            Matcher::Path(_) => true,
            Matcher::Tree(_) => false,
        })
    }

    /// The rules that replaced no node, for a warning.
    pub fn unmatched(&self) -> Vec<&MockRule> {
        self.rules
            .iter()
            .filter(|(_, count)| count.load(Ordering::Relaxed) == 0)
            .map(|(rule, _)| rule.as_ref())
            .collect()
    }

    /// Forgets how many nodes each rule replaced (before compiling again).
    pub fn reset_counts(&self) {
        for (_, count) in &self.rules {
            count.store(0, Ordering::Relaxed);
        }
    }
}

/// The spec that declares the skill `name` for a run: no inputs, and an output record
/// with the fields `writes` names (none: it binds nothing). Leaked: a run declares a
/// handful, once.
pub fn declared_spec(name: &str, writes: &[(String, serde_json::Value)]) -> &'static NodeSpec {
    let name: &'static str = Box::leak(name.to_owned().into_boxed_str());
    let fields: Vec<(&'static str, PortType, &'static str)> = writes
        .iter()
        .map(|(field, _)| (&*Box::leak(field.clone().into_boxed_str()), PortType::Any, "set by a mock rule"))
        .collect();
    let spec = NodeSpec {
        output: if writes.is_empty() { None } else { Some(PortType::Map) },
        output_fields: Box::leak(fields.into_boxed_slice()),
        description: "A skill declared by a mock rule: it does what the rule says.",
        ..NodeSpec::skill(name)
    };
    Box::leak(Box::new(spec))
}

/// The double of one node.
pub(crate) struct MockSkill {
    rule: Arc<MockRule>,
    /// The index of the next status to answer.
    next: usize,
}

impl MockSkill {
    fn answer(&mut self, inputs: String, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        if let Some(fault) = &self.rule.fault {
            ctx.messages.push(EventKind::Mock(MockCall::Fault(fault.clone())));
            return Err(SkillError::new(fault.clone()));
        }
        let statuses = &self.rule.statuses;
        let status = match (statuses.get(self.next), self.rule.then) {
            (Some(status), _) => *status,
            (None, Then::Cycle) => {
                self.next = 0;
                statuses.first().copied().unwrap_or(Status::Success)
            }
            (None, Then::Last) => statuses.last().copied().unwrap_or(Status::Success),
        };
        self.next += 1;
        ctx.messages.push(EventKind::Mock(MockCall::Tick(status, inputs)));
        if status == Status::Success && !self.rule.writes.is_empty() {
            let map: rhai::Map = self.rule.writes.iter().map(|(k, v)| (k.as_str().into(), dynamic_of(v))).collect();
            ctx.set_output(Dynamic::from_map(map));
        }
        Ok(status)
    }
}

impl Skill for MockSkill {
    fn on_start(&mut self, inputs: &Inputs, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        if self.rule.restart {
            self.next = 0;
        }
        // what the node was called with, so a test can check it
        let shown: Vec<String> = inputs
            .spec
            .inputs
            .iter()
            .zip(inputs.values)
            .filter(|(_, value)| !value.is_unit())
            .map(|(port, value)| format!("{}: {}", port.name, crate::trace::show_value(value)))
            .collect();
        self.answer(shown.join(", "), ctx)
    }

    fn on_running(&mut self, ctx: &mut SkillContext) -> Result<Status, SkillError> {
        self.answer(String::new(), ctx)
    }

    fn on_halted(&mut self, ctx: &mut SkillContext) {
        ctx.messages.push(EventKind::Mock(MockCall::Halt));
    }
}

/// A JSON value as the blackboard holds it (`null` as `()`).
pub fn dynamic_of(value: &serde_json::Value) -> Dynamic {
    use serde_json::Value;
    match value {
        Value::Null => Dynamic::UNIT,
        Value::Bool(b) => Dynamic::from_bool(*b),
        Value::Number(n) => match n.as_i64() {
            Some(i) => Dynamic::from_int(i),
            None => Dynamic::from_float(n.as_f64().unwrap_or(0.0)),
        },
        Value::String(s) => Dynamic::from(s.clone()),
        Value::Array(items) => Dynamic::from_array(items.iter().map(dynamic_of).collect()),
        Value::Object(map) => Dynamic::from_map(map.iter().map(|(k, v)| (k.as_str().into(), dynamic_of(v))).collect()),
    }
}

/// `*` matches any run of characters (`/` too), `?` one character; the rest is literal.
pub fn glob_matches(glob: &str, text: &str) -> bool {
    let (glob, text): (Vec<char>, Vec<char>) = (glob.chars().collect(), text.chars().collect());
    // the classic two-pointer match with one backtrack point for the last `*`
    let (mut g, mut t) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while t < text.len() {
        match glob.get(g) {
            Some('*') => {
                star = Some((g, t));
                g += 1;
            }
            Some(&c) if c == '?' || c == text[t] => {
                g += 1;
                t += 1;
            }
            Some(_) | None => match star {
                Some((sg, st)) => {
                    g = sg + 1;
                    t = st + 1;
                    star = Some((sg, st + 1));
                }
                None => return false,
            },
        }
    }
    glob[g..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs_match_paths() {
        assert!(glob_matches("main/serve/*", "main/serve/detect_face"));
        assert!(glob_matches("main/serve/*", "main/serve/fallback/detect_face"));
        assert!(!glob_matches("main/serve/*", "main/greet/detect_face"));
        assert!(glob_matches("*/detect_face", "main/serve/detect_face"));
        assert!(glob_matches("main/?erve/say", "main/serve/say"));
        assert!(glob_matches("main", "main"));
        assert!(!glob_matches("main", "main/say"));
        assert!(glob_matches("*", ""));
    }
}
