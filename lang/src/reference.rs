//! The node and skill reference as Markdown, written from the specs: `arbor docs` saves
//! it as `docs/REFERENCE.md`, and `arbor docs --check` compares the committed file with
//! it, so that what a node does is written once, in its spec.

use std::fmt::Write as _;

use crate::catalog::{nodes, NodeCategory, NodeSpec, PortType};

/// The reference of the node kinds of [`nodes::ALL`] and of `skills`, in that order.
pub fn markdown(skills: &[&NodeSpec]) -> String {
    let mut out = String::new();
    out.push_str("# Reference: node kinds and skills\n\n");
    out.push_str(
        "<!-- Written by `arbor docs` from the specs in `lang/src/catalog/nodes.rs` and beside each skill in\n\
         `skills/src/`; edit those, then run `arbor docs`. `arbor docs --check` fails when this file differs. -->\n\n",
    );
    out.push_str(
        "What every built-in node kind and skill takes, binds and does, as its spec declares it. The\n\
         language around them is in [LANGUAGE.md](LANGUAGE.md). *Ports* are the arguments: a port\n\
         without a default must be given; *positional* marks the port a single unnamed argument fills;\n\
         a range is checked by `arbor check` for literals and when the node runs for computed values.\n\n",
    );
    out.push_str("## Node kinds\n\n");
    for (category, title) in [
        (NodeCategory::Composite, "Composites (one or more children)"),
        (NodeCategory::Decorator, "Decorators (exactly one child)"),
        (NodeCategory::Leaf, "Leaves (no children)"),
    ] {
        let _ = writeln!(out, "### {title}\n");
        for spec in nodes::ALL.iter().filter(|spec| spec.category == category) {
            entry(&mut out, spec);
        }
    }
    out.push_str("## Skills\n\n");
    out.push_str(
        "Skills act through the robot and may run for many ticks; a halted skill stops what it was\n\
         doing. No face, no answer, no path: FAILURE; a fault (a missing model file, a corrupt face\n\
         database) is an error. `-> name` binds the output when the skill succeeds.\n\n",
    );
    for spec in skills {
        entry(&mut out, spec);
    }
    records(&mut out, skills);
    out
}

/// One node kind or skill: signature, what it does, ports, output, example.
fn entry(out: &mut String, spec: &NodeSpec) {
    let _ = writeln!(out, "#### `{}`\n", spec.name);
    let _ = writeln!(out, "```text\n{}\n```\n", spec.signature());
    let mut lines = spec.description.lines();
    if let Some(summary) = lines.next() {
        let _ = writeln!(out, "{summary}\n");
    }
    let mut outcomes = false;
    for line in lines {
        let _ = writeln!(out, "{}", line.trim_start());
        outcomes = true;
    }
    if outcomes {
        out.push('\n');
    }
    if !spec.peer.is_empty() {
        let _ = writeln!(out, "Its peer in BehaviorTree.CPP (or Nav2): `{}`.\n", spec.peer);
    }
    if !spec.inputs.is_empty() {
        out.push_str("| port | type | default | range | meaning |\n|---|---|---|---|---|\n");
        for port in spec.inputs {
            let positional = if spec.positional == Some(port.name) { " (positional)" } else { "" };
            let default = port.default.map_or("required".to_owned(), |d| format!("`{d}`"));
            let range = port.range().map_or("—".to_owned(), |range| range.describe());
            let _ = writeln!(
                out,
                "| `{}`{positional} | {} | {default} | {range} | {} |",
                port.name,
                port.ty.name(),
                cell(port.description)
            );
        }
        out.push('\n');
    }
    if let Some(output) = spec.output {
        let binds = if spec.output_fields.is_empty() {
            format!("a {}", output.name())
        } else {
            format!("a `{}` record (see [Records](#records))", output.name())
        };
        let _ = writeln!(out, "`-> name` binds {binds}.\n");
    }
    let _ = writeln!(out, "Example: `{}`\n", spec.example);
}

/// The fields of every record the skills bind, once per record type.
fn records(out: &mut String, skills: &[&NodeSpec]) {
    out.push_str("## Records\n\n");
    out.push_str(
        "The fields of what skills bind; `arbor check` reports a field that does not exist\n\
         (`unknown-field`). A record is a snapshot of the moment it was bound.\n\n",
    );
    let mut seen: Vec<PortType> = Vec::new();
    for spec in skills {
        let Some(ty) = spec.output else { continue };
        if spec.output_fields.is_empty() || seen.contains(&ty) {
            continue;
        }
        seen.push(ty);
        let bound_by: Vec<String> =
            skills.iter().filter(|other| other.output == Some(ty)).map(|other| format!("`{}`", other.name)).collect();
        let _ = writeln!(out, "### `{}`\n", ty.name());
        let _ = writeln!(out, "Bound by {}.\n", bound_by.join(", "));
        out.push_str("| field | type | meaning |\n|---|---|---|\n");
        for (name, field_ty, description) in spec.output_fields {
            let _ = writeln!(out, "| `{name}` | {} | {} |", field_ty.name(), cell(description));
        }
        out.push('\n');
    }
}

/// Text that stays inside one table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::fixture;

    #[test]
    fn every_node_kind_and_skill_has_an_entry_and_every_record_its_fields() {
        let text = markdown(fixture::SKILLS);
        for spec in nodes::ALL.iter().chain(fixture::SKILLS) {
            assert!(text.contains(&format!("#### `{}`\n", spec.name)), "{}", spec.name);
            assert!(text.contains(spec.example), "{}", spec.name);
        }
        assert!(text.contains("### `face`\n"));
        assert!(text.contains("Its peer in BehaviorTree.CPP (or Nav2): `RetryUntilSuccessful`."));
        assert_eq!(text, markdown(fixture::SKILLS), "the same specs give the same text");
    }
}
