//! People: faces, bodies, and how they walk.

pub mod body;
pub mod face;
