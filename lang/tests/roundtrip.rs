//! The formatter round trip: random well-formed ASTs print to text that parses back
//! to the same AST, and formatting is a fixed point, on them and on every fixture in
//! `tests/cases/fmt`.
//!
//! The one difference allowed is the indentation of the lines of a multi-line
//! `do { … }` script, which the formatter re-indents; [`normalize`] removes it on
//! both sides before comparing.

use arbor_lang::ast::{
    Arg, Arm, Block, Call, Expr, File, For, Ident, If, Import, ItemRef, MapEntry, Node, NodeKind, Param, Pattern,
    PatternKind, Span, StrPart, StringLit, Switch, TreeDef, Unit, Value, ValueKind, While,
};
use arbor_lang::fmt::{format_file, format_source};
use arbor_lang::FileId;
use proptest::collection::vec;
use proptest::option;
use proptest::prelude::*;

/// Words a generated name must not be.
const RESERVED: [&str; 13] =
    ["check", "do", "if", "else", "while", "switch", "for", "in", "tree", "import", "true", "false", "_"];

const NO_SPAN: Span = Span { start: 0, end: 0 };

// ---- generators -------------------------------------------------------------

/// A name that is not a reserved word.
fn name() -> impl Strategy<Value = String> {
    "[a-z_][a-z0-9_]{0,6}".prop_filter("reserved word", |s| !RESERVED.contains(&s.as_str()))
}

/// A name with no span.
fn ident() -> impl Strategy<Value = Ident> {
    name().prop_map(|name| Ident { name, span: NO_SPAN })
}

/// An expression with no span.
fn expr(text: String) -> Expr {
    Expr { text, span: NO_SPAN }
}

/// A rhai expression with no braces, on one line: `a.b + 3 > f("x y")`.
fn expr_text() -> impl Strategy<Value = String> {
    let atom = prop_oneof![
        name(),
        (name(), name()).prop_map(|(a, b)| format!("{a}.{b}")),
        (0u32..1000).prop_map(|n| n.to_string()),
        Just("0.5".to_owned()),
        "[a-z ]{0,5}".prop_map(|s| format!("\"{s}\"")),
    ];
    let op = prop_oneof![
        Just("+"),
        Just("-"),
        Just("*"),
        Just("/"),
        Just("=="),
        Just("!="),
        Just("<"),
        Just(">="),
        Just("&&"),
        Just("||"),
        Just("??")
    ];
    atom.prop_recursive(2, 8, 2, move |inner| {
        prop_oneof![
            (inner.clone(), op.clone(), inner.clone()).prop_map(|(a, op, b)| format!("{a} {op} {b}")),
            inner.clone().prop_map(|a| format!("!{a}")),
            (name(), inner.clone()).prop_map(|(f, a)| format!("{f}({a})")),
            (inner.clone(), inner).prop_map(|(a, b)| format!("[{a}, {b}]")),
        ]
    })
}

/// A rhai script: empty, one line, or several lines indented any way.
fn script() -> impl Strategy<Value = String> {
    let stmt = || (name(), expr_text()).prop_map(|(v, e)| format!("{v} = {e};"));
    prop_oneof![
        Just(String::new()),
        stmt(),
        vec(stmt(), 2..4).prop_map(|s| s.join(" ")),
        stmt().prop_map(|s| format!("{s} // note")),
        (stmt(), stmt()).prop_map(|(a, b)| format!("{a} // note\n{b}")),
        (name(), stmt(), stmt(), 0usize..9).prop_map(|(cond, a, b, n)| {
            let pad = " ".repeat(n);
            format!("if {cond} {{\n{pad}    {a}\n\n{pad}}}\n{pad}{b}")
        }),
    ]
}

/// Text of a string literal: printable, escapable and any characters.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z \"\\\\{}\\n\\t\\r\\x00\\x01\\x7fé😀]{1,6}",
        vec(any::<char>(), 1..4).prop_map(|chars| chars.into_iter().collect()),
    ]
}

/// A string literal as the parser builds it: no empty or adjacent text parts.
fn string_lit() -> impl Strategy<Value = StringLit> {
    let part = prop_oneof![
        3 => text().prop_map(StrPart::Text),
        1 => expr_text().prop_map(|t| StrPart::Interp(expr(t))),
    ];
    vec(part, 0..4).prop_map(|parts| {
        let mut merged: Vec<StrPart> = Vec::new();
        for part in parts {
            match (merged.last_mut(), part) {
                (Some(StrPart::Text(last)), StrPart::Text(more)) => last.push_str(&more),
                (Some(StrPart::Text(_) | StrPart::Interp(_)) | None, part) => merged.push(part),
            }
        }
        StringLit { parts: merged, span: NO_SPAN }
    })
}

/// A number a `.tree` file can hold: small fractions, or any finite double.
fn finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-4000i32..4000).prop_map(|n| f64::from(n) / 8.0),
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
    ]
}

/// Any unit.
fn unit() -> impl Strategy<Value = Unit> {
    proptest::sample::select(Unit::ALL.to_vec())
}

/// A value with no span.
fn value_of(kind: ValueKind) -> Value {
    Value { kind, span: NO_SPAN }
}

/// Any value, lists and maps nested up to three deep.
fn value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        any::<i64>().prop_map(ValueKind::Int),
        finite_f64().prop_map(ValueKind::Float),
        any::<bool>().prop_map(ValueKind::Bool),
        string_lit().prop_map(ValueKind::Str),
        (finite_f64(), unit()).prop_map(|(x, u)| ValueKind::Quantity(x, u)),
        vec(ident(), 1..4).prop_map(ValueKind::Path),
        expr_text().prop_map(|t| ValueKind::Expr(expr(t))),
    ]
    .prop_map(value_of);
    leaf.prop_recursive(3, 16, 3, |inner| {
        let entry = (prop_oneof![name().prop_map(|k| (k, false)), text().prop_map(|k| (k, true))], inner.clone())
            .prop_map(|((key, quoted), value)| MapEntry { key, quoted, key_span: NO_SPAN, value });
        prop_oneof![vec(inner, 0..4).prop_map(ValueKind::List), vec(entry, 0..3).prop_map(ValueKind::Map),]
            .prop_map(value_of)
    })
}

/// A switch pattern: `_` or a literal.
fn pattern() -> impl Strategy<Value = Pattern> {
    prop_oneof![
        Just(PatternKind::Wildcard),
        string_lit().prop_map(|s| PatternKind::Literal(value_of(ValueKind::Str(s)))),
        any::<i64>().prop_map(|n| PatternKind::Literal(value_of(ValueKind::Int(n)))),
        finite_f64().prop_map(|x| PatternKind::Literal(value_of(ValueKind::Float(x)))),
        any::<bool>().prop_map(|b| PatternKind::Literal(value_of(ValueKind::Bool(b)))),
        (finite_f64(), unit()).prop_map(|(x, u)| PatternKind::Literal(value_of(ValueKind::Quantity(x, u)))),
    ]
    .prop_map(|kind| Pattern { kind, span: NO_SPAN })
}

/// A block with no span.
fn block_of(nodes: Vec<Node>) -> Block {
    Block { nodes, span: NO_SPAN }
}

/// A node with no span.
fn node_of(kind: NodeKind) -> Node {
    Node { kind, span: NO_SPAN }
}

/// What comes after a call's head: nothing, children or an output.
#[derive(Debug, Clone)]
enum Tail {
    Nothing,
    Children(Block),
    Output(Ident),
}

/// A call, with children from `block` when it has any.
fn call(block: BoxedStrategy<Block>) -> impl Strategy<Value = Node> {
    let arg = (option::of(ident()), value()).prop_map(|(name, value)| Arg { name, value, span: NO_SPAN });
    let tail = prop_oneof![Just(Tail::Nothing), block.prop_map(Tail::Children), ident().prop_map(Tail::Output)];
    (ident(), option::of(vec(arg, 0..4)), option::of(string_lit()), tail).prop_map(|(name, args, label, tail)| {
        let (children, output) = match tail {
            Tail::Nothing => (None, None),
            Tail::Children(block) => (Some(block), None),
            Tail::Output(ident) => (None, Some(ident)),
        };
        node_of(NodeKind::Call(Call { name, args, label, children, output }))
    })
}

/// Any node, composites nested up to four deep (five with the tree's body).
fn node() -> BoxedStrategy<Node> {
    let never = Just(block_of(Vec::new())).boxed();
    let leaf = prop_oneof![
        3 => call(never),
        1 => expr_text().prop_map(|t| node_of(NodeKind::Check(expr(t)))),
        1 => script().prop_map(|t| node_of(NodeKind::Do(expr(t)))),
    ];
    leaf.prop_recursive(4, 64, 4, |inner| {
        let block = vec(inner.clone(), 0..4).prop_map(block_of).boxed();
        let arm = (
            vec(pattern(), 1..3),
            prop_oneof![block.clone().prop_map(|b| (b, true)), inner.clone().prop_map(|n| (block_of(vec![n]), false)),],
        )
            .prop_map(|(patterns, (body, braced))| Arm { patterns, body, braced, span: NO_SPAN });
        prop_oneof![
            2 => call(block.clone()),
            1 => (expr_text(), block.clone(), option::of(block.clone()))
                .prop_map(|(c, then, otherwise)| node_of(NodeKind::If(If { cond: expr(c), then, otherwise }))),
            1 => (expr_text(), block.clone(), option::of(block.clone()))
                .prop_map(|(c, body, otherwise)| node_of(NodeKind::While(While { cond: expr(c), body, otherwise }))),
            1 => (expr_text(), vec(arm, 0..3))
                .prop_map(|(s, arms)| node_of(NodeKind::Switch(Switch { subject: expr(s), arms }))),
            1 => (ident(), expr_text(), block)
                .prop_map(|(var, iter, body)| node_of(NodeKind::For(For { var, iter: expr(iter), body }))),
        ]
    })
    .boxed()
}

/// A line of a `///` or `//!` doc, as the parser keeps it: no blanks at its end.
fn doc_line() -> impl Strategy<Value = String> {
    "[ -~]{0,12}".prop_map(|line| line.trim_end().to_owned())
}

/// A tree with a doc, parameters and a body.
fn tree() -> impl Strategy<Value = TreeDef> {
    let param = (ident(), option::of(ident()), option::of(value())).prop_map(|(name, ty, default)| Param {
        name,
        ty,
        default,
        span: NO_SPAN,
    });
    (vec(doc_line(), 0..3), ident(), vec(param, 0..3), vec(node(), 1..5))
        .prop_map(|(doc, name, params, nodes)| TreeDef { doc, name, params, body: block_of(nodes), span: NO_SPAN })
}

/// An item of a file, before it is sorted into `imports` and `trees`.
#[derive(Debug, Clone)]
enum Item {
    Import(String),
    Tree(TreeDef),
}

/// A file of imports and trees in any order, with docs but no comments.
fn file() -> impl Strategy<Value = File> {
    let item = prop_oneof![1 => text().prop_map(Item::Import), 3 => tree().prop_map(Item::Tree)];
    (vec(doc_line(), 0..3), vec(item, 1..4)).prop_map(|(doc, items)| {
        let mut file = File { doc, ..File::default() };
        for item in items {
            match item {
                Item::Import(path) => {
                    file.order.push(ItemRef::Import(file.imports.len()));
                    file.imports.push(Import { path, path_span: NO_SPAN, span: NO_SPAN });
                }
                Item::Tree(tree) => {
                    file.order.push(ItemRef::Tree(file.trees.len()));
                    file.trees.push(tree);
                }
            }
        }
        file
    })
}

// ---- comparing ----------------------------------------------------------------

/// A copy without spans and with every script's lines after the first dedented, so
/// that the formatter's re-indenting of scripts does not count as a difference.
fn normalize(file: &File) -> File {
    let mut file = file.without_spans();
    for tree in &mut file.trees {
        normalize_block(&mut tree.body);
    }
    file
}

/// Dedents the scripts of a block, recursively.
fn normalize_block(block: &mut Block) {
    for node in &mut block.nodes {
        match &mut node.kind {
            NodeKind::Call(call) => call.children.iter_mut().for_each(normalize_block),
            NodeKind::Check(_) => {}
            NodeKind::Do(script) => script.text = dedent(&script.text),
            NodeKind::If(if_node) => {
                normalize_block(&mut if_node.then);
                if_node.otherwise.iter_mut().for_each(normalize_block);
            }
            NodeKind::While(while_node) => {
                normalize_block(&mut while_node.body);
                while_node.otherwise.iter_mut().for_each(normalize_block);
            }
            NodeKind::Switch(switch) => switch.arms.iter_mut().for_each(|arm| normalize_block(&mut arm.body)),
            NodeKind::For(for_node) => normalize_block(&mut for_node.body),
        }
    }
}

/// The lines after the first without their common indentation or trailing blanks.
fn dedent(text: &str) -> String {
    let lines: Vec<&str> = text.split('\n').map(str::trim_end).collect();
    let rest = lines.get(1..).unwrap_or_default();
    let common = rest
        .iter()
        .filter(|line| !line.is_empty())
        .map(|line| line.len() - line.trim_start_matches([' ', '\t']).len())
        .min()
        .unwrap_or(0);
    let mut out: Vec<&str> = lines.first().copied().into_iter().collect();
    out.extend(rest.iter().map(|line| line.get(common..).unwrap_or("")));
    out.join("\n")
}

// ---- tests --------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn formatting_keeps_the_ast(file in file()) {
        let text = format_file(&file, "");
        let (parsed, diags) = arbor_lang::parse(FileId(0), &text);
        prop_assert!(diags.is_empty(), "{:?}\n{}", diags, text);
        // The docs come back as comments too; the generated file has none.
        let uncommented = File { comments: Vec::new(), ..parsed.clone() };
        prop_assert_eq!(normalize(&uncommented), normalize(&file), "{}", text);
        let again = format_file(&parsed, &text);
        prop_assert_eq!(again, text);
    }
}

#[test]
fn dedent_strips_common_indentation() {
    assert_eq!(dedent("a;\n    if x {\n        b;\n\n    }"), "a;\nif x {\n    b;\n\n}");
    assert_eq!(dedent(""), "");
}

/// The fixtures of `tests/cases/fmt`: path and text.
fn fixtures() -> Vec<(std::path::PathBuf, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/cases/fmt");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.extension().is_some_and(|ext| ext == "tree"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 8, "expected at least 8 fixtures in {}", dir.display());
    paths
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            (path, text)
        })
        .collect()
}

/// Formats `source` and checks that the result is a fixed point and keeps the AST,
/// and when `no_trailing_blanks`, that no line ends in a blank. `what` names the
/// input in messages.
fn assert_formats_well(source: &str, what: &str, no_trailing_blanks: bool) {
    let once = format_source(source).unwrap_or_else(|d| panic!("{what} does not parse: {d:?}"));
    let twice = format_source(&once).unwrap_or_else(|d| panic!("{what} formats to broken text: {d:?}\n{once}"));
    assert_eq!(twice, once, "{what} is not a fixed point");
    let before = normalize(&arbor_lang::parse(FileId(0), source).0);
    let after = normalize(&arbor_lang::parse(FileId(0), &once).0);
    assert_eq!(after, before, "{what} changed its AST:\n{once}");
    if no_trailing_blanks {
        assert!(once.lines().all(|line| line == line.trim_end()), "{what} has trailing blanks:\n{once}");
    }
}

/// Every fixture in `tests/cases/fmt` parses, keeps its AST and is a fixed point.
#[test]
fn fixtures_are_fixed_points() {
    for (path, source) in fixtures() {
        assert_formats_well(&source, &path.display().to_string(), true);
    }
}

/// Comments and blank lines put between any two tokens of the fixtures: wherever
/// the result still parses, formatting keeps every comment, the docs and the AST,
/// and is a fixed point.
#[test]
fn comments_anywhere_are_kept() {
    const INSERTS: [&str; 8] = [
        " /* c */ ",
        " // c\n",
        " /// d\n",
        " //! f\n",
        "\n/* m\n  x */\n",
        " /// d\n\n",
        "\n\n// c\n\n",
        " /* a */ // b\n",
    ];
    let mut tried = 0;
    for (path, source) in fixtures() {
        // Not inside a comment: that would change its text, which is kept verbatim.
        let comments = arbor_lang::parse(FileId(0), &source).0.comments;
        let places = (0..=source.len()).filter(|&at| {
            source.is_char_boundary(at)
                && !comments.iter().any(|c| c.span.start < at && at < c.span.end)
                && source.get(at..).is_some_and(|rest| {
                    rest.is_empty() || rest.starts_with(|c: char| c.is_whitespace() || "{}()[],:|=>-\"".contains(c))
                })
        });
        // Every third place, with the inserts in turn, keeps the test quick.
        for (i, at) in places.enumerate().filter(|(i, _)| i % 3 == 0) {
            let insert = INSERTS[(i / 3) % INSERTS.len()];
            let text = format!("{}{insert}{}", &source[..at], &source[at..]);
            if arbor_lang::parse(FileId(0), &text).1.is_empty() {
                tried += 1;
                // Blanks may now end a line of a multi-line rhai string, which is kept verbatim.
                assert_formats_well(&text, &format!("{} with {insert:?} at {at}", path.display()), false);
            }
        }
    }
    assert!(tried > 500, "only {tried} variants parsed");
}
