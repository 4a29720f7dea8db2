//! A mission's world: loaded from its file with the set-up's seed and face database, put
//! behind the skills' `Robot` seam, and the skills registered over it.

use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};

use runtime::Registry;
use sim::World;
use skills::perception::Perception;

use super::{MissionError, ScratchFaces, Setup};
use crate::robot::WorldRobot;

/// A world loaded from its file, behind the skills' `Robot` seam, and the skills over it.
pub(crate) struct OpenWorld {
    pub world: Arc<Mutex<WorldRobot>>,
    /// Every skill, the robot's bound to `world`.
    pub registry: Registry,
    /// The model `classify_intent` uses.
    pub intents: Arc<skills::dialogue::classify_intent::SharedModel>,
    /// The people tracker the skills read, to be fed each sensor frame.
    pub perception: Arc<Perception>,
    /// The run's copy of the world's face database, removed on drop.
    pub scratch: Option<ScratchFaces>,
    /// The world file's scripted robot commands, which a tree run does not carry out.
    pub ignored_commands: usize,
}

/// Loads the world file `path` with `setup`'s seed and face database, and registers
/// the skills over it. Without `setup.faces`, enrolments go to a scratch copy of the
/// world's face database.
pub(crate) fn open_world(path: &Path, setup: &Setup) -> Result<OpenWorld, MissionError> {
    let LoadedWorld { robot, scratch, ignored_commands } = load_world(path, setup)?;
    let (world, shared) = robot.shared();
    let (registry, intents, perception) = skills_over(shared, setup);
    Ok(OpenWorld { world, registry, intents, perception, scratch, ignored_commands })
}

/// A world loaded for a run, behind the seam, before any skill is registered over it.
pub(crate) struct LoadedWorld {
    pub robot: WorldRobot,
    pub scratch: Option<ScratchFaces>,
    pub ignored_commands: usize,
}

/// Every skill in a registry of its own, the robot's over `robot`: what each robot of a
/// run drives with. The intent model and the people tracker it made.
pub(crate) fn skills_over(
    robot: skills::robot::SharedRobot,
    setup: &Setup,
) -> (Registry, Arc<skills::dialogue::classify_intent::SharedModel>, Arc<Perception>) {
    let mut registry = Registry::new();
    skills::register_all(&mut registry);
    let intents = skills::register_intents(&mut registry, setup.intents);
    let perception = skills::register_robot(&mut registry, robot);
    if let Some(mocks) = &setup.mocks {
        registry.set_mocks(Arc::clone(mocks));
    }
    (registry, intents, perception)
}

/// Loads the world file `path` with `setup`'s seed and face database, behind the seam.
pub(crate) fn load_world(path: &Path, setup: &Setup) -> Result<LoadedWorld, MissionError> {
    let mut scenario = crate::world_file::load(path)?;
    if let Some(seed) = setup.seed {
        scenario.seed = seed;
    }
    let mut scratch = None;
    match (setup.faces.as_deref(), &scenario.face_db) {
        (Some(faces), _) => scenario.face_db = Some(faces.to_owned()),
        (None, Some(world_faces)) => {
            let copy = ScratchFaces::copy_of(world_faces).map_err(MissionError::ScratchFaces)?;
            scenario.face_db = Some(copy.path.clone());
            scratch = Some(copy);
        }
        (None, None) => {}
    }
    let ignored_commands = scenario.commands.len();
    let mut world = World::new(scenario);
    // people who are there from the start are there for the first tick
    world.admit_people();
    let robot = WorldRobot::new(world).map_err(MissionError::MapTooLarge)?;
    Ok(LoadedWorld { robot, scratch, ignored_commands })
}

pub(crate) fn lock(world: &Mutex<WorldRobot>) -> MutexGuard<'_, WorldRobot> {
    world.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
