//! A run drawn and written: the picture format a file name asks for, the picture of a
//! world's recording in it, written over the file atomically.

use std::path::{Path, PathBuf};

use sim::render::{self, RenderOptions};
use sim::{Recording, Scenario};

use crate::error_report::error_report;
use crate::fs_loader::describe_io_error;
use crate::output::shown;

/// A picture format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    pub(crate) fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }

    /// The format a file name asks for, by its extension.
    pub fn of(path: &Path) -> Result<Format, PictureError> {
        let ext = path.extension().and_then(|ext| ext.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            Some(_) | None => Err(PictureError::UnknownFormat(path.to_owned())),
        }
    }
}

/// Why a picture was not written.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    #[error("cannot tell the picture format of `{}`", shown(.0))]
    UnknownFormat(PathBuf),
    #[error("{0}")]
    Encode(render::PngError),
    #[error("cannot draw the plot: {0}")]
    Draw(String),
    #[error("cannot write `{}`: {}", shown(.path), describe_io_error(.source))]
    Unwritable { path: PathBuf, source: std::io::Error },
    #[error("cannot write `{}`: it is a folder", shown(.0))]
    IsAFolder(PathBuf),
    #[error("cannot write `{}`: there is no folder `{}`", shown(.path), shown(.folder))]
    NoFolder { path: PathBuf, folder: PathBuf },
}

impl PictureError {
    /// The report for stderr.
    pub fn render(&self) -> String {
        let hint = match self {
            PictureError::UnknownFormat(_) => Some("name it `….svg` or `….png`"),
            PictureError::Encode(_)
            | PictureError::Draw(_)
            | PictureError::Unwritable { .. }
            | PictureError::IsAFolder(_)
            | PictureError::NoFolder { .. } => None,
        };
        error_report(self, hint)
    }
}

/// Whether a picture can be written at `path`: its folder exists and it is not a folder
/// itself. Commands ask before minutes of work, not after.
pub fn check_destination(path: &Path) -> Result<(), PictureError> {
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if path.is_dir() {
        return Err(PictureError::IsAFolder(path.to_owned()));
    }
    if !folder.is_dir() {
        return Err(PictureError::NoFolder { path: path.to_owned(), folder: folder.to_owned() });
    }
    Ok(())
}

/// A `--plot FILE` checked before the work it draws: its format by name and its
/// destination, or why it cannot be written; `None` when no picture was asked for.
pub fn plot_destination(path: Option<&Path>) -> Result<Option<(&Path, Format)>, PictureError> {
    path.map(|path| Format::of(path).and_then(|format| check_destination(path).map(|()| (path, format)))).transpose()
}

/// Draws the run in `format` and writes it over `path`.
pub fn write(
    path: &Path,
    scenario: &Scenario,
    recording: &Recording,
    options: &RenderOptions,
    format: Format,
) -> Result<(), PictureError> {
    let bytes = match format {
        Format::Svg => render::svg(scenario, recording, options).into_bytes(),
        Format::Png => render::png(scenario, recording, options).map_err(PictureError::Encode)?,
    };
    save(path, &bytes)
}

pub(crate) fn save(path: &Path, bytes: &[u8]) -> Result<(), PictureError> {
    stdx::fs::write_atomically(path, bytes).map_err(|source| PictureError::Unwritable { path: path.to_owned(), source })
}
