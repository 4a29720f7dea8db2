//! A [`lang::Loader`] over the file system, rooted at a folder it never reads outside of.
//!
//! `lang` resolves and normalises import paths, so `..` cannot climb above the root; this
//! loader closes the other door: every path is canonicalised (symlinks resolved) and must
//! still lie under the canonical root. It reads regular files only, so a FIFO or a device
//! cannot make `arbor check` hang, and refuses files larger than [`MAX_FILE_BYTES`].

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The largest file the loader reads: far beyond any hand-written tree.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Reads the files of a project under one root folder.
#[derive(Debug, Clone)]
pub struct FsLoader {
    /// Canonical: absolute, symlinks resolved.
    root: PathBuf,
}

impl FsLoader {
    /// A loader rooted at `root`, which must be an existing folder.
    pub fn new(root: &Path) -> io::Result<FsLoader> {
        let root = fs::canonicalize(root)?;
        if !root.is_dir() {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, "not a folder"));
        }
        Ok(FsLoader { root })
    }

    /// The canonical root folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where `rel` (root-relative, `/`-separated) is on disk, once symlinks are resolved;
    /// an error when it does not exist or leaves the root.
    pub fn resolve(&self, rel: &str) -> Result<PathBuf, String> {
        let mut path = self.root.clone();
        for part in rel.split('/') {
            match part {
                "" | "." => {}
                ".." => return Err("the path leaves the project root".to_owned()),
                part => path.push(part),
            }
        }
        let real = fs::canonicalize(&path).map_err(|err| describe_io_error(&err))?;
        if !real.starts_with(&self.root) {
            return Err(format!(
                "it resolves to `{}`, outside the project root `{}`",
                real.display(),
                self.root.display()
            ));
        }
        Ok(real)
    }
}

impl lang::Loader for FsLoader {
    fn read(&self, path: &str) -> Result<Vec<u8>, String> {
        let real = self.resolve(path)?;
        let meta = fs::metadata(&real).map_err(|err| describe_io_error(&err))?;
        if meta.is_dir() {
            return Err("it is a folder".to_owned());
        }
        if !meta.is_file() {
            return Err("it is not a regular file".to_owned());
        }
        if meta.len() > MAX_FILE_BYTES {
            return Err(format!(
                "it is {} MB; files larger than {} MB are refused",
                meta.len() / (1024 * 1024),
                MAX_FILE_BYTES / (1024 * 1024)
            ));
        }
        fs::read(&real).map_err(|err| describe_io_error(&err))
    }
}

/// An I/O error in the words of a diagnostic: lower-case, no OS error number.
#[allow(clippy::wildcard_enum_match_arm, reason = "`io::ErrorKind` is std's and non-exhaustive")]
pub fn describe_io_error(err: &io::Error) -> String {
    match err.kind() {
        io::ErrorKind::NotFound => "no such file or folder".to_owned(),
        io::ErrorKind::PermissionDenied => "permission denied".to_owned(),
        io::ErrorKind::IsADirectory => "it is a folder".to_owned(),
        io::ErrorKind::NotADirectory => "a part of the path is not a folder".to_owned(),
        io::ErrorKind::InvalidData => "it is not valid text".to_owned(),
        _ => {
            let text = err.to_string();
            let text = text.split(" (os error").next().unwrap_or(&text).to_owned();
            let mut chars = text.chars();
            match chars.next() {
                Some(first) => first.to_lowercase().chain(chars).collect(),
                None => "unknown I/O error".to_owned(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lang::Loader as _;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("arbor-fs-loader-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    #[test]
    fn reads_inside_and_refuses_outside() {
        let base = temp_dir("escape");
        let root = base.join("root");
        fs::create_dir_all(root.join("lib")).expect("mkdir");
        fs::write(root.join("lib/a.tree"), "tree a { succeed }").expect("write");
        fs::write(base.join("secret.tree"), "tree s { succeed }").expect("write");
        let loader = FsLoader::new(&root).expect("root");
        assert_eq!(loader.read("lib/a.tree").as_deref(), Ok(&b"tree a { succeed }"[..]));
        assert_eq!(loader.read("nope.tree"), Err("no such file or folder".to_owned()));
        assert_eq!(loader.read("lib"), Err("it is a folder".to_owned()));
        assert!(loader.read("../secret.tree").is_err());
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(base.join("secret.tree"), root.join("link.tree")).expect("symlink");
            std::os::unix::fs::symlink(&base, root.join("up")).expect("symlink");
            let err = loader.read("link.tree").expect_err("escapes");
            assert!(err.contains("outside the project root"), "{err}");
            assert!(loader.read("up/secret.tree").is_err());
            assert!(loader.read("up/root/lib/a.tree").is_ok(), "a detour that comes back in is fine");
        }
        let _ = fs::remove_dir_all(&base);
    }
}
