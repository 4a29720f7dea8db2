//! The registry tells the truth: every skill of `skills::SKILLS` is implemented, with a
//! robot; without one, those that act through a robot are declared (they check, and
//! compiling one says it needs a world) and the rest run; the checker's catalogue and the
//! registry know the same names.

use std::path::Path;

use arbor::robot::WorldRobot;
use lang::catalog::Catalog;
use runtime::Registry;
use skills::SKILLS;

/// The skills without a world: what `arbor run FILE.tree` has.
fn without_robot() -> Registry {
    let mut registry = Registry::new();
    skills::register_all(&mut registry);
    registry
}

/// Every skill the `skills` crate has: those of `register_all`, and those of
/// `register_robot` over the simulator in an empty room.
fn with_robot() -> Registry {
    let world =
        sim::load::parse_world("size: [6, 4]\nrobot: {start: {at: [1, 2], heading: 0}}\n", Path::new("room.yaml"))
            .expect("the room loads");
    let robot = WorldRobot::new(sim::World::new(world)).expect("a map");
    let (_world, shared) = robot.shared();
    let mut registry = without_robot();
    skills::register_robot(&mut registry, shared);
    registry
}

#[test]
fn every_skill_is_implemented_with_a_robot() {
    let registry = with_robot();
    let missing: Vec<&str> = SKILLS.iter().map(|e| e.spec.name).filter(|n| !registry.implements(n)).collect();
    assert_eq!(missing, Vec::<&str>::new());
}

#[test]
fn without_a_robot_the_robots_skills_are_declared_and_the_rest_run() {
    let registry = without_robot();
    let mut wrong = Vec::new();
    for entry in SKILLS {
        let name = entry.spec.name;
        if registry.implements(name) == entry.needs_robot() {
            wrong.push(format!("`{name}`: implemented without a robot = {}", registry.implements(name)));
        }
        if registry.needs_robot(name) != entry.needs_robot() {
            wrong.push(format!("`{name}`: needs_robot = {}", registry.needs_robot(name)));
        }
        if registry.lookup(name).is_none() {
            wrong.push(format!("`{name}` is unknown to the checker without a robot"));
        }
    }
    assert_eq!(wrong, Vec::<String>::new());
}

#[test]
fn the_catalogue_and_the_registry_know_the_same_names() {
    let catalogue = skills::catalog().names();
    assert_eq!(without_robot().names().len(), catalogue.len());
    let mut registry = with_robot().names().into_iter().map(str::to_owned).collect::<Vec<_>>();
    registry.sort();
    assert_eq!(registry, catalogue);
    assert_eq!(catalogue.len(), lang::catalog::nodes::ALL.len() + SKILLS.len());
}
