//! The skills a run can use, and the catalog the checker reads for them.

use std::collections::BTreeMap;

use lang::catalog::{self, Catalog, NodeSpec};

use crate::skill::{Skill, SkillSpec};

/// Makes a fresh instance of a skill for each node that calls it.
pub type SkillFactory = Box<dyn Fn() -> Box<dyn Skill> + Send + Sync>;

/// Node kinds, and the skills that have an implementation here. Skills that the built-in
/// catalog declares but nobody registered (those that need the simulator) are still known,
/// so that a program using them checks, and compiling it says what is missing.
pub struct Registry {
    skills: BTreeMap<&'static str, (&'static SkillSpec, SkillFactory)>,
    /// Whether a robot (the simulator) is behind the skills: it decides what compiling a
    /// skill without an implementation says.
    robot_attached: bool,
}

impl Default for Registry {
    fn default() -> Self {
        Registry::new()
    }
}

impl Registry {
    /// The node kinds only, no skills.
    pub fn new() -> Registry {
        Registry { skills: BTreeMap::new(), robot_attached: false }
    }

    /// Marks the skills as acting on a robot (done by whoever registers the robot's skills).
    pub fn attach_robot(&mut self) {
        self.robot_attached = true;
    }

    pub fn robot_attached(&self) -> bool {
        self.robot_attached
    }

    /// Registers `spec.name`; a later registration of the same name replaces it.
    pub fn register(&mut self, spec: &'static SkillSpec, factory: SkillFactory) {
        self.skills.insert(spec.name, (spec, factory));
    }

    /// The spec of a registered skill.
    pub(crate) fn spec(&self, name: &str) -> Option<&'static SkillSpec> {
        self.skills.get(name).map(|(spec, _)| *spec)
    }

    pub(crate) fn instantiate(&self, name: &str) -> Option<(&'static SkillSpec, Box<dyn Skill>)> {
        self.skills.get(name).map(|(spec, make)| (*spec, make()))
    }

    /// Whether `name` has an implementation.
    pub fn implements(&self, name: &str) -> bool {
        self.skills.contains_key(name)
    }
}

impl Catalog for Registry {
    fn lookup(&self, name: &str) -> Option<&NodeSpec> {
        match self.skills.get(name) {
            Some((spec, _)) => Some(spec),
            None => catalog::builtin().lookup(name),
        }
    }

    fn names(&self) -> Vec<&str> {
        let mut names = catalog::builtin().names();
        names.extend(self.skills.keys().copied().filter(|n| catalog::builtin().lookup(n).is_none()));
        names
    }
}
