//! pest pairs -> AST. pest's types stay in this file.
//!
//! pest stops at the first syntax error, so after one the file is cut at every
//! line that starts an item (`tree` or `import` in the first column) and each
//! piece is parsed alone: one mistake per tree is reported, and the trees that do
//! parse still reach the checker.

#![allow(
    clippy::wildcard_enum_match_arm,
    reason = "pest generates `Rule`: the builder matches the rules each pair can hold, the rest are grammar bugs reported as internal errors"
)]

use pest::iterators::Pair;
use std::cell::RefCell;

use pest::Parser as _;

use crate::ast::*;
use crate::diag::{Diagnostic, FileId};
use crate::{cores, scan};

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct TreeParser;

/// Parses one file. Diagnostics are syntax errors (and a few value errors such as
/// an integer that does not fit); the AST holds whatever could be parsed.
pub fn parse(file: FileId, text: &str) -> (File, Vec<Diagnostic>) {
    let diags = scan::scan(file, text);
    if !diags.is_empty() {
        return (File::default(), diags);
    }
    let mut builder = Builder::new(file);
    let chunks = item_chunks(text);
    if let Some(pieces) = parse_in_parallel(file, text, &chunks) {
        for piece in pieces {
            builder.absorb(piece);
        }
    } else {
        parse_whole(&mut builder, text, &chunks);
    }
    if builder.diags.is_empty() && builder.ast.trees.is_empty() && builder.ast.imports.is_empty() {
        builder.diags.push(
            Diagnostic::error("empty-file", file, Span::new(0, 0), "the file defines no trees")
                .with_hint("write `tree main { … }`; see docs/LANGUAGE.md"),
        );
    }
    let mut comments = builder.comments.take();
    comments.sort_by_key(|c| c.span.start);
    builder.ast.comments = comments;
    builder.attach_docs(text);
    (builder.ast, builder.diags)
}

/// Parses nodes written without a tree around them (what the REPL's user types): the
/// nodes, in order, with spans into `text`, and the syntax errors.
pub fn parse_nodes(file: FileId, text: &str) -> (Vec<Node>, Vec<Diagnostic>) {
    let diags = scan::scan(file, text);
    if !diags.is_empty() {
        return (Vec::new(), diags);
    }
    let mut builder = Builder::new(file);
    let parsed = TreeParser::parse(Rule::nodes_alone, text).or_else(|_| {
        pest::set_error_detail(true);
        let detailed = TreeParser::parse(Rule::nodes_alone, text);
        pest::set_error_detail(false);
        detailed
    });
    let mut nodes = Vec::new();
    match parsed {
        Ok(pairs) => {
            for whole in pairs {
                for pair in builder.inner(whole) {
                    match pair.as_rule() {
                        Rule::EOI => {}
                        _ => nodes.extend(builder.node(pair)),
                    }
                }
            }
        }
        Err(err) => builder.diags.push(syntax_error(file, text, 0, &err)),
    }
    (nodes, builder.diags)
}

/// Parses large files item by item on every core. Each item alone parses exactly as
/// it does inside the whole file, because an item always ends at its own `}` or
/// string. `None` when the file is small, or any piece fails to parse — a syntax
/// error, or a cut that fell inside a comment or script — and the whole file must be
/// parsed the ordinary way.
fn parse_in_parallel(file: FileId, text: &str, chunks: &[(usize, usize)]) -> Option<Vec<Piece>> {
    let threads = cores::threads();
    if threads < 2 || chunks.len() < 2 || text.len() < cores::PARALLEL_FROM_BYTES {
        return None;
    }
    let groups = cores::balanced_runs(chunks, threads, |&(start, end)| end - start);
    std::thread::scope(|scope| {
        let handles: Vec<_> = groups
            .into_iter()
            .map(|group| {
                scope.spawn(move || {
                    let mut builder = Builder::new(file);
                    for &(start, end) in group {
                        builder.base = start;
                        let pairs = TreeParser::parse(Rule::item_alone, &text[start..end]).ok()?;
                        for pair in pairs {
                            builder.items(pair);
                        }
                    }
                    Some(builder.into_piece())
                })
            })
            .collect();
        // a panicking piece is a parser bug; the ordinary parse then reports it
        handles.into_iter().map(|h| h.join().ok().flatten()).collect()
    })
}

/// The ordinary parse: the whole file at once, and after a syntax error, each item alone.
fn parse_whole(builder: &mut Builder, text: &str, chunks: &[(usize, usize)]) {
    let file = builder.file;
    match TreeParser::parse(Rule::file, text) {
        Ok(pairs) => {
            for pair in pairs {
                builder.items(pair);
            }
        }
        Err(_) => {
            for &(start, end) in chunks {
                builder.base = start;
                match TreeParser::parse(Rule::item_alone, &text[start..end]).map_err(|_| {
                    // Again, asking pest for the literal tokens it expected: only a
                    // failing piece pays for that.
                    pest::set_error_detail(true);
                    let detailed = TreeParser::parse(Rule::item_alone, &text[start..end]);
                    pest::set_error_detail(false);
                    detailed
                }) {
                    Ok(pairs) | Err(Ok(pairs)) => {
                        for pair in pairs {
                            builder.items(pair);
                        }
                    }
                    Err(Err(err)) => {
                        let diag = syntax_error(file, text, start, &err);
                        builder.diags.push(diag);
                    }
                }
            }
        }
    }
}

/// What one thread parsed: items, their comments, value errors.
struct Piece {
    ast: File,
    comments: Vec<Comment>,
    diags: Vec<Diagnostic>,
}

/// The byte ranges of the items of a file, cut where a line starts with `tree` or `import`.
fn item_chunks(text: &str) -> Vec<(usize, usize)> {
    let mut starts = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        if starts_item(line) {
            starts.push(offset);
        }
        offset += line.len();
    }
    // blanks and comments before the first item belong to it
    match starts.first_mut() {
        Some(first) => *first = 0,
        None => starts.push(0),
    }
    let mut chunks = Vec::new();
    for (i, &start) in starts.iter().enumerate() {
        let end = starts.get(i + 1).copied().unwrap_or(text.len());
        // a leading chunk of only blanks and comments is not an item
        if text[start..end].trim().is_empty() {
            continue;
        }
        chunks.push((start, end));
    }
    chunks
}

fn starts_item(line: &str) -> bool {
    ["tree", "import"].iter().any(|kw| {
        line.strip_prefix(kw).is_some_and(|rest| rest.starts_with([' ', '\t', '"', '\r', '\n']) || rest.is_empty())
    })
}

fn syntax_error(file: FileId, text: &str, base: usize, err: &pest::error::Error<Rule>) -> Diagnostic {
    let at = base
        + match err.location {
            pest::error::InputLocation::Pos(p) => p,
            pest::error::InputLocation::Span((s, _)) => s,
        };
    let found = found_token(&text[at.min(text.len())..]);
    let expected = match &err.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => {
            let mut words: Vec<String> = Vec::new();
            let tokens = err.parse_attempts().map(|a| a.expected_tokens()).unwrap_or_default();
            for token in tokens {
                // pest does not export the token type; its Display is the literal itself.
                // Only punctuation is worth naming: the rest starts a rule named below.
                let token = token.to_string();
                if PUNCTUATION.contains(&token.as_str()) {
                    let word = format!("`{token}`");
                    if !words.contains(&word) {
                        words.push(word);
                    }
                }
            }
            for rule in positives {
                if matches!(rule, Rule::COMMENT | Rule::WHITESPACE | Rule::line_comment | Rule::block_comment) {
                    continue;
                }
                let word = rule_word(*rule).to_owned();
                if !words.contains(&word) {
                    words.push(word);
                }
            }
            words
        }
        pest::error::ErrorVariant::CustomError { .. } => Vec::new(),
    };
    let span_end = at + found.len().max(1);
    let message = match (found.is_empty(), expected.is_empty()) {
        (true, true) => "unexpected end of file".to_owned(),
        (true, false) => format!("unexpected end of file, expected {}", join_or(&expected)),
        (false, true) => format!("unexpected `{found}`"),
        (false, false) => format!("unexpected `{found}`, expected {}", join_or(&expected)),
    };
    let mut diag = Diagnostic::error("syntax", file, Span::new(at, span_end.min(text.len().max(at))), message);
    if let Some(hint) = syntax_hint(&expected, found) {
        diag = diag.with_hint(hint);
    }
    diag
}

/// The characters the grammar skips as WHITESPACE.
const BLANKS: [char; 6] = [' ', '\t', '\n', '\r', '\u{c}', '\u{feff}'];

/// Literal tokens worth naming in "expected …".
const PUNCTUATION: [&str; 11] = ["(", ")", "{", "}", "]", ",", ":", "=", "=>", "->", "|"];

fn syntax_hint(expected: &[String], found: &str) -> Option<String> {
    let operator = found.starts_with(['+', '-', '*', '/', '%', '<', '>', '!', '&', '|', '[', '.', '?']);
    if operator && expected.iter().any(|w| w == "`)`" || w == "`,`") {
        return Some("to compute an argument, put the expression in parentheses: `text: (name + \"!\")`".to_owned());
    }
    if found == "=" && expected.iter().any(|w| w == "`:`") {
        return Some("arguments are written `name: value`".to_owned());
    }
    if expected.iter().any(|w| w == "an expression") {
        return Some("write a rhai expression, e.g. `battery > 0.2`".to_owned());
    }
    if expected.iter().any(|w| w == "a node") && expected.len() <= 2 {
        return Some("a block holds nodes such as `say(text: \"hi\")` or `check ready`".to_owned());
    }
    if matches!(found, "tree" | "import" | "check" | "do" | "if" | "else" | "while" | "switch" | "for" | "in")
        && expected.iter().any(|w| w == "a name")
    {
        return Some(format!("`{found}` is a reserved word and cannot be used as a name"));
    }
    None
}

/// The token at the start of `rest`, for "unexpected `…`".
fn found_token(rest: &str) -> &str {
    let rest_trimmed = rest.trim_start_matches(BLANKS);
    let skipped = rest.len() - rest_trimmed.len();
    let rest = &rest[skipped..];
    let Some(first) = rest.chars().next() else {
        return "";
    };
    if first.is_alphanumeric() || first == '_' {
        let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.')).unwrap_or(rest.len());
        let mut end = end.min(40);
        while !rest.is_char_boundary(end) {
            end -= 1;
        }
        &rest[..end]
    } else {
        &rest[..first.len_utf8()]
    }
}

fn join_or(words: &[String]) -> String {
    match words {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// Grammar rule names in words, for syntax errors.
fn rule_word(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "end of file",
        Rule::file
        | Rule::item_alone
        | Rule::item
        | Rule::import
        | Rule::tree_def
        | Rule::kw_import
        | Rule::kw_tree => "`tree` or `import`",
        Rule::nodes_alone => "a node",
        Rule::params => "parameters `(…)`",
        Rule::param => "a parameter",
        Rule::type_name => "a type name",
        Rule::block => "`{`",
        Rule::node
        | Rule::check_node
        | Rule::do_node
        | Rule::if_node
        | Rule::while_node
        | Rule::switch_node
        | Rule::for_node
        | Rule::call
        | Rule::kw_check
        | Rule::kw_do
        | Rule::kw_if
        | Rule::kw_while
        | Rule::kw_switch
        | Rule::kw_for => "a node",
        Rule::kw_else | Rule::else_if => "`else`",
        Rule::kw_in => "`in`",
        Rule::arm => "a switch arm `\"value\" => node`",
        Rule::pattern | Rule::wildcard => "a pattern",
        Rule::args => "`(`",
        Rule::arg | Rule::named_arg => "an argument",
        Rule::label => "a label",
        Rule::binding => "`->`",
        Rule::value
        | Rule::list
        | Rule::map
        | Rule::path
        | Rule::expr_paren
        | Rule::quantity
        | Rule::number
        | Rule::float
        | Rule::int
        | Rule::boolean
        | Rule::exponent => "a value",
        Rule::entry => "a map entry `key: value`",
        Rule::unit => "a unit",
        Rule::string | Rule::str_text | Rule::str_escape | Rule::interpolation => "a string",
        Rule::expr_line
        | Rule::expr_head
        | Rule::expr_interp
        | Rule::expr_inner
        | Rule::expr_char
        | Rule::group_char
        | Rule::expr_group
        | Rule::brace_group
        | Rule::rhai_string
        | Rule::rhai_comment
        | Rule::opener => "an expression",
        Rule::script | Rule::script_body => "`{` and rhai statements",
        Rule::ident | Rule::keyword | Rule::ident_start | Rule::ident_char => "a name",
        Rule::WHITESPACE | Rule::COMMENT | Rule::line_comment | Rule::block_comment => "a comment",
    }
}

struct Builder {
    file: FileId,
    /// Offset of the parsed piece in the file, after a syntax error.
    base: usize,
    diags: Vec<Diagnostic>,
    ast: File,
    /// Filled while walking down the pairs; sorted into `ast.comments` at the end.
    comments: RefCell<Vec<Comment>>,
}

impl Builder {
    fn new(file: FileId) -> Builder {
        Builder { file, base: 0, diags: Vec::new(), ast: File::default(), comments: RefCell::default() }
    }

    fn into_piece(self) -> Piece {
        Piece { ast: self.ast, comments: self.comments.into_inner(), diags: self.diags }
    }

    /// Appends a piece parsed on another thread, after what is here.
    fn absorb(&mut self, piece: Piece) {
        let (imports, trees) = (self.ast.imports.len(), self.ast.trees.len());
        self.ast.order.extend(piece.ast.order.into_iter().map(|item| match item {
            ItemRef::Import(i) => ItemRef::Import(i + imports),
            ItemRef::Tree(i) => ItemRef::Tree(i + trees),
        }));
        self.ast.imports.extend(piece.ast.imports);
        self.ast.trees.extend(piece.ast.trees);
        self.comments.get_mut().extend(piece.comments);
        self.diags.extend(piece.diags);
    }

    /// The children of a pair. The comments pest puts between them are taken out
    /// and kept, so every comment is collected on the way down.
    /// Collected at once, so that a caller that takes only the first child still
    /// keeps the comments after it.
    fn inner<'i>(&self, pair: Pair<'i, Rule>) -> std::vec::IntoIter<Pair<'i, Rule>> {
        let mut comments = self.comments.borrow_mut();
        let children: Vec<Pair<'i, Rule>> = pair
            .into_inner()
            .filter(|p| {
                if p.as_rule() != Rule::COMMENT {
                    return true;
                }
                let s = p.as_span();
                comments.push(Comment {
                    text: p.as_str().trim_end().to_owned(),
                    span: Span::new(self.base + s.start(), self.base + s.end()),
                });
                false
            })
            .collect();
        children.into_iter()
    }

    /// The span of a pair, without the blanks pest skipped at its end while
    /// trying optional parts that were not there.
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        let text = pair.as_str();
        let trailing = text.len() - text.trim_end_matches(BLANKS).len();
        Span::new(self.base + s.start(), self.base + s.end() - trailing)
    }

    fn items(&mut self, pair: Pair<'_, Rule>) {
        for item in self.inner(pair) {
            match item.as_rule() {
                Rule::import => {
                    let span = self.span(&item);
                    let Some(string) = self.inner(item).find(|p| p.as_rule() == Rule::string) else {
                        continue;
                    };
                    let path_span = self.span(&string);
                    let lit = self.string(string);
                    let path = match lit.as_plain() {
                        Some(path) => path,
                        None => {
                            self.diags.push(Diagnostic::error(
                                "syntax",
                                self.file,
                                path_span,
                                "an import path cannot interpolate `{…}`",
                            ));
                            continue;
                        }
                    };
                    self.ast.order.push(ItemRef::Import(self.ast.imports.len()));
                    self.ast.imports.push(Import { path, path_span, span });
                }
                Rule::tree_def => {
                    let tree = self.tree_def(item);
                    self.ast.order.push(ItemRef::Tree(self.ast.trees.len()));
                    self.ast.trees.push(tree);
                }
                Rule::EOI | Rule::item_alone | Rule::file => {}
                other => self.unexpected(other, &item),
            }
        }
    }

    fn unexpected(&mut self, rule: Rule, pair: &Pair<'_, Rule>) {
        // The grammar and this builder disagree: report it rather than panic.
        let span = self.span(pair);
        self.diags.push(Diagnostic::error(
            "internal",
            self.file,
            span,
            format!("internal parser error: unexpected {rule:?}"),
        ));
    }

    fn ident(&self, pair: &Pair<'_, Rule>) -> Ident {
        Ident { name: pair.as_str().to_owned(), span: self.span(pair) }
    }

    fn tree_def(&mut self, pair: Pair<'_, Rule>) -> TreeDef {
        let span = self.span(&pair);
        let mut name = Ident { name: String::new(), span };
        let mut params = Vec::new();
        let mut body = Block { nodes: Vec::new(), span };
        for part in self.inner(pair) {
            match part.as_rule() {
                Rule::kw_tree => {}
                Rule::ident => name = self.ident(&part),
                Rule::params => {
                    for param in self.inner(part) {
                        params.push(self.param(param));
                    }
                }
                Rule::block => body = self.block(part),
                other => self.unexpected(other, &part),
            }
        }
        TreeDef { doc: Vec::new(), name, params, body, span }
    }

    fn param(&mut self, pair: Pair<'_, Rule>) -> Param {
        let span = self.span(&pair);
        let mut name = Ident { name: String::new(), span };
        let mut ty = None;
        let mut default = None;
        for part in self.inner(pair) {
            match part.as_rule() {
                Rule::ident => name = self.ident(&part),
                Rule::type_name => ty = Some(self.ident(&part)),
                Rule::value => default = Some(self.value(part)),
                other => self.unexpected(other, &part),
            }
        }
        Param { name, ty, default, span }
    }

    fn block(&mut self, pair: Pair<'_, Rule>) -> Block {
        let span = self.span(&pair);
        let nodes = self.inner(pair).filter_map(|p| self.node(p)).collect();
        Block { nodes, span }
    }

    fn node(&mut self, pair: Pair<'_, Rule>) -> Option<Node> {
        let span = self.node_span(&pair);
        let kind = match pair.as_rule() {
            Rule::call => NodeKind::Call(self.call(pair)),
            Rule::check_node => NodeKind::Check(self.expr(self.inner(pair).find(|p| p.as_rule() == Rule::expr_line)?)),
            Rule::do_node => {
                let script = self.inner(pair).find(|p| p.as_rule() == Rule::script)?;
                NodeKind::Do(self.expr(self.inner(script).next()?))
            }
            Rule::if_node => NodeKind::If(self.if_node(pair)?),
            Rule::while_node => {
                let mut parts =
                    self.inner(pair).filter(|p| p.as_rule() != Rule::kw_while && p.as_rule() != Rule::kw_else);
                let cond = self.expr(parts.next()?);
                let body = self.block(parts.next()?);
                let otherwise = parts.next().map(|p| self.block(p));
                NodeKind::While(While { cond, body, otherwise })
            }
            Rule::switch_node => {
                let mut parts = self.inner(pair).filter(|p| p.as_rule() != Rule::kw_switch);
                let subject = self.expr(parts.next()?);
                let arms = parts.map(|arm| self.arm(arm)).collect();
                NodeKind::Switch(Switch { subject, arms })
            }
            Rule::for_node => {
                let mut parts = self.inner(pair).filter(|p| !matches!(p.as_rule(), Rule::kw_for | Rule::kw_in));
                let var = self.ident(&parts.next()?);
                let iter = self.expr(parts.next()?);
                let body = self.block(parts.next()?);
                NodeKind::For(For { var, iter, body })
            }
            other => {
                self.unexpected(other, &pair);
                return None;
            }
        };
        Some(Node { kind, span })
    }

    fn if_node(&mut self, pair: Pair<'_, Rule>) -> Option<If> {
        let end = self.node_span(&pair).end;
        let mut parts = self.inner(pair).filter(|p| !matches!(p.as_rule(), Rule::kw_if | Rule::kw_else));
        let cond = self.expr(parts.next()?);
        let then = self.block(parts.next()?);
        let mut branches: Vec<(Span, Expr, Block)> = Vec::new();
        let mut otherwise = None;
        for part in parts {
            if part.as_rule() == Rule::else_if {
                let mut inner = self.inner(part).filter(|p| p.as_rule() != Rule::kw_else);
                let (Some(kw_if), Some(cond), Some(block)) = (inner.next(), inner.next(), inner.next()) else {
                    continue;
                };
                let start = self.span(&kw_if).start;
                branches.push((Span::new(start, end), self.expr(cond), self.block(block)));
            } else {
                otherwise = Some(self.block(part));
            }
        }
        // An `else if` nests in the AST; a chain longer than the nesting limit would
        // make every recursive pass over the AST deep, so it is refused like deep braces.
        if let Some((span, ..)) = branches.get(scan::MAX_NESTING) {
            self.diags.push(
                Diagnostic::error(
                    "too-deep",
                    self.file,
                    Span::new(span.start, span.start + 2),
                    "too many `else if` branches",
                )
                .with_hint(format!("at most {} `else if` may follow an `if`; use `switch` instead", scan::MAX_NESTING)),
            );
            branches.truncate(scan::MAX_NESTING);
        }
        for (span, cond, then) in branches.into_iter().rev() {
            let node = Node { kind: NodeKind::If(If { cond, then, otherwise }), span };
            otherwise = Some(Block { nodes: vec![node], span });
        }
        Some(If { cond, then, otherwise })
    }

    /// A node's span without the comments after it that pest skipped while trying
    /// optional parts (`a // note` ends at `a`).
    fn node_span(&self, pair: &Pair<'_, Rule>) -> Span {
        let span = self.span(pair);
        let start = pair.as_span().start();
        let mut cut = None;
        for child in pair.clone().into_inner().rev() {
            if child.as_rule() != Rule::COMMENT {
                break;
            }
            cut = Some(child.as_span().start());
        }
        match cut {
            None => span,
            Some(cut) => {
                let kept = pair.as_str()[..cut - start].trim_end_matches(BLANKS);
                Span::new(span.start, self.base + start + kept.len())
            }
        }
    }

    fn arm(&mut self, pair: Pair<'_, Rule>) -> Arm {
        let span = self.span(&pair);
        let mut patterns = Vec::new();
        let mut body = Block { nodes: Vec::new(), span };
        let mut braced = false;
        for part in self.inner(pair) {
            match part.as_rule() {
                Rule::pattern => {
                    let pspan = self.span(&part);
                    let Some(lit) = self.inner(part).next() else { continue };
                    let kind = if lit.as_rule() == Rule::wildcard {
                        PatternKind::Wildcard
                    } else {
                        PatternKind::Literal(self.literal(lit))
                    };
                    patterns.push(Pattern { kind, span: pspan });
                }
                Rule::block => {
                    braced = true;
                    body = self.block(part);
                }
                _ => {
                    let nspan = self.span(&part);
                    if let Some(node) = self.node(part) {
                        body = Block { nodes: vec![node], span: nspan };
                    }
                }
            }
        }
        Arm { patterns, body, braced, span }
    }

    fn call(&mut self, pair: Pair<'_, Rule>) -> Call {
        let span = self.span(&pair);
        let mut call =
            Call { name: Ident { name: String::new(), span }, args: None, label: None, children: None, output: None };
        for part in self.inner(pair) {
            match part.as_rule() {
                Rule::ident => call.name = self.ident(&part),
                Rule::args => {
                    let args = self.inner(part).map(|arg| self.arg(arg)).collect();
                    call.args = Some(args);
                }
                Rule::label => {
                    if let Some(string) = self.inner(part).next() {
                        call.label = Some(self.string(string));
                    }
                }
                Rule::block => call.children = Some(self.block(part)),
                Rule::binding => {
                    if let Some(name) = self.inner(part).next() {
                        call.output = Some(self.ident(&name));
                    }
                }
                other => self.unexpected(other, &part),
            }
        }
        call
    }

    fn arg(&mut self, pair: Pair<'_, Rule>) -> Arg {
        let span = self.span(&pair);
        let part = self.inner(pair).next();
        match part {
            Some(p) if p.as_rule() == Rule::named_arg => {
                let mut parts = self.inner(p);
                let name = parts.next().map(|n| self.ident(&n));
                let value = match parts.next() {
                    Some(v) => self.value(v),
                    None => self.missing_value(span),
                };
                Arg { name, value, span }
            }
            Some(p) => Arg { name: None, value: self.value(p), span },
            None => Arg { name: None, value: self.missing_value(span), span },
        }
    }

    fn missing_value(&self, span: Span) -> Value {
        Value { kind: ValueKind::Bool(false), span }
    }

    fn value(&mut self, pair: Pair<'_, Rule>) -> Value {
        let span = self.span(&pair);
        match self.inner(pair).next() {
            Some(lit) => self.literal(lit),
            None => self.missing_value(span),
        }
    }

    /// One concrete value rule: `int`, `string`, `list`, …
    fn literal(&mut self, pair: Pair<'_, Rule>) -> Value {
        let span = self.span(&pair);
        let kind = match pair.as_rule() {
            Rule::value => return self.value(pair),
            Rule::int => match pair.as_str().parse::<i64>() {
                Ok(n) => ValueKind::Int(n),
                Err(_) => {
                    self.diags.push(
                        Diagnostic::error("bad-number", self.file, span, "integer too large").with_hint(format!(
                            "integers lie between {} and {}",
                            i64::MIN,
                            i64::MAX
                        )),
                    );
                    ValueKind::Int(0)
                }
            },
            Rule::float => ValueKind::Float(self.float(&pair, span)),
            Rule::boolean => ValueKind::Bool(pair.as_str() == "true"),
            Rule::quantity => {
                let mut parts = self.inner(pair);
                let number = parts.next().map_or(0.0, |n| self.float(&n, span));
                let unit = parts.next().and_then(|u| Unit::from_suffix(u.as_str())).unwrap_or(Unit::Seconds);
                ValueKind::Quantity(number, unit)
            }
            Rule::string => ValueKind::Str(self.string(pair)),
            Rule::list => ValueKind::List(self.inner(pair).map(|v| self.value(v)).collect()),
            Rule::map => {
                let mut entries = Vec::new();
                for entry in self.inner(pair) {
                    let mut parts = self.inner(entry);
                    let (Some(key), Some(value)) = (parts.next(), parts.next()) else {
                        continue;
                    };
                    let key_span = self.span(&key);
                    let (key, quoted) = if key.as_rule() == Rule::string {
                        let lit = self.string(key);
                        (lit.as_plain().unwrap_or_default(), true)
                    } else {
                        (key.as_str().to_owned(), false)
                    };
                    let value = self.value(value);
                    entries.push(MapEntry { key, quoted, key_span, value });
                }
                ValueKind::Map(entries)
            }
            Rule::path => ValueKind::Path(self.inner(pair).map(|p| self.ident(&p)).collect()),
            Rule::expr_paren => match self.inner(pair).next() {
                Some(text) => ValueKind::Expr(self.expr(text)),
                None => ValueKind::Expr(Expr { text: String::new(), span }),
            },
            other => {
                self.unexpected(other, &pair);
                ValueKind::Bool(false)
            }
        };
        Value { kind, span }
    }

    fn float(&mut self, pair: &Pair<'_, Rule>, span: Span) -> f64 {
        match pair.as_str().parse::<f64>() {
            Ok(x) if x.is_finite() => x,
            Ok(_) | Err(_) => {
                self.diags.push(Diagnostic::error("bad-number", self.file, span, "number out of range"));
                0.0
            }
        }
    }

    fn string(&mut self, pair: Pair<'_, Rule>) -> StringLit {
        let span = self.span(&pair);
        let mut parts: Vec<StrPart> = Vec::new();
        let mut text = String::new();
        for part in self.inner(pair) {
            match part.as_rule() {
                Rule::str_text => text.push_str(part.as_str()),
                Rule::str_escape => {
                    let escape_span = self.span(&part);
                    match unescape(part.as_str()) {
                        Some(c) => text.push(c),
                        None => self.diags.push(
                            Diagnostic::error(
                                "bad-escape",
                                self.file,
                                escape_span,
                                format!("unknown escape `{}`", part.as_str()),
                            )
                            .with_hint(r#"escapes are \n \t \r \\ \" \{ \} \0 and \u{…}"#),
                        ),
                    }
                }
                Rule::interpolation => {
                    if !text.is_empty() {
                        parts.push(StrPart::Text(std::mem::take(&mut text)));
                    }
                    let expr = match self.inner(part.clone()).next() {
                        Some(e) => self.expr(e),
                        None => {
                            let s = self.span(&part);
                            self.diags.push(
                                Diagnostic::error("syntax", self.file, s, "empty interpolation `{}`")
                                    .with_hint(r#"write an expression inside, or `\{` for a brace"#),
                            );
                            Expr { text: String::new(), span: s }
                        }
                    };
                    parts.push(StrPart::Interp(expr));
                }
                other => self.unexpected(other, &part),
            }
        }
        if !text.is_empty() {
            parts.push(StrPart::Text(text));
        }
        StringLit { parts, span }
    }

    /// An expression's text without surrounding blanks, and its exact span.
    fn expr(&self, pair: Pair<'_, Rule>) -> Expr {
        let raw = pair.as_str();
        let span = self.span(&pair);
        let lead = raw.len() - raw.trim_start().len();
        let text = raw.trim();
        Expr { text: text.to_owned(), span: Span::new(span.start + lead, span.start + lead + text.len()) }
    }

    /// Moves `///` comments right above a tree into its doc, and the leading `//!` lines into the file's.
    fn attach_docs(&mut self, text: &str) {
        let comments = &self.ast.comments;
        let first_item = self
            .ast
            .trees
            .iter()
            .map(|t| t.span.start)
            .chain(self.ast.imports.iter().map(|i| i.span.start))
            .min()
            .unwrap_or(usize::MAX);
        self.ast.doc = comments
            .iter()
            .filter(|c| c.span.start < first_item)
            .filter_map(|c| c.text.strip_prefix("//!"))
            .map(|t| t.strip_prefix(' ').unwrap_or(t).to_owned())
            .collect();
        for tree in &mut self.ast.trees {
            let mut doc = Vec::new();
            let mut end = tree.span.start;
            // comments are sorted: walk back from the last one before the tree
            let before = comments.partition_point(|c| c.span.end <= tree.span.start);
            for comment in comments[..before].iter().rev() {
                let only_blanks = text.get(comment.span.end..end).is_some_and(|gap| gap.trim().is_empty());
                match comment.text.strip_prefix("///") {
                    Some(line) if only_blanks && !line.starts_with('/') => {
                        doc.push(line.strip_prefix(' ').unwrap_or(line).to_owned());
                        end = comment.span.start;
                    }
                    Some(_) | None => break,
                }
            }
            doc.reverse();
            tree.doc = doc;
        }
    }
}

fn unescape(escape: &str) -> Option<char> {
    let body = escape.strip_prefix('\\')?;
    if let Some(hex) = body.strip_prefix("u{").and_then(|h| h.strip_suffix('}')) {
        return u32::from_str_radix(hex, 16).ok().and_then(char::from_u32);
    }
    match body {
        "n" => Some('\n'),
        "t" => Some('\t'),
        "r" => Some('\r'),
        "0" => Some('\0'),
        "\\" => Some('\\'),
        "\"" => Some('"'),
        "{" => Some('{'),
        "}" => Some('}'),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AST the ordinary one-thread parse gives.
    fn parse_on_one_thread(text: &str) -> (File, Vec<Diagnostic>) {
        let mut builder = Builder::new(FileId(0));
        parse_whole(&mut builder, text, &item_chunks(text));
        let mut comments = builder.comments.take();
        comments.sort_by_key(|c| c.span.start);
        builder.ast.comments = comments;
        builder.attach_docs(text);
        (builder.ast, builder.diags)
    }

    fn big_program(extra: &str) -> String {
        let mut text = String::from("//! many trees\nimport \"lib.tree\"\n");
        let mut i = 0;
        while text.len() < 3 * crate::cores::PARALLEL_FROM_BYTES {
            text.push_str(&format!(
                "/// tree {i}\ntree t{i}(x: int = {i}) {{\n  sequence \"s{i}\" {{ // note {i}\n    check x > {i}\n    say(text: \"n {{x}}\") -> _said\n  }}\n}}\n\n"
            ));
            i += 1;
        }
        text.push_str(extra);
        text
    }

    #[test]
    fn parsing_in_parallel_gives_the_same_ast_as_one_thread() {
        let text = big_program("");
        assert!(
            parse_in_parallel(FileId(0), &text, &item_chunks(&text)).is_some()
                || std::thread::available_parallelism().map_or(true, |n| n.get() < 2)
        );
        assert_eq!(parse(FileId(0), &text), parse_on_one_thread(&text));
    }

    #[test]
    fn a_cut_inside_a_script_or_comment_falls_back_to_the_whole_file() {
        let text =
            big_program("tree last {\n  do {\n    let x = 1;\ntree = x;\n  }\n}\n/*\ntree hidden { succeed }\n*/\n");
        assert!(parse_in_parallel(FileId(0), &text, &item_chunks(&text)).is_none());
        let (ast, diags) = parse(FileId(0), &text);
        assert_eq!((ast.clone(), diags.clone()), parse_on_one_thread(&text));
        assert!(!ast.trees.iter().any(|t| t.name.name == "hidden"));
    }
}
