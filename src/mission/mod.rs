//! A mission: a tree ticked against a simulated world.
//!
//! `arbor run MISSION_DIR` reads `mission.tree` and `world.yaml` from the folder, puts the
//! world behind the skills' `Robot` seam, and alternates: one tick of the tree, then the
//! world's physics steps up to the next tick (the tree at `--hz`, physics at the world's
//! own rate). The trace interleaves the tree's events with the world's (a person appears,
//! speaks, touches), and each skill's completion carries the robot's pose.
//!
//! A world of several robots runs one tree per robot: `mission.yaml` names each robot's
//! tree (and the world), or, without it, each robot's tree is `<its name>.tree` beside
//! `world.yaml`. Each robot has its own skills, people tracker and blackboard; all trees
//! tick at the same times, and the world is stepped once between ticks for all of them.
//!
//! This module sets a mission up (its files, its world, its program); `run` ticks it. The
//! commands that run missions (`arbor run`, `arbor repl`) call it, never the other way.

mod crew;
pub mod generated;
mod run;
mod scratch_faces;
mod world;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use runtime::{NodeId, Tree};
use skills::perception::Perception;

pub use self::crew::RobotTree;
pub(crate) use self::run::{robot_tree_line, skill_outcomes, story_line, world_lines};
pub use self::run::{MissionEnd, MissionOptions, Trace};
pub(crate) use self::scratch_faces::ScratchFaces;
pub(crate) use self::world::{lock, open_world, skills_over, OpenWorld};
use crate::error_report::error_report;
use crate::output::shown;
use crate::program::{self, EntryFile, ProgramError};
use crate::report::Style;
use crate::robot::WorldRobot;
use crate::world_file::WorldFileError;

/// The files of a mission.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mission {
    /// The folder imports are resolved in.
    pub root: PathBuf,
    /// The tree's file name within `root` (with several robots, the first robot's).
    pub tree: String,
    pub world: PathBuf,
    /// With several robots, each robot's tree, as `mission.yaml` or the files name them;
    /// empty for a mission of one robot, which runs `tree`.
    pub robot_trees: Vec<RobotTree>,
}

impl Mission {
    /// The mission `path` names: a folder with `mission.tree` (and `world.yaml`, unless
    /// `world` is given), or a `.tree` file run against `world`. `None` for a `.tree` file
    /// without a world: a run without the simulator.
    pub fn find(path: &Path, world: Option<&Path>) -> Result<Option<Mission>, MissionError> {
        if path.is_dir() {
            if path.join(crew::MISSION_FILE).is_file() {
                return crew::from_mission_file(path, world).map(Some);
            }
            let tree = path.join("mission.tree");
            if !tree.is_file() {
                // a world of several robots may give each its `<name>.tree` instead
                return match crew::from_robot_files(path, world)? {
                    Some(mission) => Ok(Some(mission)),
                    None => Err(MissionError::NoMissionTree(path.to_owned())),
                };
            }
            let world = match world {
                Some(world) => world.to_owned(),
                None => {
                    let world = path.join("world.yaml");
                    if !world.is_file() {
                        return Err(MissionError::NoWorld(path.to_owned()));
                    }
                    world
                }
            };
            return Ok(Some(Mission {
                root: path.to_owned(),
                tree: "mission.tree".to_owned(),
                world,
                robot_trees: Vec::new(),
            }));
        }
        let Some(world) = world else { return Ok(None) };
        let EntryFile { root, rel: tree, .. } = EntryFile::at(path);
        Ok(Some(Mission { root, tree, world: world.to_owned(), robot_trees: Vec::new() }))
    }
}

/// Why a mission cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The folder has no `mission.tree`.
    #[error("no `mission.tree` in `{}`", shown(.0))]
    NoMissionTree(PathBuf),
    /// The folder has no `world.yaml`, and no other world was named.
    #[error("no `world.yaml` in `{}`", shown(.0))]
    NoWorld(PathBuf),
    #[error(transparent)]
    World(#[from] WorldFileError),
    /// The world's face database cannot be copied for the run.
    #[error("cannot make a scratch copy of the face database: {0}")]
    ScratchFaces(std::io::Error),
    #[error("the world's map is too large to plan on: {0}")]
    MapTooLarge(sim::map::GridError),
    #[error(transparent)]
    Program(#[from] ProgramError),
    /// `mission.yaml` cannot be read, or is not a mission.
    #[error("`{}`: {message}", shown(.path))]
    MissionFile { path: PathBuf, message: String },
    /// `mission.yaml` names a robot the world does not hold.
    #[error("`{}` names the robot `{robot}`, but the world has no robot of that name", shown(.path))]
    UnknownRobot { path: PathBuf, robot: String, suggestion: Option<String>, known: Vec<String> },
    /// A robot of the world has no tree to run.
    #[error("the robot `{robot}` has no tree to run")]
    NoRobotTree { robot: String, mission_file: bool },
    /// One `mission.tree` for a world of several robots.
    #[error("the world has {count} robots ({}), but `mission.tree` drives one", .names.join(", "))]
    OneTreeForSeveral { count: usize, names: Vec<String> },
}

impl MissionError {
    /// The report for stderr, located problems in `style`.
    pub fn render(&self, style: Style) -> String {
        match self {
            MissionError::World(err) => err.render(style),
            MissionError::Program(err) => err.render(style),
            MissionError::NoMissionTree(_)
            | MissionError::NoWorld(_)
            | MissionError::ScratchFaces(_)
            | MissionError::MapTooLarge(_)
            | MissionError::MissionFile { .. }
            | MissionError::UnknownRobot { .. }
            | MissionError::NoRobotTree { .. }
            | MissionError::OneTreeForSeveral { .. } => error_report(self, self.hint().as_deref()),
        }
    }

    fn hint(&self) -> Option<String> {
        match self {
            MissionError::NoMissionTree(_) => {
                Some("a mission folder holds `mission.tree` and `world.yaml`; or run a `.tree` file".to_owned())
            }
            MissionError::NoWorld(_) => Some("add one, or name a world with `--world WORLD.yaml`".to_owned()),
            MissionError::MissionFile { .. } => Some(format!(
                "write `world: world.yaml` and `robots:` with one `name: file.tree` line per robot ({})",
                "docs/WORLD.md, Missions of several robots"
            )),
            MissionError::UnknownRobot { suggestion: Some(name), .. } => Some(format!("did you mean `{name}`?")),
            MissionError::UnknownRobot { suggestion: None, known, .. } => Some(format!(
                "the world's robots are {}",
                known.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
            )),
            MissionError::NoRobotTree { robot, mission_file: true } => {
                Some(format!("add `{robot}: {robot}.tree` under `robots:` in `mission.yaml`"))
            }
            MissionError::NoRobotTree { robot, mission_file: false } => {
                Some(format!("add `{robot}.tree` beside `world.yaml`, or a `mission.yaml` naming each robot's tree"))
            }
            MissionError::OneTreeForSeveral { .. } => Some(
                "give each robot its tree: a `mission.yaml` with `robots:`, or one `<robot name>.tree` per robot"
                    .to_owned(),
            ),
            MissionError::World(_)
            | MissionError::ScratchFaces(_)
            | MissionError::MapTooLarge(_)
            | MissionError::Program(_) => None,
        }
    }
}

/// What a mission is set up with, beyond its files.
#[derive(Debug, Clone, Default)]
pub struct Setup {
    /// Instead of the world's own seed.
    pub seed: Option<u64>,
    /// The face database to use in place, instead of a scratch copy of the world's.
    pub faces: Option<PathBuf>,
    /// The intent backend; `None`: the sentence encoder when installed, else the built-in.
    pub intents: Option<skills::dialogue::intent::Backend>,
    /// Test doubles in place of skills (`--mock RULES.yaml`).
    pub mocks: Option<Arc<runtime::mock::Mocks>>,
}

/// A mission ready to run: the compiled tree (or each robot's) and the world behind it.
pub struct Prepared {
    robots: Robots,
    world: Arc<Mutex<WorldRobot>>,
    /// The world file's scripted robot commands, which a mission does not carry out.
    pub ignored_commands: usize,
    /// Which intent model `classify_intent` uses, when the tree calls it.
    pub intent_backend: Option<String>,
    /// The run's copy of the world's face database, removed when the run ends.
    scratch: Option<ScratchFaces>,
}

impl Prepared {
    /// When the run works on a copy of the world's face database: a line saying so.
    pub fn faces_note(&self) -> Option<String> {
        self.scratch.as_ref().map(|scratch| {
            format!(
                "faces: enrolments go to a scratch copy of `{}` (`--faces FILE` keeps them)",
                shown(&scratch.original)
            )
        })
    }
}

/// Who runs a prepared mission.
enum Robots {
    /// One robot, its tree and its skills' people tracker, fed every tick. (The tree is
    /// boxed so that the enum is not the size of a tree.)
    One { tree: Box<Tree>, perception: Arc<Perception> },
    /// Several robots, each with its own tree and skills; the trees in the world's order
    /// of robots, apart from the rest so that they can be ticked together.
    Several { trees: Vec<Tree>, crew: Vec<crew::Member> },
}

/// Loads the world and the tree, registering the skills over the world. Warnings about the
/// tree are printed on stderr in `style`, and the mission goes on.
///
/// The face database is `faces` when given, read and written in place. Otherwise it is a
/// scratch copy of the world's, so that a run's enrolments do not change the next run
/// (`Prepared::faces_note` says so).
pub fn prepare(mission: &Mission, setup: &Setup, style: Style) -> Result<Prepared, MissionError> {
    if !mission.robot_trees.is_empty() {
        return crew::prepare(mission, setup, style);
    }
    let OpenWorld { world, registry, intents, perception, scratch, ignored_commands } =
        open_world(&mission.world, setup)?;
    let robots = lock(&world).world().scenario().robots().map(|r| r.name.clone()).collect::<Vec<_>>();
    if robots.len() > 1 {
        return Err(MissionError::OneTreeForSeveral { count: robots.len(), names: robots });
    }
    let mut tree = program::prepare(&EntryFile::in_folder(&mission.root, &mission.tree), &registry, style)?;
    // `clock.hh_mm` reads the world's clock
    tree.set_start_of_day(lock(&world).world().time_of_day());
    let intent_backend = intent_note(&tree, &registry, &intents, setup);
    Ok(Prepared {
        robots: Robots::One { tree: Box::new(tree), perception },
        world,
        ignored_commands,
        intent_backend,
        scratch,
    })
}

/// When `tree` calls `classify_intent` (and no mock rule replaces it): loads the model its
/// nodes will use, and says which.
fn intent_note(
    tree: &Tree,
    registry: &runtime::Registry,
    intents: &skills::dialogue::classify_intent::SharedModel,
    setup: &Setup,
) -> Option<String> {
    // a `classify_intent` that a mock rule replaces needs no model
    let mocked = |id: NodeId| {
        registry.mocks().is_some_and(|mocks| mocks.rules().any(|r| r.matches("classify_intent", &tree.path(id))))
    };
    let uses_intents = (0..tree.node_count())
        .map(|i| NodeId(i as u32))
        .any(|id| tree.skill_name(id) == Some("classify_intent") && !mocked(id));
    match (uses_intents, setup.intents) {
        (true, None) => Some(intents.note()),
        (true, Some(backend)) => Some(format!("intents: the {} model (--intents)", backend.name())),
        (false, _) => None,
    }
}
