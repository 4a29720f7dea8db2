//! The syntax tree of a `.tree` file. Every node carries the [`Span`] of its text.
//!
//! Equality (`==`) compares spans too; [`File::without_spans`] gives a copy for
//! comparing shapes, as the formatter's round-trip tests do.

/// A byte range in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub const fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }

    pub fn len(self) -> usize {
        self.end.saturating_sub(self.start)
    }

    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

/// A name as written, with its place: `detect_face`, `visitor`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A whole file: `import "…"` lines, then trees.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    /// The `//!` lines at the top, without the marker.
    pub doc: Vec<String>,
    pub imports: Vec<Import>,
    pub trees: Vec<TreeDef>,
    /// Every comment in the file, in order, doc comments included.
    pub comments: Vec<Comment>,
    /// The order of imports and trees as written, for the formatter.
    pub order: Vec<ItemRef>,
}

/// Which item came where in a [`File`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ItemRef {
    Import(usize),
    Tree(usize),
}

/// A comment as written, marker included: `// …`, `/* … */`, `/// …`, `//! …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Comment {
    pub text: String,
    pub span: Span,
}

/// `import "lib/dialogue.tree"`
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    /// The path as written, escapes resolved.
    pub path: String,
    pub path_span: Span,
    pub span: Span,
}

/// `tree tour(stops: list) { … }`, with its `///` doc lines.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeDef {
    pub doc: Vec<String>,
    pub name: Ident,
    pub params: Vec<Param>,
    /// Several nodes run as a `sequence`.
    pub body: Block,
    pub span: Span,
}

/// A tree parameter: `stops: list` or `pause: duration = 2s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub ty: Option<Ident>,
    pub default: Option<Value>,
    pub span: Span,
}

/// `{ node node … }`: the children of a node, or a branch. Several nodes in a
/// branch or a tree body run as a `sequence`.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub nodes: Vec<Node>,
    pub span: Span,
}

/// One node of a tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub kind: NodeKind,
    pub span: Span,
}

/// The forms a node takes.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    /// A node kind, skill or subtree: `retry(3) "label" { … }`, `detect_face() -> face`, `tour(stops: s)`.
    Call(Call),
    /// A condition: `check risk.max > 0.6`.
    Check(Expr),
    /// A script: `do { count += 1; }`.
    Do(Expr),
    /// `if <expr> { … } else { … }`; `else if` is an `If` in the else block.
    If(If),
    /// `while <expr> { … } else { … }`
    While(While),
    /// `switch <expr> { "a" => node  _ => node }`
    Switch(Switch),
    /// `for stop in stops { … }`
    For(For),
}

/// `name(args) "label" { children } -> output`
#[derive(Debug, Clone, PartialEq)]
pub struct Call {
    pub name: Ident,
    /// `None` when written without parentheses: `succeed`.
    pub args: Option<Vec<Arg>>,
    pub label: Option<StringLit>,
    pub children: Option<Block>,
    pub output: Option<Ident>,
}

/// An argument: `to: "cafe"` (named) or `3` (positional).
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    pub name: Option<Ident>,
    pub value: Value,
    pub span: Span,
}

/// `if <cond> { then } else { otherwise }`
#[derive(Debug, Clone, PartialEq)]
pub struct If {
    pub cond: Expr,
    pub then: Block,
    pub otherwise: Option<Block>,
}

/// `while <cond> { body } else { otherwise }`
#[derive(Debug, Clone, PartialEq)]
pub struct While {
    pub cond: Expr,
    pub body: Block,
    pub otherwise: Option<Block>,
}

/// `switch <subject> { arms }`
#[derive(Debug, Clone, PartialEq)]
pub struct Switch {
    pub subject: Expr,
    pub arms: Vec<Arm>,
}

/// `"a" | "b" => node` or `_ => { nodes }`
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub patterns: Vec<Pattern>,
    pub body: Block,
    /// True when written as `{ … }` rather than a single node.
    pub braced: bool,
    pub span: Span,
}

/// A pattern of a switch arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    pub kind: PatternKind,
    pub span: Span,
}

/// What a switch pattern matches.
#[derive(Debug, Clone, PartialEq)]
pub enum PatternKind {
    /// `_`
    Wildcard,
    /// `"bathroom"`, `3`, `true`, `2s`
    Literal(Value),
}

/// `for stop in stops { … }`
#[derive(Debug, Clone, PartialEq)]
pub struct For {
    pub var: Ident,
    pub iter: Expr,
    pub body: Block,
}

/// rhai source kept as text: `risk.max > 0.6`. The span covers exactly `text`.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub text: String,
    pub span: Span,
}

/// A value in an argument, a default or a list.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    pub kind: ValueKind,
    pub span: Span,
}

/// The forms a value takes.
#[derive(Debug, Clone, PartialEq)]
pub enum ValueKind {
    /// `42`
    Int(i64),
    /// `1.5`
    Float(f64),
    /// `true`
    Bool(bool),
    /// `"Hello {name}!"`
    Str(StringLit),
    /// `[1, 2]`
    List(Vec<Value>),
    /// `{name: "Ada", "full name": "Ada L."}`
    Map(Vec<MapEntry>),
    /// `2s`, `30deg`, `1.2m`: the number as written and its unit.
    Quantity(f64, Unit),
    /// `face.name`: a name read from the blackboard, with fields.
    Path(Vec<Ident>),
    /// `(count + 1)`: a rhai expression; `text` is inside the parentheses.
    Expr(Expr),
}

/// `key: value` in a map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapEntry {
    pub key: String,
    /// Whether the key was written as a string (`"full name": …`).
    pub quoted: bool,
    pub key_span: Span,
    pub value: Value,
}

/// A string literal: text and `{expr}` parts.
#[derive(Debug, Clone, PartialEq)]
pub struct StringLit {
    pub parts: Vec<StrPart>,
    pub span: Span,
}

impl StringLit {
    /// The text when there is no interpolation.
    pub fn as_plain(&self) -> Option<String> {
        let mut out = String::new();
        for part in &self.parts {
            match part {
                StrPart::Text(text) => out.push_str(text),
                StrPart::Interp(_) => return None,
            }
        }
        Some(out)
    }
}

/// A part of a string literal.
#[derive(Debug, Clone, PartialEq)]
pub enum StrPart {
    /// Plain text, escapes resolved.
    Text(String),
    /// `{face.name ?? "there"}`
    Interp(Expr),
}

/// The unit of a [`ValueKind::Quantity`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    Millis,
    Seconds,
    Minutes,
    Hours,
    Degrees,
    Radians,
    Meters,
    Centimeters,
    Millimeters,
}

/// What a unit measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dimension {
    Time,
    Angle,
    Distance,
}

impl Unit {
    /// Every unit, for parsing and docs.
    pub const ALL: [Unit; 9] = [
        Unit::Millis,
        Unit::Seconds,
        Unit::Minutes,
        Unit::Hours,
        Unit::Degrees,
        Unit::Radians,
        Unit::Meters,
        Unit::Centimeters,
        Unit::Millimeters,
    ];

    /// The suffix as written: `ms`, `s`, `min`, `h`, `deg`, `rad`, `m`, `cm`, `mm`.
    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Millis => "ms",
            Unit::Seconds => "s",
            Unit::Minutes => "min",
            Unit::Hours => "h",
            Unit::Degrees => "deg",
            Unit::Radians => "rad",
            Unit::Meters => "m",
            Unit::Centimeters => "cm",
            Unit::Millimeters => "mm",
        }
    }

    pub fn from_suffix(suffix: &str) -> Option<Unit> {
        Unit::ALL.into_iter().find(|unit| unit.suffix() == suffix)
    }

    pub fn dimension(self) -> Dimension {
        match self {
            Unit::Millis | Unit::Seconds | Unit::Minutes | Unit::Hours => Dimension::Time,
            Unit::Degrees | Unit::Radians => Dimension::Angle,
            Unit::Meters | Unit::Centimeters | Unit::Millimeters => Dimension::Distance,
        }
    }

    /// The factor to seconds, radians or meters.
    pub fn to_base(self) -> f64 {
        match self {
            Unit::Millis => 1e-3,
            Unit::Seconds => 1.0,
            Unit::Minutes => 60.0,
            Unit::Hours => 3600.0,
            Unit::Degrees => std::f64::consts::PI / 180.0,
            Unit::Radians => 1.0,
            Unit::Meters => 1.0,
            Unit::Centimeters => 1e-2,
            Unit::Millimeters => 1e-3,
        }
    }
}

impl File {
    /// A copy with every span set to zero, for comparing shapes.
    pub fn without_spans(&self) -> File {
        let mut file = self.clone();
        file.comments.iter_mut().for_each(|c| c.span = Span::default());
        for import in &mut file.imports {
            import.span = Span::default();
            import.path_span = Span::default();
        }
        for tree in &mut file.trees {
            tree.span = Span::default();
            tree.name.span = Span::default();
            for param in &mut tree.params {
                param.span = Span::default();
                param.name.span = Span::default();
                if let Some(ty) = &mut param.ty {
                    ty.span = Span::default();
                }
                if let Some(value) = &mut param.default {
                    clear_value(value);
                }
            }
            clear_block(&mut tree.body);
        }
        file
    }
}

fn clear_block(block: &mut Block) {
    block.span = Span::default();
    block.nodes.iter_mut().for_each(clear_node);
}

fn clear_node(node: &mut Node) {
    node.span = Span::default();
    match &mut node.kind {
        NodeKind::Call(call) => {
            call.name.span = Span::default();
            for arg in call.args.iter_mut().flatten() {
                arg.span = Span::default();
                if let Some(name) = &mut arg.name {
                    name.span = Span::default();
                }
                clear_value(&mut arg.value);
            }
            if let Some(label) = &mut call.label {
                clear_string(label);
            }
            if let Some(children) = &mut call.children {
                clear_block(children);
            }
            if let Some(output) = &mut call.output {
                output.span = Span::default();
            }
        }
        NodeKind::Check(expr) | NodeKind::Do(expr) => expr.span = Span::default(),
        NodeKind::If(node) => {
            node.cond.span = Span::default();
            clear_block(&mut node.then);
            if let Some(block) = &mut node.otherwise {
                clear_block(block);
            }
        }
        NodeKind::While(node) => {
            node.cond.span = Span::default();
            clear_block(&mut node.body);
            if let Some(block) = &mut node.otherwise {
                clear_block(block);
            }
        }
        NodeKind::Switch(node) => {
            node.subject.span = Span::default();
            for arm in &mut node.arms {
                arm.span = Span::default();
                for pattern in &mut arm.patterns {
                    pattern.span = Span::default();
                    match &mut pattern.kind {
                        PatternKind::Wildcard => {}
                        PatternKind::Literal(value) => clear_value(value),
                    }
                }
                clear_block(&mut arm.body);
            }
        }
        NodeKind::For(node) => {
            node.var.span = Span::default();
            node.iter.span = Span::default();
            clear_block(&mut node.body);
        }
    }
}

fn clear_string(string: &mut StringLit) {
    string.span = Span::default();
    for part in &mut string.parts {
        match part {
            StrPart::Text(_) => {}
            StrPart::Interp(expr) => expr.span = Span::default(),
        }
    }
}

fn clear_value(value: &mut Value) {
    value.span = Span::default();
    match &mut value.kind {
        ValueKind::Int(_) | ValueKind::Float(_) | ValueKind::Bool(_) | ValueKind::Quantity(..) => {}
        ValueKind::Str(string) => clear_string(string),
        ValueKind::List(items) => items.iter_mut().for_each(clear_value),
        ValueKind::Map(entries) => {
            for entry in entries {
                entry.key_span = Span::default();
                clear_value(&mut entry.value);
            }
        }
        ValueKind::Path(parts) => parts.iter_mut().for_each(|p| p.span = Span::default()),
        ValueKind::Expr(expr) => expr.span = Span::default(),
    }
}
