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

/// A progress bar on stderr for `len` steps of `what` (`episodes`, `frames`): drawn only when
/// stderr is a terminal, so that piped output holds nothing of it. Finish it with
/// `finish_and_clear`, which leaves no line behind.
pub fn progress(len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(u64::try_from(len).unwrap_or(u64::MAX)),
        indicatif::ProgressDrawTarget::stderr(),
    );
    // a fixed template: it parses, else the plain bar
    let style = indicatif::ProgressStyle::with_template("{bar:32} {pos}/{len} {msg} ({elapsed}, about {eta} left)")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message(what.to_owned());
    bar
}

/// A spinner on stderr saying `what` with the time it has taken, for work that cannot count
/// its steps (a training inside candle): a sign of life on a terminal, nothing when piped.
/// Finish it with `finish_and_clear`.
pub fn working(what: &str) -> indicatif::ProgressBar {
    let spinner = indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
    // a fixed template: it parses, else the plain spinner
    let style = indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner());
    spinner.set_style(style);
    spinner.set_message(what.to_owned());
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    spinner
}
