//! Reads a mock rules file (YAML) into `runtime::mock` rules, every mistake located.
//!
//! ```yaml
//! - skill: detect_face                 # every node calling detect_face
//!   statuses: [RUNNING, SUCCESS]       # one per tick, in order
//!   writes: {present: true, known: true, name: Alice}   # the output on SUCCESS
//! - path: "main/serve/*"               # or: the skill nodes whose path fits the glob
//!   statuses: [FAILURE]
//!   then: cycle                        # after the list: `last` (the default) or `cycle`
//!   restart: true                      # a fresh activation starts the list again
//! - skill: open_gripper                # a name nothing declares: declared for the run
//!   fault: "the gripper is jammed"     # every tick is this skill error
//! - tree: tour                         # every call of the tree `tour`, replaced whole
//!   statuses: [RUNNING, SUCCESS]
//! ```
//!
//! The file is a list of rules; the first rule that matches a node wins. Mistakes are
//! reported all at once as `file:line:col: message`, with a hint where one helps.

use std::path::Path;

use runtime::mock::{Matcher, MockRule, Then};
use runtime::Status;
use serde::Deserialize;
use sim::load::locate::{locate_all, Aim, FieldPath};

/// The largest rules file read: rules are a few lines each.
const MAX_BYTES: u64 = 1024 * 1024;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RuleFile {
    skill: Option<String>,
    path: Option<String>,
    tree: Option<String>,
    statuses: Option<Vec<String>>,
    then: Option<String>,
    restart: Option<bool>,
    writes: Option<serde_yaml::Mapping>,
    fault: Option<String>,
}

/// Why a rules file gives no rules.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MockRulesError {
    #[error("cannot read `{path}`: {why}")]
    Unreadable { path: String, why: String },
    #[error("`{path}` is {size} bytes; a rules file is at most {MAX_BYTES}")]
    TooLarge { path: String, size: u64 },
    #[error("`{path}` is not UTF-8 text")]
    NotText { path: String },
    /// Every mistake in the file, in the order of the file.
    #[error("{}", render(.path, .problems))]
    Mistakes { path: String, problems: Vec<Mistake> },
}

impl MockRulesError {
    /// The report for stderr.
    pub fn render(&self) -> String {
        match self {
            MockRulesError::Mistakes { .. } => self.to_string(),
            MockRulesError::Unreadable { .. } | MockRulesError::TooLarge { .. } | MockRulesError::NotText { .. } => {
                crate::error_report::error_report(self, None)
            }
        }
    }
}

/// One mistake in a rules file, at its place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mistake {
    pub line: usize,
    pub column: usize,
    pub message: String,
    pub hint: Option<String>,
}

/// The rules in the file at `path`, or every problem in it.
pub fn load(path: &Path) -> Result<Vec<MockRule>, MockRulesError> {
    let shown = crate::output::shown(path);
    let unreadable = |e: std::io::Error| MockRulesError::Unreadable {
        path: shown.clone(),
        why: crate::fs_loader::describe_io_error(&e),
    };
    let size = std::fs::metadata(path).map_err(unreadable)?.len();
    if size > MAX_BYTES {
        return Err(MockRulesError::TooLarge { path: shown, size });
    }
    let bytes = std::fs::read(path).map_err(unreadable)?;
    let text = String::from_utf8(bytes).map_err(|_| MockRulesError::NotText { path: shown.clone() })?;
    parse(&text, &shown)
}

/// One problem: where (a field path, or a line and column serde gave) and what.
struct Problem {
    at: Place,
    message: String,
    hint: Option<String>,
}

enum Place {
    Field(FieldPath, Aim),
    Mark(usize, usize),
}

/// The rules in `text`, shown as `shown` in messages.
pub fn parse(text: &str, shown: &str) -> Result<Vec<MockRule>, MockRulesError> {
    let files: Vec<RuleFile> = match serde_yaml::from_str::<Option<Vec<RuleFile>>>(text) {
        Ok(Some(files)) => files,
        Ok(None) => Vec::new(),
        Err(err) => {
            let (line, column) = err.location().map_or((1, 1), |l| (l.line(), l.column()));
            let message = err.to_string();
            let message = message.split(" at line ").next().unwrap_or(&message).to_owned();
            // serde_yaml starts with the path of the value (`.[0]: …`); the line says where
            let message = match message.split_once(": ") {
                Some((head, rest)) if head.starts_with(['.', '[']) && !head.contains(' ') => rest.to_owned(),
                Some(_) | None => message,
            };
            let hint = if message.contains("invalid type") && line == 1 {
                Some(
                    "the file is a list of rules: `- skill: NAME` or `- path: GLOB`, then `statuses: [...]`".to_owned(),
                )
            } else {
                None
            };
            let problem = Problem { at: Place::Mark(line, column), message, hint };
            return Err(mistakes(text, shown, &[problem]));
        }
    };
    let mut rules = Vec::new();
    let mut problems = Vec::new();
    for (i, file) in files.into_iter().enumerate() {
        let at = FieldPath::root().index(i);
        let problem = |path: FieldPath, aim: Aim, message: String, hint: Option<&str>| Problem {
            at: Place::Field(path, aim),
            message,
            hint: hint.map(str::to_owned),
        };
        let given = [file.skill.is_some(), file.path.is_some(), file.tree.is_some()].iter().filter(|g| **g).count();
        let matcher = match (file.skill, file.path, file.tree) {
            _ if given > 1 => {
                problems.push(problem(
                    at.clone(),
                    Aim::Value,
                    "a rule matches by one of `skill`, `path` or `tree`, not several".to_owned(),
                    None,
                ));
                None
            }
            (Some(skill), _, _) if is_identifier(&skill) => Some(Matcher::Skill(skill)),
            (Some(skill), _, _) => {
                problems.push(problem(
                    at.key("skill"),
                    Aim::Value,
                    format!("`{skill}` is not a skill name"),
                    Some("a letter or `_`, then letters, digits and `_`; to match paths, use `path:`"),
                ));
                None
            }
            (_, Some(glob), _) if !glob.trim().is_empty() => Some(Matcher::Path(glob)),
            (_, Some(_), _) => {
                problems.push(problem(at.key("path"), Aim::Value, "the path glob is empty".to_owned(), None));
                None
            }
            (_, _, Some(tree)) if is_identifier(&tree) => Some(Matcher::Tree(tree)),
            (_, _, Some(tree)) => {
                problems.push(problem(
                    at.key("tree"),
                    Aim::Value,
                    format!("`{tree}` is not a tree name"),
                    Some("a letter or `_`, then letters, digits and `_`"),
                ));
                None
            }
            (None, None, None) => {
                problems.push(problem(
                    at.clone(),
                    Aim::Value,
                    "the rule matches nothing: it has no `skill`, `path` or `tree`".to_owned(),
                    Some("`skill: detect_face`, `path: \"main/serve/*\"`, or `tree: tour`"),
                ));
                None
            }
        };
        let mut statuses = Vec::new();
        match (&file.statuses, &file.fault) {
            (Some(_), Some(_)) => problems.push(problem(
                at.key("fault"),
                Aim::Key,
                "a rule with `fault` answers no statuses: every tick is the fault".to_owned(),
                Some("keep `statuses` or `fault`"),
            )),
            (Some(list), None) if list.is_empty() => problems.push(problem(
                at.key("statuses"),
                Aim::Value,
                "`statuses` is empty".to_owned(),
                Some("one status per tick: `[RUNNING, SUCCESS]`"),
            )),
            (Some(list), None) => {
                for (j, name) in list.iter().enumerate() {
                    match name.to_ascii_uppercase().as_str() {
                        "RUNNING" => statuses.push(Status::Running),
                        "SUCCESS" => statuses.push(Status::Success),
                        "FAILURE" => statuses.push(Status::Failure),
                        _ => problems.push(problem(
                            at.key("statuses").index(j),
                            Aim::Value,
                            format!("`{name}` is not a status a skill answers"),
                            Some("RUNNING, SUCCESS or FAILURE"),
                        )),
                    }
                }
            }
            (None, _) => statuses.push(Status::Success),
        }
        let then = match file.then.as_deref() {
            None | Some("last") => Then::Last,
            Some("cycle") => Then::Cycle,
            Some(other) => {
                problems.push(problem(
                    at.key("then"),
                    Aim::Value,
                    format!("`then: {other}` is neither `last` nor `cycle`"),
                    Some("`last` keeps answering the last status; `cycle` starts the list over"),
                ));
                Then::Last
            }
        };
        let mut writes = Vec::new();
        for (key, value) in file.writes.iter().flatten() {
            let name = key.as_str().map(str::to_owned);
            match (name, dynamic_of(value)) {
                (Some(name), Ok(value)) => writes.push((name, value)),
                (None, _) => problems.push(problem(
                    at.key("writes"),
                    Aim::Value,
                    "a key of `writes` is not a name".to_owned(),
                    None,
                )),
                (Some(name), Err(why)) => {
                    problems.push(problem(at.key("writes"), Aim::Value, format!("`{name}`: {why}"), None));
                }
            }
        }
        if let Some(matcher) = matcher {
            rules.push(MockRule {
                matcher,
                statuses,
                then,
                restart: file.restart.unwrap_or(false),
                writes,
                fault: file.fault,
            });
        }
    }
    if problems.is_empty() {
        Ok(rules)
    } else {
        Err(mistakes(text, shown, &problems))
    }
}

/// A YAML value as a rule keeps it.
fn dynamic_of(value: &serde_yaml::Value) -> Result<serde_json::Value, String> {
    use serde_json::Value as Json;
    use serde_yaml::Value;
    Ok(match value {
        Value::Bool(b) => Json::Bool(*b),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => Json::from(i),
            (None, Some(f)) => {
                serde_json::Number::from_f64(f).map(Json::Number).ok_or_else(|| "a number must be finite".to_owned())?
            }
            (None, None) => return Err("a number must be finite".to_owned()),
        },
        Value::String(s) => Json::String(s.clone()),
        Value::Sequence(items) => Json::Array(items.iter().map(dynamic_of).collect::<Result<_, _>>()?),
        Value::Mapping(map) => {
            let mut out = serde_json::Map::new();
            for (key, item) in map {
                let key = key.as_str().ok_or_else(|| "a map key must be text".to_owned())?;
                out.insert(key.to_owned(), dynamic_of(item)?);
            }
            Json::Object(out)
        }
        Value::Tagged(tagged) => dynamic_of(&tagged.value)?,
        Value::Null => return Err("a value cannot be empty (null)".to_owned()),
    })
}

fn is_identifier(text: &str) -> bool {
    let mut chars = text.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The problems of `text` at their lines and columns.
fn mistakes(text: &str, shown: &str, problems: &[Problem]) -> MockRulesError {
    let fields: Vec<(&FieldPath, Aim)> = problems
        .iter()
        .filter_map(|p| match &p.at {
            Place::Field(path, aim) => Some((path, *aim)),
            Place::Mark(..) => None,
        })
        .collect();
    let mut marks = locate_all(text, &fields).into_iter();
    let problems = problems
        .iter()
        .map(|problem| {
            let (line, column) = match &problem.at {
                Place::Mark(line, column) => (*line, *column),
                Place::Field(..) => marks.next().flatten().unwrap_or((1, 1)),
            };
            Mistake { line, column, message: problem.message.clone(), hint: problem.hint.clone() }
        })
        .collect();
    MockRulesError::Mistakes { path: shown.to_owned(), problems }
}

/// `error: file:line:col: message`, then `  = hint: …`, one mistake after another.
fn render(path: &str, mistakes: &[Mistake]) -> String {
    let mut out = String::new();
    for mistake in mistakes {
        out.push_str(&format!("error: {path}:{}:{}: {}\n", mistake.line, mistake.column, mistake.message));
        if let Some(hint) = &mistake.hint {
            out.push_str(&format!("  = hint: {hint}\n"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rules_file_reads_into_rules() {
        let text = "- skill: detect_face\n  statuses: [running, SUCCESS]\n  writes: {name: Alice, known: true, n: 2}\n- path: \"main/*\"\n  statuses: [FAILURE]\n  then: cycle\n  restart: true\n- skill: open_gripper\n  fault: jammed\n";
        let rules = parse(text, "r.yaml").expect("reads");
        assert_eq!(rules.len(), 3);
        assert_eq!(rules[0].matcher, Matcher::Skill("detect_face".into()));
        assert_eq!(rules[0].statuses, [Status::Running, Status::Success]);
        assert_eq!(rules[0].writes.len(), 3);
        assert_eq!((rules[1].then, rules[1].restart), (Then::Cycle, true));
        assert_eq!(rules[2].fault.as_deref(), Some("jammed"));
        assert_eq!(parse("", "r.yaml").map(|r| r.len()), Ok(0));
    }

    #[test]
    fn no_text_panics_the_reader() {
        const TOKENS: [&str; 24] = [
            "- ",
            "skill: ",
            "path: ",
            "statuses: ",
            "[",
            "]",
            "{",
            "}",
            ", ",
            "RUNNING",
            "x",
            "\n",
            "  ",
            "writes: ",
            "a: 1",
            "fault: ",
            "then: ",
            "cycle",
            "restart: ",
            "true",
            "\"",
            "'",
            ": ",
            "~",
        ];
        let mut rng = <rand_pcg::Pcg64Mcg as rand::SeedableRng>::seed_from_u64(17);
        for _ in 0..3000 {
            let mut text = String::new();
            for _ in 0..rand::RngExt::random_range(&mut rng, 0..24) {
                text.push_str(TOKENS[rand::RngExt::random_range(&mut rng, 0..TOKENS.len())]);
            }
            match parse(&text, "r.yaml") {
                Ok(_) => {}
                Err(err) => assert!(err.render().starts_with("error: r.yaml:"), "{text:?}: {err}"),
            }
        }
    }

    #[test]
    fn every_mistake_is_located() {
        let text = "- skill: detect_face\n  statuses: [RUNNING, DONE]\n- path: \"x\"\n  skill: y\n- statuses: [SUCCESS]\n- skill: z\n  then: forever\n";
        let report = parse(text, "r.yaml").err().map(|err| err.render()).unwrap_or_default();
        assert!(report.contains("r.yaml:2:23: `DONE` is not a status a skill answers"), "{report}");
        assert!(
            report.contains("r.yaml:3:3: a rule matches by one of `skill`, `path` or `tree`, not several"),
            "{report}"
        );
        assert!(report.contains("r.yaml:5:3: the rule matches nothing"), "{report}");
        assert!(report.contains("r.yaml:7:9: `then: forever`"), "{report}");
        let report =
            parse("- skill: a\n  statuss: [SUCCESS]\n", "r.yaml").err().map(|err| err.render()).unwrap_or_default();
        assert!(report.contains("r.yaml:2:3: unknown field `statuss`"), "{report}");
        let report = parse("skill: a\n", "r.yaml").err().map(|err| err.render()).unwrap_or_default();
        assert!(report.contains("the file is a list of rules"), "{report}");
        let report = parse("- tree: \"my tour\"\n", "r.yaml").err().map(|err| err.render()).unwrap_or_default();
        assert!(report.contains("r.yaml:1:9: `my tour` is not a tree name"), "{report}");
    }

    #[test]
    fn a_tree_rule_replaces_the_calls_of_a_tree() {
        let rules = parse("- tree: tour\n  statuses: [RUNNING, FAILURE]\n", "r.yaml").expect("parses");
        assert_eq!(rules[0].matcher, Matcher::Tree("tour".into()));
        assert_eq!(rules[0].statuses, vec![Status::Running, Status::Failure]);
    }
}
