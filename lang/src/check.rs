//! Semantic checks over a parsed program, every diagnostic in one pass.
//!
//! A program is an entry file and every file it imports. The checker resolves each
//! call to a node kind or skill of the [`Catalog`] or to a tree, matches arguments
//! against ports, counts children, follows which names are bound where, compiles
//! every rhai expression, and finds import cycles and recursive trees. It never
//! stops at the first problem.

use std::collections::HashMap;

use crate::ast::*;
use crate::catalog::{nodes, Always, Catalog, Children, Field, NodeCategory, NodeSpec, PortSpec, PortType};
use crate::diag::{did_you_mean, Diagnostic, FileId};
use crate::expr::{ExprChecker, ExprKind, ExprProblem, OpClass, Operand, Operation, AMBIENT};

use crate::project::Project;

/// What a check run requires beyond a valid program.
#[derive(Debug, Clone, Copy, Default)]
pub struct CheckOptions {
    /// The program will be run, so its entry file must define `tree main`.
    pub require_main: bool,
}

/// Checks the program made of `entry` and every file it imports. Parse and load
/// diagnostics stay in `project.diagnostics`; this returns the semantic ones.
pub fn check(project: &Project, entry: FileId, catalog: &dyn Catalog, options: &CheckOptions) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let files = project.reachable(entry);
    import_cycles(project, entry, &mut diags);
    let trees = collect_trees(project, &files, catalog, &mut diags);

    if options.require_main {
        let has_main = project.file(entry).is_some_and(|f| f.ast.trees.iter().any(|t| t.name.name == "main"));
        // a file with syntax errors may well have a `main` that did not parse
        let parsed = !project.diagnostics.iter().any(|d| d.file == entry && d.is_error());
        if !has_main && parsed {
            let path = project.file(entry).map_or("", |f| f.path.as_str());
            diags.push(
                Diagnostic::error("no-main", entry, Span::new(0, 0), format!("`{path}` has no `tree main` to run"))
                    .with_hint("add `tree main { … }`: it is where a run starts"),
            );
        }
    }

    let record_fields = record_fields(catalog);
    // A file sees its own trees and those of the files it imports.
    let visible: HashMap<FileId, Vec<FileId>> = files.iter().map(|&f| (f, project.reachable(f))).collect();
    let jobs: Vec<(FileId, &TreeDef)> = files
        .iter()
        .filter_map(|&f| project.file(f).map(|file| (f, file)))
        .flat_map(|(f, file)| file.ast.trees.iter().map(move |tree| (f, tree)))
        .collect();
    let shared = Shared { catalog, trees: &trees, visible: &visible, record_fields: &record_fields };
    let mut calls: Vec<TreeCall> = Vec::new();
    let threads = crate::cores::threads();
    for (part_diags, part_calls) in check_trees_on_cores(&shared, &jobs, threads) {
        diags.extend(part_diags);
        calls.extend(part_calls);
    }
    recursive_trees(&trees, &calls, &mut diags);
    diags
}

/// What every tree check reads, the same for all of them.
struct Shared<'a> {
    catalog: &'a dyn Catalog,
    trees: &'a HashMap<&'a str, TreeInfo<'a>>,
    visible: &'a HashMap<FileId, Vec<FileId>>,
    record_fields: &'a HashMap<PortType, &'static [Field]>,
}

/// Checks each tree on its own; a large program is cut into contiguous runs of trees
/// of about equal size, one per thread. Returns the diagnostics and tree calls of each
/// run in source order, so the result does not depend on the number of cores.
fn check_trees_on_cores(
    shared: &Shared,
    jobs: &[(FileId, &TreeDef)],
    threads: usize,
) -> Vec<(Vec<Diagnostic>, Vec<TreeCall>)> {
    let weight = |(_, tree): &(FileId, &TreeDef)| tree.span.end - tree.span.start;
    let total: usize = jobs.iter().map(weight).sum();
    if threads < 2 || jobs.len() < 2 || total < crate::cores::PARALLEL_FROM_BYTES {
        return vec![check_trees(shared, jobs)];
    }
    let groups = crate::cores::balanced_runs(jobs, threads, weight);
    std::thread::scope(|scope| {
        let handles: Vec<_> = groups.iter().map(|group| scope.spawn(|| check_trees(shared, group))).collect();
        // a panic in a check is a checker bug: pass it on to the caller as it is
        handles.into_iter().map(|h| h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))).collect()
    })
}

/// Checks trees one after the other with one rhai engine.
fn check_trees(shared: &Shared, jobs: &[(FileId, &TreeDef)]) -> (Vec<Diagnostic>, Vec<TreeCall>) {
    let exprs = ExprChecker::new();
    let (mut diags, mut calls) = (Vec::new(), Vec::new());
    for &(file, tree) in jobs {
        let mut checker = TreeChecker {
            file,
            tree: &tree.name.name,
            catalog: shared.catalog,
            trees: shared.trees,
            visible: shared.visible.get(&file).map_or(&[], Vec::as_slice),
            exprs: &exprs,
            record_fields: shared.record_fields,
            scope: Vec::new(),
            diags: &mut diags,
            calls: &mut calls,
        };
        checker.check_tree(tree);
    }
    (diags, calls)
}

/// A tree as the checker knows it: where it is and what it declares.
struct TreeInfo<'a> {
    file: FileId,
    def: &'a TreeDef,
}

/// One call of a tree by another, for finding recursion.
struct TreeCall {
    caller: String,
    callee: String,
    file: FileId,
    span: Span,
}

fn collect_trees<'a>(
    project: &'a Project,
    files: &[FileId],
    catalog: &dyn Catalog,
    diags: &mut Vec<Diagnostic>,
) -> HashMap<&'a str, TreeInfo<'a>> {
    let mut trees: HashMap<&str, TreeInfo> = HashMap::new();
    for &file_id in files {
        let Some(file) = project.file(file_id) else { continue };
        for def in &file.ast.trees {
            let name = def.name.name.as_str();
            if let Some(spec) = catalog.lookup(name) {
                diags.push(
                    Diagnostic::error(
                        "shadowed-builtin",
                        file_id,
                        def.name.span,
                        format!("tree `{name}` has the name of a built-in {}", spec.category.name()),
                    )
                    .with_hint("give the tree another name"),
                );
                continue;
            }
            match trees.get(name) {
                Some(first) => diags.push(
                    Diagnostic::error(
                        "duplicate-tree",
                        file_id,
                        def.name.span,
                        format!("tree `{name}` is defined twice"),
                    )
                    .with_note(first.file, first.def.name.span, "first defined here")
                    .with_hint("rename one of them; tree names are shared by all files of a program"),
                ),
                None => {
                    trees.insert(name, TreeInfo { file: file_id, def });
                }
            }
        }
    }
    trees
}

/// Reports each import that closes a cycle.
fn import_cycles(project: &Project, entry: FileId, diags: &mut Vec<Diagnostic>) {
    let mut done: Vec<FileId> = Vec::new();
    let mut stack: Vec<FileId> = Vec::new();
    visit_imports(project, entry, &mut stack, &mut done, diags);
}

fn visit_imports(
    project: &Project,
    file_id: FileId,
    stack: &mut Vec<FileId>,
    done: &mut Vec<FileId>,
    diags: &mut Vec<Diagnostic>,
) {
    if done.contains(&file_id) {
        return;
    }
    let Some(file) = project.file(file_id) else { return };
    stack.push(file_id);
    for (import, target) in file.ast.imports.iter().zip(&file.imports) {
        let Some(target) = *target else { continue };
        if let Some(at) = stack.iter().position(|&f| f == target) {
            let chain: Vec<String> = stack[at..]
                .iter()
                .chain(std::iter::once(&target))
                .filter_map(|&f| project.file(f).map(|f| f.path.clone()))
                .collect();
            diags.push(
                Diagnostic::error(
                    "import-cycle",
                    file_id,
                    import.path_span,
                    format!("import cycle: {}", chain.join(" → ")),
                )
                .with_hint("move the trees both files need into a third file that both import"),
            );
        } else {
            visit_imports(project, target, stack, done, diags);
        }
    }
    stack.pop();
    done.push(file_id);
}

/// Reports trees that call themselves, directly or through others: one depth-first
/// search over the call graph, one diagnostic per call that closes a loop.
fn recursive_trees(trees: &HashMap<&str, TreeInfo>, calls: &[TreeCall], diags: &mut Vec<Diagnostic>) {
    let mut names: Vec<&str> = trees.keys().copied().collect();
    names.sort_unstable();
    let index: HashMap<&str, usize> = names.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let mut out: Vec<Vec<&TreeCall>> = vec![Vec::new(); names.len()];
    for call in calls {
        if let (Some(&from), true) = (index.get(call.caller.as_str()), index.contains_key(call.callee.as_str())) {
            out[from].push(call);
        }
    }
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        OnPath,
        Done,
    }
    let mut mark = vec![Mark::New; names.len()];
    for root in 0..names.len() {
        if mark[root] != Mark::New {
            continue;
        }
        // (tree, next outgoing call to follow)
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        mark[root] = Mark::OnPath;
        while let Some(top) = stack.last_mut() {
            let (node, next) = *top;
            let Some(call) = out[node].get(next) else {
                mark[node] = Mark::Done;
                stack.pop();
                continue;
            };
            top.1 += 1;
            let Some(&callee) = index.get(call.callee.as_str()) else { continue };
            match mark[callee] {
                Mark::New => {
                    mark[callee] = Mark::OnPath;
                    stack.push((callee, 0));
                }
                Mark::OnPath => {
                    let from = stack.iter().position(|&(n, _)| n == callee).unwrap_or(0);
                    let cycle: Vec<&str> = stack[from..].iter().map(|&(n, _)| names[n]).collect();
                    let message = match cycle.as_slice() {
                        [only] => format!("tree `{only}` calls itself"),
                        more => {
                            let chain: Vec<String> =
                                more.iter().chain(std::iter::once(&more[0])).map(|n| format!("`{n}`")).collect();
                            format!("trees call each other in a loop: {}", chain.join(" → "))
                        }
                    };
                    diags.push(
                        Diagnostic::error("recursive-tree", call.file, call.span, message)
                            .with_hint("a tree cannot call itself; loop with `repeat`, `while` or `retry` instead"),
                    );
                }
                Mark::Done => {}
            }
        }
    }
}

/// A name in scope while checking a tree.
struct Binding {
    name: String,
    ty: Option<PortType>,
    span: Span,
    /// Only `-> name` bindings are warned about when unused.
    warn_unused: bool,
    used: bool,
}

struct TreeChecker<'a, 'd> {
    file: FileId,
    tree: &'a str,
    catalog: &'a dyn Catalog,
    trees: &'a HashMap<&'a str, TreeInfo<'a>>,
    visible: &'a [FileId],
    exprs: &'a ExprChecker,
    /// The fields of each record type that skills output.
    record_fields: &'a HashMap<PortType, &'static [Field]>,
    scope: Vec<Binding>,
    diags: &'d mut Vec<Diagnostic>,
    calls: &'d mut Vec<TreeCall>,
}

/// What a call names.
enum Target<'a> {
    Spec(&'a NodeSpec),
    Tree(&'a TreeDef),
}

impl<'a> TreeChecker<'a, '_> {
    fn error(&mut self, code: &'static str, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::error(code, self.file, span, message));
        let last = self.diags.len() - 1;
        &mut self.diags[last]
    }

    fn warning(&mut self, code: &'static str, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diags.push(Diagnostic::warning(code, self.file, span, message));
        let last = self.diags.len() - 1;
        &mut self.diags[last]
    }

    fn check_tree(&mut self, tree: &TreeDef) {
        for (i, param) in tree.params.iter().enumerate() {
            if let Some(first) = tree.params[..i].iter().find(|p| p.name.name == param.name.name) {
                let first_span = first.name.span;
                let file = self.file;
                self.error(
                    "duplicate-param",
                    param.name.span,
                    format!("parameter `{}` is declared twice", param.name.name),
                )
                .notes
                .push((file, first_span, "first declared here".to_owned()));
            }
            let ty = match &param.ty {
                None => None,
                Some(ty) => match PortType::from_name(&ty.name) {
                    Some(t) => Some(t),
                    None => {
                        let hint = match did_you_mean(&ty.name, PortType::USER_NAMES.iter().copied()) {
                            Some(best) => format!("did you mean `{best}`?"),
                            None => format!("types are {}", PortType::USER_NAMES.join(", ")),
                        };
                        self.error("unknown-type", ty.span, format!("unknown type `{}`", ty.name)).hints.push(hint);
                        None
                    }
                },
            };
            if let Some(default) = &param.default {
                self.check_value(default);
                if let (Some(ty), Some(found)) = (ty, self.value_type(default)) {
                    if !ty.accepts(found) {
                        self.error(
                            "type-mismatch",
                            default.span,
                            format!(
                                "default of `{}` should be {}, found {}",
                                param.name.name,
                                article(ty),
                                article(found)
                            ),
                        );
                    }
                }
            }
            self.scope.push(Binding {
                name: param.name.name.clone(),
                ty,
                span: param.name.span,
                warn_unused: false,
                used: false,
            });
        }
        if tree.body.nodes.is_empty() {
            self.error("child-count", tree.name.span, format!("tree `{}` is empty", tree.name.name))
                .hints
                .push("give it a node, e.g. `succeed`".to_owned());
        }
        self.check_children(&tree.body.nodes, Some(&nodes::SEQUENCE));
        for binding in &self.scope {
            if binding.warn_unused && !binding.used && !binding.name.starts_with('_') {
                self.diags.push(
                    Diagnostic::warning(
                        "unused-binding",
                        self.file,
                        binding.span,
                        format!("`{}` is bound but never read", binding.name),
                    )
                    .with_hint(format!("remove `-> {0}`, or call it `_{0}`", binding.name)),
                );
            }
        }
    }

    /// Checks the nodes of a block, and warns about children that can never run.
    /// `parent` is the composite that ticks them, when known (a tree's body and a block run
    /// as a `sequence`).
    fn check_children(&mut self, block: &[Node], parent: Option<&NodeSpec>) {
        let mut blocked: Option<(&Node, Always)> = None;
        for node in block {
            if let Some((by, always)) = blocked.take() {
                let what = node_name(by);
                let parent = parent.map_or(nodes::SEQUENCE.name, |spec| spec.name);
                let reason = match always {
                    Always::Success => "always succeeds",
                    Always::Failure => "always fails",
                    Always::Running => "never finishes",
                };
                self.warning(
                    "unreachable-child",
                    node.span,
                    format!("unreachable: `{what}` before it {reason}, so `{parent}` never gets here"),
                )
                .hints
                .push("remove this node, or move it before that one".to_owned());
                // one warning per block is enough
                self.check_node(node);
                continue;
            }
            self.check_node(node);
            if let (Some(parent), Some(always)) = (parent, self.always(node)) {
                if parent.ends_on.contains(&always) {
                    blocked = Some((node, always));
                }
            }
        }
    }

    /// What a node always returns, when that is fixed.
    fn always(&self, node: &Node) -> Option<Always> {
        let NodeKind::Call(call) = &node.kind else { return None };
        if self.tree_named(&call.name.name).is_some() {
            return None;
        }
        let spec = self.catalog.lookup(&call.name.name)?;
        if spec.always.is_some() {
            return spec.always;
        }
        let child = match call.children.as_ref().map(|c| c.nodes.as_slice()) {
            Some([only]) => self.always(only),
            Some(_) | None => None,
        };
        spec.turns.and_then(|turns| turns.apply(child))
    }

    fn tree_named(&self, name: &str) -> Option<&'a TreeInfo<'a>> {
        let (trees, visible) = (self.trees, self.visible);
        trees.get(name).filter(|t| visible.contains(&t.file))
    }

    fn check_node(&mut self, node: &Node) {
        match &node.kind {
            NodeKind::Call(call) => self.check_call(call, node.span),
            // a condition may be a rhai block (`check { let n = 2; n > 1 }`): compiled as
            // statements, whose last value is the result
            NodeKind::Check(expr) => self.check_condition(expr),
            NodeKind::Do(expr) => self.check_expr(expr, ExprKind::Statements),
            NodeKind::If(node) => {
                self.check_expr(&node.cond, ExprKind::Expression);
                self.check_block(&node.then, "if");
                if let Some(block) = &node.otherwise {
                    self.check_block(block, "else");
                }
            }
            NodeKind::While(node) => {
                self.check_expr(&node.cond, ExprKind::Expression);
                self.check_block(&node.body, "while");
                if let Some(block) = &node.otherwise {
                    self.check_block(block, "else");
                }
            }
            NodeKind::Switch(switch) => {
                self.check_expr(&switch.subject, ExprKind::Expression);
                self.check_arms(switch);
            }
            NodeKind::For(node) => {
                self.check_expr(&node.iter, ExprKind::Expression);
                let depth = self.scope.len();
                self.scope.push(Binding {
                    name: node.var.name.clone(),
                    ty: None,
                    span: node.var.span,
                    warn_unused: false,
                    used: false,
                });
                self.check_block(&node.body, "for");
                // bindings made inside the loop stay visible after it; the loop variable does not
                self.scope.remove(depth);
            }
        }
    }

    /// A branch or loop body: one node or several (run as a sequence).
    fn check_block(&mut self, block: &Block, what: &str) {
        if block.nodes.is_empty() {
            self.error("child-count", block.span, format!("empty `{what}` block"))
                .hints
                .push("give it a node, e.g. `succeed`".to_owned());
        }
        self.check_children(&block.nodes, Some(&nodes::SEQUENCE));
    }

    fn check_arms(&mut self, switch: &Switch) {
        let mut seen: Vec<(String, Span)> = Vec::new();
        let mut wildcard: Option<Span> = None;
        for arm in &switch.arms {
            if let Some(at) = wildcard {
                let file = self.file;
                self.warning("unreachable-child", arm.span, "unreachable: `_` above already matches everything")
                    .notes
                    .push((file, at, "the `_` arm".to_owned()));
            }
            for pattern in &arm.patterns {
                match &pattern.kind {
                    PatternKind::Wildcard => wildcard = wildcard.or(Some(pattern.span)),
                    PatternKind::Literal(value) => {
                        let key = pattern_key(value);
                        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == key) {
                            let first = *first;
                            let file = self.file;
                            self.warning("unreachable-child", pattern.span, "this pattern is matched by an arm above")
                                .notes
                                .push((file, first, "first matched here".to_owned()));
                        } else {
                            seen.push((key, pattern.span));
                        }
                        self.check_value(value);
                    }
                }
            }
            self.check_block(&arm.body, "switch arm");
        }
        if switch.arms.is_empty() {
            self.error("child-count", switch.subject.span, "`switch` has no arms")
                .hints
                .push("add arms such as `\"yes\" => say(text: \"ok\")` and `_ => fail`".to_owned());
        }
    }

    fn check_call(&mut self, call: &Call, span: Span) {
        let name = call.name.name.as_str();
        let catalog = self.catalog;
        let target = match (self.tree_named(name), catalog.lookup(name)) {
            (Some(tree), _) => Target::Tree(tree.def),
            (None, Some(spec)) => Target::Spec(spec),
            (None, None) => {
                self.unknown_node(call);
                // still look inside, so the rest is checked
                for arg in call.args.iter().flatten() {
                    self.check_value(&arg.value);
                }
                if let Some(children) = &call.children {
                    self.check_children(&children.nodes, None);
                }
                if let Some(output) = &call.output {
                    self.bind(output, None);
                }
                return;
            }
        };
        if let Some(label) = &call.label {
            self.check_string(label);
        }
        match target {
            Target::Spec(spec) => {
                self.check_spec_args(call, spec);
                self.check_child_count(call, spec, span);
                if let Some(children) = &call.children {
                    let parent = (spec.category == NodeCategory::Composite).then_some(spec);
                    self.check_children(&children.nodes, parent);
                }
                if let Some(output) = &call.output {
                    match spec.output {
                        Some(ty) => self.bind(output, Some(ty)),
                        None => {
                            self.error("output-not-allowed", output.span, format!("`{name}` outputs nothing to bind"))
                                .hints
                                .push(format!("remove `-> {}`", output.name));
                        }
                    }
                }
            }
            Target::Tree(def) => {
                self.calls.push(TreeCall {
                    caller: self.tree.to_owned(),
                    callee: name.to_owned(),
                    file: self.file,
                    span: call.name.span,
                });
                self.check_tree_args(call, def);
                if let Some(children) = &call.children {
                    self.error("child-count", children.span, format!("tree `{name}` takes no children"))
                        .hints
                        .push("pass what it needs as arguments".to_owned());
                    self.check_children(&children.nodes, None);
                }
                if let Some(output) = &call.output {
                    self.error("output-not-allowed", output.span, format!("tree `{name}` outputs nothing to bind"))
                        .hints
                        .push("a subtree shares results through `global.*`".to_owned());
                }
            }
        }
    }

    fn unknown_node(&mut self, call: &Call) {
        let name = call.name.name.as_str();
        let mut candidates: Vec<&str> = self.catalog.names();
        let trees: Vec<&str> =
            self.trees.iter().filter(|(_, t)| self.visible.contains(&t.file)).map(|(n, _)| *n).collect();
        candidates.extend(trees);
        let hint = match did_you_mean(name, candidates.iter().copied()) {
            Some(best) => format!("did you mean `{best}`?"),
            None => "node kinds, skills and trees are listed in docs/LANGUAGE.md".to_owned(),
        };
        let hidden = self.trees.get(name).is_some();
        let diag = self.error("unknown-node", call.name.span, format!("unknown node `{name}`"));
        if hidden {
            diag.hints.push(format!("a tree `{name}` exists in a file this one does not import"));
        } else {
            diag.hints.push(hint);
        }
    }

    fn check_child_count(&mut self, call: &Call, spec: &NodeSpec, span: Span) {
        let count = call.children.as_ref().map_or(0, |c| c.nodes.len());
        if spec.children.allows(count) {
            return;
        }
        let name = spec.name;
        let at = call.children.as_ref().map_or(span, |c| c.span);
        let (message, hint) = match spec.children {
            Children::None => (
                format!("`{name}` takes no children, found {count}"),
                "put the nodes beside it in a `sequence`".to_owned(),
            ),
            Children::Exactly(1) if count == 0 => {
                (format!("`{name}` takes exactly one child, found none"), format!("write `{name} {{ node }}`"))
            }
            Children::Exactly(n) => (
                format!(
                    "`{name}` takes exactly {} child{}, found {}",
                    words(n),
                    if n == 1 { "" } else { "ren" },
                    count_words(count)
                ),
                "wrap several nodes in a `sequence` or `fallback`".to_owned(),
            ),
            Children::AtLeast(n) => (
                format!(
                    "`{name}` needs at least {} child{}, found {}",
                    words(n),
                    if n == 1 { "" } else { "ren" },
                    count_words(count)
                ),
                format!("write `{name} {{ node node … }}`"),
            ),
        };
        self.error("child-count", at, message).hints.push(hint);
    }

    fn check_spec_args(&mut self, call: &Call, spec: &NodeSpec) {
        let args: &[Arg] = call.args.as_deref().unwrap_or(&[]);
        let mut given: Vec<(&str, Span)> = Vec::new();
        let mut positional_seen = false;
        for arg in args {
            self.check_value(&arg.value);
            let port = match &arg.name {
                Some(key) => match spec.input(&key.name) {
                    Some(port) => Some(port),
                    None => {
                        let hint = match did_you_mean(&key.name, spec.inputs.iter().map(|p| p.name)) {
                            Some(best) => format!("did you mean `{best}`?"),
                            None if spec.inputs.is_empty() => format!("`{}` takes no arguments", spec.name),
                            None => format!("its arguments are {}", list_names(spec.inputs.iter().map(|p| p.name))),
                        };
                        self.error(
                            "unknown-argument",
                            key.span,
                            format!("`{}` has no argument `{}`", spec.name, key.name),
                        )
                        .hints
                        .push(hint);
                        None
                    }
                },
                None => {
                    if positional_seen {
                        self.error("positional-argument", arg.span, "only one argument may be positional")
                            .hints
                            .push("name the others: `key: value`".to_owned());
                        None
                    } else {
                        positional_seen = true;
                        match spec.positional_port() {
                            Some(port) => Some(port),
                            None => {
                                let hint = match spec.inputs {
                                    [] => format!("`{}` takes no arguments", spec.name),
                                    [only] => format!("name it: `{}: …`", only.name),
                                    more => format!("name it: one of {}", list_names(more.iter().map(|p| p.name))),
                                };
                                self.error(
                                    "positional-argument",
                                    arg.span,
                                    format!("`{}` takes no positional argument", spec.name),
                                )
                                .hints
                                .push(hint);
                                None
                            }
                        }
                    }
                }
            };
            let Some(port) = port else { continue };
            if let Some((_, first)) = given.iter().find(|(n, _)| *n == port.name) {
                let first = *first;
                let file = self.file;
                self.error("duplicate-argument", arg.span, format!("argument `{}` is given twice", port.name))
                    .notes
                    .push((file, first, "first given here".to_owned()));
                continue;
            }
            given.push((port.name, arg.span));
            if let Some(found) = self.value_type(&arg.value) {
                if !port.ty.accepts(found) {
                    let hint = self.field_hint(&arg.value, found, port.ty).unwrap_or_else(|| type_hint(port.ty));
                    self.error(
                        "type-mismatch",
                        arg.value.span,
                        format!(
                            "argument `{}` of `{}` expects {}, found {}",
                            port.name,
                            spec.name,
                            article(port.ty),
                            article(found)
                        ),
                    )
                    .hints
                    .push(hint);
                    continue;
                }
            }
            self.check_range(&arg.value, port, spec);
        }
        for port in spec.required_inputs() {
            if !given.iter().any(|(n, _)| *n == port.name) {
                let example = if spec.positional == Some(port.name) {
                    format!("{}(…)", spec.name)
                } else {
                    format!("{}({}: …)", spec.name, port.name)
                };
                let hint = match (&call.label, spec.positional == Some(port.name)) {
                    (Some(_), true) if call.args.is_none() => format!(
                        "the string after `{0}` is read as a label; pass it in parentheses: `{0}(\"…\")`",
                        spec.name
                    ),
                    (Some(_) | None, true | false) => format!("write `{example}`: {}", port.description),
                };
                self.error(
                    "missing-argument",
                    call.name.span,
                    format!("`{}` needs the argument `{}`", spec.name, port.name),
                )
                .hints
                .push(hint);
            }
        }
    }

    /// A literal number must be in the port's range: `wait(-5s)`, `retry(0)`. What is
    /// computed is checked when the node runs.
    fn check_range(&mut self, value: &Value, port: &PortSpec, spec: &NodeSpec) {
        let (base, shown) = match &value.kind {
            ValueKind::Int(n) => (*n as f64, n.to_string()),
            ValueKind::Float(x) => (*x, x.to_string()),
            ValueKind::Quantity(x, unit) => (x * unit.to_base(), format!("{x}{}", unit.suffix())),
            ValueKind::Bool(_)
            | ValueKind::Str(_)
            | ValueKind::List(_)
            | ValueKind::Map(_)
            | ValueKind::Path(_)
            | ValueKind::Expr(_) => return,
        };
        if let Some(out) = port.out_of_range(spec.name, base, &shown) {
            self.error("out-of-range", value.span, out.message).hints.push(out.hint);
        }
    }

    fn check_tree_args(&mut self, call: &Call, def: &TreeDef) {
        let args: &[Arg] = call.args.as_deref().unwrap_or(&[]);
        let mut given: Vec<(&str, Span)> = Vec::new();
        for arg in args {
            self.check_value(&arg.value);
            let param = match &arg.name {
                Some(key) => match def.params.iter().find(|p| p.name.name == key.name) {
                    Some(param) => Some(param),
                    None => {
                        let hint = match did_you_mean(&key.name, def.params.iter().map(|p| p.name.name.as_str())) {
                            Some(best) => format!("did you mean `{best}`?"),
                            None if def.params.is_empty() => format!("tree `{}` takes no arguments", def.name.name),
                            None => format!(
                                "its parameters are {}",
                                list_names(def.params.iter().map(|p| p.name.name.as_str()))
                            ),
                        };
                        self.error(
                            "unknown-argument",
                            key.span,
                            format!("tree `{}` has no parameter `{}`", def.name.name, key.name),
                        )
                        .hints
                        .push(hint);
                        None
                    }
                },
                None => match def.params.as_slice() {
                    [only] if given.is_empty() => Some(only),
                    params => {
                        let hint = match params {
                            [] => format!("tree `{}` takes no arguments", def.name.name),
                            more => {
                                format!("name it: one of {}", list_names(more.iter().map(|p| p.name.name.as_str())))
                            }
                        };
                        self.error(
                            "positional-argument",
                            arg.span,
                            format!(
                                "tree `{}` takes a positional argument only when it has one parameter",
                                def.name.name
                            ),
                        )
                        .hints
                        .push(hint);
                        None
                    }
                },
            };
            let Some(param) = param else { continue };
            let pname = param.name.name.as_str();
            if let Some((_, first)) = given.iter().find(|(n, _)| *n == pname) {
                let first = *first;
                let file = self.file;
                self.error("duplicate-argument", arg.span, format!("argument `{pname}` is given twice")).notes.push((
                    file,
                    first,
                    "first given here".to_owned(),
                ));
                continue;
            }
            given.push((pname, arg.span));
            let declared = param.ty.as_ref().and_then(|t| PortType::from_name(&t.name));
            if let (Some(declared), Some(found)) = (declared, self.value_type(&arg.value)) {
                if !declared.accepts(found) {
                    self.error(
                        "type-mismatch",
                        arg.value.span,
                        format!(
                            "argument `{pname}` of tree `{}` expects {}, found {}",
                            def.name.name,
                            article(declared),
                            article(found)
                        ),
                    )
                    .hints
                    .push(type_hint(declared));
                }
            }
        }
        for param in &def.params {
            if param.default.is_none() && !given.iter().any(|(n, _)| *n == param.name.name) {
                self.error(
                    "missing-argument",
                    call.name.span,
                    format!("tree `{}` needs the argument `{}`", def.name.name, param.name.name),
                )
                .hints
                .push(format!("write `{}({}: …)`", def.name.name, param.name.name));
            }
        }
    }

    fn bind(&mut self, name: &Ident, ty: Option<PortType>) {
        if AMBIENT.contains(&name.name.as_str()) {
            self.error(
                "output-not-allowed",
                name.span,
                format!("`{}` is a built-in name and cannot be bound", name.name),
            )
            .hints
            .push(format!("write to `global.something` in a `do` node, or pick another name than `{}`", name.name));
            return;
        }
        // Binding a name again overwrites it; the warning is about the last binding.
        self.scope.push(Binding { name: name.name.clone(), ty, span: name.span, warn_unused: true, used: false });
    }

    fn mark_used(&mut self, name: &str) {
        // every binding of the name counts as read: a later read may see any of them
        for binding in self.scope.iter_mut().filter(|b| b.name == name) {
            binding.used = true;
        }
    }

    fn check_condition(&mut self, expr: &Expr) {
        self.check_text(expr, ExprKind::Condition, true);
    }

    fn check_expr(&mut self, expr: &Expr, kind: ExprKind) {
        self.check_text(expr, kind, kind == ExprKind::Expression);
    }

    /// `ends_at_line_end`: the text is an expression that runs to the end of its line,
    /// which a hint may point out.
    fn check_text(&mut self, expr: &Expr, kind: ExprKind, ends_at_line_end: bool) {
        if expr.text.trim().is_empty() {
            self.error("rhai-syntax", expr.span, "empty expression");
            return;
        }
        let report = {
            let bound: Vec<&str> = self.scope.iter().map(|b| b.name.as_str()).collect();
            self.exprs.check(&expr.text, kind, &bound)
        };
        for name in &report.reads {
            self.mark_used(name);
        }
        for read in &report.fields {
            let at = expr.span.start + read.offset;
            let root = Ident { name: read.name.clone(), span: Span::new(at, at) };
            let field = Ident { name: read.field.clone(), span: Span::new(at, at + read.field.len()) };
            self.check_field(&root, &field);
        }
        for operation in &report.operations {
            self.check_operation(operation, expr.span.start);
        }
        for problem in report.problems {
            match problem {
                ExprProblem::Unbound { name, offset } => {
                    let at = expr.span.start + offset;
                    self.unbound(&name, Span::new(at, at + name.len()));
                }
                ExprProblem::Syntax { message, offset } => {
                    let at = (expr.span.start + offset).min(expr.span.end);
                    let before = expr.text.get(..offset).unwrap_or_default();
                    let hint = if ends_at_line_end && before.ends_with(' ') {
                        "an expression runs to the end of its line (or its `{`): start the next node on a new line"
                    } else {
                        "expressions are rhai: https://rhai.rs/book/"
                    };
                    self.error("rhai-syntax", Span::new(at, (at + 1).min(expr.span.end.max(at + 1))), message)
                        .hints
                        .push(hint.to_owned());
                }
            }
        }
    }

    /// An operator whose operands' types are known for sure and cannot agree:
    /// `visitor.distance > "far"`, `face.known == 3`, `face.confidence && true`. What is
    /// not known passes: it is checked when it runs.
    fn check_operation(&mut self, operation: &Operation, start: usize) {
        let kinds: Vec<Option<(ValueKindOf, PortType)>> = operation
            .operands
            .iter()
            .map(|o| self.operand_type(&o.operand).and_then(|ty| kind_of(ty).map(|k| (k, ty))))
            .collect();
        let symbol = operation.symbol.as_str();
        let op_span = Span::new(start + operation.offset, start + operation.offset + symbol.len());
        match operation.class {
            OpClass::Compare | OpClass::Arithmetic => {
                let ([left, right], [Some((lk, lty)), Some((rk, rty))]) =
                    (operation.operands.as_slice(), kinds.as_slice())
                else {
                    return;
                };
                // `+` joins text to anything: `"count: " + n`
                let joins = symbol == "+" && (*lk == ValueKindOf::Text || *rk == ValueKindOf::Text);
                if lk == rk || (operation.class == OpClass::Arithmetic && joins) {
                    return;
                }
                let message = if operation.class == OpClass::Compare {
                    format!("`{symbol}` compares {} with {}", article(*lty), article(*rty))
                } else {
                    format!("`{symbol}` cannot take {} and {}", article(*lty), article(*rty))
                };
                let hint = format!("`{}` is {} and `{}` is {}", left.text, article(*lty), right.text, article(*rty));
                self.error("type-mismatch", op_span, message).hints.push(hint);
            }
            OpClass::Logic => {
                for (operand, kind) in operation.operands.iter().zip(&kinds) {
                    let Some((kind, ty)) = kind else { continue };
                    if *kind == ValueKindOf::Bool {
                        continue;
                    }
                    let at = start + operand.offset;
                    self.error(
                        "type-mismatch",
                        Span::new(at, at + operand.text.len()),
                        format!("`{symbol}` takes bools, found {}", article(*ty)),
                    )
                    .hints
                    .push(format!(
                        "`{}` is {}: compare it to get a bool, e.g. `{} == …`",
                        operand.text,
                        article(*ty),
                        operand.text
                    ));
                }
            }
        }
    }

    /// The type of an operand when it is known for sure: a literal, or a name (or a field
    /// of one) whose every binding in scope has the same type.
    fn operand_type(&self, operand: &Operand) -> Option<PortType> {
        let bound = |name: &str| -> Option<PortType> {
            let mut types = self.scope.iter().filter(|b| b.name == name).map(|b| b.ty);
            let first = types.next()??;
            types.all(|ty| ty == Some(first)).then_some(first)
        };
        match operand {
            Operand::Int => Some(PortType::Int),
            Operand::Float => Some(PortType::Float),
            Operand::Bool => Some(PortType::Bool),
            Operand::Text => Some(PortType::String),
            Operand::Name(name) => bound(name),
            Operand::Field(name, field) => {
                let fields = self.fields_of(bound(name)?)?;
                fields.iter().find(|(n, ..)| n == field).map(|(_, ty, _)| *ty)
            }
            Operand::Unknown => None,
        }
    }

    fn unbound(&mut self, name: &str, span: Span) {
        let candidates: Vec<String> = self.scope.iter().map(|b| b.name.clone()).collect();
        let hint = match did_you_mean(name, candidates.iter().map(String::as_str)) {
            Some(best) => format!("did you mean `{best}`?"),
            None => format!("bind it first with `-> {name}`, declare it as a tree parameter, or use `global.{name}`"),
        };
        self.error("unbound-name", span, format!("unbound name `{name}`")).hints.push(hint);
    }

    fn check_string(&mut self, string: &StringLit) {
        for part in &string.parts {
            match part {
                StrPart::Text(_) => {}
                StrPart::Interp(expr) => self.check_expr(expr, ExprKind::Expression),
            }
        }
    }

    /// Checks the names and expressions inside a value.
    fn check_value(&mut self, value: &Value) {
        match &value.kind {
            ValueKind::Int(_) | ValueKind::Float(_) | ValueKind::Bool(_) | ValueKind::Quantity(..) => {}
            ValueKind::Str(string) => self.check_string(string),
            ValueKind::List(items) => items.iter().for_each(|v| self.check_value(v)),
            ValueKind::Map(entries) => entries.iter().for_each(|e| self.check_value(&e.value)),
            ValueKind::Path(parts) => self.check_path(parts),
            ValueKind::Expr(expr) => self.check_expr(expr, ExprKind::Expression),
        }
    }

    fn check_path(&mut self, parts: &[Ident]) {
        let Some(root) = parts.first() else { return };
        if AMBIENT.contains(&root.name.as_str()) {
            return;
        }
        if !self.scope.iter().any(|b| b.name == root.name) {
            self.unbound(&root.name, root.span);
            return;
        }
        self.mark_used(&root.name);
        if let Some(field) = parts.get(1) {
            self.check_field(root, field);
        }
    }

    /// A field of a record with known fields must exist: `face.nme` is an error.
    fn check_field(&mut self, root: &Ident, field: &Ident) {
        let ty = self.scope.iter().rev().find(|b| b.name == root.name).and_then(|b| b.ty);
        if let Some(ty) = ty {
            if let Some(fields) = self.fields_of(ty) {
                if !fields.iter().any(|(n, ..)| *n == field.name) {
                    let hint = match did_you_mean(&field.name, fields.iter().map(|(n, ..)| *n)) {
                        Some(best) => format!("did you mean `{best}`?"),
                        None => format!("its fields are {}", list_names(fields.iter().map(|(n, ..)| *n))),
                    };
                    self.error(
                        "unknown-field",
                        field.span,
                        format!("`{}` ({}) has no field `{}`", root.name, article(ty), field.name),
                    )
                    .hints
                    .push(hint);
                }
            }
        }
    }

    fn fields_of(&self, ty: PortType) -> Option<&'static [Field]> {
        self.record_fields.get(&ty).copied()
    }

    /// "did you mean `utterance.text`?" when a record is passed whole and one of its
    /// fields has the type wanted.
    fn field_hint(&self, value: &Value, found: PortType, wanted: PortType) -> Option<String> {
        let ValueKind::Path(parts) = &value.kind else { return None };
        let [root] = parts.as_slice() else { return None };
        let fields = self.fields_of(found)?;
        let (field, ..) = fields.iter().find(|(_, ty, _)| *ty == wanted)?;
        Some(format!("did you mean `{}.{field}`?", root.name))
    }

    /// The type of a value, when it can be known before running.
    fn value_type(&self, value: &Value) -> Option<PortType> {
        match &value.kind {
            ValueKind::Int(_) => Some(PortType::Int),
            ValueKind::Float(_) => Some(PortType::Float),
            ValueKind::Bool(_) => Some(PortType::Bool),
            ValueKind::Str(_) => Some(PortType::String),
            ValueKind::List(_) => Some(PortType::List),
            ValueKind::Map(_) => Some(PortType::Map),
            ValueKind::Quantity(_, unit) => Some(match unit.dimension() {
                Dimension::Time => PortType::Duration,
                Dimension::Angle => PortType::Angle,
                Dimension::Distance => PortType::Distance,
            }),
            ValueKind::Path(parts) => {
                let root = parts.first()?;
                let binding = self.scope.iter().rev().find(|b| b.name == root.name)?;
                let ty = binding.ty?;
                match parts.get(1) {
                    None => Some(ty),
                    Some(field) => {
                        let fields = self.fields_of(ty)?;
                        let (_, field_ty, _) = fields.iter().find(|(n, ..)| *n == field.name)?;
                        // deeper fields are not known
                        (parts.len() == 2).then_some(*field_ty)
                    }
                }
            }
            ValueKind::Expr(_) => None,
        }
    }
}

/// The fields of each record type the catalogue's skills output (`face`, `person`): those
/// of the first skill that declares them.
fn record_fields(catalog: &dyn Catalog) -> HashMap<PortType, &'static [Field]> {
    let mut fields: HashMap<PortType, &'static [Field]> = HashMap::new();
    for name in catalog.names() {
        if let Some(NodeSpec { output: Some(ty), output_fields, .. }) = catalog.lookup(name) {
            if !output_fields.is_empty() {
                fields.entry(*ty).or_insert(output_fields);
            }
        }
    }
    fields
}

/// What a value is at run time, for operators: every number-like type is a number there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ValueKindOf {
    Number,
    Text,
    Bool,
}

/// The run-time kind of a port type, when it has exactly one.
fn kind_of(ty: PortType) -> Option<ValueKindOf> {
    match ty {
        PortType::Int | PortType::Float | PortType::Duration | PortType::Angle | PortType::Distance => {
            Some(ValueKindOf::Number)
        }
        PortType::String => Some(ValueKindOf::Text),
        PortType::Bool => Some(ValueKindOf::Bool),
        // a person is a name or a record, a place a name, a point or a pose
        PortType::List | PortType::Map | PortType::Any | PortType::Place | PortType::Person | PortType::Record(_) => {
            None
        }
    }
}

/// What a switch pattern matches, spans aside: `"a"`, `3`, `2s` as `2 s`.
fn pattern_key(value: &Value) -> String {
    match &value.kind {
        ValueKind::Str(string) => format!("{:?}", string.as_plain().unwrap_or_default()),
        ValueKind::Int(n) => format!("{n}"),
        ValueKind::Float(x) => format!("{x:?}"),
        ValueKind::Bool(b) => format!("{b}"),
        ValueKind::Quantity(x, unit) => format!("{:?} {:?}", x * unit.to_base(), unit.dimension()),
        ValueKind::List(_) | ValueKind::Map(_) | ValueKind::Path(_) | ValueKind::Expr(_) => format!("{:?}", value.span),
    }
}

/// The name a node is shown by in messages.
fn node_name(node: &Node) -> String {
    match &node.kind {
        NodeKind::Call(call) => call.name.name.clone(),
        NodeKind::Check(expr) => format!("check {}", expr.text),
        NodeKind::Do(_) => "do".to_owned(),
        NodeKind::If(_) => "if".to_owned(),
        NodeKind::While(_) => "while".to_owned(),
        NodeKind::Switch(_) => "switch".to_owned(),
        NodeKind::For(_) => "for".to_owned(),
    }
}

/// "a duration", "an int", "a face".
fn article(ty: PortType) -> String {
    let name = ty.name();
    let vowel = name.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {name}", if vowel { "an" } else { "a" })
}

/// How to write a value of a type.
fn type_hint(ty: PortType) -> String {
    match ty {
        PortType::Int => "write a whole number, e.g. `3`".to_owned(),
        PortType::Float => "write a number, e.g. `0.5`".to_owned(),
        PortType::Bool => "write `true` or `false`".to_owned(),
        PortType::String => "write text in quotes, e.g. `\"hello\"`".to_owned(),
        PortType::Duration => "write a duration with its unit, e.g. `500ms`, `2s` or `1.5min`".to_owned(),
        PortType::Angle => "write an angle with its unit, e.g. `30deg` or `0.5rad`".to_owned(),
        PortType::Distance => "write a distance with its unit, e.g. `1.2m` or `40cm`".to_owned(),
        PortType::List => "write a list, e.g. `[\"cafe\", \"platform 1\"]`".to_owned(),
        PortType::Map => "write a map, e.g. `{x: 1.0, y: 2.0}`".to_owned(),
        PortType::Any => "any value is accepted here".to_owned(),
        PortType::Place => "write a place name (`\"cafe\"`), a point (`[2.0, 3.5]`) or a pose map".to_owned(),
        PortType::Person => "pass a person or face bound by a skill, or a name in quotes".to_owned(),
        PortType::Record(name) => format!("pass a `{name}` bound by a skill with `-> name`"),
    }
}

/// "none", "2".
fn count_words(n: usize) -> String {
    if n == 0 {
        "none".to_owned()
    } else {
        n.to_string()
    }
}

fn words(n: usize) -> String {
    match n {
        1 => "one".to_owned(),
        2 => "two".to_owned(),
        3 => "three".to_owned(),
        n => n.to_string(),
    }
}

fn list_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<String> = names.map(|n| format!("`{n}`")).collect();
    names.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{catalog, testgen, MemoryLoader};

    /// A large program with mistakes in many trees gives the same diagnostics, in the
    /// same order, whether its trees are checked on one thread or on several.
    #[test]
    fn checking_on_several_threads_changes_nothing() {
        let mut text = testgen::large_program(300 * 1024, 7);
        // misspelt node kinds, and arguments of the wrong type
        text = text.replace("say(", "sya(").replace("wait(2s)", "wait(\"soon\")");
        let loader = MemoryLoader::new([("big.tree", text.as_str())]);
        let mut project = Project::new("");
        let entry = project.add_text(&loader, "big.tree", &text);
        assert!(project.diagnostics.is_empty(), "{:?}", project.diagnostics.first());
        let files = project.reachable(entry);
        let trees = collect_trees(&project, &files, catalog::fixture(), &mut Vec::new());
        let visible: HashMap<FileId, Vec<FileId>> = files.iter().map(|&f| (f, project.reachable(f))).collect();
        let record_fields = HashMap::new();
        let shared =
            Shared { catalog: catalog::fixture(), trees: &trees, visible: &visible, record_fields: &record_fields };
        let file = project.file(entry).expect("the file was added");
        let jobs: Vec<(FileId, &TreeDef)> = file.ast.trees.iter().map(|t| (entry, t)).collect();

        let flatten = |parts: Vec<(Vec<Diagnostic>, Vec<TreeCall>)>| {
            let mut diags = Vec::new();
            let mut calls = Vec::new();
            for (d, c) in parts {
                diags.extend(d);
                calls.extend(c.into_iter().map(|c| (c.caller, c.callee, c.span)));
            }
            (diags, calls)
        };
        let one = check_trees_on_cores(&shared, &jobs, 1);
        assert_eq!(one.len(), 1);
        let (one_diags, one_calls) = flatten(one);
        let several = check_trees_on_cores(&shared, &jobs, 3);
        assert_eq!(several.len(), 3, "300 KiB of trees is cut into one run per thread");
        let (several_diags, several_calls) = flatten(several);
        assert!(one_diags.iter().filter(|d| d.code == "unknown-node").count() > 50);
        assert!(one_diags.iter().filter(|d| d.code == "type-mismatch").count() > 5);
        assert_eq!(one_diags, several_diags);
        assert_eq!(one_calls, several_calls);
    }
}
