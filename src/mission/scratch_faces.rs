//! A scratch copy of a world's face database, so that a run's enrolments do not change the
//! next run.

use std::path::{Path, PathBuf};

/// A copy of a face database in a fresh temporary folder, removed on drop.
pub(crate) struct ScratchFaces {
    /// The world's database, as the world file names it.
    pub(super) original: PathBuf,
    /// The copy: the same file name in the temporary folder (which may not exist yet, as
    /// the original need not).
    pub(super) path: PathBuf,
    dir: PathBuf,
}

impl ScratchFaces {
    pub(super) fn copy_of(original: &Path) -> std::io::Result<ScratchFaces> {
        let name = original.file_name().map_or_else(|| "faces.yaml".into(), |n| n.to_owned());
        let mut attempt = 0u32;
        let dir = loop {
            let dir = std::env::temp_dir().join(format!("arbor-faces-{}-{attempt}", std::process::id()));
            match std::fs::create_dir(&dir) {
                Ok(()) => break dir,
                Err(err) if err.kind() == std::io::ErrorKind::AlreadyExists && attempt < 1000 => attempt += 1,
                Err(err) => return Err(err),
            }
        };
        let path = dir.join(name);
        if original.is_file() {
            if let Err(err) = std::fs::copy(original, &path) {
                let _ = std::fs::remove_dir_all(&dir);
                return Err(err);
            }
        }
        Ok(ScratchFaces { original: original.to_owned(), path, dir })
    }
}

impl Drop for ScratchFaces {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
