//! What the checker knows about names: node kinds, skill signatures and their typed ports.
//!
//! A [`NodeSpec`] declares a node kind or a skill once — its ports with types and defaults,
//! how many children it takes, what `-> name` binds, a description and a one-line example —
//! and the checker, the formatter, the XML `TreeNodesModel` export, the REPL's `:help` and
//! the spec tests all read it, so the documentation cannot drift from the code.
//!
//! The checker sees specs only through the [`Catalog`] trait, and `lang` knows no skill by
//! name: [`node_kinds`] holds the built-in node kinds of [`nodes`] (DESIGN §3); each skill
//! declares its spec beside its code in the `skills` crate, and whoever checks a program
//! gives the checker a catalogue of both ([`Specs`], or the runtime's registry). The
//! special forms `check`, `do`, `if`, `while`, `switch` and `for` belong to the grammar,
//! not to the catalog.

#[cfg(any(test, feature = "testgen"))]
pub mod fixture;
pub mod nodes;

use std::sync::OnceLock;

/// The type of a port (argument or output).
///
/// Users write the first twelve by name in tree parameters (`tree tour(stops: list)`);
/// [`PortType::accepts`] says which value types a port takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PortType {
    /// A whole number: `3`, `-1`.
    Int,
    /// A number: `0.5`, `2`; accepts ints too.
    Float,
    /// `true` or `false`.
    Bool,
    /// Text: `"Hello!"`, with `{expr}` interpolation.
    String,
    /// Simulated time: `500ms`, `2s`, `1.5min`, `1h`.
    Duration,
    /// An angle: `30deg`, `1.2rad`.
    Angle,
    /// A length: `1.2m`, `40cm`, `5mm`.
    Distance,
    /// A list: `[1, 2, 3]`.
    List,
    /// A map: `{x: 1.0, y: 2.0}`; accepts records, which are maps at run time.
    Map,
    /// Anything; used where a port takes several shapes (see its description).
    Any,
    /// a named place (string), a point `[x, y]` or a pose map
    ///
    /// A pose map is `{x: 1.0, y: 2.0, heading: 90deg}` in the world frame, in metres.
    Place,
    /// a person record (from a skill output) or a person's name
    ///
    /// A face record (from `detect_face`) is accepted too: it carries its person. The empty
    /// name `""`, the default of perception skills, means the nearest person in view.
    Person,
    /// a record produced by a skill output, e.g. Record("face"); fields in NodeSpec::output_fields
    Record(&'static str),
}

impl PortType {
    /// The name users read in messages and write in tree parameters: `"int"`, `"duration"`;
    /// a record's own name, such as `"face"`.
    pub fn name(self) -> &'static str {
        match self {
            PortType::Int => "int",
            PortType::Float => "float",
            PortType::Bool => "bool",
            PortType::String => "string",
            PortType::Duration => "duration",
            PortType::Angle => "angle",
            PortType::Distance => "distance",
            PortType::List => "list",
            PortType::Map => "map",
            PortType::Any => "any",
            PortType::Place => "place",
            PortType::Person => "person",
            PortType::Record(name) => name,
        }
    }

    /// Parses a type name that users write in tree parameters (`stops: list`):
    /// `int float bool string duration angle distance list map any place person`.
    /// Record names are not accepted: a parameter cannot promise a skill's record.
    pub fn from_name(s: &str) -> Option<PortType> {
        Some(match s {
            "int" => PortType::Int,
            "float" => PortType::Float,
            "bool" => PortType::Bool,
            "string" => PortType::String,
            "duration" => PortType::Duration,
            "angle" => PortType::Angle,
            "distance" => PortType::Distance,
            "list" => PortType::List,
            "map" => PortType::Map,
            "any" => PortType::Any,
            "place" => PortType::Place,
            "person" => PortType::Person,
            _ => return None,
        })
    }

    /// The names [`PortType::from_name`] accepts, for hints and completion.
    pub const USER_NAMES: &'static [&'static str] =
        &["int", "float", "bool", "string", "duration", "angle", "distance", "list", "map", "any", "place", "person"];

    /// Whether a port of this type takes a value of type `value`.
    ///
    /// `any` takes everything and goes everywhere; `float` takes ints; `map` takes records;
    /// `place` takes strings (place names), lists (`[x, y]`) and maps (poses); `person`
    /// takes strings (names) and face records. Otherwise the types must be equal.
    pub fn accepts(self, value: PortType) -> bool {
        if self == value || value == PortType::Any {
            return true;
        }
        match self {
            PortType::Any => true,
            PortType::Float => value == PortType::Int,
            PortType::Map => matches!(value, PortType::Record(_)),
            PortType::Place => {
                matches!(value, PortType::String | PortType::List | PortType::Map)
            }
            PortType::Person => {
                matches!(value, PortType::String | PortType::Record("face"))
            }
            PortType::Int
            | PortType::Bool
            | PortType::String
            | PortType::Duration
            | PortType::Angle
            | PortType::Distance
            | PortType::List
            | PortType::Record(_) => false,
        }
    }
}

/// The family of a node kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeCategory {
    /// Ticks several children: `sequence { … }`.
    Composite,
    /// Wraps exactly one child: `retry(3) { … }`.
    Decorator,
    /// A built-in leaf with no children: `wait(2s)`.
    Leaf,
    /// A robot skill: a leaf that senses or acts through the robot, `navigate(to: "cafe")`.
    Skill,
}

impl NodeCategory {
    /// `"composite"`, `"decorator"`, `"leaf"` or `"skill"`.
    pub fn name(self) -> &'static str {
        match self {
            NodeCategory::Composite => "composite",
            NodeCategory::Decorator => "decorator",
            NodeCategory::Leaf => "leaf",
            NodeCategory::Skill => "skill",
        }
    }
}

/// How many children a node takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Children {
    /// No children block: leaves and skills.
    None,
    /// Exactly this many: decorators take one.
    Exactly(usize),
    /// At least this many: composites take one or more.
    AtLeast(usize),
}

impl Children {
    /// Whether `count` children are allowed.
    pub fn allows(self, count: usize) -> bool {
        match self {
            Children::None => count == 0,
            Children::Exactly(n) => count == n,
            Children::AtLeast(n) => count >= n,
        }
    }

    /// Words for a message: "no children", "exactly 1 child", "at least 1 child".
    pub fn describe(self) -> String {
        let children = |n| stdx::suggest::plural(n, "child", "children");
        match self {
            Children::None => "no children".to_string(),
            Children::Exactly(n) => format!("exactly {n} {}", children(n)),
            Children::AtLeast(n) => format!("at least {n} {}", children(n)),
        }
    }
}

/// What a leaf always returns, when it is fixed (used for unreachable-child warnings).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Always {
    /// Always SUCCESS: nothing after it in a `fallback` runs.
    Success,
    /// Always FAILURE: nothing after it in a `sequence` runs.
    Failure,
    /// Always RUNNING: nothing after it in a `sequence` or a `fallback` runs.
    Running,
}

impl Always {
    /// The status as the trace writes it: `"SUCCESS"`, `"FAILURE"`, `"RUNNING"`.
    pub fn name(self) -> &'static str {
        match self {
            Always::Success => "SUCCESS",
            Always::Failure => "FAILURE",
            Always::Running => "RUNNING",
        }
    }
}

/// What the runtime runs for a node: one of the built-in kinds, or a skill found in the
/// skill registry. Compiling matches it exhaustively, so a new [`nodes::Builtin`] variant
/// makes the compiler list every place that must learn it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Builtin(nodes::Builtin),
    Skill,
}

/// What a decorator makes of its child's outcome, when that is fixed (`invert`,
/// `force_success`): a child that never finishes keeps it RUNNING.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Turns {
    /// what a child SUCCESS becomes
    pub success: Always,
    /// what a child FAILURE becomes
    pub failure: Always,
}

impl Turns {
    /// What the decorator always returns over a child that always returns `child`, or, when
    /// the child's outcome is not fixed (`None`), when both outcomes become the same.
    pub fn apply(self, child: Option<Always>) -> Option<Always> {
        match child {
            Some(Always::Running) => Some(Always::Running),
            Some(Always::Success) => Some(self.success),
            Some(Always::Failure) => Some(self.failure),
            None => (self.success == self.failure).then_some(self.success),
        }
    }
}

/// The numbers a port takes. `arbor check` rejects a literal outside it; when the node
/// runs, a computed value outside it is a located fault, never clamped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// 0 or more: durations, distances, thresholds
    NonNegative,
    /// more than 0: rates
    Positive,
    /// a count: 1 or more, or -1 for "forever" or "all"
    Count,
    /// a whole number of 1 or more: frames to capture
    AtLeastOne,
    /// 0 to 1: probabilities and confidences
    Fraction,
}

impl Range {
    /// Whether `value` (in base units: seconds, metres, radians) is in the range.
    pub fn contains(self, value: f64) -> bool {
        match self {
            Range::NonNegative => value >= 0.0,
            Range::Positive => value > 0.0,
            Range::Count => value == -1.0 || (value >= 1.0 && value.fract() == 0.0),
            Range::AtLeastOne => value >= 1.0 && value.fract() == 0.0,
            Range::Fraction => (0.0..=1.0).contains(&value),
        }
    }

    /// The range in words, for hints and the reference: "≥ 0", "1 or more, or -1 for ever".
    pub fn describe(self) -> String {
        match self {
            Range::NonNegative => "0 or more".to_owned(),
            Range::Positive => "more than 0".to_owned(),
            Range::Count => "1 or more, or -1 (no limit)".to_owned(),
            Range::AtLeastOne => "1 or more".to_owned(),
            Range::Fraction => "0 to 1".to_owned(),
        }
    }
}

/// One input port of a node: `tolerance: distance = 0.25m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortSpec {
    pub name: &'static str,
    pub ty: PortType,
    /// default value written as `.tree` source, e.g. "1.0m", "10s"; None = required
    pub default: Option<&'static str>,
    /// the numbers it takes, for number-like ports; None = any
    pub range: Option<Range>,
    pub description: &'static str,
}

impl PortSpec {
    /// A port the user must give.
    pub const fn required(name: &'static str, ty: PortType, description: &'static str) -> PortSpec {
        PortSpec { name, ty, default: None, range: None, description }
    }

    /// The port, taking only the numbers of `range`.
    pub const fn within(self, range: Range) -> PortSpec {
        PortSpec { range: Some(range), ..self }
    }

    /// A port with a default, written as `.tree` source (`"0.25m"`, `"10s"`, `"\"\""`).
    pub const fn optional(
        name: &'static str,
        ty: PortType,
        default: &'static str,
        description: &'static str,
    ) -> PortSpec {
        PortSpec { name, ty, default: Some(default), range: None, description }
    }

    /// True when the port has no default.
    pub fn is_required(&self) -> bool {
        self.default.is_none()
    }

    /// The numbers the port takes: its own range, else the rule of its type — a duration
    /// or a distance is never negative — so that no spec has to repeat the rule.
    pub fn range(&self) -> Option<Range> {
        self.range.or(match self.ty {
            PortType::Duration | PortType::Distance => Some(Range::NonNegative),
            PortType::Int
            | PortType::Float
            | PortType::Bool
            | PortType::String
            | PortType::Angle
            | PortType::List
            | PortType::Map
            | PortType::Any
            | PortType::Place
            | PortType::Person
            | PortType::Record(_) => None,
        })
    }

    /// Why `value` (in base units) does not fit the port of node `node`, when it does not:
    /// "argument `attempts` of `retry` is 0, out of range". `shown` is the value as the
    /// user should read it (`-5s`); the checker and the runtime say the same words.
    pub fn out_of_range(&self, node: &str, value: f64, shown: &str) -> Option<OutOfRange> {
        let range = self.range()?;
        (!range.contains(value)).then(|| OutOfRange {
            message: format!("argument `{}` of `{node}` is {shown}, out of range", self.name),
            hint: format!("`{}` takes {}", self.name, range.describe()),
        })
    }

    /// A value in base units as users write it for this port's type: `-5s`, `-0.5m`, `0`.
    pub fn show(&self, value: f64) -> String {
        match self.ty {
            PortType::Duration => format!("{value}s"),
            PortType::Distance => format!("{value}m"),
            PortType::Angle => format!("{value}rad"),
            PortType::Int
            | PortType::Float
            | PortType::Bool
            | PortType::String
            | PortType::List
            | PortType::Map
            | PortType::Any
            | PortType::Place
            | PortType::Person
            | PortType::Record(_) => format!("{value}"),
        }
    }
}

/// A value outside a port's range, in words: the message and a hint with the range.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutOfRange {
    pub message: String,
    pub hint: String,
}

/// One field of an output record: (name, type, description).
pub type Field = (&'static str, PortType, &'static str);

/// Everything the tools know about one node kind or skill.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeSpec {
    pub name: &'static str,
    pub kind: Kind,
    pub category: NodeCategory,
    pub children: Children,
    pub inputs: &'static [PortSpec],
    /// the port a single positional argument fills (`retry(3)` -> "attempts"); None = named only
    pub positional: Option<&'static str>,
    /// the type of the value bound by `-> name` (skills); None = binds nothing
    pub output: Option<PortType>,
    /// fields of that output record, for docs and field checks: (name, type, description)
    pub output_fields: &'static [(&'static str, PortType, &'static str)],
    pub always: Option<Always>,
    /// decorators: what the node makes of its child's outcome, when that is fixed
    pub turns: Option<Turns>,
    /// composites: the child outcomes that end the node, so that a child which always
    /// returns one of them leaves the children after it unreachable
    pub ends_on: &'static [Always],
    /// the BehaviorTree.CPP 4 (or Nav2) node with the same semantics, `""` when none
    pub peer: &'static str,
    /// What the node does; the first line is a summary, then one line per child outcome.
    pub description: &'static str,
    /// one line of `.tree` source using the node; it must be valid in the language (see below)
    ///
    /// It checks clean inside `tree main { … }`: only built-in names, no free variables.
    pub example: &'static str,
}

impl NodeSpec {
    /// A spec of `category` with no ports, no output and an empty description; the
    /// constructors below fill in the children, and a struct update fills the rest:
    /// `NodeSpec { inputs: &[…], ..NodeSpec::decorator("retry") }`.
    pub const fn new(name: &'static str, kind: Kind, category: NodeCategory, children: Children) -> NodeSpec {
        NodeSpec {
            name,
            kind,
            category,
            children,
            inputs: &[],
            positional: None,
            output: None,
            output_fields: &[],
            always: None,
            turns: None,
            ends_on: &[],
            peer: "",
            description: "",
            example: "",
        }
    }

    /// A built-in composite: one or more children.
    pub const fn composite(name: &'static str, kind: nodes::Builtin) -> NodeSpec {
        NodeSpec::new(name, Kind::Builtin(kind), NodeCategory::Composite, Children::AtLeast(1))
    }

    /// A built-in decorator: exactly one child.
    pub const fn decorator(name: &'static str, kind: nodes::Builtin) -> NodeSpec {
        NodeSpec::new(name, Kind::Builtin(kind), NodeCategory::Decorator, Children::Exactly(1))
    }

    /// A built-in leaf: no children.
    pub const fn leaf(name: &'static str, kind: nodes::Builtin) -> NodeSpec {
        NodeSpec::new(name, Kind::Builtin(kind), NodeCategory::Leaf, Children::None)
    }

    /// A skill: no children.
    pub const fn skill(name: &'static str) -> NodeSpec {
        NodeSpec::new(name, Kind::Skill, NodeCategory::Skill, Children::None)
    }

    /// The input port called `name`.
    pub fn input(&self, name: &str) -> Option<&PortSpec> {
        self.inputs.iter().find(|port| port.name == name)
    }

    /// The port a positional argument fills, when there is one.
    pub fn positional_port(&self) -> Option<&PortSpec> {
        self.positional.and_then(|name| self.input(name))
    }

    /// The ports without a default.
    pub fn required_inputs(&self) -> impl Iterator<Item = &PortSpec> {
        self.inputs.iter().filter(|port| port.is_required())
    }

    /// The field called `name` of the output record.
    pub fn output_field(&self, name: &str) -> Option<&Field> {
        self.output_fields.iter().find(|field| field.0 == name)
    }

    /// The first line of the description.
    pub fn summary(&self) -> &'static str {
        self.description.lines().next().unwrap_or("")
    }

    /// The signature as users write it, for help and hover text:
    /// `retry(attempts: int) { child }`, `detect_face(min_confidence: float = 0.5, …) -> face`.
    /// The positional port, if any, comes first.
    pub fn signature(&self) -> String {
        let mut ports: Vec<&PortSpec> = self.positional_port().into_iter().collect();
        ports.extend(self.inputs.iter().filter(|port| Some(port.name) != self.positional));
        let args: Vec<String> = ports
            .iter()
            .map(|port| match port.default {
                Some(default) => format!("{}: {} = {}", port.name, port.ty.name(), default),
                None => format!("{}: {}", port.name, port.ty.name()),
            })
            .collect();
        let mut out = self.name.to_string();
        if !args.is_empty() || self.category == NodeCategory::Skill {
            out.push('(');
            out.push_str(&args.join(", "));
            out.push(')');
        }
        match self.children {
            Children::None => {}
            Children::Exactly(1) => out.push_str(" { child }"),
            Children::Exactly(_) | Children::AtLeast(_) => out.push_str(" { children }"),
        }
        if let Some(output) = self.output {
            out.push_str(" -> ");
            out.push_str(output.name());
        }
        out
    }
}

/// Where the checker learns node kinds and skill signatures.
pub trait Catalog: Sync {
    fn lookup(&self, name: &str) -> Option<&NodeSpec>;
    /// every name, for "did you mean" and completion
    fn names(&self) -> Vec<&str>;
}

/// A catalogue of specs held in memory: the node kinds and the skills someone registered.
#[derive(Debug, Clone)]
pub struct Specs {
    /// Sorted by name, names unique.
    specs: Vec<&'static NodeSpec>,
}

impl Specs {
    /// The node kinds of [`nodes::ALL`] and `skills`.
    ///
    /// # Panics
    ///
    /// When two specs share a name: that is a programming error of whoever lists them.
    pub fn new(skills: impl IntoIterator<Item = &'static NodeSpec>) -> Self {
        let mut specs: Vec<&'static NodeSpec> = nodes::ALL.iter().copied().chain(skills).collect();
        specs.sort_by_key(|spec| spec.name);
        if let Some(pair) = specs.windows(2).find(|pair| pair[0].name == pair[1].name) {
            panic!("two specs are called `{}`", pair[0].name);
        }
        Specs { specs }
    }

    /// Every spec, sorted by name.
    pub fn specs(&self) -> impl Iterator<Item = &NodeSpec> {
        self.specs.iter().copied()
    }

    /// The specs of one category, sorted by name.
    pub fn of_category(&self, category: NodeCategory) -> impl Iterator<Item = &NodeSpec> {
        self.specs().filter(move |spec| spec.category == category)
    }

    /// The fields of a record type, for field checks on `face.name`: those of the first
    /// output of that type that declares fields. None for types without fields.
    pub fn fields_of(&self, ty: PortType) -> Option<&'static [Field]> {
        self.specs
            .iter()
            .find(|spec| spec.output == Some(ty) && !spec.output_fields.is_empty())
            .map(|spec| spec.output_fields)
    }
}

impl Catalog for Specs {
    fn lookup(&self, name: &str) -> Option<&NodeSpec> {
        self.specs.binary_search_by(|spec| spec.name.cmp(name)).ok().and_then(|index| self.specs.get(index).copied())
    }

    fn names(&self) -> Vec<&str> {
        self.specs.iter().map(|spec| spec.name).collect()
    }
}

/// The built-in node kinds alone: what a program may use with no skill registered.
pub fn node_kinds() -> &'static Specs {
    static CATALOG: OnceLock<Specs> = OnceLock::new();
    CATALOG.get_or_init(|| Specs::new([]))
}

/// The node kinds and the [`fixture`] skills, for `lang`'s tests and generators.
#[cfg(any(test, feature = "testgen"))]
pub fn fixture() -> &'static Specs {
    static CATALOG: OnceLock<Specs> = OnceLock::new();
    CATALOG.get_or_init(|| Specs::new(fixture::SKILLS.iter().copied()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn names_are_unique_and_sorted() {
        let names = fixture().names();
        let unique: HashSet<&str> = names.iter().copied().collect();
        assert_eq!(unique.len(), names.len());
        assert_eq!(names.len(), nodes::ALL.len() + fixture::SKILLS.len());
        let mut sorted = names.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, names);
    }

    /// Each built-in kind has one spec, and the spec's kind agrees with its category.
    #[test]
    fn node_kinds_are_one_variant_each() {
        let kinds: Vec<Kind> = nodes::ALL.iter().map(|spec| spec.kind).collect();
        for (i, kind) in kinds.iter().enumerate() {
            assert!(!kinds[..i].contains(kind), "{kind:?} has two specs");
        }
        for spec in fixture().specs() {
            assert_eq!(spec.kind == Kind::Skill, spec.category == NodeCategory::Skill, "{}", spec.name);
            assert_eq!(spec.turns.is_some(), matches!(spec.name, "invert" | "force_success" | "force_failure"));
            if !spec.ends_on.is_empty() {
                assert_eq!(spec.category, NodeCategory::Composite, "{}", spec.name);
            }
        }
    }

    #[test]
    fn turns_fix_a_decorators_outcome_only_when_it_is_fixed() {
        let invert = nodes::INVERT.turns.expect("invert turns");
        assert_eq!(invert.apply(Some(Always::Success)), Some(Always::Failure));
        assert_eq!(invert.apply(None), None);
        let force = nodes::FORCE_SUCCESS.turns.expect("force_success turns");
        assert_eq!(force.apply(None), Some(Always::Success));
        assert_eq!(force.apply(Some(Always::Running)), Some(Always::Running));
    }

    #[test]
    fn every_positional_names_an_input() {
        for spec in fixture().specs() {
            if let Some(positional) = spec.positional {
                assert!(spec.input(positional).is_some(), "{}: positional `{positional}` is not an input", spec.name);
            }
        }
    }

    #[test]
    fn lookup_finds_retry() {
        let retry = fixture().lookup("retry").expect("retry is built in");
        assert_eq!(retry.category, NodeCategory::Decorator);
        assert_eq!(retry.children, Children::Exactly(1));
        assert_eq!(retry.positional, Some("attempts"));
        let attempts = retry.input("attempts").expect("retry has attempts");
        assert_eq!(attempts.ty, PortType::Int);
        assert!(attempts.is_required());
        assert_eq!(retry.signature(), "retry(attempts: int) { child }");
        assert_eq!(fixture().lookup("detect_fase"), None);
    }

    #[test]
    fn special_forms_are_not_catalog_names() {
        for form in ["check", "do", "if", "else", "while", "switch", "for", "in", "tree", "import"] {
            assert_eq!(fixture().lookup(form), None, "{form}");
        }
    }

    #[test]
    fn ports_are_unique_and_described() {
        for spec in fixture().specs() {
            let mut seen = HashSet::new();
            for port in spec.inputs {
                assert!(seen.insert(port.name), "{}: port `{}` twice", spec.name, port.name);
                assert!(!port.description.is_empty(), "{}.{}", spec.name, port.name);
                if let Some(default) = port.default {
                    assert!(!default.is_empty(), "{}.{}: empty default", spec.name, port.name);
                }
            }
            let mut seen = HashSet::new();
            for field in spec.output_fields {
                assert!(seen.insert(field.0), "{}: field `{}` twice", spec.name, field.0);
            }
            assert!(!spec.description.is_empty(), "{}", spec.name);
        }
    }

    #[test]
    fn shapes_match_categories() {
        for spec in fixture().specs() {
            match spec.category {
                // `recovery` takes exactly its action and its recovery
                NodeCategory::Composite => {
                    assert!(matches!(spec.children, Children::AtLeast(1) | Children::Exactly(2)), "{}", spec.name);
                }
                NodeCategory::Decorator => assert_eq!(spec.children, Children::Exactly(1)),
                NodeCategory::Leaf => {
                    assert_eq!(spec.children, Children::None);
                    assert_eq!(spec.output, None, "{}", spec.name);
                }
                NodeCategory::Skill => {
                    assert_eq!(spec.children, Children::None);
                    assert_eq!(spec.positional, None, "{}", spec.name);
                    assert_eq!(spec.always, None, "{}", spec.name);
                }
            }
            if !spec.output_fields.is_empty() {
                assert!(
                    matches!(spec.output, Some(PortType::Record(_) | PortType::Person)),
                    "{}: fields without a record output",
                    spec.name
                );
            }
        }
    }

    /// Every example is one line, uses its node, and calls only catalog names.
    #[test]
    fn examples_use_only_builtin_names() {
        let catalog = fixture();
        for spec in catalog.specs() {
            let example = spec.example;
            assert!(!example.is_empty(), "{}: no example", spec.name);
            assert!(!example.contains('\n'), "{}: example spans lines", spec.name);
            assert!(!example.contains('{') || example.contains('}'), "{}", spec.name);
            let mut words = Vec::new();
            let mut in_string = false;
            let mut word = String::new();
            for c in example.chars() {
                if c == '"' {
                    in_string = !in_string;
                    continue;
                }
                if in_string {
                    assert_ne!(c, '{', "{}: interpolation in an example", spec.name);
                    continue;
                }
                if c.is_ascii_alphanumeric() || c == '_' {
                    word.push(c);
                    continue;
                }
                if !word.is_empty() {
                    words.push((std::mem::take(&mut word), c));
                }
            }
            if !word.is_empty() {
                words.push((word, ' '));
            }
            assert!(words.iter().any(|(w, _)| w == spec.name), "{}: example does not use it", spec.name);
            // A word followed by `(` is a call of a node kind or skill.
            for (w, next) in &words {
                assert!(*next != '(' || catalog.lookup(w).is_some(), "{}: example calls unknown `{w}`", spec.name);
            }
        }
    }

    #[test]
    fn type_names_round_trip() {
        for name in PortType::USER_NAMES {
            let ty = PortType::from_name(name).expect("a user type name");
            assert_eq!(ty.name(), *name);
        }
        assert_eq!(PortType::from_name("face"), None);
        assert_eq!(PortType::Record("face").name(), "face");
    }

    #[test]
    fn accepts_follows_the_documented_rules() {
        assert!(PortType::Float.accepts(PortType::Int));
        assert!(!PortType::Int.accepts(PortType::Float));
        assert!(PortType::Place.accepts(PortType::String));
        assert!(PortType::Place.accepts(PortType::List));
        assert!(PortType::Person.accepts(PortType::String));
        assert!(PortType::Person.accepts(PortType::Record("face")));
        assert!(!PortType::Person.accepts(PortType::Record("intent")));
        assert!(PortType::Map.accepts(PortType::Record("risk")));
        assert!(PortType::Duration.accepts(PortType::Any));
        assert!(!PortType::Duration.accepts(PortType::Distance));
    }

    #[test]
    fn record_fields_are_found() {
        let catalog = fixture();
        let face = catalog.fields_of(PortType::Record("face")).expect("face fields");
        assert!(face.iter().any(|field| field.0 == "name"));
        let person = catalog.fields_of(PortType::Person).expect("person fields");
        assert!(person.iter().any(|field| field.0 == "name"));
        assert_eq!(catalog.fields_of(PortType::Int), None);
        // Every record type a skill outputs has its fields somewhere.
        for spec in catalog.specs() {
            if let Some(ty @ PortType::Record(_)) = spec.output {
                assert!(catalog.fields_of(ty).is_some(), "{}", spec.name);
            }
        }
    }
}
