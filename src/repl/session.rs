//! What the REPL holds between inputs, and what each input does to it.
//!
//! A session has the `.tree` files loaded, the trees typed at the prompt, the names set or
//! bound so far, and, when opened on a mission or a world file, the simulated world. One
//! tree at a time is *active*: the one `:tick`, `:step`, `:until` and `:run` advance. The
//! session's clock keeps going across trees, and the world with it, until `:reset`.
//!
//! Every input comes back as text; nothing here prints, reads a terminal or exits, so a
//! session can be driven by tests as it is by people.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use lang::ast::{Ident, Param, Value, ValueKind};
use lang::catalog::Catalog as _;
use lang::{CheckOptions, MemoryLoader, Project, Span};
use rhai::Dynamic;
use runtime::run::{FixedClock, DEFAULT_MAX_TICKS};
use runtime::trace::show_value;
use runtime::{CompileOptions, EventKind, Registry, Status, Time, TraceMode, Tree};
use sim::scenario::Command;

use super::help;
use super::input::{self, Input};
use crate::fs_loader::FsLoader;
use crate::mission::{self, OpenWorld, Setup, Trace};
use crate::report::{self, Style, Tally};
use crate::robot::WorldRobot;

/// The tree the nodes typed at the prompt become; trace paths start with it.
const INPUT_TREE: &str = "prompt";
/// The file typed nodes are parsed as, and the name diagnostics show for it.
const INPUT_FILE: &str = "<input>";

/// What a session is opened on.
#[derive(Debug, Clone, Default)]
pub struct Opening {
    /// A mission folder, or a world file.
    pub target: Option<PathBuf>,
    /// `.tree` files to load.
    pub files: Vec<PathBuf>,
    pub seed: Option<u64>,
    pub intents: Option<skills::dialogue::intent::Backend>,
}

/// Where the active tree came from, so that `:reload` can build it again.
#[derive(Debug, Clone, PartialEq)]
enum Origin {
    /// `:run NAME`.
    Tree(String),
    /// Nodes typed at the prompt, the `n`-th input.
    Typed { text: String, number: usize },
}

struct Active {
    tree: Tree,
    origin: Origin,
}

impl Active {
    fn name(&self) -> String {
        match &self.origin {
            Origin::Tree(name) => format!("tree {name}"),
            Origin::Typed { number, .. } => format!("input {number}"),
        }
    }
}

/// The world, and what the session needs to open it again.
struct WorldState {
    file: PathBuf,
    world: Arc<Mutex<WorldRobot>>,
    /// The skills' people tracker, fed every tick.
    perception: Arc<skills::perception::Perception>,
    /// World events already shown.
    shown_events: usize,
    /// Kept for the life of the world: the scratch face database is removed on drop.
    _scratch: Option<mission::ScratchFaces>,
}

/// What a session answers: text for stdout, and whether the user asked to leave.
#[derive(Debug, Default, PartialEq)]
pub struct Reply {
    pub text: String,
    pub quit: bool,
}

impl Reply {
    fn text(text: impl Into<String>) -> Reply {
        Reply { text: text.into(), quit: false }
    }
}

pub struct Session {
    /// The folder files are loaded from; imports may not leave it.
    root: PathBuf,
    /// Root-relative paths of the loaded files, in load order.
    files: Vec<String>,
    /// Trees typed at the prompt: the name of the file each is kept in, and the text.
    defs: Vec<(String, String)>,
    world: Option<WorldState>,
    registry: Registry,
    active: Option<Active>,
    /// Names set with `:set` or bound by earlier trees.
    vars: BTreeMap<String, Dynamic>,
    trace: Vec<String>,
    now: Time,
    hz: f64,
    seed: Option<u64>,
    intents: Option<skills::dialogue::intent::Backend>,
    inputs: usize,
    style: Style,
    /// Set by Ctrl-C: the running command halts the tree at the next tick.
    interrupt: Arc<AtomicBool>,
    /// The last nodes typed that checked, for `:fmt`.
    last_typed: Option<String>,
}

impl Session {
    /// Opens a session: the world (from a mission folder or a world file) and the files.
    /// The text is what to show first (what was loaded), or why the session cannot open.
    pub fn open(opening: &Opening, style: Style, interrupt: Arc<AtomicBool>) -> Result<(Session, String), String> {
        let mut files = Vec::new();
        let (root, world_file) = match &opening.target {
            None => (PathBuf::from("."), None),
            Some(target) if target.is_dir() => {
                let world = target.join("world.yaml");
                if !world.is_file() {
                    return Err(format!(
                        "error: no `world.yaml` in `{}`\n  = hint: open a mission folder, a world file, or `.tree` files\n",
                        crate::output::shown(target)
                    ));
                }
                if target.join("mission.tree").is_file() {
                    files.push(target.join("mission.tree"));
                }
                // files load from the current folder when the mission is in it (so that
                // `:load trees/x.tree` works beside it), else from the mission's folder
                let inside = |dir: &Path| {
                    let real = |p: &Path| std::fs::canonicalize(p).ok();
                    real(dir).zip(real(Path::new("."))).is_some_and(|(dir, here)| dir.starts_with(here))
                };
                let root = if inside(target) { PathBuf::from(".") } else { target.clone() };
                (root, Some(world))
            }
            Some(target) if is_tree_file(target) => {
                files.push(target.clone());
                (PathBuf::from("."), None)
            }
            Some(target) => (PathBuf::from("."), Some(target.clone())),
        };
        files.extend(opening.files.iter().cloned());
        let mut session = Session {
            root,
            files: Vec::new(),
            defs: Vec::new(),
            world: None,
            registry: crate::program::registry(),
            active: None,
            vars: BTreeMap::new(),
            trace: Vec::new(),
            now: Time::ZERO,
            hz: 10.0,
            seed: opening.seed,
            intents: opening.intents,
            inputs: 0,
            style,
            interrupt,
            last_typed: None,
        };
        let mut text = String::new();
        if let Some(world_file) = world_file {
            text.push_str(&session.open_world(&world_file)?);
        }
        for file in files {
            let reply = session.load(&file);
            if reply.starts_with("error") {
                return Err(reply);
            }
            text.push_str(&reply);
        }
        Ok((session, text))
    }

    /// Loads `file` into a fresh world, replacing the one there was.
    fn open_world(&mut self, file: &Path) -> Result<String, String> {
        let setup = Setup { seed: self.seed, faces: None, intents: self.intents, mocks: None };
        // the session answers in plain text, world problems included
        let OpenWorld { world, registry, scratch, perception, .. } =
            mission::open_world(file, &setup).map_err(|err| err.render(Style::PLAIN))?;
        let line = {
            let robot = mission::lock(&world);
            let scenario = robot.world().scenario();
            let present = robot.world().people().iter().filter(|p| p.present()).count();
            format!(
                "world: {} (seed {}), {} places, {} people ({} here now)\n",
                scenario.name,
                scenario.seed,
                scenario.places.len(),
                scenario.people.len(),
                present
            )
        };
        self.registry = registry;
        self.world = Some(WorldState { file: file.to_owned(), world, perception, shown_events: 0, _scratch: scratch });
        self.now = Time::ZERO;
        Ok(line)
    }

    /// Names for completion: node kinds and skills, trees, and the names set so far.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.registry.names().into_iter().map(str::to_owned).collect();
        names.extend(self.tree_names());
        names.extend(self.visible_vars().into_keys());
        names.extend(["global", "clock"].map(str::to_owned));
        names.sort();
        names.dedup();
        names
    }

    /// Every tree of the loaded files and typed at the prompt.
    pub fn tree_names(&self) -> Vec<String> {
        let (project, _) = self.project(None);
        let mut names: Vec<String> =
            project.files.iter().flat_map(|f| f.ast.trees.iter().map(|t| t.name.name.clone())).collect();
        names.retain(|n| n != INPUT_TREE);
        names.sort();
        names.dedup();
        names
    }

    /// Answers one input: a command, a tree definition, nodes, or an expression.
    pub fn handle(&mut self, text: &str, out: &mut dyn FnMut(&str)) -> Reply {
        self.interrupt.store(false, Ordering::SeqCst);
        match input::classify(text, &|name| self.is_node_name(name)) {
            Input::Empty => Reply::default(),
            Input::Command(name, rest) => self.command(&name, rest.trim(), out),
            Input::Definition => Reply::text(self.define(text)),
            Input::Nodes => Reply::text(self.start_typed(text, out)),
            Input::Expression => Reply::text(self.evaluate(text)),
        }
    }

    fn is_node_name(&self, name: &str) -> bool {
        self.registry.lookup(name).is_some() || self.tree_names().iter().any(|t| t == name)
    }

    fn command(&mut self, name: &str, rest: &str, out: &mut dyn FnMut(&str)) -> Reply {
        let text = match name {
            "quit" | "q" | "exit" => return Reply { text: String::new(), quit: true },
            "help" | "h" | "?" => help::help(rest, &self.registry),
            "load" | "l" => match rest {
                "" => "error: `:load` needs a file: `:load trees/greet.tree`\n".to_owned(),
                file => self.load(Path::new(file)),
            },
            "reload" => self.reload(out),
            // `:run` alone goes on with a running tree, else starts `main`
            "run" if rest.is_empty() && self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) => {
                self.advance(Limit::Finished, out)
            }
            "run" => self.run_tree(if rest.is_empty() { "main" } else { rest }, out),
            "tick" | "t" => match parse_count(rest) {
                Ok(n) => self.advance(Limit::Ticks(n), out),
                Err(why) => why,
            },
            "until" | "u" => match input::parse_duration(rest) {
                Ok(seconds) => self.advance(Limit::For(seconds), out),
                Err(why) => format!("error: {why}\n  = hint: `:until 5s`, `:until 500ms`, `:until 2min`\n"),
            },
            "step" | "s" => {
                let mut text = self.advance(Limit::Ticks(1), out);
                text.push_str(&self.show_tree());
                text
            }
            "tree" => self.show_tree(),
            "bb" => self.show_blackboard(),
            "set" => self.set(rest),
            "say" => self.say(rest),
            "world" | "w" => self.show_world(),
            "people" | "p" => self.show_people(),
            "tracks" => self.show_tracks(),
            "trace" => match parse_count(if rest.is_empty() { "20" } else { rest }) {
                Ok(n) => {
                    let from = self.trace.len().saturating_sub(n as usize);
                    let mut text: String = self.trace[from..].iter().map(|l| format!("{l}\n")).collect();
                    if text.is_empty() {
                        text = "(nothing has happened yet)\n".to_owned();
                    }
                    text
                }
                Err(why) => why,
            },
            "halt" => self.halt(out),
            "reset" => self.reset(),
            "seed" => match rest.parse::<u64>() {
                Ok(seed) => {
                    self.seed = Some(seed);
                    self.reset()
                }
                Err(_) => format!("error: `:seed` needs a whole number, not `{rest}`\n"),
            },
            "check" => self.check(),
            "fmt" => self.fmt(),
            other => {
                let hint = match lang::diag::did_you_mean(other, help::COMMANDS.iter().map(|c| c.name)) {
                    Some(near) => format!("did you mean `:{near}`?"),
                    None => "`:help` lists the commands".to_owned(),
                };
                format!("error: no command `:{other}`\n  = hint: {hint}\n")
            }
        };
        Reply::text(text)
    }

    // -----------------------------------------------------------------------------------
    // Files and definitions
    // -----------------------------------------------------------------------------------

    /// The session's program: the loaded files and typed trees, and, with `typed`, nodes
    /// as the body of tree `_input` in an entry file that imports the rest.
    fn project(&self, typed: Option<&str>) -> (Project, lang::FileId) {
        let mut memory = MemoryLoader::default();
        for (file, text) in &self.defs {
            memory.files.insert(file.clone(), text.clone());
        }
        let disk = FsLoader::new(&self.root).ok();
        let loader = SessionLoader { memory, disk };
        let mut project = Project::new(crate::output::shown(&self.root));
        let mut imports = self.files.clone();
        imports.extend(self.defs.iter().map(|(file, _)| file.clone()));
        let params = match typed {
            Some(_) => self.visible_vars().iter().filter_map(|(name, value)| parameter(name, value)).collect(),
            None => Vec::new(),
        };
        let entry = project.add_nodes(
            &loader,
            INPUT_FILE,
            // without nodes, the entry only imports; its tree must still check
            typed.unwrap_or("succeed"),
            INPUT_TREE,
            params,
            &imports,
        );
        (project, entry)
    }

    /// Loads a `.tree` file: checked, then its trees are callable.
    fn load(&mut self, file: &Path) -> String {
        let rel = match self.relative(file) {
            Ok(rel) => rel,
            Err(why) => return why,
        };
        if self.files.contains(&rel) {
            return format!("{} is loaded already (`:reload` reads it again)\n", crate::output::shown(file));
        }
        self.files.push(rel.clone());
        let (report, errors) = self.check_program();
        if errors {
            self.files.retain(|f| *f != rel);
            return format!("{report}error: {} is not loaded\n", crate::output::shown(file));
        }
        let (project, _) = self.project(None);
        let trees: Vec<String> = project
            .files
            .iter()
            .filter(|f| f.path == rel)
            .flat_map(|f| f.ast.trees.iter().map(|t| t.name.name.clone()))
            .collect();
        format!("{report}loaded {}: {}\n", crate::output::shown(file), plural(trees.len(), "tree", &trees))
    }

    /// `file` as a path under the session's root.
    fn relative(&self, file: &Path) -> Result<String, String> {
        let shown = crate::output::shown(file);
        let real = std::fs::canonicalize(file)
            .map_err(|e| format!("error: cannot read `{shown}`: {}\n", crate::fs_loader::describe_io_error(&e)))?;
        let root = std::fs::canonicalize(&self.root)
            .map_err(|e| format!("error: cannot read the folder `{}`: {e}\n", crate::output::shown(&self.root)))?;
        let rel = real.strip_prefix(&root).map_err(|_| {
            format!(
                "error: `{shown}` is outside the session's folder `{}`\n  = hint: open the REPL in a folder that holds it\n",
                crate::output::shown(&self.root)
            )
        })?;
        Ok(rel.to_string_lossy().replace('\\', "/"))
    }

    /// Checks the loaded files and typed trees: the rendered diagnostics, and whether
    /// there were errors.
    fn check_program(&self) -> (String, bool) {
        let (project, entry) = self.project(None);
        let mut diags = project.diagnostics.clone();
        diags.extend(lang::check(&project, entry, &self.registry, &CheckOptions { require_main: false }));
        lang::sort_diagnostics(&project, &mut diags);
        let mut tally = Tally::default();
        tally.add(&diags);
        let text = if diags.is_empty() { String::new() } else { report::render(&project.sources, &diags, self.style) };
        (text, tally.errors > 0)
    }

    /// A `tree name { … }` typed at the prompt: kept when the program still checks.
    fn define(&mut self, text: &str) -> String {
        let (parsed, diags) = lang::parse(lang::FileId(0), text);
        if !diags.is_empty() {
            let mut sources = lang::Sources::default();
            sources.add(INPUT_FILE.to_owned(), text.to_owned());
            return report::render(&sources, &diags, self.style);
        }
        if !parsed.imports.is_empty() {
            return "error: type `:load FILE` to load a file; `import` belongs in files\n".to_owned();
        }
        let names: Vec<String> = parsed.trees.iter().map(|t| t.name.name.clone()).collect();
        // a tree typed again replaces the one typed before
        let before = self.defs.clone();
        self.defs
            .retain(|(_, def)| lang::parse(lang::FileId(0), def).0.trees.iter().all(|t| !names.contains(&t.name.name)));
        let file = format!("<tree {}>", names.join(", "));
        self.defs.push((file.clone(), text.trim().to_owned()));
        let (report, errors) = self.check_program();
        // the diagnostics of what was just typed point into it
        let report = report.replace(&Project::new(crate::output::shown(&self.root)).display_path(&file), INPUT_FILE);
        if errors {
            self.defs = before;
            return report;
        }
        format!("{report}defined {}\n", names.join(", "))
    }

    fn reload(&mut self, out: &mut dyn FnMut(&str)) -> String {
        let (report, errors) = self.check_program();
        if errors {
            return format!("{report}error: the files have errors; the active tree is unchanged\n");
        }
        let mut text = format!("{report}reloaded {}\n", plural(self.files.len(), "file", &self.files));
        if let Some(origin) = self.active.as_ref().map(|a| a.origin.clone()) {
            if self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) {
                text.push_str(&self.halt(out));
            }
            let (project, entry) = match &origin {
                Origin::Tree(_) => self.project(None),
                Origin::Typed { text, .. } => self.project(Some(text)),
            };
            let root = match &origin {
                Origin::Tree(name) => name.clone(),
                Origin::Typed { .. } => INPUT_TREE.to_owned(),
            };
            match self.compile(&project, entry, &root) {
                Ok(tree) => {
                    self.active = Some(Active { tree, origin });
                    text.push_str("the active tree is rebuilt from the new files, idle\n");
                }
                Err(report) => {
                    self.active = None;
                    text.push_str(&report);
                }
            }
        }
        text
    }

    fn compile(&self, project: &Project, entry: lang::FileId, root: &str) -> Result<Tree, String> {
        let mut diags = project.diagnostics.clone();
        // after a syntax error, what the checker would add about the broken input is noise
        if !diags.iter().any(lang::Diagnostic::is_error) {
            diags.extend(lang::check(project, entry, &self.registry, &CheckOptions { require_main: false }));
        }
        diags.retain(lang::Diagnostic::is_error);
        lang::sort_diagnostics(project, &mut diags);
        if !diags.is_empty() {
            return Err(report::render(&project.sources, &diags, self.style));
        }
        let mut tree = runtime::compile_root(project, entry, root, &self.registry, &CompileOptions::default())
            .map_err(|diags| report::render(&project.sources, &diags, self.style))?;
        tree.set_trace(TraceMode::On);
        if let Some(world) = &self.world {
            let robot = mission::lock(&world.world);
            // the tree's clock starts now, so its `clock.hh_mm` is the world's time of day
            tree.set_start_of_day(robot.world().time_of_day() - self.now.as_secs_f64());
        }
        Ok(tree)
    }

    // -----------------------------------------------------------------------------------
    // Running
    // -----------------------------------------------------------------------------------

    /// Makes `tree` the active tree, halting the one before and keeping its names.
    fn activate(&mut self, tree: Tree, origin: Origin, out: &mut dyn FnMut(&str)) -> String {
        let mut text = String::new();
        if self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) {
            text.push_str(&self.halt(out));
        }
        self.keep_names();
        self.active = Some(Active { tree, origin });
        text
    }

    /// Copies the root call's names of the active tree into the session's.
    fn keep_names(&mut self) {
        if let Some(active) = &self.active {
            for (name, value) in root_variables(&active.tree) {
                self.vars.insert(name, value);
            }
        }
    }

    fn run_tree(&mut self, name: &str, out: &mut dyn FnMut(&str)) -> String {
        let trees = self.tree_names();
        if !trees.iter().any(|t| t == name) {
            let hint = match lang::diag::did_you_mean(name, trees.iter().map(String::as_str)) {
                Some(near) => format!("did you mean `{near}`?"),
                None if trees.is_empty() => {
                    "no trees are loaded: `:load FILE.tree`, or type `tree name { … }`".to_owned()
                }
                None => format!("the trees are {}", trees.join(", ")),
            };
            return format!("error: no tree `{name}`\n  = hint: {hint}\n");
        }
        let (project, entry) = self.project(None);
        match self.compile(&project, entry, name) {
            Ok(tree) => {
                let mut text = self.activate(tree, Origin::Tree(name.to_owned()), out);
                text.push_str(&self.advance(Limit::Finished, out));
                text
            }
            Err(report) => report,
        }
    }

    /// Nodes typed at the prompt: checked, made the active tree, and ticked once.
    fn start_typed(&mut self, text: &str, out: &mut dyn FnMut(&str)) -> String {
        let (project, entry) = self.project(Some(text));
        match self.compile(&project, entry, INPUT_TREE) {
            Ok(tree) => {
                self.inputs += 1;
                self.last_typed = Some(text.trim().to_owned());
                let origin = Origin::Typed { text: text.to_owned(), number: self.inputs };
                let mut reply = self.activate(tree, origin, out);
                reply.push_str(&self.advance(Limit::Ticks(1), out));
                reply
            }
            Err(report) => report,
        }
    }

    /// Ticks the active tree until `limit`, printing what happens as it happens. The text
    /// is the summary line.
    fn advance(&mut self, limit: Limit, out: &mut dyn FnMut(&str)) -> String {
        // time passes for a finished or halted tree without starting it again (a tick would)
        let stopped = self.active.as_ref().is_some_and(|a| a.tree.status() != Status::Running);
        if stopped && matches!(limit, Limit::For(_)) {
            let status = self.active.as_ref().map_or(Status::Idle, |a| a.tree.status());
            let Limit::For(seconds) = limit else { return String::new() };
            let until = self.now.as_secs_f64() + seconds;
            while self.now.as_secs_f64() + 1e-9 < until && !self.interrupted() {
                self.step_world(out);
            }
            let interrupted = if self.interrupted() { "interrupted: " } else { "" };
            let state = match status {
                Status::Idle => "is not running".to_owned(),
                Status::Running | Status::Success | Status::Failure => format!("has finished ({status})"),
            };
            return format!("{interrupted}the active tree {state}; the world ran to t={}\n", self.now);
        }
        let Some(mut active) = self.active.take() else {
            return match limit {
                Limit::For(seconds) if self.world.is_some() => {
                    // no tree: the world goes on by itself
                    let until = self.now.as_secs_f64() + seconds;
                    while self.now.as_secs_f64() + 1e-9 < until && !self.interrupted() {
                        self.step_world(out);
                    }
                    let stopped = if self.interrupted() { "interrupted: " } else { "" };
                    format!("{stopped}no active tree; the world ran to t={}\n", self.now)
                }
                Limit::For(_) | Limit::Ticks(_) | Limit::Finished => {
                    "no active tree: type a node, or `:run TREE`\n".to_owned()
                }
            };
        };
        let start = self.now;
        let mut ticks = 0u64;
        let mut status = active.tree.status();
        let mut halted = false;
        loop {
            let done = match limit {
                Limit::Ticks(n) => ticks >= n,
                Limit::For(seconds) => self.now.as_secs_f64() - start.as_secs_f64() >= seconds - 1e-9,
                Limit::Finished => ticks > 0 && status.is_finished() || ticks >= DEFAULT_MAX_TICKS,
            };
            if done {
                break;
            }
            if self.interrupted() {
                halted = true;
                break;
            }
            // what happened in the world since (a `:say`) comes before the tick that hears it
            self.show_world_events(out);
            status = active.tree.tick(&FixedClock(self.now));
            ticks += 1;
            let events = active.tree.take_events();
            self.show_events(&active.tree, &events, out);
            self.step_world(out);
            // a finished root would start again on the next tick: let the user ask for that
            if status.is_finished() {
                break;
            }
        }
        let name = active.name();
        self.active = Some(active);
        let mut text = String::new();
        if halted {
            text.push_str("interrupted\n");
            text.push_str(&self.halt(out));
        }
        let status = self.active.as_ref().map_or(Status::Idle, |a| a.tree.status());
        let next = match status {
            Status::Running => "; `:step`, `:tick N`, `:until 5s` or `:run` go on",
            Status::Success | Status::Failure | Status::Idle => "",
        };
        text.push_str(&format!("{name}: {status} after {ticks} tick{}, t={}{next}\n", s(ticks), self.now));
        text
    }

    fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::SeqCst)
    }

    /// Shows the tree's events and lets people hear what the robot said.
    fn show_events(&mut self, tree: &Tree, events: &[runtime::Event], out: &mut dyn FnMut(&str)) {
        let mut text = String::new();
        for event in events {
            let line = match &self.world {
                Some(world) => {
                    let mut robot = mission::lock(&world.world);
                    if let EventKind::Say(said) = &event.kind {
                        robot.world_mut().apply(&Command::Say(said.clone()));
                    }
                    mission::tree_line(tree, event, &robot, Trace::Text)
                }
                None => Some(tree.format_event(event)),
            };
            if let Some(line) = line {
                text.push_str(&line);
                text.push('\n');
                self.trace.push(line);
            }
        }
        if !text.is_empty() {
            out(&text);
        }
    }

    /// Moves the session's clock one tick on, and the world with it; shows what happened
    /// in the world meanwhile.
    fn step_world(&mut self, out: &mut dyn FnMut(&str)) {
        let next = Time::from_secs_f64(self.now.as_secs_f64() + 1.0 / self.hz);
        self.now = next;
        let Some(world) = &mut self.world else { return };
        let mut robot = mission::lock(&world.world);
        let inner = robot.world_mut();
        let until = next.as_secs_f64() - inner.dt() * 0.5;
        while inner.time() < until {
            inner.step();
        }
        // the tracker sees every tick's frame, whether or not a skill looks
        world.perception.update(&*robot);
        drop(robot);
        self.show_world_events(out);
    }

    /// The world's events not shown yet.
    fn show_world_events(&mut self, out: &mut dyn FnMut(&str)) {
        let Some(world) = &mut self.world else { return };
        let robot = mission::lock(&world.world);
        let text = mission::world_lines(robot.world(), &mut world.shown_events, Trace::Text);
        drop(robot);
        if !text.is_empty() {
            self.trace.extend(text.lines().map(str::to_owned));
            out(&text);
        }
    }

    fn halt(&mut self, out: &mut dyn FnMut(&str)) -> String {
        let Some(mut active) = self.active.take() else { return "no active tree\n".to_owned() };
        let text = if active.tree.status() == Status::Running {
            active.tree.halt(&FixedClock(self.now));
            let events = active.tree.take_events();
            self.show_events(&active.tree, &events, out);
            format!("halted {}\n", active.name())
        } else {
            format!("{} is not running ({})\n", active.name(), active.tree.status())
        };
        self.active = Some(active);
        text
    }

    fn reset(&mut self) -> String {
        let mut ignored = |_: &str| {};
        if self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) {
            self.halt(&mut ignored);
        }
        self.active = None;
        self.vars.clear();
        self.trace.clear();
        self.now = Time::ZERO;
        match self.world.as_ref().map(|w| w.file.clone()) {
            Some(file) => {
                self.world = None;
                match self.open_world(&file) {
                    Ok(line) => format!("reset: {line}"),
                    Err(report) => report,
                }
            }
            None => "reset: no active tree, no names, the clock at 0\n".to_owned(),
        }
    }

    // -----------------------------------------------------------------------------------
    // Looking
    // -----------------------------------------------------------------------------------

    /// The active tree, each node with its status; the children of an idle node are
    /// folded into `{ … }`.
    fn show_tree(&self) -> String {
        let Some(active) = &self.active else { return "no active tree\n".to_owned() };
        let mut text = format!("{} at t={}:\n", active.name(), self.now);
        let nodes = active.tree.statuses();
        // ids are in pre-order: a node's parent is the last node one level up
        let mut open: Vec<Status> = Vec::new();
        for (i, (_, path, status)) in nodes.iter().enumerate() {
            let depth = path.matches('/').count();
            open.truncate(depth);
            let shown = open.iter().all(|s| *s != Status::Idle);
            open.push(*status);
            if !shown {
                continue;
            }
            let segment = path.rsplit('/').next().unwrap_or(path);
            let has_children = nodes.get(i + 1).is_some_and(|(_, next, _)| next.matches('/').count() > depth);
            let folded = if *status == Status::Idle && has_children { " { … }" } else { "" };
            let mark = match status {
                Status::Idle => String::new(),
                Status::Running | Status::Success | Status::Failure => format!("  {status}"),
            };
            text.push_str(&format!("{}{segment}{folded}{mark}\n", "  ".repeat(depth + 1)));
        }
        text
    }

    /// The names an expression or a typed node sees: the session's, then the active tree's
    /// root call's over them.
    fn visible_vars(&self) -> BTreeMap<String, Dynamic> {
        let mut vars = self.vars.clone();
        if let Some(active) = &self.active {
            vars.extend(root_variables(&active.tree));
        }
        vars
    }

    fn show_blackboard(&self) -> String {
        let mut text = String::new();
        if let Some(active) = &self.active {
            let variables = active.tree.variables();
            if !variables.is_empty() {
                text.push_str(&format!("{}:\n", active.name()));
                for (call, name, value) in variables {
                    let depth = call.matches('/').count();
                    let prefix = if depth == 0 { String::new() } else { format!("{call}: ") };
                    text.push_str(&format!("  {prefix}{name} = {}\n", show_value(&value)));
                }
            }
            let global = active.tree.global_map();
            if !global.is_empty() {
                text.push_str("global:\n");
                for (name, value) in global {
                    text.push_str(&format!("  global.{name} = {}\n", show_value(&value)));
                }
            }
        }
        let active_names: Vec<String> = self
            .active
            .as_ref()
            .map(|a| root_variables(&a.tree).into_iter().map(|(n, _)| n).collect())
            .unwrap_or_default();
        let earlier: Vec<(&String, &Dynamic)> = self.vars.iter().filter(|(n, _)| !active_names.contains(n)).collect();
        if !earlier.is_empty() {
            text.push_str("session (`:set`, and names bound by earlier trees):\n");
            for (name, value) in earlier {
                text.push_str(&format!("  {name} = {}\n", show_value(value)));
            }
        }
        if text.is_empty() {
            text.push_str("(the blackboard is empty)\n");
        }
        text
    }

    /// `:set name = expr`.
    fn set(&mut self, rest: &str) -> String {
        let Some((name, expr)) = rest.split_once('=') else {
            return "error: `:set` takes `name = expression`: `:set visitor = \"Ada\"`\n".to_owned();
        };
        let name = name.trim();
        if !input::is_identifier(name) {
            return format!("error: `{name}` is not a name: a letter or `_`, then letters, digits and `_`\n");
        }
        match self.eval_text(expr.trim()) {
            Ok(value) => {
                let text = format!("{name} = {}\n", show_value(&value));
                self.vars.insert(name.to_owned(), value);
                text
            }
            Err(why) => why,
        }
    }

    fn evaluate(&self, text: &str) -> String {
        match self.eval_text(text.trim()) {
            Ok(value) => format!("{}\n", show_value(&value)),
            Err(why) => why,
        }
    }

    /// Evaluates a rhai expression in the session's sandbox, against its names, `global`
    /// and `clock`.
    fn eval_text(&self, text: &str) -> Result<Dynamic, String> {
        let engine = runtime::expr::sandboxed_engine(&runtime::expr::Limits::default());
        let mut scope = rhai::Scope::new();
        let mut names = self.visible_vars();
        // an expression also sees what the subtree calls bound (`visitor` of `serve`)
        if let Some(active) = &self.active {
            for (_, name, value) in active.tree.variables() {
                names.entry(name).or_insert(value);
            }
        }
        for (name, value) in names {
            scope.push_dynamic(name, value);
        }
        let global = self.active.as_ref().map(|a| a.tree.global_map()).unwrap_or_default();
        scope.push_dynamic("global", Dynamic::from_map(global));
        scope.push_dynamic("clock", self.clock_value());
        engine.eval_expression_with_scope::<Dynamic>(&mut scope, text).map_err(|err| {
            let message = err.to_string();
            let message = message.split(" (line ").next().unwrap_or(&message).to_owned();
            format!("error: {message}\n")
        })
    }

    fn clock_value(&self) -> Dynamic {
        let seconds = self.now.as_secs_f64();
        let of_day = self.world.as_ref().map_or(seconds, |w| mission::lock(&w.world).world().time_of_day());
        let of_day = of_day.rem_euclid(86_400.0) as u64;
        let (h, m, sec) = (of_day / 3600, of_day / 60 % 60, of_day % 60);
        let mut map = rhai::Map::new();
        map.insert("seconds".into(), Dynamic::from_float(seconds));
        map.insert("hh_mm".into(), Dynamic::from(format!("{h:02}:{m:02}")));
        map.insert("hh_mm_ss".into(), Dynamic::from(format!("{h:02}:{m:02}:{sec:02}")));
        Dynamic::from_map(map)
    }

    fn say(&mut self, text: &str) -> String {
        if text.is_empty() {
            return "error: `:say` needs words: `:say Hello robot`\n".to_owned();
        }
        let Some(world) = &self.world else { return no_world() };
        let mut robot = mission::lock(&world.world);
        let inner = robot.world_mut();
        match inner.nearest_person() {
            Some(person) => {
                let (name, distance) = inner
                    .people()
                    .get(person)
                    .map(|p| (p.name.clone(), (p.position - inner.robot().pose.position).norm()))
                    .unwrap_or_default();
                let earshot = inner.scenario().robot.earshot;
                if !inner.say_as(person, text) {
                    return format!("error: {name} cannot speak now\n");
                }
                if distance > earshot {
                    format!(
                        "{name} says {text:?}, {distance:.1} m from the robot: beyond its earshot of {earshot:.1} m, so it will not hear\n"
                    )
                } else {
                    format!("{name} says {text:?}\n")
                }
            }
            None => "error: nobody is in the world to say it\n  = hint: `:people` shows who is there\n".to_owned(),
        }
    }

    fn show_world(&self) -> String {
        let Some(world) = &self.world else { return no_world() };
        let robot = mission::lock(&world.world);
        let inner = robot.world();
        let mut text = format!("t={}\n", self.now);
        text.push_str(&sim::render::ascii(inner.scenario(), inner.robot(), inner.people(), 72, 24));
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text
    }

    /// What the robot perceives of people: the tracker's confirmed tracks, as skills see
    /// them (`:people` shows the world's truth).
    fn show_tracks(&self) -> String {
        let Some(world) = &self.world else { return no_world() };
        let people = world.perception.people();
        if people.is_empty() {
            return "the robot tracks nobody now\n".to_owned();
        }
        let me = mission::lock(&world.world).world().robot().pose.position;
        people
            .iter()
            .map(|p| {
                let name = if p.name.is_empty() {
                    "(unknown)".to_owned()
                } else {
                    format!("{} ({:.2})", p.name, p.similarity)
                };
                format!(
                    "{:<9} {:<16} at ({:.1}, {:.1}), {:.1} m away, {:.1} m/s, facing {:.0}°\n",
                    p.id,
                    name,
                    p.position.x,
                    p.position.y,
                    (p.position - me).norm(),
                    p.velocity.norm(),
                    p.heading.to_degrees()
                )
            })
            .collect()
    }

    fn show_people(&self) -> String {
        let Some(world) = &self.world else { return no_world() };
        let robot = mission::lock(&world.world);
        let inner = robot.world();
        let me = inner.robot().pose;
        let mut text = String::new();
        for person in inner.people() {
            if !person.present() {
                continue;
            }
            let offset = person.position - me.position;
            let bearing = sim::geometry::wrap_angle(offset.y.atan2(offset.x) - me.heading).to_degrees();
            let doing = match person.activity {
                sim::state::Activity::Standing => "standing",
                sim::state::Activity::Walking => "walking",
                sim::state::Activity::Touching => "touching the robot's arm",
                sim::state::Activity::Absent => "away",
            };
            text.push_str(&format!(
                "{:<10} at ({:.1}, {:.1}), {:.1} m away, bearing {:+.0}°, {doing}\n",
                person.name,
                person.position.x,
                person.position.y,
                offset.norm(),
                bearing
            ));
        }
        if text.is_empty() {
            text.push_str("nobody is in the world now\n");
        }
        text
    }

    // -----------------------------------------------------------------------------------
    // Checking and formatting
    // -----------------------------------------------------------------------------------

    fn check(&self) -> String {
        let (report, errors) = self.check_program();
        let count = self.files.len() + usize::from(!self.defs.is_empty());
        match (errors, report.is_empty()) {
            (false, true) => format!("ok: {} checked, no problems\n", plural(count, "file", &[])),
            (false, false) => format!("{report}ok: no errors\n"),
            (true, _) => report,
        }
    }

    /// The trees typed at the prompt and the last nodes typed, as a `.tree` file.
    fn fmt(&self) -> String {
        let mut source = self.defs.iter().map(|(_, text)| text.as_str()).collect::<Vec<_>>().join("\n\n");
        if let Some(typed) = &self.last_typed {
            if !source.is_empty() {
                source.push_str("\n\n");
            }
            // the session's names it reads become parameters, their values the defaults
            let words: Vec<&str> = typed.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).collect();
            let params: Vec<String> = self
                .vars
                .iter()
                .filter(|(name, _)| words.contains(&name.as_str()))
                .filter_map(|(name, value)| Some(format!("{name} = {}", lang::fmt::value_text(&literal(value)?))))
                .collect();
            let params = if params.is_empty() { String::new() } else { format!("({})", params.join(", ")) };
            source.push_str(&format!("tree main{params} {{\n{typed}\n}}\n"));
        }
        if source.is_empty() {
            return "nothing typed yet: `:fmt` shows the trees and nodes typed here as a `.tree` file\n".to_owned();
        }
        match lang::fmt::format_source(&source) {
            Ok(text) => text,
            Err(diags) => {
                let mut sources = lang::Sources::default();
                sources.add(INPUT_FILE.to_owned(), source.clone());
                report::render(&sources, &diags, self.style)
            }
        }
    }
}

/// How far a command advances the active tree.
#[derive(Debug, Clone, Copy)]
enum Limit {
    Ticks(u64),
    /// Seconds of simulated time.
    For(f64),
    /// Until the root finishes (at most `DEFAULT_MAX_TICKS`).
    Finished,
}

/// The names bound in the root call of `tree`.
fn root_variables(tree: &Tree) -> Vec<(String, Dynamic)> {
    tree.variables().into_iter().filter(|(call, _, _)| !call.contains('/')).map(|(_, n, v)| (n, v)).collect()
}

/// A session name as a parameter of the typed tree, its value the default; `None` for a
/// value the language cannot write.
fn parameter(name: &str, value: &Dynamic) -> Option<Param> {
    let none = Span::new(0, 0);
    Some(Param {
        name: Ident { name: name.to_owned(), span: none },
        ty: None,
        default: Some(literal(value)?),
        span: none,
    })
}

/// A value as the literal that writes it.
fn literal(value: &Dynamic) -> Option<Value> {
    let none = Span::new(0, 0);
    let kind = if let Some(i) = value.clone().try_cast::<i64>() {
        ValueKind::Int(i)
    } else if let Some(f) = value.clone().try_cast::<f64>() {
        ValueKind::Float(f)
    } else if let Some(b) = value.clone().try_cast::<bool>() {
        ValueKind::Bool(b)
    } else if value.is_string() {
        let text = value.clone().into_string().ok()?;
        ValueKind::Str(lang::ast::StringLit { parts: vec![lang::ast::StrPart::Text(text)], span: none })
    } else if value.is_array() {
        let items = value.clone().into_array().ok()?;
        ValueKind::List(items.iter().map(literal).collect::<Option<Vec<_>>>()?)
    } else if value.is_map() {
        let map = value.clone().try_cast::<rhai::Map>()?;
        let mut entries = Vec::new();
        for (key, item) in map {
            entries.push(lang::ast::MapEntry {
                key: key.to_string(),
                quoted: !input::is_identifier(&key),
                key_span: none,
                value: literal(&item)?,
            });
        }
        ValueKind::Map(entries)
    } else {
        return None;
    };
    Some(Value { kind, span: none })
}

/// Reads the typed trees from memory and files from disk.
struct SessionLoader {
    memory: MemoryLoader,
    disk: Option<FsLoader>,
}

impl lang::Loader for SessionLoader {
    fn read(&self, path: &str) -> Result<Vec<u8>, String> {
        match (self.memory.read(path), &self.disk) {
            (Ok(bytes), _) => Ok(bytes),
            (Err(_), Some(disk)) => disk.read(path),
            (Err(why), None) => Err(why),
        }
    }
}

fn is_tree_file(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "tree")
}

fn no_world() -> String {
    "error: there is no world\n  = hint: open the REPL on a mission folder or a world file: `arbor repl examples/station_master`\n"
        .to_owned()
}

fn parse_count(text: &str) -> Result<u64, String> {
    match text {
        "" => Ok(1),
        text => match text.parse::<u64>() {
            Ok(n) if n > 0 => Ok(n),
            Ok(_) | Err(_) => Err(format!("error: `{text}` is not a number of ticks (1 or more)\n")),
        },
    }
}

fn s(n: u64) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// `2 trees (greet, main)`, `1 file`, `no trees`.
fn plural(n: usize, word: &str, names: &[String]) -> String {
    let words = match n {
        0 => format!("no {word}s"),
        1 => format!("1 {word}"),
        n => format!("{n} {word}s"),
    };
    if names.is_empty() {
        words
    } else {
        format!("{words} ({})", names.join(", "))
    }
}
