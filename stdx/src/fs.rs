//! Writing a file so that a crash, a kill or a full disk leaves the old contents or the
//! new, never half of them: `arbor fmt` rewriting a user's tree, `arbor test --bless`
//! writing expectations, pictures a browser may be watching, trained weights, the face
//! database.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Writes `contents` to `path` through a temporary file in the same folder (`tempfile`),
/// synced, then renamed over it; the folder is synced after, so that the rename itself
/// survives a power cut (best effort: not every platform can open a folder). An existing
/// file is replaced where it really is (a symlink's target, so the link stays a link) and
/// keeps its permissions; a missing one is created as `fs::write` would create it.
pub fn write_atomically(path: &Path, contents: &[u8]) -> io::Result<()> {
    let (target, permissions) = match fs::canonicalize(path) {
        Ok(real) => {
            let permissions = fs::metadata(&real)?.permissions();
            (real, Some(permissions))
        }
        Err(err) if err.kind() == io::ErrorKind::NotFound => (path.to_path_buf(), None),
        Err(err) => return Err(err),
    };
    let dir: PathBuf = match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        Some(_) | None => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
    let mut builder = tempfile::Builder::new();
    // hidden, and named after the file, so that a leftover from a killed process is
    // recognisable and no watcher of `*.svg` or `*.tree` sees it
    let prefix = format!(".{name}.");
    builder.prefix(&prefix).suffix(".tmp");
    let permissions = permissions.or_else(new_file_permissions);
    if let Some(permissions) = permissions {
        // tempfile creates 0600; a new file gets what `fs::write` would give (0666 less
        // the umask), a replaced one keeps its own
        builder.permissions(permissions);
    }
    let mut file = builder.tempfile_in(&dir)?;
    file.write_all(contents)?;
    file.as_file().sync_all()?;
    // on failure the temporary file is removed as `PersistError` drops it
    file.persist(&target).map_err(|err| err.error)?;
    if let Ok(dir) = fs::File::open(&dir) {
        let _ = dir.sync_all();
    }
    Ok(())
}

#[cfg(unix)]
fn new_file_permissions() -> Option<fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    // the mode passed to open(2), which the kernel narrows by the umask
    Some(fs::Permissions::from_mode(0o666))
}

#[cfg(not(unix))]
fn new_file_permissions() -> Option<fs::Permissions> {
    None
}

#[cfg(test)]
mod tests {
    use super::write_atomically;
    use std::path::PathBuf;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("stdx-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    #[test]
    fn a_new_file_is_created_an_old_one_replaced_and_no_temporary_file_is_left() {
        let dir = scratch("replace");
        let path = dir.join("out.txt");
        write_atomically(&path, b"first").expect("creates");
        write_atomically(&path, b"second").expect("replaces");
        assert_eq!(std::fs::read_to_string(&path).expect("reads"), "second");
        let names: Vec<_> = std::fs::read_dir(&dir).expect("lists").flatten().map(|e| e.file_name()).collect();
        assert_eq!(names, ["out.txt"]);
        assert!(write_atomically(&dir.join("missing-folder").join("x"), b"x").is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_stays_a_link_to_the_replaced_target_and_permissions_are_kept() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("symlink");
        let target = dir.join("real.txt");
        std::fs::write(&target, "old").expect("writes");
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).expect("chmod");
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink(&target, &link).expect("links");
        write_atomically(&link, b"new").expect("writes through the link");
        assert!(std::fs::symlink_metadata(&link).expect("stat").file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&target).expect("reads"), "new");
        let mode = std::fs::metadata(&target).expect("stat").permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        // a new file is not the 0600 of a temporary one
        let fresh = dir.join("fresh.txt");
        write_atomically(&fresh, b"x").expect("creates");
        let mode = std::fs::metadata(&fresh).expect("stat").permissions().mode() & 0o777;
        assert_ne!(mode, 0o600, "a new file is made as fs::write would make it");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
