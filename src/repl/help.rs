//! `:help`: the commands, and node kinds and skills from their specs.

use lang::catalog::{Catalog as _, NodeCategory};
use runtime::Registry;

/// One REPL command.
pub struct CommandHelp {
    pub name: &'static str,
    pub usage: &'static str,
    pub summary: &'static str,
}

/// Every command, in the order `:help` lists them.
pub const COMMANDS: &[CommandHelp] = &[
    CommandHelp { name: "load", usage: ":load FILE.tree", summary: "load a file's trees (checked first)" },
    CommandHelp { name: "reload", usage: ":reload", summary: "read the loaded files again; the world stays as it is" },
    CommandHelp {
        name: "run",
        usage: ":run [TREE]",
        summary: "start TREE (default: go on with the running tree, else `main`) and tick it until it finishes",
    },
    CommandHelp { name: "tick", usage: ":tick [N]", summary: "tick the active tree N times (default 1)" },
    CommandHelp { name: "until", usage: ":until 5s", summary: "tick for this much simulated time" },
    CommandHelp { name: "step", usage: ":step", summary: "one tick, then the tree with each node's status" },
    CommandHelp { name: "tree", usage: ":tree", summary: "the active tree with each node's status" },
    CommandHelp { name: "bb", usage: ":bb", summary: "the blackboard: the names bound, `global`, the session's names" },
    CommandHelp {
        name: "set",
        usage: ":set name = expr",
        summary: "give a name a value; typed nodes and expressions see it",
    },
    CommandHelp { name: "say", usage: ":say TEXT", summary: "the person nearest the robot says TEXT" },
    CommandHelp { name: "world", usage: ":world", summary: "the world from above, in characters" },
    CommandHelp {
        name: "people",
        usage: ":people",
        summary: "who is in the world, where, and what they do (the truth)",
    },
    CommandHelp { name: "tracks", usage: ":tracks", summary: "the people the robot tracks, as its skills see them" },
    CommandHelp { name: "trace", usage: ":trace [N]", summary: "the last N lines of the trace (default 20)" },
    CommandHelp { name: "halt", usage: ":halt", summary: "halt the active tree (and what the robot is doing)" },
    CommandHelp {
        name: "reset",
        usage: ":reset",
        summary: "the world back to its start, no active tree, no names, the clock at 0",
    },
    CommandHelp { name: "seed", usage: ":seed N", summary: "reset with the world's seed N" },
    CommandHelp { name: "check", usage: ":check", summary: "check the loaded files and the trees typed here" },
    CommandHelp { name: "fmt", usage: ":fmt", summary: "the trees and nodes typed here, as a formatted `.tree` file" },
    CommandHelp { name: "help", usage: ":help [TOPIC]", summary: "this list, or a command, node kind or skill" },
    CommandHelp { name: "quit", usage: ":quit", summary: "leave (Ctrl-D too)" },
];

/// `:robot`, which `:help` lists only in a world of several robots (a world of one has
/// nothing to choose).
pub const ROBOT_COMMAND: CommandHelp = CommandHelp {
    name: "robot",
    usage: ":robot [NAME]",
    summary: "the world's robots; with a name, typed nodes drive that one (the others stand idle)",
};

/// `:help` and `:help TOPIC`; `several_robots` lists `:robot` too.
pub fn help(topic: &str, registry: &Registry, several_robots: bool) -> String {
    let topic = topic.trim().trim_start_matches(':');
    if topic.is_empty() {
        return overview(registry, several_robots);
    }
    if let Some(command) = COMMANDS.iter().chain([&ROBOT_COMMAND]).find(|c| c.name == topic) {
        return format!("{}\n  {}\n", command.usage, command.summary);
    }
    if let Some(spec) = registry.lookup(topic) {
        let mut text = format!("{}  ({})\n", spec.signature(), category(spec.category));
        for line in spec.description.lines() {
            text.push_str(&format!("  {line}\n"));
        }
        for (name, ty, about) in spec.output_fields {
            text.push_str(&format!("    .{name}: {}  {about}\n", ty.name()));
        }
        if !spec.example.is_empty() {
            text.push_str(&format!("example:\n  {}\n", spec.example));
        }
        return text;
    }
    let names = COMMANDS.iter().map(|c| c.name).chain(registry.names());
    let hint = match lang::diag::did_you_mean(topic, names) {
        Some(near) => format!("did you mean `{near}`?"),
        None => "`:help` lists the commands and node kinds".to_owned(),
    };
    format!("error: no help on `{topic}`\n  = hint: {hint}\n")
}

fn overview(registry: &Registry, several_robots: bool) -> String {
    let mut text = String::from(
        "Type a node to check it, make it the active tree and tick it once:\n  sequence { say(text: \"Hello!\")  navigate(to: \"cafe\") }\n\
         Type an expression to see its value: `1 + 2`, `face.name`. Type `tree name { … }` to define a tree.\n\
         A line with an open `{` goes on to the next. Ctrl-C halts what runs, Ctrl-D leaves.\n\ncommands:\n",
    );
    for command in COMMANDS.iter().chain(several_robots.then_some(&ROBOT_COMMAND)) {
        text.push_str(&format!("  {:<18} {}\n", command.usage, command.summary));
    }
    for (category_name, kind) in [
        ("composites", NodeCategory::Composite),
        ("decorators", NodeCategory::Decorator),
        ("leaves", NodeCategory::Leaf),
        ("skills", NodeCategory::Skill),
    ] {
        let mut names: Vec<&str> =
            registry.names().into_iter().filter(|n| registry.lookup(n).is_some_and(|s| s.category == kind)).collect();
        names.sort_unstable();
        text.push_str(&format!("\n{category_name}: {}\n", names.join(", ")));
    }
    text.push_str("\n`:help NAME` shows one, with an example.\n");
    text
}

fn category(category: NodeCategory) -> &'static str {
    match category {
        NodeCategory::Composite => "composite",
        NodeCategory::Decorator => "decorator",
        NodeCategory::Leaf => "leaf",
        NodeCategory::Skill => "skill",
    }
}
