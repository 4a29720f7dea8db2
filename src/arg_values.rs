//! Values typed on the command line, and at the REPL's prompt, that several commands
//! read: a duration such as `30s`, an intent backend.

use skills::dialogue::intent::Backend;

/// `30s`, `500ms`, `2min` in seconds; the units of time of the language.
pub fn parse_duration(text: &str) -> Result<f64, String> {
    let split = text.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let amount: f64 = number.parse().map_err(|_| format!("`{text}` is not a duration such as `30s`"))?;
    let unit = lang::ast::Unit::from_suffix(unit)
        .filter(|u| u.dimension() == lang::ast::Dimension::Time)
        .ok_or_else(|| format!("`{text}` needs a unit of time: `ms`, `s`, `min` or `h`"))?;
    Ok(amount * unit.to_base())
}

/// An intent backend on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// Hashed word and character n-grams into a small network, shipped in the binary
    Builtin,
    /// The all-MiniLM-L6-v2 sentence encoder with a trained head (`arbor models install minilm`)
    Minilm,
}

impl BackendArg {
    pub fn backend(self) -> Backend {
        match self {
            BackendArg::Builtin => Backend::Builtin,
            BackendArg::Minilm => Backend::Minilm,
        }
    }
}
