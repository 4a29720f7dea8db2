//! The Arbor skills: what the robot can sense and do, behind the skill leaves of a tree.
//!
//! Its one job is the skill implementations. A skill sees the world only through
//! `trait Robot` (all a skill may sense and do); it never depends on the simulator, which
//! the root crate plugs in as a `Robot`. Signatures are declared once, in
//! `lang::catalog::skills`.
//!
//! Today: `say` (`dialogue/say.rs`), which needs no world. Issues 5 and 6 add `trait
//! Robot` and one file per skill under `<area>/` (motion, faces, dialogue, intention,
//! contact), with the learned models they load — trained by `arbor train` from simulator
//! data and shipped as safetensors under `skills/models/`.

pub mod dialogue;
pub mod motion;

use lang::catalog::skills as specs;
use runtime::Registry;

/// Registers every skill that runs without a simulator.
pub fn register_all(registry: &mut Registry) {
    registry.register(&specs::SAY, Box::new(|| Box::new(dialogue::say::Say::new())));
}
