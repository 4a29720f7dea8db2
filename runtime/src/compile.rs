//! Compiles a checked program into a [`Tree`]: the flat arena, every name resolved to a
//! blackboard slot, every expression compiled once.
//!
//! Tree calls are inlined: each call site gets its own copy of the called tree's nodes
//! and its own range of slots, which is what gives a subtree its own scope. Recursion is
//! refused by the checker, so inlining ends; [`MAX_NODES`] bounds the result.

use std::collections::HashMap;

use lang::ast::{self, NodeKind, StrPart, ValueKind};
use lang::catalog::nodes::{self, Builtin};
use lang::catalog::{Catalog, Kind, NodeSpec, PortSpec};
use lang::expr::{ExprChecker, ExprKind};
use lang::{Diagnostic, FileId, Project, Span};
use rhai::Dynamic;

use crate::blackboard::{Blackboard, SlotRef};
use crate::clock::Time;
use crate::expr::{sandboxed_engine, Form, Limits, Script};
use crate::registry::Registry;
use crate::status::Status;
use crate::tree::{ArgSrc, Frame, Loop, Node, Op, Param, Part, Site, SkillNode, Switch, Tree, NONE};

/// Most nodes a program may have once its tree calls are inlined.
pub const MAX_NODES: usize = 2_000_000;

/// Deepest a node may be once tree calls are inlined. Ticking and halting recurse once
/// per level; files nest at most 100 levels, but a chain of trees calling trees has no
/// such bound (8,000 trees in a chain overflowed the stack).
pub const MAX_DEPTH: u32 = 1_000;

/// How to compile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CompileOptions {
    /// Evaluate simple expressions natively (the default); off, everything goes through
    /// rhai, for measuring one path against the other.
    pub native_fast_path: bool,
    pub limits: Limits,
}

impl Default for CompileOptions {
    fn default() -> Self {
        CompileOptions { native_fast_path: true, limits: Limits::default() }
    }
}

/// Compiles tree `main` of `entry`. The program must have passed `lang::check` (with
/// `require_main`); what only the runtime can know — a skill with no implementation
/// here, a `main` parameter without a default — comes back as diagnostics.
pub fn compile(
    project: &Project,
    entry: FileId,
    registry: &Registry,
    options: &CompileOptions,
) -> Result<Tree, Vec<Diagnostic>> {
    compile_root(project, entry, "main", registry, options)
}

/// [`compile`] with the tree called `root` at the root instead of `main` (the REPL's
/// `:run TREE`); every parameter of `root` needs a default.
pub fn compile_root(
    project: &Project,
    entry: FileId,
    root: &str,
    registry: &Registry,
    options: &CompileOptions,
) -> Result<Tree, Vec<Diagnostic>> {
    let mut trees = HashMap::new();
    for file_id in project.reachable(entry) {
        let Some(file) = project.file(file_id) else { continue };
        for def in &file.ast.trees {
            trees.entry(def.name.name.as_str()).or_insert((file_id, def));
        }
    }
    let Some(&(main_file, main)) = trees.get(root) else {
        let path = project.file(entry).map_or("", |f| f.path.as_str());
        if root != "main" {
            let mut names: Vec<&str> = trees.keys().copied().collect();
            names.sort_unstable();
            return Err(vec![Diagnostic::error(
                "no-tree",
                entry,
                Span::new(0, 0),
                format!("no tree `{root}` to run in `{path}` or what it imports"),
            )
            .with_hint(format!("the trees are {}", names.join(", ")))]);
        }
        return Err(vec![Diagnostic::error(
            "no-main",
            entry,
            Span::new(0, 0),
            format!("`{path}` has no `tree main` to run"),
        )
        .with_hint("add `tree main { … }`: it is where a run starts")]);
    };
    let depth = program_depth(&trees, root);
    if depth > MAX_DEPTH {
        return Err(vec![Diagnostic::error(
            "too-deep",
            main_file,
            main.name.span,
            format!("the program nests {depth} levels deep once its tree calls are inlined; at most {MAX_DEPTH}"),
        )
        .with_hint("flatten a chain of trees calling trees")]);
    }
    let mut compiler = Compiler {
        project,
        registry,
        trees,
        options: *options,
        engine: sandboxed_engine(&options.limits),
        names: ExprChecker::new(),
        nodes: Vec::new(),
        kids: Vec::new(),
        sites: Vec::new(),
        args: Vec::new(),
        scripts: Vec::new(),
        skills: Vec::new(),
        frames: Vec::new(),
        switches: Vec::new(),
        loops: Vec::new(),
        slots: 0,
        diags: Vec::new(),
        too_large: false,
        depths: Vec::new(),
        too_deep: false,
        defaults: HashMap::new(),
        slot_names: Vec::new(),
    };
    for param in &main.params {
        if param.default.is_none() {
            compiler.diags.push(
                Diagnostic::error(
                    "main-parameter",
                    main_file,
                    param.name.span,
                    format!("`{root}` parameter `{}` has no default, and a run has nobody to pass it", param.name.name),
                )
                .with_hint(format!("give it a default: `{}: … = …`", param.name.name)),
            );
        }
    }
    let root = compiler.tree_call(main_file, main, None, NONE, main.span, Vec::new());
    if !compiler.diags.is_empty() {
        return Err(compiler.diags);
    }
    let Compiler {
        nodes, kids, sites, args, scripts, skills, frames, switches, loops, slots, engine, slot_names, ..
    } = compiler;
    Ok(Tree {
        nodes,
        kids,
        sites,
        args,
        scripts,
        skills,
        frames,
        switches,
        loops,
        root,
        bb: Blackboard::new(slots as usize),
        engine,
        scope: rhai::Scope::new(),
        now: Time::ZERO,
        tracing: false,
        events: Vec::new(),
        faults: 0,
        input_buf: Vec::new(),
        native_writes: Vec::new(),
        skill_messages: Vec::new(),
        output: None,
        slot_names,
    })
}

/// Checks `text` as the program `path` (it must define `tree main`) with `registry` as the
/// catalog, then compiles it: for tests, benches and tools that hold a program in memory.
/// The errors of checking, or else of compiling; warnings are not returned.
pub fn compile_source(
    path: &str,
    text: &str,
    registry: &Registry,
    options: &CompileOptions,
) -> Result<Tree, Vec<Diagnostic>> {
    let loader = lang::MemoryLoader::new([(path, text)]);
    let mut project = Project::new("");
    let entry = project.add_text(&loader, path, text);
    let mut diags = project.diagnostics.clone();
    diags.extend(lang::check(&project, entry, registry, &lang::CheckOptions { require_main: true }));
    diags.retain(Diagnostic::is_error);
    if !diags.is_empty() {
        return Err(diags);
    }
    compile(&project, entry, registry, options)
}

struct Compiler<'a> {
    project: &'a Project,
    registry: &'a Registry,
    trees: HashMap<&'a str, (FileId, &'a ast::TreeDef)>,
    options: CompileOptions,
    engine: rhai::Engine,
    names: ExprChecker,
    nodes: Vec<Node>,
    kids: Vec<u32>,
    sites: Vec<Site>,
    args: Vec<ArgSrc>,
    scripts: Vec<Script>,
    skills: Vec<SkillNode>,
    frames: Vec<Frame>,
    switches: Vec<Switch>,
    loops: Vec<Loop>,
    slots: u32,
    diags: Vec<Diagnostic>,
    too_large: bool,
    /// How deep each node is.
    depths: Vec<u32>,
    too_deep: bool,
    /// Port defaults, parsed.
    defaults: HashMap<&'static str, ast::Value>,
    /// For each parameter and binding slot: the tree call's node and the name.
    slot_names: Vec<(u32, u32, String)>,
}

/// The names visible while compiling one tree call.
struct Scope {
    file: FileId,
    /// Parameters and `-> name` bindings of the call: one slot each.
    names: Vec<(String, u32)>,
    /// Enclosing `for` variables, innermost last.
    loop_vars: Vec<(String, u32)>,
    /// Slots for this call's `for` variables, taken in order.
    next_loop_slot: u32,
}

impl Scope {
    fn resolve(&self, name: &str) -> Option<SlotRef> {
        if let Some((_, slot)) = self.loop_vars.iter().rev().find(|(n, _)| n == name) {
            return Some(SlotRef::Local(*slot));
        }
        if let Some((_, slot)) = self.names.iter().find(|(n, _)| n == name) {
            return Some(SlotRef::Local(*slot));
        }
        match name {
            "global" => Some(SlotRef::Global),
            "clock" => Some(SlotRef::Clock),
            _ => None,
        }
    }

    fn bound(&self) -> Vec<&str> {
        self.names.iter().chain(&self.loop_vars).map(|(n, _)| n.as_str()).collect()
    }
}

impl<'a> Compiler<'a> {
    fn location(&self, file: FileId, span: Span) -> String {
        let (line, col) = self.project.sources.line_col(file, span.start);
        let path = self.project.sources.get(file).map_or("", |f| f.path.as_str());
        format!("{path}:{line}:{col}")
    }

    /// Why a skill the catalog declares cannot run here: it needs a world, or nothing in
    /// Arbor implements it yet.
    fn missing_skill(&self, name: &str, file: FileId, span: Span) -> Diagnostic {
        if self.registry.needs_robot(name) {
            Diagnostic::error(
                "needs-simulator",
                file,
                span,
                format!("skill `{name}` needs the simulator, and this run has none attached"),
            )
            .with_hint("run it against a world: `arbor run MISSION_DIR` (a folder with `mission.tree` and `world.yaml`), or add `--world WORLD.yaml`, or mock it with `--mock RULES.yaml`")
        } else {
            // known through a mock rule that matches other nodes than this one
            Diagnostic::error("no-implementation", file, span, format!("skill `{name}` has no implementation in this run"))
                .with_hint("the mock rules declare it, but none of them matches this node: add a rule by skill name, or one whose path matches it")
        }
    }

    /// The path of node `id` as the trace shows it (`main/serve/detect_face`).
    fn path_of(&self, id: u32) -> String {
        crate::tree::node_path(&self.nodes, &self.sites, id)
    }

    /// Adds a node with no children yet; returns its id.
    fn push(&mut self, op: Op, parent: u32, segment: String, file: FileId, span: Span, traced: bool) -> u32 {
        if self.nodes.len() >= MAX_NODES {
            if !self.too_large {
                self.too_large = true;
                self.diags.push(
                    Diagnostic::error(
                        "too-large",
                        file,
                        span,
                        format!("the program has more than {MAX_NODES} nodes once its tree calls are inlined"),
                    )
                    .with_hint("call big trees from fewer places, or loop with `for` or `repeat`"),
                );
            }
            return 0;
        }
        let id = self.nodes.len() as u32;
        let depth = self.depths.get(parent as usize).map_or(0, |d| d + 1);
        self.depths.push(depth);
        self.nodes.push(Node {
            op,
            status: Status::Idle,
            traced,
            first: 0,
            len: 0,
            parent,
            cursor: 0,
            count: 0,
            limit: 0,
            since: Time::ZERO,
        });
        let location = self.location(file, span);
        self.sites.push(Site { segment, location });
        id
    }

    fn set_kids(&mut self, id: u32, kids: &[u32]) {
        if self.too_large {
            return;
        }
        let first = self.kids.len() as u32;
        self.kids.extend_from_slice(kids);
        if let Some(node) = self.nodes.get_mut(id as usize) {
            node.first = first;
            node.len = kids.len() as u32;
        }
    }

    /// Compiles one call of `def`: a [`Op::Call`] node over its inlined body, with a
    /// fresh range of slots. `args` are the parameter sources, in the caller's scope.
    fn tree_call(
        &mut self,
        file: FileId,
        def: &'a ast::TreeDef,
        caller: Option<&Scope>,
        parent: u32,
        span: Span,
        given: Vec<(String, ArgSrc)>,
    ) -> u32 {
        if self.depths.get(parent as usize).is_some_and(|d| *d >= MAX_DEPTH) {
            if !self.too_deep {
                self.too_deep = true;
                let file = caller.map_or(file, |c| c.file);
                self.diags.push(
                    Diagnostic::error(
                        "too-deep",
                        file,
                        span,
                        format!("tree calls nest more than {MAX_DEPTH} levels deep here"),
                    )
                    .with_hint("flatten the chain of trees calling trees"),
                );
            }
            return 0;
        }
        let (id, mut scope) = self.open_frame(file, def, parent, span, given);
        let body = self.block(&def.body, id, &mut scope);
        self.set_kids(id, &[body]);
        id
    }

    /// The slots, parameters and [`Op::Call`] node of one call of `def`, and the callee's
    /// scope; out of line, so that the recursion through [`Self::tree_call`] stays small.
    #[inline(never)]
    fn open_frame(
        &mut self,
        file: FileId,
        def: &'a ast::TreeDef,
        parent: u32,
        span: Span,
        given: Vec<(String, ArgSrc)>,
    ) -> (u32, Scope) {
        // every name the tree binds, then one slot per `for`
        let mut names: Vec<String> = def.params.iter().map(|p| p.name.name.clone()).collect();
        let mut loops = 0;
        collect_bindings(&def.body.nodes, &mut names, &mut loops);
        let start = self.slots;
        let mut scope = Scope { file, names: Vec::new(), loop_vars: Vec::new(), next_loop_slot: 0 };
        let first_name = self.slot_names.len();
        for name in names {
            if !scope.names.iter().any(|(n, _)| *n == name) {
                // the call's node is pushed below; its id is filled in then
                self.slot_names.push((self.slots, u32::MAX, name.clone()));
                scope.names.push((name, self.slots));
                self.slots += 1;
            }
        }
        scope.next_loop_slot = self.slots;
        self.slots += loops;
        let mut params = Vec::new();
        for param in &def.params {
            let slot = scope.names.iter().find(|(n, _)| *n == param.name.name).map_or(0, |(_, s)| *s);
            let (src, is_default) = match given.iter().find(|(n, _)| *n == param.name.name) {
                Some((_, src)) => (src.clone(), false),
                // a default may read the parameters before it: the callee's scope
                None => match &param.default {
                    Some(value) => (self.value(value, &scope), true),
                    None => (ArgSrc::Const(Dynamic::UNIT), true),
                },
            };
            params.push(Param { slot, src, is_default });
        }
        let frame = self.frames.len() as u32;
        self.frames.push(Frame { start, len: self.slots - start, params });
        let id = self.push(Op::Call { frame }, parent, def.name.name.clone(), file, span, true);
        for entry in &mut self.slot_names[first_name..] {
            entry.1 = id;
        }
        (id, scope)
    }

    /// One node, or an implicit sequence of several.
    fn block(&mut self, block: &'a ast::Block, parent: u32, scope: &mut Scope) -> u32 {
        if let [only] = block.nodes.as_slice() {
            return self.node(only, parent, scope);
        }
        let id = self.push(Op::Sequence, parent, nodes::SEQUENCE.name.to_owned(), scope.file, block.span, false);
        let kids: Vec<u32> = block.nodes.iter().map(|n| self.node(n, id, scope)).collect();
        if block.nodes.is_empty() {
            // an empty block is a checker error; an empty sequence succeeds
        }
        self.set_kids(id, &kids);
        id
    }

    fn node(&mut self, node: &'a ast::Node, parent: u32, scope: &mut Scope) -> u32 {
        if self.too_large {
            return 0;
        }
        let file = scope.file;
        match &node.kind {
            NodeKind::Call(call) => self.call(call, node.span, parent, scope),
            NodeKind::Check(expr) => {
                let expr = self.script(&expr.text, Form::Condition, scope, expr.span);
                self.push(Op::Check { expr }, parent, "check".to_owned(), file, node.span, true)
            }
            NodeKind::Do(expr) => {
                let script = self.script(&expr.text, Form::Statements, scope, expr.span);
                self.push(Op::Do { script }, parent, "do".to_owned(), file, node.span, true)
            }
            NodeKind::If(n) => {
                let op = |cond, has_else| Op::If { cond, has_else };
                self.branches(op, "if", &n.cond, &n.then, n.otherwise.as_ref(), node.span, parent, scope)
            }
            NodeKind::While(n) => {
                let op = |cond, has_else| Op::While { cond, has_else };
                self.branches(op, "while", &n.cond, &n.body, n.otherwise.as_ref(), node.span, parent, scope)
            }
            NodeKind::Switch(switch) => self.switch(switch, node.span, parent, scope),
            NodeKind::For(for_node) => self.for_loop(for_node, node.span, parent, scope),
        }
    }

    #[inline(never)]
    fn switch(&mut self, switch: &'a ast::Switch, span: Span, parent: u32, scope: &mut Scope) -> u32 {
        let file = scope.file;
        let subject = self.script(&switch.subject.text, Form::Expression, scope, switch.subject.span);
        let arms = self.switches.len() as u32;
        self.switches.push(Switch { patterns: Vec::new() });
        let id = self.push(Op::Switch { subject, arms }, parent, "switch".to_owned(), file, span, true);
        let mut kids = Vec::new();
        for (index, arm) in switch.arms.iter().enumerate() {
            for pattern in &arm.patterns {
                let value = match &pattern.kind {
                    ast::PatternKind::Wildcard => None,
                    // patterns are literals, so their values are constants
                    ast::PatternKind::Literal(value) => match self.value(value, scope) {
                        ArgSrc::Const(v) => Some(v),
                        ArgSrc::Name(..)
                        | ArgSrc::Field(..)
                        | ArgSrc::Expr(_)
                        | ArgSrc::Interp(_)
                        | ArgSrc::List(_)
                        | ArgSrc::Map(_)
                        | ArgSrc::Ranged { .. } => Some(Dynamic::UNIT),
                    },
                };
                self.switches[arms as usize].patterns.push((value, index as u32));
            }
            kids.push(self.block(&arm.body, id, scope));
        }
        self.set_kids(id, &kids);
        id
    }

    #[inline(never)]
    fn for_loop(&mut self, for_node: &'a ast::For, span: Span, parent: u32, scope: &mut Scope) -> u32 {
        let file = scope.file;
        let iter = self.script(&for_node.iter.text, Form::Expression, scope, for_node.iter.span);
        let var = scope.next_loop_slot;
        scope.next_loop_slot += 1;
        let state = self.loops.len() as u32;
        self.loops.push(Loop { var, var_name: for_node.var.name.clone(), items: Vec::new() });
        let id = self.push(Op::For { iter, state }, parent, "for".to_owned(), file, span, true);
        scope.loop_vars.push((for_node.var.name.clone(), var));
        let body = self.block(&for_node.body, id, scope);
        scope.loop_vars.pop();
        self.set_kids(id, &[body]);
        id
    }

    /// `if` and `while`: a condition, a branch, and maybe an `else` branch.
    #[allow(clippy::too_many_arguments, reason = "the parts of the node, each used once")]
    fn branches(
        &mut self,
        op: impl FnOnce(u32, bool) -> Op,
        segment: &str,
        cond: &ast::Expr,
        then: &'a ast::Block,
        otherwise: Option<&'a ast::Block>,
        span: Span,
        parent: u32,
        scope: &mut Scope,
    ) -> u32 {
        let cond = self.script(&cond.text, Form::Expression, scope, cond.span);
        let id = self.push(op(cond, otherwise.is_some()), parent, segment.to_owned(), scope.file, span, true);
        let mut kids = vec![self.block(then, id, scope)];
        if let Some(otherwise) = otherwise {
            kids.push(self.block(otherwise, id, scope));
        }
        self.set_kids(id, &kids);
        id
    }

    /// A call of a tree or of a node kind. The two paths are functions of their own, kept
    /// out of line: a chain of trees calling trees recurses through here, and one frame
    /// holding both paths' locals made a few hundred levels overflow a test thread's stack.
    fn call(&mut self, call: &'a ast::Call, span: Span, parent: u32, scope: &mut Scope) -> u32 {
        match self.trees.get(call.name.name.as_str()) {
            Some(&(tree_file, def)) => self.call_of_tree(call, tree_file, def, span, parent, scope),
            None => self.call_of_node(call, span, parent, scope),
        }
    }

    #[inline(never)]
    fn call_of_tree(
        &mut self,
        call: &'a ast::Call,
        tree_file: FileId,
        def: &'a ast::TreeDef,
        span: Span,
        parent: u32,
        scope: &mut Scope,
    ) -> u32 {
        if let Some((spec, double)) = self.registry.mocks().and_then(|m| m.double_for_tree(&def.name.name)) {
            // the whole call is one leaf, named as the call's node would be
            let index = self.skills.len() as u32;
            self.skills.push(SkillNode { spec, skill: Box::new(double), inputs: Vec::new(), output: None });
            return self.push(Op::Skill { index }, parent, def.name.name.clone(), scope.file, span, true);
        }
        let mut given = Vec::new();
        for (i, arg) in call.args.iter().flatten().enumerate() {
            let param = match &arg.name {
                Some(n) => n.name.clone(),
                None => def.params.get(i).map_or_else(String::new, |p| p.name.name.clone()),
            };
            given.push((param, self.value(&arg.value, scope)));
        }
        self.tree_call(tree_file, def, Some(scope), parent, span, given)
    }

    #[inline(never)]
    fn call_of_node(&mut self, call: &'a ast::Call, span: Span, parent: u32, scope: &mut Scope) -> u32 {
        let file = scope.file;
        let name = call.name.name.as_str();
        let segment = call.label.as_ref().and_then(ast::StringLit::as_plain).unwrap_or_else(|| name.to_owned());
        if self.registry.lookup(name).is_none() {
            self.diags.push(Diagnostic::error("unknown-node", file, call.name.span, format!("unknown node `{name}`")));
            return 0;
        }
        let spec: &'static NodeSpec = match lang::catalog::node_kinds().lookup(name) {
            Some(builtin) => builtin,
            None => match self.registry.spec(name) {
                Some(spec) => spec,
                None => {
                    self.diags.push(self.missing_skill(name, file, call.name.span));
                    return 0;
                }
            },
        };
        // arguments by port: named, or the one positional argument
        let mut given: HashMap<&str, &'a ast::Value> = HashMap::new();
        for arg in call.args.iter().flatten() {
            let port = match &arg.name {
                Some(n) => n.name.as_str(),
                None => spec.positional.unwrap_or(""),
            };
            given.insert(port, &arg.value);
        }
        // where a port's value comes from: its argument, else its default (a constant in
        // range: the spec tests say so)
        let source = |this: &mut Self, port: &'static PortSpec, node: &'static str| match given.get(port.name) {
            Some(value) => {
                let src = this.value(value, scope);
                Some(this.ranged(src, port, node))
            }
            None => port.default.map(|default| this.default_value(default, scope)),
        };
        let arg = |this: &mut Self, port: &str| -> u32 {
            let Some(src) = spec.input(port).and_then(|port| source(this, port, spec.name)) else { return NONE };
            this.args.push(src);
            (this.args.len() - 1) as u32
        };
        let op = match spec.kind {
            Kind::Builtin(kind) => match kind {
                Builtin::Sequence => Op::Sequence,
                Builtin::ReactiveSequence => Op::ReactiveSequence,
                Builtin::SequenceWithMemory => Op::SequenceWithMemory,
                Builtin::Fallback => Op::Fallback,
                Builtin::ReactiveFallback => Op::ReactiveFallback,
                Builtin::Parallel => Op::Parallel { success: arg(self, "success"), failure: arg(self, "failure") },
                Builtin::ParallelAll => Op::ParallelAll { max_failures: arg(self, "max_failures") },
                Builtin::PipelineSequence => Op::PipelineSequence,
                Builtin::Recovery => Op::Recovery { retries: arg(self, "retries") },
                Builtin::RoundRobin => Op::RoundRobin { wrap_around: arg(self, "wrap_around") },
                Builtin::Invert => Op::Invert,
                Builtin::ForceSuccess => Op::ForceSuccess,
                Builtin::ForceFailure => Op::ForceFailure,
                Builtin::Repeat => Op::Repeat { times: arg(self, "times") },
                Builtin::Retry => Op::Retry { attempts: arg(self, "attempts") },
                Builtin::Timeout => Op::Timeout { after: arg(self, "after") },
                Builtin::Delay => Op::Delay { by: arg(self, "by") },
                Builtin::Once => Op::Once,
                Builtin::Cooldown => Op::Cooldown { period: arg(self, "period") },
                Builtin::Rate => Op::Rate { hz: arg(self, "hz") },
                Builtin::UntilFailure => Op::UntilFailure,
                Builtin::Wait => Op::Wait { duration: arg(self, "duration") },
                Builtin::Succeed => Op::Succeed,
                Builtin::Fail => Op::Fail,
                Builtin::Running => Op::Running,
                Builtin::Log => Op::Log { text: arg(self, "text") },
            },
            Kind::Skill => {
                let path = match self.path_of(parent) {
                    parent_path if parent_path.is_empty() => segment.clone(),
                    parent_path => format!("{parent_path}/{segment}"),
                };
                let Some((spec, skill)) = self.registry.instantiate_at(name, &path) else {
                    // a mock rule's glob made the spec known, but matches another path
                    self.diags.push(self.missing_skill(name, file, call.name.span));
                    return 0;
                };
                let inputs: Vec<ArgSrc> = spec
                    .inputs
                    .iter()
                    .map(|port| source(self, port, spec.name).unwrap_or(ArgSrc::Const(Dynamic::UNIT)))
                    .collect();
                let output = call.output.as_ref().and_then(|out| match scope.resolve(&out.name) {
                    Some(SlotRef::Local(slot)) => Some((slot, out.name.clone())),
                    Some(SlotRef::Global | SlotRef::Clock) | None => None,
                });
                let index = self.skills.len() as u32;
                self.skills.push(SkillNode { spec, skill, inputs, output });
                Op::Skill { index }
            }
        };
        let id = self.push(op, parent, segment, file, span, true);
        if let Some(children) = &call.children {
            let kids: Vec<u32> = children.nodes.iter().map(|n| self.node(n, id, scope)).collect();
            self.set_kids(id, &kids);
        }
        id
    }

    /// `src` checked against `port`'s range whenever it is evaluated, when it is computed
    /// and the port has a range; a constant was checked before the run and stays as it is,
    /// so ticking it does no more work than before.
    fn ranged(&mut self, src: ArgSrc, port: &'static PortSpec, node: &'static str) -> ArgSrc {
        if matches!(src, ArgSrc::Const(_)) || port.range().is_none() {
            return src;
        }
        self.args.push(src);
        ArgSrc::Ranged { arg: (self.args.len() - 1) as u32, port, node }
    }

    /// A default from a port spec, such as `-1`, `2m` or `""`, parsed once per program.
    fn default_value(&mut self, default: &'static str, scope: &Scope) -> ArgSrc {
        if let Some(value) = self.defaults.get(default).cloned() {
            return self.value(&value, scope);
        }
        let text = format!("tree t {{ x(a: {default}) }}");
        let (file, _) = lang::parse(FileId(u32::MAX), &text);
        let value = file.trees.first().and_then(|t| t.body.nodes.first()).and_then(|n| match &n.kind {
            NodeKind::Call(call) => call.args.as_ref().and_then(|a| a.first()).map(|a| a.value.clone()),
            NodeKind::Check(_)
            | NodeKind::Do(_)
            | NodeKind::If(_)
            | NodeKind::While(_)
            | NodeKind::Switch(_)
            | NodeKind::For(_) => None,
        });
        match value {
            Some(value) => {
                self.defaults.insert(default, value.clone());
                self.value(&value, scope)
            }
            None => ArgSrc::Const(Dynamic::from(default.to_owned())),
        }
    }

    fn value(&mut self, value: &ast::Value, scope: &Scope) -> ArgSrc {
        match &value.kind {
            ValueKind::Int(i) => ArgSrc::Const(Dynamic::from_int(*i)),
            ValueKind::Float(f) => ArgSrc::Const(Dynamic::from_float(*f)),
            ValueKind::Bool(b) => ArgSrc::Const(Dynamic::from_bool(*b)),
            ValueKind::Quantity(amount, unit) => ArgSrc::Const(Dynamic::from_float(amount * unit.to_base())),
            ValueKind::Str(string) => self.string(string, scope),
            ValueKind::List(items) => {
                let items: Vec<ArgSrc> = items.iter().map(|v| self.value(v, scope)).collect();
                if items.iter().all(|i| matches!(i, ArgSrc::Const(_))) {
                    let list = items.into_iter().filter_map(|i| if let ArgSrc::Const(v) = i { Some(v) } else { None });
                    ArgSrc::Const(Dynamic::from_array(list.collect()))
                } else {
                    ArgSrc::List(items)
                }
            }
            ValueKind::Map(entries) => {
                let entries: Vec<(String, ArgSrc)> =
                    entries.iter().map(|e| (e.key.clone(), self.value(&e.value, scope))).collect();
                if entries.iter().all(|(_, v)| matches!(v, ArgSrc::Const(_))) {
                    let mut map = rhai::Map::new();
                    for (key, value) in entries {
                        if let ArgSrc::Const(v) = value {
                            map.insert(key.as_str().into(), v);
                        }
                    }
                    ArgSrc::Const(Dynamic::from_map(map))
                } else {
                    ArgSrc::Map(entries)
                }
            }
            ValueKind::Path(parts) => {
                let Some((first, fields)) = parts.split_first() else { return ArgSrc::Const(Dynamic::UNIT) };
                let slot = scope.resolve(&first.name).unwrap_or(SlotRef::Global);
                if fields.is_empty() {
                    ArgSrc::Name(slot, first.name.clone())
                } else {
                    ArgSrc::Field(slot, first.name.clone(), fields.iter().map(|f| f.name.clone()).collect())
                }
            }
            ValueKind::Expr(expr) => ArgSrc::Expr(self.script(&expr.text, Form::Expression, scope, expr.span)),
        }
    }

    fn string(&mut self, string: &ast::StringLit, scope: &Scope) -> ArgSrc {
        if let Some(plain) = string.as_plain() {
            return ArgSrc::Const(Dynamic::from(plain));
        }
        let parts = string
            .parts
            .iter()
            .map(|part| match part {
                StrPart::Text(text) => Part::Text(text.clone()),
                StrPart::Interp(expr) => Part::Expr(self.script(&expr.text, Form::Expression, scope, expr.span)),
            })
            .collect();
        ArgSrc::Interp(parts)
    }

    /// Compiles an expression or script once; returns its index.
    fn script(&mut self, text: &str, form: Form, scope: &Scope, span: Span) -> u32 {
        let kind = match form {
            Form::Expression => ExprKind::Expression,
            Form::Condition => ExprKind::Condition,
            Form::Statements => ExprKind::Statements,
        };
        let report = self.names.check(text, kind, &scope.bound());
        let names: Vec<(String, SlotRef)> =
            report.reads.iter().filter_map(|name| scope.resolve(name).map(|slot| (name.clone(), slot))).collect();
        match Script::compile(&self.engine, text, form, names, self.options.native_fast_path) {
            Ok(script) => {
                self.scripts.push(script);
                (self.scripts.len() - 1) as u32
            }
            Err(message) => {
                self.diags.push(Diagnostic::error("rhai-syntax", scope.file, span, message));
                0
            }
        }
    }
}

/// How deep the program's nodes go once tree calls are inlined, worked out over the call
/// graph without recursing along it (a chain of calls may be as long as the program).
fn program_depth(trees: &HashMap<&str, (FileId, &ast::TreeDef)>, root: &str) -> u32 {
    /// The deepest node of a block at `depth` (several nodes sit under an implicit
    /// sequence), and each tree call with its depth.
    fn block<'t>(nodes: &'t [ast::Node], depth: u32, deepest: &mut u32, calls: &mut Vec<(&'t str, u32)>) {
        let depth = if nodes.len() == 1 { depth } else { depth + 1 };
        walk(nodes, depth, deepest, calls);
    }
    fn walk<'t>(nodes: &'t [ast::Node], depth: u32, deepest: &mut u32, calls: &mut Vec<(&'t str, u32)>) {
        for node in nodes {
            *deepest = (*deepest).max(depth);
            match &node.kind {
                NodeKind::Call(call) => {
                    calls.push((call.name.name.as_str(), depth));
                    if let Some(children) = &call.children {
                        walk(&children.nodes, depth + 1, deepest, calls);
                    }
                }
                NodeKind::Check(_) | NodeKind::Do(_) => {}
                NodeKind::If(n) => {
                    block(&n.then.nodes, depth + 1, deepest, calls);
                    if let Some(b) = &n.otherwise {
                        block(&b.nodes, depth + 1, deepest, calls);
                    }
                }
                NodeKind::While(n) => {
                    block(&n.body.nodes, depth + 1, deepest, calls);
                    if let Some(b) = &n.otherwise {
                        block(&b.nodes, depth + 1, deepest, calls);
                    }
                }
                NodeKind::Switch(n) => {
                    for arm in &n.arms {
                        block(&arm.body.nodes, depth + 1, deepest, calls);
                    }
                }
                NodeKind::For(n) => block(&n.body.nodes, depth + 1, deepest, calls),
            }
        }
    }
    /// A tree's deepest node and its calls, with the depth of each.
    type Own<'t> = (u32, Vec<(&'t str, u32)>);
    let mut own: HashMap<&str, Own> = HashMap::new();
    for (name, (_, def)) in trees {
        let (mut deepest, mut calls) = (0, Vec::new());
        // depths relative to the tree's call node, whose body is one level down
        block(&def.body.nodes, 1, &mut deepest, &mut calls);
        calls.retain(|(callee, _)| trees.contains_key(callee));
        own.insert(name, (deepest, calls));
    }
    // post-order over the call graph with an explicit stack; a cycle (refused by the
    // checker) counts as depth 0
    let mut depth: HashMap<&str, u32> = HashMap::new();
    let mut open: std::collections::HashSet<&str> = std::collections::HashSet::new();
    let mut stack: Vec<(&str, bool)> = vec![(root, false)];
    while let Some((name, expanded)) = stack.pop() {
        if depth.contains_key(name) {
            continue;
        }
        let Some((deepest, calls)) = own.get(name) else {
            depth.insert(name, 0);
            continue;
        };
        if expanded {
            let through_calls = calls.iter().map(|(callee, at)| at + depth.get(callee).copied().unwrap_or(0));
            depth.insert(name, through_calls.fold(*deepest, u32::max));
            open.remove(name);
        } else {
            open.insert(name);
            stack.push((name, true));
            for (callee, _) in calls {
                if !depth.contains_key(callee) && !open.contains(callee) {
                    stack.push((callee, false));
                }
            }
        }
    }
    depth.get(root).copied().unwrap_or(0)
}

/// Every name a tree binds (`-> name`), and how many `for` loops it has.
fn collect_bindings(nodes: &[ast::Node], names: &mut Vec<String>, loops: &mut u32) {
    for node in nodes {
        match &node.kind {
            NodeKind::Call(call) => {
                if let Some(out) = &call.output {
                    names.push(out.name.clone());
                }
                if let Some(children) = &call.children {
                    collect_bindings(&children.nodes, names, loops);
                }
            }
            NodeKind::Check(_) | NodeKind::Do(_) => {}
            NodeKind::If(n) => {
                collect_bindings(&n.then.nodes, names, loops);
                if let Some(b) = &n.otherwise {
                    collect_bindings(&b.nodes, names, loops);
                }
            }
            NodeKind::While(n) => {
                collect_bindings(&n.body.nodes, names, loops);
                if let Some(b) = &n.otherwise {
                    collect_bindings(&b.nodes, names, loops);
                }
            }
            NodeKind::Switch(n) => {
                for arm in &n.arms {
                    collect_bindings(&arm.body.nodes, names, loops);
                }
            }
            NodeKind::For(n) => {
                *loops += 1;
                collect_bindings(&n.body.nodes, names, loops);
            }
        }
    }
}
