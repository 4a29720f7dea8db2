//! What each node kind does on a tick, by family. Each function is the row of DESIGN §3
//! for its kind; `Tree::tick_node` dispatches to them and records the status.

mod composite;
mod decorator;
mod leaf;
mod special;
