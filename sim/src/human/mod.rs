//! People: faces, bodies, how they walk, and what they decide to do.

pub mod body;
pub mod comfort;
pub mod face;
pub mod mind;
pub mod reshape;
pub mod route;
pub mod walk;
