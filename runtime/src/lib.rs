//! The Arbor runtime: compiles a checked `.tree` program into a flat, tickable arena and
//! ticks it.
//!
//! Its one job is running trees, not robots: it knows node kinds, statuses, halting, the
//! blackboard and the trace, and reaches the world only through the skill leaves it is
//! given. It depends on `lang` for the checked AST and the catalog, never on `sim`.
//!
//! What lands here, in issue 3: `compile` (checked AST → arena), the node kinds of
//! DESIGN §3 (one file per kind under `nodes/<family>/`), the blackboard and its scopes,
//! rhai evaluation with operation and depth limits (compiled once at load), the skill
//! lifecycle (`on_start`, `on_running`, `on_halted`), a `Clock` passed in as an argument,
//! and the `Trace` of every status change.
