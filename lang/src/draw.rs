//! Pictures of trees for `arbor tree`: a `tree(1)`-style outline, Graphviz dot, or
//! a Mermaid flowchart.
//!
//! Each tree is first turned into an outline of `Vertex`es, one line of text per node
//! (printed by [`crate::fmt`], so values look as they do in source), and the
//! outline is then drawn in the chosen style. Special forms get helper vertices:
//! an `if` has `then`, `else if …` and `else` children, a `while` with an `else`
//! has `body` and `else`, and a switch has one child per arm, labelled with its
//! patterns.

use crate::ast::{Block, File, Node, NodeKind, TreeDef};
use crate::fmt;

/// How [`draw_file`] draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DrawStyle {
    /// Box-drawing lines, like `tree(1)`.
    Unicode,
    /// One Graphviz `digraph` per tree.
    Dot,
    /// One Mermaid `flowchart TD` holding every tree.
    Mermaid,
}

/// Draws every tree of `file`, in the order written.
pub fn draw_file(file: &File, style: DrawStyle) -> String {
    let outlines: Vec<Vertex> = file.trees.iter().map(tree_vertex).collect();
    match style {
        DrawStyle::Unicode => unicode(&outlines),
        DrawStyle::Dot => dot(file, &outlines),
        DrawStyle::Mermaid => mermaid(&outlines),
    }
}

/// One line of the outline and what hangs below it.
#[derive(Debug, Clone, PartialEq)]
struct Vertex {
    label: String,
    children: Vec<Vertex>,
}

impl Vertex {
    /// A vertex with no children.
    fn leaf(label: String) -> Vertex {
        Vertex { label, children: Vec::new() }
    }

    /// A helper vertex (`then`, `else`, an arm) over the nodes of a block.
    fn branch(label: impl Into<String>, block: &Block) -> Vertex {
        Vertex { label: label.into(), children: nodes(block) }
    }
}

/// The root of a tree: its name and parameters, over its body.
fn tree_vertex(tree: &TreeDef) -> Vertex {
    Vertex::branch(one_line(&fmt::tree_head(tree)), &tree.body)
}

/// The vertices of a block's nodes.
fn nodes(block: &Block) -> Vec<Vertex> {
    block.nodes.iter().map(node_vertex).collect()
}

/// A node as one line: `say(text: "hi") -> done`, `check risk > 0.6`, `do { x += 1; … }`.
fn node_vertex(node: &Node) -> Vertex {
    match &node.kind {
        NodeKind::Call(call) => {
            let mut label = one_line(&fmt::call_head(call));
            if let Some(output) = &call.output {
                label.push_str(" -> ");
                label.push_str(&output.name);
            }
            let children = call.children.as_ref().map(nodes).unwrap_or_default();
            Vertex { label, children }
        }
        NodeKind::Check(expr) => Vertex::leaf(format!("check {}", one_line(&expr.text))),
        NodeKind::Do(expr) => Vertex::leaf(script_label(&expr.text)),
        NodeKind::If(if_node) => {
            // An `else if` chain hangs flat below the first `if`, however long it is.
            let mut children = vec![Vertex::branch("then", &if_node.then)];
            let mut otherwise = if_node.otherwise.as_ref();
            while let Some(block) = otherwise {
                match block.nodes.as_slice() {
                    [Node { kind: NodeKind::If(chained), .. }] => {
                        let label = format!("else if {}", one_line(&chained.cond.text));
                        children.push(Vertex::branch(label, &chained.then));
                        otherwise = chained.otherwise.as_ref();
                    }
                    _ => {
                        children.push(Vertex::branch("else", block));
                        otherwise = None;
                    }
                }
            }
            Vertex { label: format!("if {}", one_line(&if_node.cond.text)), children }
        }
        NodeKind::While(while_node) => {
            let label = format!("while {}", one_line(&while_node.cond.text));
            let children = match &while_node.otherwise {
                None => nodes(&while_node.body),
                Some(otherwise) => vec![Vertex::branch("body", &while_node.body), Vertex::branch("else", otherwise)],
            };
            Vertex { label, children }
        }
        NodeKind::Switch(switch) => {
            let children = switch
                .arms
                .iter()
                .map(|arm| Vertex::branch(format!("{} =>", fmt::patterns_text(&arm.patterns)), &arm.body))
                .collect();
            Vertex { label: format!("switch {}", one_line(&switch.subject.text)), children }
        }
        NodeKind::For(for_node) => {
            Vertex::branch(format!("for {} in {}", for_node.var.name, one_line(&for_node.iter.text)), &for_node.body)
        }
    }
}

/// `do { first line }`, with ` …` when the script goes on.
fn script_label(text: &str) -> String {
    let mut lines = text.lines().map(str::trim).filter(|line| !line.is_empty());
    match (lines.next(), lines.next()) {
        (None, _) => "do {}".to_owned(),
        (Some(first), None) => format!("do {{ {first} }}"),
        (Some(first), Some(_)) => format!("do {{ {first} … }}"),
    }
}

/// Text that spans lines (an expression, or a call with one in its arguments), on one line.
fn one_line(text: &str) -> String {
    text.lines().map(str::trim).filter(|line| !line.is_empty()).collect::<Vec<_>>().join(" ")
}

/// `main`, then `├─ `/`└─ ` lines; trees are separated by a blank line.
fn unicode(outlines: &[Vertex]) -> String {
    let mut out = String::new();
    for (i, root) in outlines.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&root.label);
        out.push('\n');
        unicode_children(&mut out, &root.children, "");
    }
    out
}

/// The children of a vertex, each line after `prefix`.
fn unicode_children(out: &mut String, children: &[Vertex], prefix: &str) {
    for (i, child) in children.iter().enumerate() {
        let last = i + 1 == children.len();
        out.push_str(prefix);
        out.push_str(if last { "└─ " } else { "├─ " });
        out.push_str(&child.label);
        out.push('\n');
        let deeper = format!("{prefix}{}", if last { "   " } else { "│  " });
        unicode_children(out, &child.children, &deeper);
    }
}

/// Graph names that dot reserves, which must be quoted.
const DOT_KEYWORDS: [&str; 6] = ["node", "edge", "graph", "digraph", "subgraph", "strict"];

/// One `digraph name { … }` per tree, nodes `n0`, `n1`, … in pre-order.
fn dot(file: &File, outlines: &[Vertex]) -> String {
    let mut out = String::new();
    for (tree, root) in file.trees.iter().zip(outlines) {
        let name = &tree.name.name;
        if DOT_KEYWORDS.contains(&name.to_ascii_lowercase().as_str()) {
            out.push_str(&format!("digraph \"{name}\" {{\n"));
        } else {
            out.push_str(&format!("digraph {name} {{\n"));
        }
        out.push_str("  node [shape=box, fontname=\"Helvetica\"];\n");
        let mut edges = Vec::new();
        let mut next = 0;
        dot_vertex(&mut out, &mut edges, root, &mut next);
        for (from, to) in edges {
            out.push_str(&format!("  n{from} -> n{to};\n"));
        }
        out.push_str("}\n");
    }
    out
}

/// Declares `vertex` and its descendants, numbering them from `next` in pre-order,
/// and collects the edges.
fn dot_vertex(out: &mut String, edges: &mut Vec<(usize, usize)>, vertex: &Vertex, next: &mut usize) {
    let id = *next;
    *next += 1;
    out.push_str(&format!("  n{id} [label=\"{}\"];\n", dot_escape(&vertex.label)));
    for child in &vertex.children {
        edges.push((id, *next));
        dot_vertex(out, edges, child, next);
    }
}

/// A label inside dot's double quotes: `\` and `"` escaped.
fn dot_escape(label: &str) -> String {
    let mut out = String::with_capacity(label.len());
    for c in label.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '"' => out.push_str("\\\""),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out
}

/// `flowchart TD` with every tree: `n0["main"]`, then `n0 --> n1` edges.
fn mermaid(outlines: &[Vertex]) -> String {
    let mut out = String::from("flowchart TD\n");
    let mut edges = Vec::new();
    let mut next = 0;
    for root in outlines {
        mermaid_vertex(&mut out, &mut edges, root, &mut next);
    }
    for (from, to) in edges {
        out.push_str(&format!("  n{from} --> n{to}\n"));
    }
    out
}

/// Declares `vertex` and its descendants, numbering them from `next` in pre-order,
/// and collects the edges.
fn mermaid_vertex(out: &mut String, edges: &mut Vec<(usize, usize)>, vertex: &Vertex, next: &mut usize) {
    let id = *next;
    *next += 1;
    out.push_str(&format!("  n{id}[\"{}\"]\n", mermaid_escape(&vertex.label)));
    for child in &vertex.children {
        edges.push((id, *next));
        mermaid_vertex(out, edges, child, next);
    }
}

/// A label inside Mermaid's `["…"]`: `"`, `#`, `<` and `>` as entity codes.
fn mermaid_escape(label: &str) -> String {
    let mut out = String::with_capacity(label.len());
    for c in label.chars() {
        match c {
            '#' => out.push_str("#35;"),
            '"' => out.push_str("#quot;"),
            '<' => out.push_str("#lt;"),
            '>' => out.push_str("#gt;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::FileId;

    /// The tree of DESIGN.md §2, cut down.
    const STATION: &str = r#"
tree main {
  reactive_fallback {
    sequence "keep safe" {
      anticipate_contact(horizon: 2s) -> risk
      check risk.max > 0.6
      retract_arm()
    }
    sequence "serve" {
      if battery > 0.2 { say(text: "Hello {face.name ?? "there"}!") } else if charging { wait } else { dock }
      switch intent.label {
        "greeting" => say(text: "hi")
        "tour" | "walk" => { tour(stops: ["ticket office", "cafe"]) wave }
      }
      do {
        count += 1;
        log(count);
      }
    }
  }
}

tree tour(stops: list) {
  for stop in stops { navigate(to: stop) }
  while busy { wait } else { give_up }
}
"#;

    fn draw(style: DrawStyle) -> String {
        let (file, diags) = crate::parse(FileId(0), STATION);
        assert_eq!(diags, []);
        draw_file(&file, style)
    }

    #[test]
    fn draws_unicode() {
        let expected = r#"main
└─ reactive_fallback
   ├─ sequence "keep safe"
   │  ├─ anticipate_contact(horizon: 2s) -> risk
   │  ├─ check risk.max > 0.6
   │  └─ retract_arm()
   └─ sequence "serve"
      ├─ if battery > 0.2
      │  ├─ then
      │  │  └─ say(text: "Hello {face.name ?? "there"}!")
      │  ├─ else if charging
      │  │  └─ wait
      │  └─ else
      │     └─ dock
      ├─ switch intent.label
      │  ├─ "greeting" =>
      │  │  └─ say(text: "hi")
      │  └─ "tour" | "walk" =>
      │     ├─ tour(stops: ["ticket office", "cafe"])
      │     └─ wave
      └─ do { count += 1; … }

tour(stops: list)
├─ for stop in stops
│  └─ navigate(to: stop)
└─ while busy
   ├─ body
   │  └─ wait
   └─ else
      └─ give_up
"#;
        assert_eq!(draw(DrawStyle::Unicode), expected);
    }

    #[test]
    fn draws_dot() {
        let out = draw(DrawStyle::Dot);
        let tour = out.split("digraph tour {\n").nth(1).unwrap_or_default();
        let expected = r#"  node [shape=box, fontname="Helvetica"];
  n0 [label="tour(stops: list)"];
  n1 [label="for stop in stops"];
  n2 [label="navigate(to: stop)"];
  n3 [label="while busy"];
  n4 [label="body"];
  n5 [label="wait"];
  n6 [label="else"];
  n7 [label="give_up"];
  n0 -> n1;
  n1 -> n2;
  n0 -> n3;
  n3 -> n4;
  n4 -> n5;
  n3 -> n6;
  n6 -> n7;
}
"#;
        assert_eq!(tour, expected);
        assert!(out.starts_with("digraph main {\n"));
        let quoted = r#"  n9 [label="say(text: \"Hello {face.name ?? \"there\"}!\")"];"#;
        assert_eq!(out.lines().find(|line| line.starts_with("  n9 ")), Some(quoted));
    }

    #[test]
    fn draws_mermaid() {
        let out = draw(DrawStyle::Mermaid);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.first(), Some(&"flowchart TD"));
        assert_eq!(lines.get(1), Some(&r#"  n0["main"]"#));
        assert_eq!(lines.get(4), Some(&"  n3[\"anticipate_contact(horizon: 2s) -#gt; risk\"]"));
        assert!(lines.contains(&"  n0 --> n1"));
        assert!(lines.contains(&r#"  n9["say(text: #quot;Hello {face.name ?? #quot;there#quot;}!#quot;)"]"#));
        // ids run on across trees
        assert!(lines.contains(&r#"  n21["tour(stops: list)"]"#));
    }

    #[test]
    fn quotes_reserved_dot_names() {
        let (file, _) = crate::parse(FileId(0), "tree node { check a < b }");
        assert_eq!(
            draw_file(&file, DrawStyle::Dot),
            "digraph \"node\" {\n  node [shape=box, fontname=\"Helvetica\"];\n  n0 [label=\"node\"];\n  n1 [label=\"check a < b\"];\n  n0 -> n1;\n}\n"
        );
        assert_eq!(
            draw_file(&file, DrawStyle::Mermaid),
            "flowchart TD\n  n0[\"node\"]\n  n1[\"check a #lt; b\"]\n  n0 --> n1\n"
        );
    }

    #[test]
    fn labels_scripts_and_long_expressions() {
        assert_eq!(script_label(""), "do {}");
        assert_eq!(script_label("x += 1;"), "do { x += 1; }");
        assert_eq!(script_label("\n  a;\n  b;"), "do { a; … }");
        assert_eq!(one_line("a &&\n    b"), "a && b");
    }
}
