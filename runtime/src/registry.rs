//! The skills a run can use, and the catalog the checker reads for them.

use std::collections::BTreeMap;

use lang::catalog::{self, Catalog, NodeSpec};

use std::sync::Arc;

use crate::mock::{self, Matcher, Mocks};
use crate::skill::{Skill, SkillSpec};

/// Makes a fresh instance of a skill for each node that calls it.
pub type SkillFactory = Box<dyn Fn() -> Box<dyn Skill> + Send + Sync>;

/// Node kinds, and the skills that have an implementation here. Skills that come with a
/// robot are known without one (whoever registers the skills declares them), so that a
/// program using them checks, and compiling it says that it needs a world.
pub struct Registry {
    skills: BTreeMap<&'static str, (&'static SkillSpec, SkillFactory)>,
    /// Test doubles, consulted before `skills` for every skill node.
    mocks: Option<Arc<Mocks>>,
    /// Skills that only mock rules declare (names no catalog knows).
    declared: BTreeMap<&'static str, &'static SkillSpec>,
    /// Whether a robot (the simulator) is behind the skills: it decides what compiling a
    /// skill without an implementation says.
    robot_attached: bool,
    /// The skills that come with a robot, as whoever registers the skills without one
    /// declares them.
    with_robot: BTreeMap<&'static str, &'static SkillSpec>,
}

impl Default for Registry {
    fn default() -> Self {
        Registry::new()
    }
}

impl Registry {
    /// The node kinds only, no skills.
    pub fn new() -> Registry {
        Registry {
            skills: BTreeMap::new(),
            mocks: None,
            declared: BTreeMap::new(),
            robot_attached: false,
            with_robot: BTreeMap::new(),
        }
    }

    /// Marks the skills as acting on a robot (done by whoever registers the robot's skills).
    pub fn attach_robot(&mut self) {
        self.robot_attached = true;
    }

    pub fn robot_attached(&self) -> bool {
        self.robot_attached
    }

    /// Declares the skills that attaching a robot registers, so that without one they
    /// check, and compiling one says it needs a world.
    pub fn expect_with_robot(&mut self, specs: impl IntoIterator<Item = &'static SkillSpec>) {
        self.with_robot.extend(specs.into_iter().map(|spec| (spec.name, spec)));
    }

    /// Whether `name`, which has no implementation here, would have one with a robot.
    pub fn needs_robot(&self, name: &str) -> bool {
        !self.robot_attached && self.with_robot.contains_key(name)
    }

    /// Registers `spec.name`; a later registration of the same name replaces it.
    pub fn register(&mut self, spec: &'static SkillSpec, factory: SkillFactory) {
        self.skills.insert(spec.name, (spec, factory));
    }

    /// Replaces skills by test doubles: a rule's first matching node calls its double
    /// instead. A rule naming a skill that no catalog knows declares it (no inputs, an
    /// output record of its `writes`). Returns the names so declared.
    pub fn set_mocks(&mut self, mocks: Arc<Mocks>) -> Vec<String> {
        let mut declared = Vec::new();
        for rule in mocks.rules() {
            if let Matcher::Skill(name) = &rule.matcher {
                if self.lookup(name).is_none() {
                    let spec = mock::declared_spec(name, &rule.writes);
                    self.declared.insert(spec.name, spec);
                    declared.push(name.clone());
                }
            }
        }
        self.mocks = Some(mocks);
        declared
    }

    /// The doubles of the run, if any.
    pub fn mocks(&self) -> Option<&Arc<Mocks>> {
        self.mocks.as_ref()
    }

    /// The spec of a skill that a node may call: registered, declared by a mock rule, or
    /// coming with a robot when a rule may replace it (a double needs no simulator).
    pub(crate) fn spec(&self, name: &str) -> Option<&'static SkillSpec> {
        if let Some((spec, _)) = self.skills.get(name) {
            return Some(*spec);
        }
        if let Some(spec) = self.declared.get(name) {
            return Some(*spec);
        }
        let mockable = self.mocks.as_ref().is_some_and(|m| m.may_replace(name));
        self.with_robot.get(name).copied().filter(|_| mockable)
    }

    /// The skill specs this registry knows, sorted by name: registered, coming with a
    /// robot, declared by mock rules.
    pub fn skill_specs(&self) -> Vec<&'static SkillSpec> {
        let mut specs: BTreeMap<&'static str, &'static SkillSpec> = self.with_robot.clone();
        specs.extend(self.declared.iter().map(|(name, spec)| (*name, *spec)));
        specs.extend(self.skills.iter().map(|(name, (spec, _))| (*name, *spec)));
        specs.into_values().collect()
    }

    /// The skill for the node at `path` calling `name`: a double when a rule matches,
    /// else a fresh instance of the registered skill.
    pub(crate) fn instantiate_at(&self, name: &str, path: &str) -> Option<(&'static SkillSpec, Box<dyn Skill>)> {
        let spec = self.spec(name)?;
        if let Some(double) = self.mocks.as_ref().and_then(|m| m.double_for(name, path)) {
            return Some((spec, Box::new(double)));
        }
        self.skills.get(name).map(|(spec, make)| (*spec, make()))
    }

    /// Whether `name` has an implementation.
    pub fn implements(&self, name: &str) -> bool {
        self.skills.contains_key(name)
    }
}

impl Catalog for Registry {
    fn lookup(&self, name: &str) -> Option<&NodeSpec> {
        if let Some((spec, _)) = self.skills.get(name) {
            return Some(spec);
        }
        let skill = self.declared.get(name).or_else(|| self.with_robot.get(name));
        skill.copied().or_else(|| catalog::node_kinds().lookup(name))
    }

    fn names(&self) -> Vec<&str> {
        let mut names = catalog::node_kinds().names();
        names.extend(self.skill_specs().into_iter().map(|spec| spec.name));
        names
    }
}
