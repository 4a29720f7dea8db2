//! Missions of several robots: which tree each robot runs, read from `mission.yaml` or
//! from one `<robot name>.tree` per robot, and each robot's skills over its view of the
//! shared world.
//!
//! `mission.yaml`:
//!
//! ```yaml
//! world: world.yaml        # default: world.yaml (`--world` overrides it)
//! robots:                  # every robot of the world, each with its tree
//!   stool: stool.tree
//!   chair: chair.tree
//! ```

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use skills::perception::Perception;

use super::world::{load_world, skills_over, LoadedWorld};
use super::{intent_note, lock, Mission, MissionError, Prepared, Robots, Setup};
use crate::program::{self, EntryFile};
use crate::report::Style;
use crate::robot::{RobotView, WorldRobot};

/// The file that names each robot's tree.
pub const MISSION_FILE: &str = "mission.yaml";

/// A robot of the world and the tree it runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotTree {
    /// The robot's name in the world file.
    pub robot: String,
    /// The tree's file within the mission's folder.
    pub tree: String,
}

/// One robot of a running mission: its name, its view of the world and its people
/// tracker.
pub(super) struct Member {
    pub name: String,
    pub view: Arc<Mutex<RobotView>>,
    pub perception: Arc<Perception>,
}

/// `mission.yaml` as written.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionFile {
    world: Option<String>,
    robots: Option<serde_yaml::Mapping>,
}

/// The mission that `folder/mission.yaml` describes; its world is `world` when given.
pub(super) fn from_mission_file(folder: &Path, world: Option<&Path>) -> Result<Mission, MissionError> {
    let path = folder.join(MISSION_FILE);
    let problem = |message: String| MissionError::MissionFile { path: path.clone(), message };
    let text = std::fs::read_to_string(&path).map_err(|err| problem(format!("cannot be read: {err}")))?;
    let file: MissionFile = serde_yaml::from_str(&text).map_err(|err| problem(err.to_string()))?;
    let Some(robots) = file.robots.filter(|robots| !robots.is_empty()) else {
        return Err(problem("names no robot: `robots:` gives each robot of the world its tree".to_owned()));
    };
    let mut robot_trees = Vec::new();
    for (name, tree) in robots {
        let (Some(name), Some(tree)) = (name.as_str(), tree.as_str()) else {
            return Err(problem(
                "each line under `robots:` is a robot's name and its tree's file, `stool: stool.tree`".to_owned(),
            ));
        };
        robot_trees.push(RobotTree { robot: name.to_owned(), tree: tree.to_owned() });
    }
    let world = match (world, file.world) {
        (Some(world), _) => world.to_owned(),
        (None, Some(named)) => folder.join(named),
        (None, None) => folder.join("world.yaml"),
    };
    if !world.is_file() {
        return Err(MissionError::NoWorld(folder.to_owned()));
    }
    let tree = robot_trees[0].tree.clone();
    Ok(Mission { root: folder.to_owned(), tree, world, robot_trees })
}

/// For a folder without `mission.tree` or `mission.yaml`: when its world holds several
/// robots and the folder has a `<name>.tree` for any of them, the mission of those trees.
/// `None` otherwise (the folder is no mission), and for a world that does not load (the
/// folder's missing `mission.tree` is the problem to report).
pub(super) fn from_robot_files(folder: &Path, world: Option<&Path>) -> Result<Option<Mission>, MissionError> {
    let world: PathBuf = world.map_or_else(|| folder.join("world.yaml"), Path::to_owned);
    let Ok(scenario) = crate::world_file::load(&world) else { return Ok(None) };
    if scenario.robot_count() < 2 {
        return Ok(None);
    }
    let robot_trees: Vec<RobotTree> =
        scenario.robots().map(|r| RobotTree { robot: r.name.clone(), tree: format!("{}.tree", r.name) }).collect();
    if !robot_trees.iter().any(|r| folder.join(&r.tree).is_file()) {
        return Ok(None);
    }
    if let Some(missing) = robot_trees.iter().find(|r| !folder.join(&r.tree).is_file()) {
        return Err(MissionError::NoRobotTree { robot: missing.robot.clone(), mission_file: false });
    }
    let tree = robot_trees[0].tree.clone();
    Ok(Some(Mission { root: folder.to_owned(), tree, world, robot_trees }))
}

/// Loads the shared world and each robot's tree, over skills of its own.
pub(super) fn prepare(mission: &Mission, setup: &Setup, style: Style) -> Result<Prepared, MissionError> {
    let LoadedWorld { robot, scratch, ignored_commands } = load_world(&mission.world, setup)?;
    let names: Vec<String> = robot.world().scenario().robots().map(|r| r.name.clone()).collect();
    let from_file = mission.root.join(MISSION_FILE).is_file();
    // every tree names a robot of the world, and every robot has a tree
    for named in &mission.robot_trees {
        if !names.contains(&named.robot) {
            let suggestion = stdx::suggest::did_you_mean(&named.robot, names.iter().map(String::as_str));
            return Err(MissionError::UnknownRobot {
                path: mission.root.join(MISSION_FILE),
                robot: named.robot.clone(),
                suggestion: suggestion.map(str::to_owned),
                known: names.clone(),
            });
        }
    }
    if let Some(missing) = names.iter().find(|name| !mission.robot_trees.iter().any(|r| &r.robot == *name)) {
        return Err(MissionError::NoRobotTree { robot: missing.clone(), mission_file: from_file });
    }
    let start_of_day = robot.world().time_of_day();
    let world = Arc::new(Mutex::new(robot));
    let views = WorldRobot::views(&world);
    let mut trees = Vec::new();
    let mut crew = Vec::new();
    let mut intent_backend = None;
    // in the world's order of robots, whatever the order of `mission.yaml`
    for (name, view) in names.iter().zip(views) {
        let Some(named) = mission.robot_trees.iter().find(|r| &r.robot == name) else { continue };
        let (view, shared) = view.shared();
        let (registry, intents, perception) = skills_over(shared, setup);
        let mut tree = program::prepare(&EntryFile::in_folder(&mission.root, &named.tree), &registry, style)?;
        tree.set_start_of_day(start_of_day);
        if intent_backend.is_none() {
            intent_backend = intent_note(&tree, &registry, &intents, setup);
        }
        trees.push(tree);
        crew.push(Member { name: name.clone(), view, perception });
    }
    debug_assert_eq!(lock(&world).world().robot_count(), crew.len());
    Ok(Prepared { robots: Robots::Several { trees, crew }, world, ignored_commands, intent_backend, scratch })
}
