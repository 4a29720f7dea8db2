//! Generators of large, realistic `.tree` programs for the parse + check bench, the limit
//! tests and fuzz seeds. Compiled only for tests and under the `testgen` feature.
//!
//! [`large_program`] writes many trees with parameters, subtree calls to earlier trees (so
//! never recursion), labelled composites and decorators, skill calls whose arguments follow
//! the catalog's signatures, `-> name` bindings that later `check`s, conditions and string
//! interpolations read, `if`/`switch`/`for`/`while`/`do`, and comments. It is laid out as
//! people write: two spaces a level, short composites on one line
//! (`sequence { detect_face() -> face_3  check face_3.known }`), the rest a node a line.
//! That comes to about 32 bytes a node, 32,000 nodes a megabyte (the hand-written
//! `trees/` take about 43); [`program_with_nodes`] sizes a program by its node count.
//!
//! The same seed always gives the same text: the generator draws from a seeded `rand_pcg`
//! generator and reads nothing else.

use crate::ast::{Block, File, Node, NodeKind};
use crate::catalog::{self, Catalog, NodeCategory, NodeSpec, PortType};

/// A valid program of about `target_bytes` bytes (a little more, never much less), the
/// same for the same `seed`. It ends with `tree main`, which no other tree calls.
pub fn large_program(target_bytes: usize, seed: u64) -> String {
    let mut gen = Gen::new(seed);
    gen.program(target_bytes);
    gen.out
}

/// A program like [`large_program`] with about `nodes` nodes (within a few per cent):
/// generated twice, the second time at the size the first one's density asks for.
pub fn program_with_nodes(nodes: usize, seed: u64) -> String {
    let probe_bytes = nodes.saturating_mul(32).max(4096);
    let probe = large_program(probe_bytes, seed);
    let (file, _) = crate::parse(crate::diag::FileId(0), &probe);
    let found = count_nodes(&file).max(1);
    let bytes = (probe.len() as f64 * nodes as f64 / found as f64) as usize;
    large_program(bytes, seed)
}

/// The text of a syntax error that [`with_error_near_end`] inserts, alone on its line.
pub const ERROR_LINE: &str = "say(text \"the colon after `text` is missing\")";

/// `program` with one syntax error ([`ERROR_LINE`]) as the first node of its last tree, so
/// that every tree before it still parses and the error lies near the end of the file.
pub fn with_error_near_end(program: String) -> String {
    let mut program = program;
    let last_tree = program.rfind("\ntree ").map(|at| at + 1).or_else(|| program.starts_with("tree ").then_some(0));
    let body = last_tree.and_then(|at| program[at..].find("{\n").map(|brace| at + brace + 2));
    match body {
        Some(at) => program.insert_str(at, &format!("  {ERROR_LINE}\n")),
        None => program.push_str(&format!("\ntree broken {{\n  {ERROR_LINE}\n}}\n")),
    }
    program
}

/// How many nodes the trees of `file` hold: calls, checks, scripts and the special forms,
/// at every depth (arguments and values are not nodes).
pub fn count_nodes(file: &File) -> usize {
    fn block(b: &Block) -> usize {
        b.nodes.iter().map(node).sum()
    }
    fn node(n: &Node) -> usize {
        1 + match &n.kind {
            NodeKind::Call(call) => call.children.as_ref().map_or(0, block),
            NodeKind::Check(_) | NodeKind::Do(_) => 0,
            NodeKind::If(n) => block(&n.then) + n.otherwise.as_ref().map_or(0, block),
            NodeKind::While(n) => block(&n.body) + n.otherwise.as_ref().map_or(0, block),
            NodeKind::Switch(n) => n.arms.iter().map(|arm| block(&arm.body)).sum(),
            NodeKind::For(n) => block(&n.body),
        }
    }
    file.trees.iter().map(|tree| block(&tree.body)).sum()
}

/// The seeded generator, with the few draws the generator needs.
struct Rng(rand_pcg::Pcg64Mcg);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }

    /// A number in `0..n`; `n` must not be 0.
    fn below(&mut self, n: usize) -> usize {
        rand::RngExt::random_range(&mut self.0, 0..n.max(1))
    }

    /// A number in `lo..=hi`.
    fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.below(hi - lo + 1)
    }

    fn chance(&mut self, percent: u64) -> bool {
        rand::RngExt::random_range(&mut self.0, 0..100) < percent
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const PLACES: &[&str] = &[
    "cafe",
    "toilets",
    "ticket office",
    "platform 1",
    "platform 2",
    "entrance",
    "kiosk",
    "lift",
    "information desk",
    "waiting room",
    "bookshelf",
    "coffee table",
];
const PEOPLE: &[&str] = &["Alice", "Bob", "Chidi", "Dana", "Emil", "Farah", "Goran", "Hana"];
const PHRASES: &[&str] = &[
    "Hello!",
    "How can I help?",
    "Follow me.",
    "Mind the gap!",
    "Goodbye!",
    "This way.",
    "Sorry?",
    "Have a nice day!",
    "Please wait here.",
    "The toilets are to your left.",
    "The next train leaves from platform 2.",
    "Say \\\"cheese\\\"!",
    "One moment,\\nplease.",
];
/// Sentences with one `{}` where an interpolation goes, by the type of what goes there.
const STRING_TEMPLATES: &[&str] = &["Hi {}!", "Welcome back, {}!", "I heard: {}", "Noted: {}", "You want {}?"];
const FLOAT_TEMPLATES: &[&str] = &["I am {} sure.", "Risk: {}"];
const PLACE_TEMPLATES: &[&str] = &["This is the {}.", "To the {}!"];
const LABELS: &[&str] = &[
    "greet the visitor",
    "find someone to help",
    "offer help",
    "handle the answer",
    "stay safe",
    "look around",
    "say goodbye",
    "lead the way",
    "check the platform",
    "recover",
    "serve visitor",
    "wait for a reply",
];
const COMMENTS: &[&str] = &[
    "look for someone to talk to",
    "the visitor may already have left",
    "keep a comfortable distance",
    "TODO: tune this timeout on the real robot",
    "known faces get a personal greeting",
    "nothing else to do: go back to the dock",
    "ask at most twice, people find more annoying",
    "the station master wants this logged",
];
const DURATIONS: &[&str] = &["500ms", "1s", "2s", "5s", "10s", "30s", "1.5min", "250ms"];
const ANGLES: &[&str] = &["0deg", "30deg", "90deg", "45deg", "180deg", "1.2rad"];
const DISTANCES: &[&str] = &["0.5m", "1.2m", "2.0m", "40cm", "1m", "1.5m"];
const VERBS: &[&str] = &["greet", "guide", "tour", "serve", "patrol", "assist", "announce", "escort", "watch", "help"];
const NOUNS: &[&str] =
    &["visitor", "platform", "cafe", "entrance", "lobby", "kiosk", "queue", "traveller", "guest", "desk"];
/// Switch labels known for a record's `label` field, by record type.
const INTENT_LABELS: &[&str] = &["greeting", "goodbye", "bathroom", "tour", "time", "add_to_db"];
const INTENTION_LABELS: &[&str] = &["meeting", "leaving", "crossing_left", "crossing_right", "standing"];
const MOOD_LABELS: &[&str] = &["confident", "suspicious"];
const ANSWERS: &[&str] = &["yes", "no", "maybe", "the cafe", "the toilets"];
const CONTACT_PARTS: &[&str] = &["arm", "body"];
const QUESTIONS: &[&str] = &["Can I help?", "Where to?", "Your name?", "A tour?", "Yes or no?"];
/// Skills a real tree calls most; picked half of the time.
const COMMON_SKILLS: &[&str] =
    &["say", "navigate", "detect_face", "listen", "ask", "classify_intent", "approach", "turn_to"];
/// Parameters a tree may declare: name, type, default (`None` = required).
const PARAMS: &[(&str, PortType, Option<&str>)] = &[
    ("who", PortType::Person, None),
    ("destination", PortType::Place, Some("\"cafe\"")),
    ("stops", PortType::List, Some("[\"cafe\", \"kiosk\", \"platform 1\"]")),
    ("pause", PortType::Duration, Some("2s")),
    ("topic", PortType::String, Some("\"the station\"")),
    ("tries", PortType::Int, Some("3")),
    ("threshold", PortType::Float, Some("0.6")),
    ("gap", PortType::Distance, Some("1.2m")),
];

/// Deepest indentation at which a composite, decorator or special form may open.
const MAX_DEPTH: usize = 4;

/// Whether a name (or its field `field`) of type `value` makes sense for a port of type
/// `port`: what the checker accepts, narrowed to what a person would write — a place from
/// a place or a goal's `place`, a person from a person, a face or a `name`.
fn fits(port: PortType, value: PortType, field: Option<&str>) -> bool {
    match port {
        PortType::Place | PortType::Any => value == PortType::Place || field == Some("place"),
        PortType::Person => {
            matches!(value, PortType::Person | PortType::Record("face"))
                || (field == Some("name") && value == PortType::String)
        }
        PortType::String => value == PortType::String && matches!(field, None | Some("text")),
        PortType::Int
        | PortType::Float
        | PortType::Bool
        | PortType::Duration
        | PortType::Angle
        | PortType::Distance
        | PortType::List
        | PortType::Map
        | PortType::Record(_) => port == value,
    }
}

/// A tree defined so far, for subtree calls.
struct TreeSig {
    name: String,
    params: Vec<(&'static str, PortType, bool)>,
}

/// A name in scope: a parameter, a `-> name` binding or a `for` variable.
struct Var {
    name: String,
    ty: PortType,
    read: bool,
}

/// Whether a block runs its children as a sequence, where a binding can be followed by
/// the nodes that read it, or picks among them.
#[derive(Clone, Copy, PartialEq)]
enum Flow {
    Seq,
    Alt,
    /// The one child of a decorator.
    Single,
}

struct Gen {
    rng: Rng,
    seed: u64,
    out: String,
    trees: Vec<TreeSig>,
    vars: Vec<Var>,
    /// Where each open block's names start in `vars`.
    frames: Vec<usize>,
    /// Numbers the bindings of a tree: `face_3`.
    counter: usize,
    skills: Vec<&'static NodeSpec>,
    composites: Vec<&'static NodeSpec>,
    decorators: Vec<&'static NodeSpec>,
}

impl Gen {
    fn new(seed: u64) -> Gen {
        let catalog = catalog::fixture();
        Gen {
            rng: Rng::new(seed),
            seed,
            out: String::new(),
            trees: Vec::new(),
            vars: Vec::new(),
            frames: Vec::new(),
            counter: 0,
            skills: catalog.of_category(NodeCategory::Skill).collect(),
            // Nav2's composites are not drawn: the programs stay those that the benches'
            // figures were measured on, and `recovery` takes exactly two children
            composites: catalog
                .of_category(NodeCategory::Composite)
                .filter(|spec| !matches!(spec.name, "parallel_all" | "pipeline_sequence" | "recovery" | "round_robin"))
                .collect(),
            decorators: catalog.of_category(NodeCategory::Decorator).collect(),
        }
    }

    fn line(&mut self, depth: usize, text: &str) {
        for _ in 0..depth {
            self.out.push_str("  ");
        }
        self.out.push_str(text);
        self.out.push('\n');
    }

    fn program(&mut self, target: usize) {
        self.out.push_str(&format!("//! Generated by `lang::testgen::large_program` (seed {}).\n", self.seed));
        self.out.push_str("//! Many small behaviours of a station robot; `main` is last and calls a few.\n\n");
        let mut index = 0;
        while self.out.len() < target {
            self.tree(index);
            index += 1;
        }
        self.main_tree();
    }

    fn tree(&mut self, index: usize) {
        let name = format!("{}_{}_{index}", self.rng.pick(VERBS), self.rng.pick(NOUNS));
        let verb = *self.rng.pick(&["Helps to", "Tries to", "Knows how to"]);
        let label = *self.rng.pick(LABELS);
        self.line(0, &format!("/// {verb} {label}."));
        if self.rng.chance(15) {
            self.line(0, "///");
            self.line(0, "/// Called by the trees after it; it calls only trees before it.");
        }
        let mut params: Vec<(&'static str, PortType, bool)> = Vec::new();
        let mut header = Vec::new();
        for _ in 0..self.rng.below(4) {
            let &(pname, ty, default) = self.rng.pick(PARAMS);
            if params.iter().any(|p| p.0 == pname) {
                continue;
            }
            let default = if default.is_none() || self.rng.chance(30) { None } else { default };
            header.push(match default {
                Some(value) => format!("{pname}: {} = {value}", ty.name()),
                None => format!("{pname}: {}", ty.name()),
            });
            params.push((pname, ty, default.is_none()));
        }
        let header =
            if header.is_empty() && self.rng.chance(50) { String::new() } else { format!("({})", header.join(", ")) };
        self.line(0, &format!("tree {name}{header} {{"));
        self.counter = 0;
        self.frames.push(self.vars.len());
        for &(pname, ty, _) in &params {
            self.vars.push(Var { name: pname.to_owned(), ty, read: false });
        }
        if self.rng.chance(70) {
            let spec = *self.rng.pick(&self.composites);
            let spec = if spec.name == "parallel" { self.composites[0] } else { spec };
            self.composite(1, "", spec, true);
        } else {
            for _ in 0..self.rng.range(2, 5) {
                self.step(1);
            }
        }
        self.close_frame(1);
        self.line(0, "}");
        self.out.push('\n');
        self.trees.push(TreeSig { name, params });
    }

    fn main_tree(&mut self) {
        self.line(0, "/// The entry point: keep everyone safe, then serve whoever comes.");
        self.line(0, "tree main {");
        self.counter = 0;
        self.frames.push(self.vars.len());
        self.line(1, "reactive_fallback \"station master\" {");
        self.line(2, "sequence \"stay safe\" {");
        self.line(3, "anticipate_contact(horizon: 2s) -> risk");
        self.line(3, "check risk.max > 0.6");
        self.line(3, "retract_arm()");
        self.line(2, "}");
        self.line(2, "sequence \"serve\" {");
        let first = self.trees.len().saturating_sub(4);
        for index in first..self.trees.len() {
            let call = self.subtree_call(index);
            self.line(3, &call);
        }
        self.line(3, "log(\"served a visitor\")");
        self.line(2, "}");
        self.line(2, "go_home()");
        self.line(1, "}");
        self.close_frame(1);
        self.line(0, "}");
    }

    fn open_frame(&mut self) {
        self.frames.push(self.vars.len());
    }

    /// Reads every unread name of the innermost block, then forgets them.
    fn close_frame(&mut self, depth: usize) {
        let start = self.frames.pop().unwrap_or(0);
        for index in start..self.vars.len() {
            if !self.vars[index].read {
                self.consume(depth, index);
            }
        }
        self.vars.truncate(start);
    }

    /// One or more nodes in a sequence: a unit, or a binding and what reads it.
    fn step(&mut self, depth: usize) {
        if self.rng.chance(3) {
            let comment = *self.rng.pick(COMMENTS);
            self.line(depth, &format!("// {comment}"));
        } else if self.rng.chance(1) {
            let comment = *self.rng.pick(COMMENTS);
            self.line(depth, &format!("/* {comment} */"));
        }
        if self.rng.chance(30) && self.bind_step(depth) {
            return;
        }
        self.unit(depth, "", Flow::Seq);
    }

    /// Exactly one node, whose own bindings stay inside it.
    fn unit(&mut self, depth: usize, prefix: &str, flow: Flow) {
        let nest = match depth {
            0..=2 => 30,
            3 => 22,
            4 => 12,
            _ => 0,
        };
        let roll = self.rng.below(100);
        if depth <= MAX_DEPTH && roll < nest {
            if self.rng.chance(35) {
                let mut spec = *self.rng.pick(&self.decorators);
                // `force_failure` would make what follows in a sequence unreachable, and
                // `force_success` what follows in a fallback
                let unreachable: &[&str] = match flow {
                    Flow::Seq => &["force_failure"],
                    Flow::Alt => &["force_success"],
                    // `invert { force_failure { … } }` always succeeds
                    Flow::Single => &["force_failure", "force_success"],
                };
                if unreachable.contains(&spec.name) {
                    spec = self.decorators[0];
                }
                self.decorator(depth, prefix, spec);
            } else {
                let spec = *self.rng.pick(&self.composites);
                self.composite(depth, prefix, spec, false);
            }
        } else if depth <= MAX_DEPTH && roll < nest + 9 {
            self.special(depth, prefix);
        } else if roll < nest + 18 && !self.trees.is_empty() {
            let index = self.rng.below(self.trees.len());
            let call = self.subtree_call(index);
            self.line(depth, &format!("{prefix}{call}"));
        } else if roll < nest + 28 {
            let check = self.condition();
            self.line(depth, &format!("{prefix}check {check}"));
        } else if roll < nest + 64 {
            let inline = self.inline_composite();
            self.line(depth, &format!("{prefix}{inline}"));
        } else {
            let leaf = self.leaf();
            let trailing = if self.rng.chance(4) { format!("  // {}", self.rng.pick(COMMENTS)) } else { String::new() };
            self.line(depth, &format!("{prefix}{leaf}{trailing}"));
        }
    }

    /// `detect_face() -> face_3`, and maybe at once what reads it. False when no skill
    /// with an output could be called here.
    fn bind_step(&mut self, depth: usize) -> bool {
        let with_output: Vec<&'static NodeSpec> = self.skills.iter().copied().filter(|s| s.output.is_some()).collect();
        let spec = *self.rng.pick(&with_output);
        let (Some(call), Some(ty)) = (self.skill_call(spec), spec.output) else {
            return false;
        };
        self.counter += 1;
        let base = match ty {
            PortType::Record(name) => name,
            PortType::Person => "visitor",
            PortType::Distance => "comfort",
            PortType::Int
            | PortType::Float
            | PortType::Bool
            | PortType::String
            | PortType::Duration
            | PortType::Angle
            | PortType::List
            | PortType::Map
            | PortType::Any
            | PortType::Place => "value",
        };
        let name = format!("{base}_{}", self.counter);
        self.line(depth, &format!("{call} -> {name}"));
        self.vars.push(Var { name, ty, read: false });
        if self.rng.chance(60) {
            let index = self.vars.len() - 1;
            self.consume(depth, index);
        }
        true
    }

    /// A leaf without a binding: a skill, `wait`, `log`, `do`.
    fn leaf(&mut self) -> String {
        if self.rng.chance(30) {
            return self.short_leaf();
        }
        match self.rng.below(10) {
            0 => format!("wait({})", self.rng.pick(DURATIONS)),
            1 => {
                let text = self.string_value();
                format!("log({text})")
            }
            2 if self.rng.chance(50) => {
                let script = *self.rng.pick(&[
                    "global.visits += 1;",
                    "global.last_place = \"entrance\";",
                    "let n = global.visits; global.visits = n + 1;",
                    "if global.visits > 100 { global.visits = 0; }",
                ]);
                format!("do {{ {script} }}")
            }
            _ => {
                for _ in 0..4 {
                    let spec = self.some_skill();
                    if let Some(call) = self.skill_call(spec) {
                        if spec.name == "follow" {
                            return format!("timeout(30s) {{ {call} }}");
                        }
                        return call;
                    }
                }
                "stop()".to_owned()
            }
        }
    }

    fn some_skill(&mut self) -> &'static NodeSpec {
        if self.rng.chance(50) {
            let name = *self.rng.pick(COMMON_SKILLS);
            if let Some(spec) = catalog::fixture().lookup(name) {
                return spec;
            }
        }
        self.skills[self.rng.below(self.skills.len())]
    }

    /// `name(port: value, …)`, or None when a required port cannot be filled here.
    fn skill_call(&mut self, spec: &'static NodeSpec) -> Option<String> {
        let mut args = Vec::new();
        for port in spec.inputs {
            if !port.is_required() && !self.rng.chance(12) {
                continue;
            }
            let value = match (spec.name, port.name) {
                (_, "question") => Some(format!("\"{}\"", self.rng.pick(QUESTIONS))),
                ("enrol", "name") => Some(format!("\"{}\"", self.rng.pick(PEOPLE))),
                _ => self.value(port.ty),
            };
            match value {
                Some(value) => args.push(format!("{}: {value}", port.name)),
                None if port.is_required() => return None,
                None => {}
            }
        }
        Some(format!("{}({})", spec.name, args.join(", ")))
    }

    /// `tour_3(stops: […])`: every required parameter and a few optional ones.
    fn subtree_call(&mut self, index: usize) -> String {
        let params = self.trees[index].params.clone();
        let mut args = Vec::new();
        for (pname, ty, required) in params {
            if !required && !self.rng.chance(30) {
                continue;
            }
            let value = self.value(ty).unwrap_or_else(|| "\"\"".to_owned());
            args.push(format!("{pname}: {value}"));
        }
        let name = &self.trees[index].name;
        if args.is_empty() && self.rng.chance(50) {
            name.clone()
        } else {
            format!("{name}({})", args.join(", "))
        }
    }

    /// A value of type `ty`: often a name or field in scope, else a literal. None for a
    /// record type with nothing in scope.
    fn value(&mut self, ty: PortType) -> Option<String> {
        let mut candidates: Vec<(usize, Option<&'static str>)> = Vec::new();
        for (index, var) in self.vars.iter().enumerate() {
            if fits(ty, var.ty, None) {
                candidates.push((index, None));
            }
            for field in catalog::fixture().fields_of(var.ty).unwrap_or(&[]) {
                if fits(ty, field.1, Some(field.0)) {
                    candidates.push((index, Some(field.0)));
                }
            }
        }
        if !candidates.is_empty() && (self.rng.chance(60) || matches!(ty, PortType::Record(_))) {
            let (index, field) = *self.rng.pick(&candidates);
            let var = &mut self.vars[index];
            var.read = true;
            return Some(match field {
                Some(field) => format!("{}.{field}", var.name),
                None => var.name.clone(),
            });
        }
        Some(match ty {
            PortType::Int => self.rng.range(1, 5).to_string(),
            PortType::Float => format!("0.{}", self.rng.range(3, 9)),
            PortType::Bool => (*self.rng.pick(&["true", "false"])).to_owned(),
            PortType::String => self.string_value(),
            PortType::Duration => (*self.rng.pick(DURATIONS)).to_owned(),
            PortType::Angle => (*self.rng.pick(ANGLES)).to_owned(),
            PortType::Distance => (*self.rng.pick(DISTANCES)).to_owned(),
            PortType::List => {
                let a = self.rng.pick(PLACES);
                let b = self.rng.pick(PLACES);
                format!("[\"{a}\", \"{b}\"]")
            }
            PortType::Map => format!("{{x: {}.5, y: -{}.0}}", self.rng.below(10), self.rng.below(10)),
            PortType::Any => format!("\"{}\"", self.rng.pick(PLACES)),
            PortType::Place => match self.rng.below(10) {
                0 => format!("[{}.5, -{}.0]", self.rng.below(20), self.rng.below(20)),
                1 => format!(
                    "{{x: {}.0, y: {}.5, heading: {}}}",
                    self.rng.below(20),
                    self.rng.below(20),
                    self.rng.pick(ANGLES)
                ),
                _ => format!("\"{}\"", self.rng.pick(PLACES)),
            },
            PortType::Person => match self.rng.below(8) {
                0 => "\"\"".to_owned(),
                _ => format!("\"{}\"", self.rng.pick(PEOPLE)),
            },
            PortType::Record(_) => return None,
        })
    }

    /// A string literal, sometimes interpolating a name or field in scope.
    fn string_value(&mut self) -> String {
        if self.rng.chance(40) {
            if let Some((expr, ty)) = self.readable_typed(&[PortType::String, PortType::Float, PortType::Place]) {
                let template = match ty {
                    PortType::Float => *self.rng.pick(FLOAT_TEMPLATES),
                    PortType::Place => *self.rng.pick(PLACE_TEMPLATES),
                    PortType::Int
                    | PortType::Bool
                    | PortType::String
                    | PortType::Duration
                    | PortType::Angle
                    | PortType::Distance
                    | PortType::List
                    | PortType::Map
                    | PortType::Any
                    | PortType::Person
                    | PortType::Record(_) => *self.rng.pick(STRING_TEMPLATES),
                };
                return format!("\"{}\"", template.replace("{}", &format!("{{{expr}}}")));
            }
        }
        format!("\"{}\"", self.rng.pick(PHRASES))
    }

    /// A name or field in scope of one of `types`, marked as read, preferring unread ones.
    fn readable(&mut self, types: &[PortType]) -> Option<String> {
        self.readable_typed(types).map(|(path, _)| path)
    }

    /// [`Gen::readable`], with the type of what it found.
    fn readable_typed(&mut self, types: &[PortType]) -> Option<(String, PortType)> {
        let mut candidates: Vec<(usize, Option<&'static str>, PortType)> = Vec::new();
        for (index, var) in self.vars.iter().enumerate() {
            if types.contains(&var.ty) {
                candidates.push((index, None, var.ty));
            }
            for field in catalog::fixture().fields_of(var.ty).unwrap_or(&[]) {
                if types.contains(&field.1) {
                    candidates.push((index, Some(field.0), field.1));
                }
            }
        }
        if candidates.is_empty() {
            return None;
        }
        let unread: Vec<_> = candidates.iter().copied().filter(|c| !self.vars[c.0].read).collect();
        let (index, field, ty) = if unread.is_empty() { *self.rng.pick(&candidates) } else { *self.rng.pick(&unread) };
        let var = &mut self.vars[index];
        var.read = true;
        let path = match field {
            Some(field) => format!("{}.{field}", var.name),
            None => var.name.clone(),
        };
        Some((path, ty))
    }

    /// A rhai condition over names in scope or `global.*`.
    fn condition(&mut self) -> String {
        let mut candidates: Vec<(usize, Option<&'static str>, PortType)> = Vec::new();
        for (index, var) in self.vars.iter().enumerate() {
            if matches!(var.ty, PortType::Int | PortType::Float | PortType::String | PortType::Bool) {
                candidates.push((index, None, var.ty));
            }
            for field in catalog::fixture().fields_of(var.ty).unwrap_or(&[]) {
                if matches!(field.1, PortType::Float | PortType::String | PortType::Bool) {
                    candidates.push((index, Some(field.0), field.1));
                }
            }
        }
        let unread: Vec<_> = candidates.iter().copied().filter(|c| !self.vars[c.0].read).collect();
        let pool = if unread.is_empty() { candidates } else { unread };
        if pool.is_empty() || self.rng.chance(15) {
            return (*self.rng.pick(&[
                "global.battery > 0.2",
                "global.visits < 100",
                "global.open",
                "!global.emergency",
                "global.queue_length > 0 && global.open",
            ]))
            .to_owned();
        }
        let (index, field, ty) = *self.rng.pick(&pool);
        let var = &mut self.vars[index];
        var.read = true;
        let path = match field {
            Some(field) => format!("{}.{field}", var.name),
            None => var.name.clone(),
        };
        match ty {
            PortType::Bool if self.rng.chance(30) => format!("!{path}"),
            PortType::Bool => path,
            PortType::Int => format!("{path} > {}", self.rng.below(3)),
            PortType::Float => format!("{path} {} 0.{}", self.rng.pick(&[">", "<", ">="]), self.rng.range(2, 8)),
            PortType::String if field == Some("text") => format!("{path}.contains(\"{}\")", self.rng.pick(ANSWERS)),
            PortType::String => format!("{path} != \"\""),
            PortType::Duration
            | PortType::Angle
            | PortType::Distance
            | PortType::List
            | PortType::Map
            | PortType::Any
            | PortType::Place
            | PortType::Person
            | PortType::Record(_) => format!("{path} != ()"),
        }
    }

    /// Nodes that read `vars[index]`.
    fn consume(&mut self, depth: usize, index: usize) {
        self.vars[index].read = true;
        let name = self.vars[index].name.clone();
        let ty = self.vars[index].ty;
        let fields = catalog::fixture().fields_of(ty).unwrap_or(&[]);
        let pick = |rng: &mut Rng, want: PortType| {
            let matching: Vec<&str> = fields.iter().filter(|f| f.1 == want).map(|f| f.0).collect();
            (!matching.is_empty()).then(|| *rng.pick(&matching))
        };
        if !fields.is_empty() {
            let bool_field = pick(&mut self.rng, PortType::Bool);
            let float_field = pick(&mut self.rng, PortType::Float);
            let string_field = pick(&mut self.rng, PortType::String);
            let roll = self.rng.below(100);
            if let (Some(field), true) = (bool_field, roll < 35 && depth <= MAX_DEPTH) {
                self.line(depth, &format!("if {name}.{field} {{"));
                self.open_frame();
                let text = self.string_value();
                self.line(depth + 1, &format!("say(text: {text})"));
                self.close_frame(depth + 1);
                self.line(depth, "} else {");
                let leaf = self.leaf();
                self.line(depth + 1, &leaf);
                self.line(depth, "}");
            } else if let (Some(field), true) = (string_field, roll < 50 && depth <= MAX_DEPTH) {
                self.switch_on(depth, "", &format!("{name}.{field}"), ty, field);
            } else if let (Some(field), true) = (float_field, roll < 75) {
                let bound = self.rng.range(3, 8);
                self.line(depth, &format!("check {name}.{field} > 0.{bound}"));
            } else if let Some(field) = string_field {
                let template = *self.rng.pick(STRING_TEMPLATES);
                let text = template.replace("{}", &format!("{{{name}.{field}}}"));
                self.line(depth, &format!("say(text: \"{text}\")"));
            } else {
                self.line(depth, &format!("log(\"{name}: {{{name}}}\")"));
            }
            return;
        }
        let text = match ty {
            PortType::Person => format!("approach(person: {name})"),
            PortType::Place => format!("navigate(to: {name})"),
            PortType::Distance => {
                let who = self.value(PortType::Person).unwrap_or_else(|| "\"\"".to_owned());
                format!("approach(person: {who}, distance: {name})")
            }
            PortType::Duration => format!("wait({name})"),
            PortType::String => format!("say(text: \"About {{{name}}}:\")"),
            PortType::Int => format!("retry({name}) {{ navigate(to: \"{}\") }}", self.rng.pick(PLACES)),
            PortType::Float => format!("detect_face(min_confidence: {name})"),
            PortType::Angle => format!("turn_to(target: {name})"),
            PortType::List if depth <= MAX_DEPTH => {
                let var = self.loop_var();
                self.line(depth, &format!("for {var} in {name} {{"));
                self.line(depth + 1, &format!("navigate(to: {var})"));
                self.line(depth + 1, &format!("say(text: \"This is the {{{var}}}.\")"));
                self.line(depth, "}");
                return;
            }
            PortType::List | PortType::Bool | PortType::Map | PortType::Any | PortType::Record(_) => {
                format!("log(\"{name}: {{{name}}}\")")
            }
        };
        self.line(depth, &text);
    }

    /// `sequence "label" {` … `}` with two to five children.
    fn composite(&mut self, depth: usize, prefix: &str, spec: &'static NodeSpec, root: bool) {
        let args = if spec.name == "parallel" { "(success: 1)" } else { "" };
        let label = if root || self.rng.chance(40) { format!(" \"{}\"", self.rng.pick(LABELS)) } else { String::new() };
        self.line(depth, &format!("{prefix}{}{args}{label} {{", spec.name));
        self.open_frame();
        let flow = if spec.name.contains("sequence") { Flow::Seq } else { Flow::Alt };
        let count = if root { self.rng.range(8, 16) } else { self.rng.range(2, 5) };
        for i in 0..count {
            if flow == Flow::Seq {
                self.step(depth + 1);
            } else if i + 1 == count && spec.name == "fallback" && self.rng.chance(25) {
                self.line(depth + 1, "succeed");
            } else {
                self.unit(depth + 1, "", Flow::Alt);
            }
        }
        self.close_frame(depth + 1);
        self.line(depth, "}");
    }

    /// `retry(3) "label" { child }`
    fn decorator(&mut self, depth: usize, prefix: &str, spec: &'static NodeSpec) {
        let args = match spec.positional_port() {
            Some(port) if port.is_required() || self.rng.chance(60) => {
                let value = match port.ty {
                    PortType::Int => self.rng.range(2, 5).to_string(),
                    PortType::Float => format!("{}.0", self.rng.range(1, 5)),
                    PortType::Duration => (*self.rng.pick(DURATIONS)).to_owned(),
                    PortType::Bool
                    | PortType::String
                    | PortType::Angle
                    | PortType::Distance
                    | PortType::List
                    | PortType::Map
                    | PortType::Any
                    | PortType::Place
                    | PortType::Person
                    | PortType::Record(_) => self.value(port.ty).unwrap_or_default(),
                };
                if self.rng.chance(15) {
                    format!("({}: {value})", port.name)
                } else {
                    format!("({value})")
                }
            }
            Some(_) | None => String::new(),
        };
        let label = if self.rng.chance(15) { format!(" \"{}\"", self.rng.pick(LABELS)) } else { String::new() };
        let head = format!("{}{args}{label}", spec.name);
        self.open_frame();
        if self.rng.chance(70) {
            let leaf = if self.rng.chance(50) { self.short_leaf() } else { self.leaf() };
            self.line(depth, &format!("{prefix}{head} {{ {leaf} }}"));
        } else {
            self.line(depth, &format!("{prefix}{head} {{"));
            self.unit(depth + 1, "", Flow::Single);
            self.line(depth, "}");
        }
        self.frames.pop();
    }

    /// `fallback { navigate(to: "cafe")  say(text: "…") }` on one line, or
    /// `sequence { detect_face() -> face_3  check face_3.known }`.
    fn inline_composite(&mut self) -> String {
        if self.rng.chance(35) {
            if let Some(line) = self.inline_binding() {
                return line;
            }
        }
        let spec = *self.rng.pick(&["sequence", "fallback", "reactive_sequence", "sequence", "parallel(success: 1)"]);
        let mut children = Vec::new();
        for _ in 0..self.rng.range(2, 3) {
            children.push(self.short_leaf());
        }
        if self.rng.chance(40) {
            let check = self.condition();
            children.push(format!("check {check}"));
        }
        format!("{spec} {{ {} }}", children.join("  "))
    }

    /// `sequence { detect_face() -> face_3  check face_3.known }`: a binding read at once.
    fn inline_binding(&mut self) -> Option<String> {
        let spec =
            *self.rng.pick(&["detect_face", "listen", "detect_mood", "anticipate_contact", "detect_perturbation"]);
        let spec = catalog::fixture().lookup(spec)?;
        let call = self.skill_call(spec)?;
        let fields: Vec<_> = catalog::fixture()
            .fields_of(spec.output?)?
            .iter()
            .filter(|f| matches!(f.1, PortType::Bool | PortType::Float | PortType::String))
            .collect();
        if fields.is_empty() {
            return None;
        }
        let &&(field, ty, _) = self.rng.pick(&fields);
        self.counter += 1;
        let name = format!("{}_{}", spec.output?.name(), self.counter);
        let read = match ty {
            PortType::Bool => format!("check {name}.{field}"),
            PortType::Float => format!("check {name}.{field} < 0.{}", self.rng.range(3, 8)),
            PortType::String => format!("log(\"{{{name}.{field}}}\")"),
            PortType::Int
            | PortType::Duration
            | PortType::Angle
            | PortType::Distance
            | PortType::List
            | PortType::Map
            | PortType::Any
            | PortType::Place
            | PortType::Person
            | PortType::Record(_) => format!("check {name}.{field} != ()"),
        };
        Some(format!("sequence {{ {call} -> {name}  {read} }}"))
    }

    /// A leaf that fits on a line with others: `wait(2s)`, `stop()`, `say(text: "Hello!")`.
    fn short_leaf(&mut self) -> String {
        match self.rng.below(9) {
            0 => format!("wait({})", self.rng.pick(DURATIONS)),
            1 => "stop()".to_owned(),
            2 => "detect_face()".to_owned(),
            3 => "go_home()".to_owned(),
            4 => format!("turn_to(target: \"{}\")", self.rng.pick(PLACES)),
            5 => format!("navigate(to: \"{}\")", self.rng.pick(PLACES)),
            6 => "retract_arm()".to_owned(),
            7 => format!("log(\"{}\")", self.rng.pick(PHRASES)),
            _ => format!("say(text: \"{}\")", self.rng.pick(PHRASES)),
        }
    }

    /// `if`, `while`, `switch`, `for` or `do`.
    fn special(&mut self, depth: usize, prefix: &str) {
        match self.rng.below(5) {
            0 => {
                let cond = self.condition();
                self.line(depth, &format!("{prefix}if {cond} {{"));
                self.seq_block(depth + 1, 1, 3);
                if self.rng.chance(30) {
                    let cond = self.condition();
                    self.line(depth, &format!("}} else if {cond} {{"));
                    self.seq_block(depth + 1, 1, 2);
                }
                if self.rng.chance(60) {
                    self.line(depth, "} else {");
                    self.seq_block(depth + 1, 1, 2);
                }
                self.line(depth, "}");
            }
            1 => {
                let cond = self.condition();
                self.line(depth, &format!("{prefix}while {cond} {{"));
                self.seq_block(depth + 1, 1, 3);
                if self.rng.chance(40) {
                    self.line(depth, "} else {");
                    self.seq_block(depth + 1, 1, 1);
                }
                self.line(depth, "}");
            }
            2 => {
                let subject = self.readable(&[PortType::String]);
                match subject {
                    Some(path) => {
                        let field = path.rsplit('.').next().unwrap_or("").to_owned();
                        let ty = path
                            .split('.')
                            .next()
                            .and_then(|n| self.vars.iter().find(|v| v.name == n))
                            .map_or(PortType::String, |v| v.ty);
                        self.switch_on(depth, prefix, &path, ty, &field);
                    }
                    None => self.switch_on(depth, prefix, "global.mode", PortType::Any, ""),
                }
            }
            3 => {
                let list = match self.readable(&[PortType::List]) {
                    Some(path) => path,
                    None => {
                        let a = self.rng.pick(PLACES);
                        let b = self.rng.pick(PLACES);
                        format!("[\"{a}\", \"{b}\"]")
                    }
                };
                let var = self.loop_var();
                self.line(depth, &format!("{prefix}for {var} in {list} {{"));
                self.open_frame();
                self.vars.push(Var { name: var, ty: PortType::Place, read: false });
                for _ in 0..self.rng.range(1, 3) {
                    self.step(depth + 1);
                }
                self.close_frame(depth + 1);
                self.line(depth, "}");
            }
            _ => {
                self.line(depth, &format!("{prefix}do {{"));
                self.line(depth + 1, "global.visits += 1;");
                self.line(depth + 1, "if global.visits % 10 == 0 { global.report = true; }");
                self.line(depth, "}");
            }
        }
    }

    /// `stop`, or `stop_4` inside another loop.
    fn loop_var(&mut self) -> String {
        if self.vars.iter().any(|v| v.name == "stop") {
            self.counter += 1;
            format!("stop_{}", self.counter)
        } else {
            "stop".to_owned()
        }
    }

    /// `switch subject { "a" | "b" => node  _ => { … } }`
    fn switch_on(&mut self, depth: usize, prefix: &str, subject: &str, ty: PortType, field: &str) {
        let labels: &[&str] = match (ty, field) {
            (PortType::Record("intent"), "label") => INTENT_LABELS,
            (PortType::Record("intention"), "label") => INTENTION_LABELS,
            (PortType::Record("mood"), "label") => MOOD_LABELS,
            (PortType::Any, _) => &["busy", "idle", "closed"],
            (_, "name") => PEOPLE,
            (PortType::Record("risk"), "part") => CONTACT_PARTS,
            _ => ANSWERS,
        };
        self.line(depth, &format!("{prefix}switch {subject} {{"));
        // distinct labels: `arms` of them from `start` on, and one more for a `|`
        let arms = self.rng.range(1, labels.len().min(3));
        let start = self.rng.below(labels.len());
        for arm in 0..arms {
            let mut pattern = format!("\"{}\"", labels[(start + arm) % labels.len()]);
            if arm == 0 && labels.len() > arms && self.rng.chance(30) {
                pattern.push_str(&format!(" | \"{}\"", labels[(start + arms) % labels.len()]));
            }
            self.arm(depth + 1, &pattern);
        }
        self.arm(depth + 1, "_");
        self.line(depth, "}");
    }

    fn arm(&mut self, depth: usize, pattern: &str) {
        if depth <= MAX_DEPTH && self.rng.chance(35) {
            self.line(depth, &format!("{pattern} => {{"));
            self.seq_block(depth + 1, 1, 3);
            self.line(depth, "}");
        } else {
            self.open_frame();
            self.unit(depth, &format!("{pattern} => "), Flow::Alt);
            self.frames.pop();
        }
    }

    /// The nodes of an `if`/`while`/arm block, which run as a sequence.
    fn seq_block(&mut self, depth: usize, lo: usize, hi: usize) {
        self.open_frame();
        for _ in 0..self.rng.range(lo, hi) {
            self.step(depth);
        }
        self.close_frame(depth);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ast::{Call, ValueKind};
    use crate::diag::FileId;
    use std::collections::HashMap;

    /// The parts of the checker's rules that a generated program must keep even while
    /// `check` is being written: known names, known and required arguments, arity.
    fn validate(file: &File) -> Vec<String> {
        let catalog = catalog::fixture();
        let mut trees: HashMap<&str, &crate::ast::TreeDef> = HashMap::new();
        let mut problems = Vec::new();
        for tree in &file.trees {
            trees.insert(&tree.name.name, tree);
        }
        fn walk<'a>(block: &'a Block, out: &mut Vec<&'a Call>) {
            for node in &block.nodes {
                match &node.kind {
                    NodeKind::Call(call) => {
                        out.push(call);
                        if let Some(children) = &call.children {
                            walk(children, out);
                        }
                    }
                    NodeKind::Check(_) | NodeKind::Do(_) => {}
                    NodeKind::If(n) => {
                        walk(&n.then, out);
                        n.otherwise.iter().for_each(|b| walk(b, out));
                    }
                    NodeKind::While(n) => {
                        walk(&n.body, out);
                        n.otherwise.iter().for_each(|b| walk(b, out));
                    }
                    NodeKind::Switch(n) => n.arms.iter().for_each(|arm| walk(&arm.body, out)),
                    NodeKind::For(n) => walk(&n.body, out),
                }
            }
        }
        for (position, tree) in file.trees.iter().enumerate() {
            let mut calls = Vec::new();
            walk(&tree.body, &mut calls);
            for call in calls {
                let name = call.name.name.as_str();
                let args = call.args.as_deref().unwrap_or(&[]);
                let children = call.children.as_ref().map_or(0, |b| b.nodes.len());
                if let Some(spec) = catalog.lookup(name) {
                    for arg in args {
                        let port = match &arg.name {
                            Some(n) => spec.input(&n.name),
                            None => spec.positional_port(),
                        };
                        if port.is_none() {
                            problems.push(format!("{}: `{name}` has no such argument", tree.name.name));
                        }
                    }
                    for port in spec.required_inputs() {
                        let given = args.iter().any(|a| {
                            a.name.as_ref().map_or(spec.positional == Some(port.name), |n| n.name == port.name)
                        });
                        if !given {
                            problems.push(format!("{}: `{name}` misses `{}`", tree.name.name, port.name));
                        }
                    }
                    if !spec.children.allows(children) {
                        problems.push(format!("{}: `{name}` has {children} children", tree.name.name));
                    }
                    if call.output.is_some() && spec.output.is_none() {
                        problems.push(format!("{}: `{name}` binds nothing", tree.name.name));
                    }
                } else if let Some(callee) = trees.get(name) {
                    let callee_position = file.trees.iter().position(|t| t.name.name == name).unwrap_or(usize::MAX);
                    if callee_position >= position {
                        problems.push(format!("{}: calls `{name}`, defined later", tree.name.name));
                    }
                    for param in &callee.params {
                        let given = args.iter().any(|a| a.name.as_ref().is_some_and(|n| n.name == param.name.name));
                        if param.default.is_none() && !given {
                            problems.push(format!("{}: `{name}` misses `{}`", tree.name.name, param.name.name));
                        }
                    }
                    for arg in args {
                        let known =
                            arg.name.as_ref().is_some_and(|n| callee.params.iter().any(|p| p.name.name == n.name));
                        if !known {
                            problems.push(format!("{}: `{name}` has an unknown argument", tree.name.name));
                        }
                        if let ValueKind::Path(parts) = &arg.value.kind {
                            assert!(!parts.is_empty());
                        }
                    }
                } else {
                    problems.push(format!("{}: unknown `{name}`", tree.name.name));
                }
            }
        }
        problems
    }

    #[test]
    fn same_seed_same_program() {
        assert_eq!(large_program(20_000, 7), large_program(20_000, 7));
        assert_ne!(large_program(20_000, 7), large_program(20_000, 8));
    }

    #[test]
    fn programs_parse_cleanly_and_keep_the_rules() {
        for seed in 0..20 {
            let text = large_program(30_000, seed);
            let (file, diags) = crate::parse(FileId(0), &text);
            assert_eq!(diags, [], "seed {seed}");
            assert_eq!(validate(&file), Vec::<String>::new(), "seed {seed}");
            assert_eq!(file.trees.last().map(|t| t.name.name.as_str()), Some("main"));
        }
    }

    #[test]
    fn programs_check_cleanly() {
        for seed in 0..8 {
            let text = large_program(100_000, seed);
            let (_, diags) =
                crate::check_source("large.tree", &text, crate::catalog::fixture(), &crate::CheckOptions::default());
            assert_eq!(diags, [], "seed {seed}");
        }
    }

    #[test]
    fn a_megabyte_holds_about_32_000_nodes() {
        let text = large_program(1 << 20, 42);
        assert!(text.len() >= 1 << 20 && text.len() < (1 << 20) + 16_384, "{}", text.len());
        let (file, diags) = crate::parse(FileId(0), &text);
        assert_eq!(diags, []);
        let nodes = count_nodes(&file);
        assert!((29_000..=36_000).contains(&nodes), "{nodes} nodes");
    }

    #[test]
    fn sized_by_nodes() {
        let text = program_with_nodes(5_000, 9);
        let (file, diags) = crate::parse(FileId(0), &text);
        assert_eq!(diags, []);
        let nodes = count_nodes(&file);
        assert!((4_750..=5_250).contains(&nodes), "{nodes} nodes");
    }

    #[test]
    fn the_error_is_in_the_last_tree() {
        let text = with_error_near_end(large_program(50_000, 3));
        let (file, diags) = crate::parse(FileId(0), &text);
        assert_eq!(diags.len(), 1, "{diags:?}");
        let line = text.lines().position(|l| l.trim() == ERROR_LINE).map(|i| i + 1);
        let (diag_line, _) = crate::diag::line_col(&text, diags[0].span.start);
        assert_eq!(Some(diag_line), line);
        assert!(file.trees.iter().all(|t| t.name.name != "main"));
    }
}
