//! The canonical formatter: an AST and its source text in, one layout out.
//!
//! Layout: two spaces a level, every node on its own line, one blank line between
//! trees, and at most one blank line kept where the author left some between
//! siblings. Comments are kept, in order: each goes on its own line above the
//! node, item or closing brace that follows it, except a comment written on the
//! same line after a node (or after an opening `{`), which stays there. A comment
//! inside a node's header (in an argument list, say) moves above the node; one
//! inside a tree's header moves to the top of the tree's body, and one between
//! `import` and its path stays there, so that no comment can join or split a
//! `///` or `//!` doc. Items keep the order they were written in
//! ([`File::order`]); expressions and comments are kept verbatim.
//!
//! The result re-parses to the same AST (spans aside) and formatting it again
//! changes nothing. The one deliberate change is the indentation of the lines of a
//! multi-line `do { … }` script, which is re-indented to its new depth (unless it
//! may hold a multi-line rhai string).
//!
//! The value, argument and header printers are public so that `draw`, the XML
//! export and the REPL print values the same way.

use crate::ast::{
    Arg, Block, Call, Comment, Expr, File, If, Import, ItemRef, MapEntry, Node, NodeKind, Param, Pattern, PatternKind,
    StrPart, StringLit, Switch, TreeDef, Value, ValueKind,
};
use crate::diag::{Diagnostic, FileId, Severity};

/// One level of indentation.
const INDENT: &str = "  ";

/// Words the grammar reserves; a map key that is one of them must be quoted.
const KEYWORDS: [&str; 12] =
    ["check", "do", "if", "else", "while", "switch", "for", "in", "tree", "import", "true", "false"];

/// Parses `text` and formats it. A file with any syntax error is never formatted:
/// the diagnostics come back instead.
pub fn format_source(text: &str) -> Result<String, Vec<Diagnostic>> {
    let (file, diags) = crate::parser::parse(FileId(0), text);
    if diags.iter().any(|d| d.severity == Severity::Error) {
        return Err(diags);
    }
    Ok(format_file(&file, text))
}

/// Formats a parsed file. `source` is the text it was parsed from: it is read only
/// to place comments and to see where the author left blank lines. An AST built by
/// hand (all spans zero, no comments) formats with `source` empty.
pub fn format_file(file: &File, source: &str) -> String {
    let mut printer = Printer::new(source, &file.comments);
    printer.file(file);
    printer.finish()
}

/// A value as written in a `.tree` file: `2s`, `"hi {name}"`, `[1, 2]`, `{a: 1}`, `(n + 1)`.
pub fn value_text(value: &Value) -> String {
    let mut out = String::new();
    write_value(&mut out, value);
    out
}

/// Appends [`value_text`] of `value` to `out`.
pub fn write_value(out: &mut String, value: &Value) {
    match &value.kind {
        ValueKind::Int(n) => out.push_str(&n.to_string()),
        // `{:?}` keeps a `.` or an exponent, so the number reads back as a float.
        ValueKind::Float(x) => out.push_str(&format!("{x:?}")),
        ValueKind::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        ValueKind::Str(string) => write_string(out, string),
        ValueKind::List(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_value(out, item);
            }
            out.push(']');
        }
        ValueKind::Map(entries) => {
            out.push('{');
            for (i, entry) in entries.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_entry(out, entry);
            }
            out.push('}');
        }
        // `{}` never uses an exponent, which the number of a quantity cannot have.
        ValueKind::Quantity(x, unit) => {
            out.push_str(&x.to_string());
            out.push_str(unit.suffix());
        }
        ValueKind::Path(parts) => {
            for (i, part) in parts.iter().enumerate() {
                if i > 0 {
                    out.push('.');
                }
                out.push_str(&part.name);
            }
        }
        ValueKind::Expr(expr) => {
            out.push('(');
            out.push_str(&expr.text);
            if ends_in_line_comment(&expr.text) {
                // else the `)` would be read as part of the comment
                out.push('\n');
            }
            out.push(')');
        }
    }
}

/// Whether the last line of rhai text may end in a `// comment`, which would
/// swallow a closing bracket written after it on the same line.
fn ends_in_line_comment(text: &str) -> bool {
    text.rsplit('\n').next().is_some_and(|last| last.contains("//"))
}

/// `key: value` of a map; a key that was quoted, or is not a plain name, is quoted.
fn write_entry(out: &mut String, entry: &MapEntry) {
    if entry.quoted || !is_ident(&entry.key) {
        write_plain_string(out, &entry.key);
    } else {
        out.push_str(&entry.key);
    }
    out.push_str(": ");
    write_value(out, &entry.value);
}

/// Whether `text` can be written as a bare name: `face`, `_tmp`, but not `if`.
fn is_ident(text: &str) -> bool {
    let mut chars = text.chars();
    let starts_well = chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    starts_well && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') && !KEYWORDS.contains(&text)
}

/// A string literal as written: `"Hello {face.name}!\n"`.
pub fn string_text(string: &StringLit) -> String {
    let mut out = String::new();
    write_string(&mut out, string);
    out
}

/// Appends a string literal, re-escaping its text and keeping `{expr}` parts.
fn write_string(out: &mut String, string: &StringLit) {
    out.push('"');
    for part in &string.parts {
        match part {
            StrPart::Text(text) => escape_into(out, text),
            StrPart::Interp(expr) => {
                out.push('{');
                out.push_str(&expr.text);
                out.push('}');
            }
        }
    }
    out.push('"');
}

/// Appends `text` as a string literal with no interpolation (import paths, map keys).
fn write_plain_string(out: &mut String, text: &str) {
    out.push('"');
    escape_into(out, text);
    out.push('"');
}

/// Escapes the text of a string: `\\`, `\"`, `\n`, `\t`, `\r`, `\0`, `\{` (which
/// would open an interpolation) and `\u{…}` for other control characters.
fn escape_into(out: &mut String, text: &str) {
    for c in text.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '"' => out.push_str("\\\""),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            '\0' => out.push_str("\\0"),
            '{' => out.push_str("\\{"),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", u32::from(c))),
            c => out.push(c),
        }
    }
}

/// Arguments without their parentheses: `to: "kiosk", 3`.
pub fn args_text(args: &[Arg]) -> String {
    let mut out = String::new();
    for (i, arg) in args.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        if let Some(name) = &arg.name {
            out.push_str(&name.name);
            out.push_str(": ");
        }
        write_value(&mut out, &arg.value);
    }
    out
}

/// The head of a call, without children or output: `retry(3) "label"`, `succeed`,
/// `detect_face()`. Parentheses appear exactly when the AST has an argument list.
pub fn call_head(call: &Call) -> String {
    let mut out = call.name.name.clone();
    if let Some(args) = &call.args {
        out.push('(');
        out.push_str(&args_text(args));
        out.push(')');
    }
    if let Some(label) = &call.label {
        out.push(' ');
        write_string(&mut out, label);
    }
    out
}

/// A tree's name and parameters: `main`, `tour(stops: list, pause: duration = 2s)`.
pub fn tree_head(tree: &TreeDef) -> String {
    let mut out = tree.name.name.clone();
    if !tree.params.is_empty() {
        out.push('(');
        for (i, param) in tree.params.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            write_param(&mut out, param);
        }
        out.push(')');
    }
    out
}

/// `name: type = default`
fn write_param(out: &mut String, param: &Param) {
    out.push_str(&param.name.name);
    if let Some(ty) = &param.ty {
        out.push_str(": ");
        out.push_str(&ty.name);
    }
    if let Some(default) = &param.default {
        out.push_str(" = ");
        write_value(out, default);
    }
}

/// The patterns of a switch arm: `"a" | "b"`, `_`.
pub fn patterns_text(patterns: &[Pattern]) -> String {
    let mut out = String::new();
    for (i, pattern) in patterns.iter().enumerate() {
        if i > 0 {
            out.push_str(" | ");
        }
        match &pattern.kind {
            PatternKind::Wildcard => out.push('_'),
            PatternKind::Literal(value) => write_value(&mut out, value),
        }
    }
    out
}

/// Writes a file line by line, handing out its comments in order as it goes.
struct Printer<'a> {
    source: &'a str,
    /// Every comment, sorted by place.
    comments: Vec<&'a Comment>,
    /// The first comment not yet written.
    next: usize,
    out: String,
}

impl<'a> Printer<'a> {
    /// A printer over `source` and its comments.
    fn new(source: &'a str, comments: &'a [Comment]) -> Printer<'a> {
        let mut comments: Vec<&Comment> = comments.iter().collect();
        comments.sort_by_key(|c| (c.span.start, c.span.end));
        Printer { source, comments, next: 0, out: String::new() }
    }

    /// The text, ending in exactly one newline (or empty for an empty file).
    fn finish(mut self) -> String {
        let kept = self.out.trim_end_matches(['\n', ' ', '\t']).len();
        self.out.truncate(kept);
        if !self.out.is_empty() {
            self.out.push('\n');
        }
        self.out
    }

    // ---- lines -------------------------------------------------------------

    /// Starts a line at `level`.
    fn indent(&mut self, level: usize) {
        for _ in 0..level {
            self.out.push_str(INDENT);
        }
    }

    /// Ends the line, dropping blanks at its end.
    fn newline(&mut self) {
        let kept = self.out.trim_end_matches([' ', '\t']).len();
        self.out.truncate(kept);
        self.out.push('\n');
    }

    /// Makes the next line follow one blank line (never at the top of the file).
    fn blank_line(&mut self) {
        if !self.out.is_empty() && !self.out.ends_with("\n\n") {
            self.out.push('\n');
        }
    }

    /// Whether the author left a blank line between `from` (the end of the last thing
    /// written) and `to`. Only the blanks right after `from` count, so a comment that
    /// moves out of a header does not bring the header's blank lines along.
    fn blank_between(&self, from: Option<usize>, to: usize) -> bool {
        let Some(gap) = from.and_then(|from| self.source.get(from..to)) else {
            return false;
        };
        let blanks = gap.len() - gap.trim_start_matches(is_blank).len();
        gap.get(..blanks).is_some_and(|b| b.matches('\n').count() >= 2)
    }

    // ---- comments ----------------------------------------------------------

    /// Whether a comment not yet written starts before `pos`.
    fn pending_before(&self, pos: usize) -> bool {
        self.comments.get(self.next).is_some_and(|c| c.span.start < pos)
    }

    /// Whether any comment starts in `from..to`.
    fn comment_within(&self, from: usize, to: usize) -> bool {
        self.comments.iter().any(|c| c.span.start >= from && c.span.start < to)
    }

    /// Writes every pending comment that starts before `pos`, each on its own line at
    /// `level`, keeping one blank line where the author left some. `prev` is the end
    /// of the last thing written at this level.
    fn comments_before(&mut self, pos: usize, level: usize, prev: &mut Option<usize>) {
        while let Some(comment) = self.comments.get(self.next).copied() {
            if comment.span.start >= pos {
                break;
            }
            if self.blank_between(*prev, comment.span.start) {
                self.blank_line();
            }
            self.indent(level);
            self.out.push_str(&comment.text);
            self.newline();
            *prev = Some(comment.span.end);
            self.next += 1;
        }
    }

    /// Writes the comments that follow `end` on the same source line (after blanks or
    /// commas only) at the end of the current line. Returns where they end.
    fn trailing(&mut self, end: usize) -> usize {
        let mut end = end;
        while let Some(comment) = self.comments.get(self.next).copied() {
            let same_line = comment.span.start >= end
                && self
                    .source
                    .get(end..comment.span.start)
                    .is_some_and(|gap| gap.chars().all(|c| matches!(c, ' ' | '\t' | ',')));
            if !same_line {
                break;
            }
            self.out.push(' ');
            self.out.push_str(&comment.text);
            end = comment.span.end;
            self.next += 1;
            if comment.text.starts_with("//") {
                break;
            }
        }
        end
    }

    // ---- where things end --------------------------------------------------

    /// The first place at or after `pos` that is not a blank or a comment.
    fn skip_trivia(&self, pos: usize) -> usize {
        let mut pos = pos;
        loop {
            let Some(rest) = self.source.get(pos..) else {
                return pos;
            };
            pos += rest.len() - rest.trim_start_matches(is_blank).len();
            match self.comments.binary_search_by_key(&pos, |c| c.span.start) {
                Ok(i) => match self.comments.get(i) {
                    Some(comment) if comment.span.end > pos => pos = comment.span.end,
                    Some(_) | None => return pos,
                },
                Err(_) => return pos,
            }
        }
    }

    /// Where a node's text ends. A node's span may run on over the blanks and
    /// comments after it, so this is worked out from its last part. An `else if`
    /// chain is walked in a loop, so a long one cannot overflow the stack.
    fn node_end(&self, node: &Node) -> usize {
        let mut node = node;
        loop {
            match &node.kind {
                NodeKind::Call(call) => return self.call_end(call, node),
                NodeKind::Check(expr) => return expr.span.end,
                NodeKind::Do(_) | NodeKind::Switch(_) | NodeKind::For(_) => return node.span.end,
                NodeKind::If(if_node) => match &if_node.otherwise {
                    None => return if_node.then.span.end,
                    Some(block) => match block.nodes.as_slice() {
                        // written `else if`: the block is the `if` itself
                        [inner] if inner.span.start == block.span.start => node = inner,
                        _ => return block.span.end,
                    },
                },
                NodeKind::While(while_node) => {
                    return match &while_node.otherwise {
                        None => while_node.body.span.end,
                        Some(block) => block.span.end,
                    }
                }
            }
        }
    }

    /// Where a call ends: after its output, children, label or `)`.
    fn call_end(&self, call: &Call, node: &Node) -> usize {
        if let Some(output) = &call.output {
            return output.span.end;
        }
        if let Some(children) = &call.children {
            return children.span.end;
        }
        if let Some(label) = &call.label {
            return label.span.end;
        }
        let Some(args) = &call.args else {
            return call.name.span.end;
        };
        // The `)` has no span of its own: look for it after the last argument.
        let mut pos = args.last().map_or(call.name.span.end, |arg| arg.span.end);
        loop {
            pos = self.skip_trivia(pos);
            match self.source.as_bytes().get(pos) {
                Some(b'(' | b',') => pos += 1,
                Some(b')') => return pos + 1,
                Some(_) | None => return pos.min(node.span.end),
            }
        }
    }

    /// Where a node's header ends: comments before this place move above the node.
    fn header_end(&self, node: &Node) -> usize {
        match &node.kind {
            NodeKind::Call(call) => match &call.children {
                Some(children) => children.span.start,
                None => self.call_end(call, node),
            },
            NodeKind::Check(_) | NodeKind::Do(_) => self.node_end(node),
            NodeKind::If(if_node) => if_node.then.span.start,
            NodeKind::While(while_node) => while_node.body.span.start,
            NodeKind::Switch(switch) => self.switch_open(switch),
            NodeKind::For(for_node) => for_node.body.span.start,
        }
    }

    /// The place of the `{` that opens a switch's arms.
    fn switch_open(&self, switch: &Switch) -> usize {
        let pos = self.skip_trivia(switch.subject.span.end);
        match self.source.as_bytes().get(pos) {
            Some(b'{') => pos,
            Some(_) | None => switch.subject.span.end,
        }
    }

    // ---- items -------------------------------------------------------------

    /// Writes the file: its items in the order written, then the last comments.
    ///
    /// Docs are written from the comments. An AST built by hand has no comments,
    /// so then its `//!` and `///` docs are written from `File::doc` and `TreeDef::doc`.
    fn file(&mut self, file: &File) {
        let docs_from_ast = file.comments.is_empty();
        if docs_from_ast {
            write_doc(&mut self.out, "//!", &file.doc);
            if !file.doc.is_empty() {
                self.blank_line();
            }
        }
        let mut prev = None;
        let mut prev_was_tree = false;
        for (i, item) in item_order(file).iter().enumerate() {
            let is_tree = match item {
                ItemRef::Import(_) => false,
                ItemRef::Tree(_) => true,
            };
            if i > 0 && (is_tree || prev_was_tree) {
                self.blank_line();
            }
            match item {
                ItemRef::Import(index) => {
                    if let Some(import) = file.imports.get(*index) {
                        prev = Some(self.import(import, prev));
                    }
                }
                ItemRef::Tree(index) => {
                    if let Some(tree) = file.trees.get(*index) {
                        if docs_from_ast {
                            write_doc(&mut self.out, "///", &tree.doc);
                        }
                        prev = Some(self.tree(tree, prev));
                    }
                }
            }
            prev_was_tree = is_tree;
        }
        self.comments_before(usize::MAX, 0, &mut prev);
    }

    /// `import "path"`, with the comments before it. Returns where it ends in the source.
    ///
    /// A comment between `import` and the path stays there: moved above the first
    /// import, a `//!` comment would join the file's doc.
    fn import(&mut self, import: &Import, prev: Option<usize>) -> usize {
        let mut prev = prev;
        self.comments_before(import.span.start, 0, &mut prev);
        if self.blank_between(prev, import.span.start) {
            self.blank_line();
        }
        self.out.push_str("import");
        let mut line_start = false;
        while let Some(comment) = self.comments.get(self.next).copied() {
            if comment.span.start >= import.span.end {
                break;
            }
            if !line_start {
                self.out.push(' ');
            }
            self.out.push_str(&comment.text);
            self.next += 1;
            line_start = comment.text.starts_with("//");
            if line_start {
                self.newline();
                self.indent(1);
            }
        }
        if !line_start {
            self.out.push(' ');
        }
        write_plain_string(&mut self.out, &import.path);
        let end = self.trailing(import.span.end);
        self.newline();
        end
    }

    /// `tree name(params) { … }`, with the comments before it. Comments inside the
    /// header are left pending, so they open the body. Returns where it ends.
    fn tree(&mut self, tree: &TreeDef, prev: Option<usize>) -> usize {
        let mut prev = prev;
        self.comments_before(tree.span.start, 0, &mut prev);
        if self.blank_between(prev, tree.span.start) {
            self.blank_line();
        }
        self.out.push_str("tree ");
        self.out.push_str(&tree_head(tree));
        self.out.push(' ');
        self.braced(&tree.body, 0);
        let end = self.trailing(tree.span.end);
        self.newline();
        end
    }

    // ---- nodes -------------------------------------------------------------

    /// `{ … }` after a header on the current line: children at `level + 1`, the `}`
    /// at `level`. An empty block with no comments is `{}`.
    fn braced(&mut self, block: &Block, level: usize) {
        if block.nodes.is_empty() && !self.pending_before(block.span.end) {
            self.out.push_str("{}");
            return;
        }
        self.out.push('{');
        self.trailing(block.span.start + 1);
        self.newline();
        let mut prev = None;
        for node in &block.nodes {
            self.node_line(node, level + 1, &mut prev);
        }
        self.comments_before(block.span.end, level + 1, &mut prev);
        self.indent(level);
        self.out.push('}');
    }

    /// One node on its own lines at `level`, with the comments before it and after it.
    fn node_line(&mut self, node: &Node, level: usize, prev: &mut Option<usize>) {
        self.comments_before(self.header_end(node), level, prev);
        if self.blank_between(*prev, node.span.start) {
            self.blank_line();
        }
        self.indent(level);
        self.node(node, level);
        let end = self.trailing(self.node_end(node));
        self.newline();
        *prev = Some(end);
    }

    /// A node from the current place on the line; its lines after the first are at
    /// `level` and deeper. Ends without a newline.
    fn node(&mut self, node: &Node, level: usize) {
        match &node.kind {
            NodeKind::Call(call) => {
                self.out.push_str(&call_head(call));
                if let Some(children) = &call.children {
                    self.out.push(' ');
                    self.braced(children, level);
                }
                if let Some(output) = &call.output {
                    self.out.push_str(" -> ");
                    self.out.push_str(&output.name);
                }
            }
            NodeKind::Check(expr) => {
                self.out.push_str("check ");
                self.out.push_str(&expr.text);
            }
            NodeKind::Do(expr) => self.script(expr, level),
            NodeKind::If(if_node) => self.if_node(if_node, level),
            NodeKind::While(while_node) => {
                self.out.push_str("while ");
                self.out.push_str(&while_node.cond.text);
                self.out.push(' ');
                self.braced(&while_node.body, level);
                if let Some(otherwise) = &while_node.otherwise {
                    self.out.push_str(" else ");
                    self.braced(otherwise, level);
                }
            }
            NodeKind::Switch(switch) => self.switch(switch, node, level),
            NodeKind::For(for_node) => {
                self.out.push_str("for ");
                self.out.push_str(&for_node.var.name);
                self.out.push_str(" in ");
                self.out.push_str(&for_node.iter.text);
                self.out.push(' ');
                self.braced(&for_node.body, level);
            }
        }
    }

    /// `if c { … } else if d { … } else { … }`. An else block that holds a single
    /// `if` prints as `else if`, unless comments sit in it around that `if`. The
    /// chain is written in a loop, so a long one cannot overflow the stack.
    fn if_node(&mut self, if_node: &If, level: usize) {
        let mut current = if_node;
        loop {
            self.out.push_str("if ");
            self.out.push_str(&current.cond.text);
            self.out.push(' ');
            self.braced(&current.then, level);
            let Some(otherwise) = &current.otherwise else {
                return;
            };
            self.out.push_str(" else ");
            match otherwise.nodes.as_slice() {
                [inner @ Node { kind: NodeKind::If(chained), .. }]
                    if inner.span.start == otherwise.span.start
                        || !(self.comment_within(otherwise.span.start, inner.span.start)
                            || self.comment_within(self.node_end(inner), otherwise.span.end)) =>
                {
                    current = chained;
                }
                _ => {
                    self.braced(otherwise, level);
                    return;
                }
            }
        }
    }

    /// `switch x { … }`: one arm a line at `level + 1`.
    fn switch(&mut self, switch: &Switch, node: &Node, level: usize) {
        self.out.push_str("switch ");
        self.out.push_str(&switch.subject.text);
        self.out.push(' ');
        let close = node.span.end;
        if switch.arms.is_empty() && !self.pending_before(close) {
            self.out.push_str("{}");
            return;
        }
        self.out.push('{');
        self.trailing(self.switch_open(switch) + 1);
        self.newline();
        let mut prev = None;
        let arm_level = level + 1;
        for arm in &switch.arms {
            // A single node written without braces stays inline after `=>`.
            let inline = match (arm.braced, arm.body.nodes.as_slice()) {
                (false, [only]) => Some(only),
                (false, _) | (true, _) => None,
            };
            let (header_end, end) = match inline {
                Some(only) => (self.header_end(only), self.node_end(only)),
                None => (arm.body.span.start, arm.body.span.end),
            };
            self.comments_before(header_end, arm_level, &mut prev);
            if self.blank_between(prev, arm.span.start) {
                self.blank_line();
            }
            self.indent(arm_level);
            self.out.push_str(&patterns_text(&arm.patterns));
            self.out.push_str(" => ");
            match inline {
                Some(only) => self.node(only, arm_level),
                None => self.braced(&arm.body, arm_level),
            }
            let end = self.trailing(end);
            self.newline();
            prev = Some(end);
        }
        self.comments_before(close, arm_level, &mut prev);
        self.indent(level);
        self.out.push('}');
    }

    /// `do { x += 1; }` on one line, or `do {`, the script's lines at `level + 1`, `}`.
    ///
    /// The lines after the first lose their common indentation and keep the rest. A
    /// script that may hold a multi-line rhai string (a backtick, or a line ending
    /// in `\`) keeps those lines exactly. A one-line script that holds `//` is
    /// written on its own line, so a rhai comment cannot swallow the `}`.
    fn script(&mut self, expr: &Expr, level: usize) {
        let text = expr.text.as_str();
        if text.is_empty() {
            self.out.push_str("do {}");
            return;
        }
        let lines: Vec<&str> = text.split('\n').map(|line| line.strip_suffix('\r').unwrap_or(line)).collect();
        if let [only] = lines.as_slice() {
            if !ends_in_line_comment(only) {
                self.out.push_str("do { ");
                self.out.push_str(only);
                self.out.push_str(" }");
                return;
            }
        }
        let verbatim = text.contains('`') || lines.iter().any(|line| line.ends_with('\\'));
        let rest = lines.get(1..).unwrap_or_default();
        let common = rest
            .iter()
            .filter(|line| !line.trim().is_empty())
            .map(|line| line.len() - line.trim_start_matches([' ', '\t']).len())
            .min()
            .unwrap_or(0);
        self.out.push_str("do {");
        self.newline();
        self.indent(level + 1);
        self.out.push_str(lines.first().copied().unwrap_or_default());
        self.newline();
        for line in rest {
            if verbatim {
                self.out.push_str(line);
                self.out.push('\n');
            } else if line.trim().is_empty() {
                self.newline();
            } else {
                self.indent(level + 1);
                self.out.push_str(line.get(common..).unwrap_or(line));
                self.newline();
            }
        }
        self.indent(level);
        self.out.push('}');
    }
}

/// The items of a file in the order written; imports then trees when `order` does
/// not list each item once (an AST built by hand may leave it empty).
fn item_order(file: &File) -> Vec<ItemRef> {
    let mut seen_imports = vec![false; file.imports.len()];
    let mut seen_trees = vec![false; file.trees.len()];
    let complete = file.order.len() == file.imports.len() + file.trees.len()
        && file.order.iter().all(|item| {
            let seen = match item {
                ItemRef::Import(i) => seen_imports.get_mut(*i),
                ItemRef::Tree(i) => seen_trees.get_mut(*i),
            };
            seen.is_some_and(|seen| !std::mem::replace(seen, true))
        });
    if complete {
        return file.order.clone();
    }
    (0..file.imports.len()).map(ItemRef::Import).chain((0..file.trees.len()).map(ItemRef::Tree)).collect()
}

/// Writes doc lines after `marker` (`//!` or `///`), one a line.
fn write_doc(out: &mut String, marker: &str, lines: &[String]) {
    for line in lines {
        out.push_str(marker);
        if !line.is_empty() {
            out.push(' ');
            out.push_str(line.trim_end());
        }
        out.push('\n');
    }
}

/// The blanks of the grammar's `WHITESPACE`.
fn is_blank(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\r' | '\n' | '\u{feff}')
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ast::{Ident, Span, Unit};

    /// Formats `text`, which must parse, and checks that formatting is a fixed point
    /// and keeps the AST.
    fn fmt(text: &str) -> String {
        let out = match format_source(text) {
            Ok(out) => out,
            Err(diags) => panic!("{text:?} does not parse: {diags:?}"),
        };
        let again = format_source(&out).unwrap_or_else(|d| panic!("formatted text does not parse: {d:?}\n{out}"));
        assert_eq!(again, out, "not a fixed point");
        let before = crate::parse(FileId(0), text).0.without_spans();
        let after = crate::parse(FileId(0), &out).0.without_spans();
        assert_eq!(after, before, "the AST changed:\n{out}");
        out
    }

    fn value(kind: ValueKind) -> Value {
        Value { kind, span: Span::default() }
    }

    fn text(text: &str) -> StrPart {
        StrPart::Text(text.to_owned())
    }

    #[test]
    fn lays_out_nodes_one_a_line() {
        let out = fmt("tree main{sequence \"serve\"{detect_face()->face say(text:\"hi\")}succeed}");
        assert_eq!(
            out,
            "tree main {\n  sequence \"serve\" {\n    detect_face() -> face\n    say(text: \"hi\")\n  }\n  succeed\n}\n"
        );
    }

    #[test]
    fn keeps_parentheses_as_written() {
        assert_eq!(fmt("tree t { a  b( ) c(1,) }"), "tree t {\n  a\n  b()\n  c(1)\n}\n");
    }

    #[test]
    fn prints_every_value_kind() {
        let out = fmt(
            "tree t { f(1, -2, 1.5, 2.0e3, 1e-7, true, false, 500ms, 1.5min, -30deg, 2m, [1, [2]], {a: 1, \"b c\": [x.y]}, (n + 1), [], {}) }",
        );
        assert_eq!(
            out,
            "tree t {\n  f(1, -2, 1.5, 2000.0, 1e-7, true, false, 500ms, 1.5min, -30deg, 2m, [1, [2]], {a: 1, \"b c\": [x.y]}, (n + 1), [], {})\n}\n"
        );
    }

    #[test]
    fn reescapes_strings() {
        let out = fmt(r#"tree t { say(text: "a\\b \"q\" \n\t\r\0 \{x} \u{7} é {name ?? "there"}!") }"#);
        assert_eq!(
            out,
            "tree t {\n  say(text: \"a\\\\b \\\"q\\\" \\n\\t\\r\\0 \\{x} \\u{7} é {name ?? \"there\"}!\")\n}\n"
        );
    }

    #[test]
    fn escapes_text_built_by_hand() {
        let string = StringLit {
            parts: vec![text("{\u{1b}"), StrPart::Interp(Expr { text: "x".into(), span: Span::default() })],
            span: Span::default(),
        };
        assert_eq!(string_text(&string), r#""\{\u{1b}{x}""#);
        let key =
            MapEntry { key: "if".into(), quoted: false, key_span: Span::default(), value: value(ValueKind::Int(1)) };
        assert_eq!(value_text(&value(ValueKind::Map(vec![key]))), r#"{"if": 1}"#);
        assert_eq!(value_text(&value(ValueKind::Quantity(2.0, Unit::Seconds))), "2s");
        assert_eq!(value_text(&value(ValueKind::Float(3.0))), "3.0");
        let path =
            vec![Ident { name: "a".into(), span: Span::default() }, Ident { name: "b".into(), span: Span::default() }];
        assert_eq!(value_text(&value(ValueKind::Path(path))), "a.b");
    }

    #[test]
    fn prints_special_forms() {
        let out = fmt(concat!(
            "tree t(stops: list, pause: duration = 2s, n) {\n",
            "  check   risk.max > 0.6\n",
            "  do {count += 1;}\n",
            "  if battery > 0.2 { a } else if x { b } else { c }\n",
            "  while busy { wait } else { give_up }\n",
            "  for stop in stops { navigate(to: stop) }\n",
            "  switch intent.label { \"a\" | \"b\" => say(text: \"x\"), 3 => { one two } _ => {} }\n",
            "}\n",
        ));
        assert_eq!(
            out,
            concat!(
                "tree t(stops: list, pause: duration = 2s, n) {\n",
                "  check risk.max > 0.6\n",
                "  do { count += 1; }\n",
                "  if battery > 0.2 {\n    a\n  } else if x {\n    b\n  } else {\n    c\n  }\n",
                "  while busy {\n    wait\n  } else {\n    give_up\n  }\n",
                "  for stop in stops {\n    navigate(to: stop)\n  }\n",
                "  switch intent.label {\n",
                "    \"a\" | \"b\" => say(text: \"x\")\n",
                "    3 => {\n      one\n      two\n    }\n",
                "    _ => {}\n",
                "  }\n",
                "}\n",
            )
        );
    }

    #[test]
    fn else_block_with_one_if_becomes_else_if() {
        let out = fmt("tree t { if a { x } else { if b { y } } }");
        assert_eq!(out, "tree t {\n  if a {\n    x\n  } else if b {\n    y\n  }\n}\n");
        // a comment in the else block keeps the braces
        let out = fmt("tree t { if a { x } else {\n // why\n if b { y } } }");
        assert_eq!(out, "tree t {\n  if a {\n    x\n  } else {\n    // why\n    if b {\n      y\n    }\n  }\n}\n");
    }

    #[test]
    fn reindents_scripts() {
        let source = "tree t {\n sequence {\n do {\n          let a = 1;\n          if a > 0 {\n              b = 2;\n          }\n\n          c = 3;\n   }\n }\n}";
        let out = format_source(source).unwrap_or_else(|d| panic!("{d:?}"));
        assert_eq!(format_source(&out).as_ref(), Ok(&out), "not a fixed point");
        assert_eq!(
            out,
            "tree t {\n  sequence {\n    do {\n      let a = 1;\n      if a > 0 {\n          b = 2;\n      }\n\n      c = 3;\n    }\n  }\n}\n"
        );
        // a one-line script ending in a rhai comment keeps its `}` on another line
        assert_eq!(fmt("tree t { do { x = 1; // note\n } }"), "tree t {\n  do {\n    x = 1; // note\n  }\n}\n");
        assert_eq!(fmt("tree t { do {} do { } }"), "tree t {\n  do {}\n  do {}\n}\n");
    }

    #[test]
    fn scripts_with_multiline_strings_are_kept() {
        let out = fmt("tree t { do { let s = `a\n      b`;\n  x = s; } }");
        assert_eq!(out, "tree t {\n  do {\n    let s = `a\n      b`;\n  x = s;\n  }\n}\n");
    }

    #[test]
    fn keeps_comments_in_place() {
        let out = fmt(concat!(
            "//! The file.\n",
            "import \"lib.tree\" // trailing import\n",
            "/// The main tree.\n",
            "tree main { // after brace\n",
            "  // before a\n",
            "  a(x: 1, // in args\n",
            "    y: 2) // after a\n",
            "\n\n\n",
            "  /* before b */ b\n",
            "  // before close\n",
            "}\n",
            "// at the end\n",
        ));
        assert_eq!(
            out,
            concat!(
                "//! The file.\n",
                "import \"lib.tree\" // trailing import\n",
                "\n",
                "/// The main tree.\n",
                "tree main { // after brace\n",
                "  // before a\n",
                "  // in args\n",
                "  a(x: 1, y: 2) // after a\n",
                "\n",
                "  /* before b */\n",
                "  b\n",
                "  // before close\n",
                "}\n",
                "// at the end\n",
            )
        );
    }

    #[test]
    fn import_comments_stay_inside_the_import() {
        assert_eq!(fmt("import /* a */ \"x\" tree t {}"), "import /* a */ \"x\"\n\ntree t {}\n");
        assert_eq!(fmt("import //! not the file doc\n\"x\""), "import //! not the file doc\n  \"x\"\n");
    }

    #[test]
    fn expressions_ending_in_a_rhai_comment_keep_their_parenthesis() {
        assert_eq!(fmt("tree t { f((n + 1 // one more\n), 2) }"), "tree t {\n  f((n + 1 // one more\n), 2)\n}\n");
    }

    #[test]
    fn tree_header_comments_open_the_body() {
        let out = fmt("/// doc\ntree main /* h */ (a: int) {}\n");
        assert_eq!(out, "/// doc\ntree main(a: int) {\n  /* h */\n}\n");
    }

    #[test]
    fn comments_in_switches() {
        let out = fmt(concat!(
            "tree t { switch x { // subject\n",
            "  \"a\" => b, // after a\n",
            "  // before c\n",
            "  \"c\" | // between\n",
            "  \"d\" => d(/* arg */ 1)\n",
            "  // last\n",
            "} }",
        ));
        assert_eq!(
            out,
            concat!(
                "tree t {\n",
                "  switch x { // subject\n",
                "    \"a\" => b // after a\n",
                "    // before c\n",
                "    // between\n",
                "    /* arg */\n",
                "    \"c\" | \"d\" => d(1)\n",
                "    // last\n",
                "  }\n",
                "}\n",
            )
        );
    }

    #[test]
    fn one_blank_line_between_trees() {
        assert_eq!(fmt("tree a {}\n\n\n\ntree b {} tree c {}"), "tree a {}\n\ntree b {}\n\ntree c {}\n");
        assert_eq!(
            fmt("import \"a\"\nimport \"b\"\n\n\nimport \"c\"\ntree t {}"),
            "import \"a\"\nimport \"b\"\n\nimport \"c\"\n\ntree t {}\n"
        );
        assert_eq!(format_file(&File::default(), ""), "");
        let (only_comment, _) = crate::parse(FileId(0), "// only a comment\n\n\n");
        assert_eq!(format_file(&only_comment, "// only a comment\n\n\n"), "// only a comment\n");
    }

    #[test]
    fn writes_docs_and_items_of_a_hand_built_ast() {
        let (mut file, _) = crate::parse(FileId(0), "tree b {}\nimport \"a\"\ntree c {}");
        file.comments.clear();
        file.order.clear();
        file.doc = vec!["The file.".into(), String::new()];
        if let Some(tree) = file.trees.get_mut(1) {
            tree.doc = vec!["Tree c.".into()];
        }
        let out = format_file(&file, "");
        assert_eq!(out, "//! The file.\n//!\n\nimport \"a\"\n\ntree b {}\n\n/// Tree c.\ntree c {}\n");
        let (again, diags) = crate::parse(FileId(0), &out);
        assert_eq!(diags, []);
        assert_eq!((again.doc, again.trees.get(1).map(|t| t.doc.clone())), (file.doc, Some(vec!["Tree c.".into()])));
    }

    #[test]
    fn refuses_broken_files() {
        let Err(diags) = format_source("tree main { say(text: ) }") else {
            panic!("a broken file was formatted");
        };
        assert_eq!(diags.len(), 1);
        assert_eq!(diags.first().map(|d| d.code), Some("syntax"));
    }
}
