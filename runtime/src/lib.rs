//! The Arbor runtime: compiles a checked `.tree` program into a flat, tickable arena and
//! ticks it.
//!
//! Its one job is running trees, not robots: it knows node kinds, statuses, halting, the
//! blackboard and the trace, and reaches the world only through the [`Skill`] leaves it
//! is given in a [`Registry`]. It depends on `lang` for the checked AST and the catalog,
//! never on `sim`, and it never reads the wall clock: time comes from a [`Clock`].
//!
//! - [`compile`]: checked AST → [`Tree`] (`compile.rs`); names → blackboard slots,
//!   expressions compiled once, tree calls inlined with their own slots;
//! - [`Tree::tick`] and [`Tree::halt`] (`tree.rs`), with each kind's semantics in
//!   `nodes/` (DESIGN §3);
//! - rhai in a sandbox (`expr.rs`) and the native fast path for simple conditions
//!   (`native.rs`);
//! - the trace (`trace.rs`), the run loop (`run.rs`), the benchmark workloads
//!   (`workloads.rs`).

mod blackboard;
pub mod clock;
mod compile;
pub mod expr;
pub mod mock;
pub mod native;
mod nodes;
pub mod registry;
pub mod run;
pub mod skill;
pub mod status;
pub mod trace;
mod tree;
pub mod workloads;

pub use clock::{Clock, SimClock, Time};
pub use compile::{compile, compile_root, compile_source, CompileOptions, MAX_DEPTH, MAX_NODES};
pub use registry::Registry;
pub use skill::{Inputs, Skill, SkillContext, SkillError, SkillSpec};
pub use status::Status;
pub use trace::{Event, EventKind, MockCall, NodeId, TraceMode};
pub use tree::Tree;
