//! Writing a file so that a crash, a kill or a full disk leaves the old contents or the
//! new, never half of them: `arbor fmt` rewriting a user's tree, `arbor test --bless`
//! writing expectations, pictures a browser may be watching.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Writes `contents` to `path` through a temporary file in the same folder, synced, then
/// renamed over it; the folder is synced after (best effort: not every platform can open
/// one). An existing file is replaced where it really is (a symlink's target) and keeps its
/// permissions; a missing one is created.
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
    let mut attempt = 0;
    let (tmp, mut file) = loop {
        let tmp = dir.join(format!(".{name}.arbor-{}-{attempt}.tmp", std::process::id()));
        match fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => break (tmp, file),
            Err(err) if err.kind() == io::ErrorKind::AlreadyExists && attempt < 100 => attempt += 1,
            Err(err) => return Err(err),
        }
    };
    let written = file
        .write_all(contents)
        .and_then(|()| match permissions {
            Some(permissions) => file.set_permissions(permissions),
            None => Ok(()),
        })
        .and_then(|()| file.sync_all())
        .and_then(|()| {
            drop(file);
            fs::rename(&tmp, &target)
        });
    if let Err(err) = written {
        let _ = fs::remove_file(&tmp);
        return Err(err);
    }
    if let Ok(dir) = fs::File::open(&dir) {
        let _ = dir.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::write_atomically;

    #[test]
    fn a_new_file_is_created_an_old_one_replaced_and_no_temporary_file_is_left() {
        let dir = std::env::temp_dir().join(format!("arbor-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("out.txt");
        write_atomically(&path, b"first").expect("creates");
        write_atomically(&path, b"second").expect("replaces");
        assert_eq!(std::fs::read_to_string(&path).expect("reads"), "second");
        let names: Vec<_> = std::fs::read_dir(&dir).expect("lists").flatten().map(|e| e.file_name()).collect();
        assert_eq!(names, ["out.txt"]);
        assert!(write_atomically(&dir.join("missing-folder").join("x"), b"x").is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
