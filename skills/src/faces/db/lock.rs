//! The writers' lock: an advisory lock (`fd-lock`: `flock` on unix, `LockFileEx` on
//! Windows) on `<database>.lock`, held while one handle reads the file again, merges and
//! writes it.
//!
//! The operating system releases the lock when its holder exits, however it exits, so a
//! killed run never leaves a lock that blocks the next: there is nothing stale to detect.
//! The lock file itself stays: removing it while another process waits on it would let a
//! third create a new one and lock that, and two writers would each hold "the" lock.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use super::FaceDbError;

/// `<database>.lock`, beside the database.
pub(super) fn lock_path(database: &Path) -> PathBuf {
    let mut name = database.file_name().map_or_else(|| "faces".into(), |n| n.to_os_string());
    name.push(".lock");
    database.with_file_name(name)
}

/// Runs `f` holding the lock at `path`, waiting up to `wait` for another process to let go
/// of it; [`FaceDbError::Locked`] after that, naming the holder if it wrote its id.
pub(super) fn with_lock<T>(
    path: &Path,
    wait: Duration,
    f: impl FnOnce() -> Result<T, FaceDbError>,
) -> Result<T, FaceDbError> {
    let io = |action: &'static str| move |source| FaceDbError::Io { path: path.to_path_buf(), action, source };
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(io("create the lock"))?;
    let mut lock = fd_lock::RwLock::new(file);
    let mut waited = Duration::ZERO;
    let mut pause = Duration::from_millis(1);
    let mut guard = loop {
        match lock.try_write() {
            Ok(guard) => break guard,
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(source) => return Err(io("take the lock")(source)),
        }
        if waited >= wait {
            return Err(FaceDbError::Locked { lock: path.to_path_buf(), holder: holder(path) });
        }
        std::thread::sleep(pause);
        waited += pause;
        pause = (pause * 2).min(Duration::from_millis(10));
    };
    // Only for the message of a run that waits in vain: the lock is the flock, not the text.
    let _ = name_holder(&mut guard);
    f()
}

fn name_holder(file: &mut File) -> io::Result<()> {
    file.set_len(0)?;
    file.rewind()?;
    writeln!(file, "{}", std::process::id())
}

/// The process id the lock's holder wrote, if it did.
fn holder(path: &Path) -> Option<u32> {
    let mut text = String::new();
    File::open(path).ok()?.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}
