//! The Arbor skills: what the robot can sense and do, behind the skill leaves of a tree.
//!
//! Its one job is the skill implementations. A skill sees the world only through
//! `trait Robot` (all a skill may sense and do); it never depends on the simulator, which
//! the root crate plugs in as a `Robot`. Signatures are declared once, in
//! `lang::catalog::skills`.
//!
//! What lands here, in issues 5 and 6: `trait Robot`, one file per skill under
//! `<area>/` (motion, faces, dialogue, intention, contact) registered by
//! `register_all()`, and the learned models they load — trained by `arbor train` from
//! simulator data and shipped as safetensors under `skills/models/`.
