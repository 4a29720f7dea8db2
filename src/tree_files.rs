//! Finding the `.tree` files that command-line paths name: files as given, folders
//! searched.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::fs_loader::describe_io_error;
use crate::output::eprint_str;

/// An input path and what it turned out to be.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Input {
    /// A file named on the command line.
    File(PathBuf),
    /// A folder named on the command line and the `.tree` files found in it, sorted.
    Dir(PathBuf, Vec<PathBuf>),
}

/// `error: cannot read `x`: …` on stderr.
pub fn report_io_error(path: &Path, why: &str) {
    eprint_str(&format!("error: cannot read `{}`: {why}\n", path.display()));
}

/// Sorts the command-line paths into files and folders (searched for `*.tree`). A path
/// that cannot be read is reported on stderr and left out; `false` then.
pub fn collect_inputs(paths: &[PathBuf]) -> (Vec<Input>, bool) {
    let mut inputs = Vec::new();
    let mut all_read = true;
    for path in paths {
        match fs::metadata(path) {
            Err(err) => {
                report_io_error(path, &describe_io_error(&err));
                all_read = false;
            }
            Ok(meta) if meta.is_dir() => {
                let mut found = Vec::new();
                match find_tree_files(path, &mut found) {
                    Ok(()) => {
                        if found.is_empty() {
                            eprint_str(&format!("warning: no `.tree` files in `{}`\n", path.display()));
                        }
                        found.sort();
                        inputs.push(Input::Dir(path.clone(), found));
                    }
                    Err((at, err)) => {
                        report_io_error(&at, &describe_io_error(&err));
                        all_read = false;
                    }
                }
            }
            Ok(meta) if meta.is_file() => inputs.push(Input::File(path.clone())),
            Ok(_) => {
                report_io_error(path, "it is not a regular file or folder");
                all_read = false;
            }
        }
    }
    (inputs, all_read)
}

/// Every `*.tree` file under `dir`, recursively. Hidden entries (`.git`) are skipped and
/// symlinked folders are not followed, so a link cycle cannot loop.
pub fn find_tree_files(dir: &Path, found: &mut Vec<PathBuf>) -> Result<(), (PathBuf, io::Error)> {
    let entries = fs::read_dir(dir).map_err(|err| (dir.to_owned(), err))?;
    for entry in entries {
        let entry = entry.map_err(|err| (dir.to_owned(), err))?;
        let name = entry.file_name();
        if name.to_string_lossy().starts_with('.') {
            continue;
        }
        let path = entry.path();
        let file_type = entry.file_type().map_err(|err| (path.clone(), err))?;
        if file_type.is_dir() {
            find_tree_files(&path, found)?;
        } else if path.extension().is_some_and(|ext| ext == "tree") && (file_type.is_file() || path.is_file()) {
            found.push(path);
        }
    }
    Ok(())
}

/// Every file of `inputs`, for commands that treat files one by one (`fmt`).
pub fn all_files(inputs: &[Input]) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for input in inputs {
        match input {
            Input::File(path) => files.push(path.clone()),
            Input::Dir(_, found) => files.extend(found.iter().cloned()),
        }
    }
    files
}
