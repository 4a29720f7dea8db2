//! What the command writes to the terminal: stdout and stderr that survive a closed pipe,
//! and paths as users see them in those lines.

use std::io::{self, Write as _};
use std::path::Path;

/// Writes to stderr; a closed stderr is not worth a panic.
pub fn eprint_str(text: &str) {
    let mut err = io::stderr().lock();
    let _ = err.write_all(text.as_bytes());
    let _ = err.flush();
}

/// Writes to stdout; `false` when stdout is closed (`arbor check --format json | head -1`).
pub fn print_str(text: &str) -> bool {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).is_ok()
}

/// A path as users see it in messages: as they wrote it, `/`-separated.
pub fn shown(path: &Path) -> String {
    path.to_string_lossy().replace('\\', "/")
}
