//! What the REPL holds between inputs, and what each input does to it.
//!
//! A session has the `.tree` files loaded, the trees typed at the prompt, the names set or
//! bound so far, and, when opened on a mission or a world file, the simulated world. One
//! tree at a time is *active*: the one `:tick`, `:step`, `:until` and `:run` advance. The
//! session's clock keeps going across trees, and the world with it, until `:reset`.
//!
//! Every input comes back as text; nothing here prints, reads a terminal or exits, so a
//! session can be driven by tests as it is by people.
//!
//! This file holds the session's state and sorts each input; the answers live beside it:
//! `commands` reads a `:` command, `program` keeps the files and typed trees and compiles
//! them, `ticking` runs the active tree, `world` steps and shows the world, and `inspect`
//! shows the tree, the blackboard and expressions' values.

mod commands;
mod inspect;
mod program;
mod ticking;
mod world;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use lang::catalog::Catalog as _;
use rhai::Dynamic;
use runtime::{Registry, Time, Tree};

use super::input::{self, Input};
use crate::error_report::error_report;
use crate::mission::{self, MissionError};
use crate::output::shown;
use crate::report::Style;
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
    /// Which robot typed nodes drive (0, the first, until `:robot` chooses another).
    robot: usize,
    /// The chosen robot's view of the world once `:robot` chose one; `None`: the skills
    /// drive `world` itself, the first robot.
    view: Option<Arc<Mutex<crate::robot::RobotView>>>,
    /// The skills' people tracker, fed every tick.
    perception: Arc<skills::perception::Perception>,
    /// World events already shown.
    shown_events: usize,
    /// Kept for the life of the world: the scratch face database is removed on drop.
    _scratch: Option<mission::ScratchFaces>,
}

/// Why a session cannot open.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error("`{}`: the REPL opens one mission folder or world file, and `.tree` files", shown(.0))]
    SecondTarget(PathBuf),
    #[error("no `world.yaml` in `{}`", shown(.0))]
    NoWorld(PathBuf),
    #[error(transparent)]
    World(#[from] MissionError),
    /// A file to open with has errors or cannot be read: what `:load` answered.
    #[error("{0}")]
    Load(String),
}

impl OpenError {
    /// The report for stderr; plain, as the session's answers are.
    pub fn render(&self) -> String {
        match self {
            OpenError::SecondTarget(_) => error_report(self, None),
            OpenError::NoWorld(_) => error_report(self, Some("open a mission folder, a world file, or `.tree` files")),
            OpenError::World(err) => err.render(Style::PLAIN),
            OpenError::Load(answer) => answer.clone(),
        }
    }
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
    pub fn open(opening: &Opening, style: Style, interrupt: Arc<AtomicBool>) -> Result<(Session, String), OpenError> {
        let mut files = Vec::new();
        let (root, world_file) = match &opening.target {
            None => (PathBuf::from("."), None),
            Some(target) if target.is_dir() => {
                let world = target.join("world.yaml");
                if !world.is_file() {
                    return Err(OpenError::NoWorld(target.clone()));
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
                return Err(OpenError::Load(reply));
            }
            text.push_str(&reply);
        }
        Ok((session, text))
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

    /// The prompt: `arbor> `, or in a world of several robots the one typed nodes drive,
    /// `arbor [stool]> `.
    pub fn prompt(&self) -> String {
        match self.robot_label() {
            Some(name) => format!("arbor [{name}]> "),
            None => "arbor> ".to_owned(),
        }
    }
}

fn is_tree_file(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "tree")
}
