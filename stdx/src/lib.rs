//! Small extensions of std that every Arbor crate needs, each written once: suggesting a
//! name for a typo, wrapping an angle, writing a file atomically, how long words take to
//! say, where an offset falls in lines and columns.
//!
//! Like rust-analyzer's `stdx`, this crate depends on no other Arbor crate, so that any of
//! them may use it; a module belongs here only when it knows nothing of trees, worlds or
//! robots.

pub mod angle;
pub mod fs;
pub mod normal;
pub mod speech;
pub mod suggest;
pub mod text;
