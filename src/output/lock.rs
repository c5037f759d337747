//! The exclusive lock of an output file for the whole run (docs/RELIABILITY.md):
//! `<name>.lock` beside the file, created with `O_EXCL` (`create_new`) and held
//! with an OS advisory lock (`flock` on Unix, `LockFileEx` on Windows) for as
//! long as its [`OutputLock`] lives.
//!
//! ```text
//! acquire(target):
//!   loop
//!     create_new(<target>.lock)  -> ours: try_lock, check it is still the file at the path
//!     exists                     -> open it, try_lock:
//!        would block             -> refused: the holder's pid and command line
//!        locked                  -> stale (its writer died, the OS dropped its lock):
//!                                   take it over if it is still the file at the path
//!     the path changed meanwhile -> again
//!   write "pid <pid>\ncommand <command line>\n"
//! release (drop): remove <target>.lock while still locked, then close it
//! ```
//!
//! The OS lock, not the pid, decides whether a lock file is held: it dies
//! with its process (a `kill -9`, a crash, a power cut leave the file, never
//! the lock), and a pid may be reused. A lock file is removed only by the
//! holder of its lock, so two runs cannot both believe they hold it. Advisory
//! locks bind only the programs that take them: another gearsweep, not an
//! editor; and over NFS they are as good as the server's lock manager.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::OutputError;

/// Attempts at a lock file that keeps changing under us before giving up.
const ATTEMPTS: usize = 8;

/// The held lock of one output file; released when dropped.
#[derive(Debug)]
pub struct OutputLock {
    file: File,
    path: PathBuf,
}

impl OutputLock {
    /// Takes the lock of `target` (the file `<target>.lock`), recording the
    /// pid and `command_line` in it; refuses with [`OutputError::Locked`]
    /// while another process holds it. A lock file that no process holds
    /// (left by a killed run) is taken over.
    pub fn acquire(target: &Path, command_line: &str) -> Result<OutputLock, OutputError> {
        let path = lock_path(target);
        let create = |error| OutputError::Create {
            path: path.clone(),
            error,
        };
        for _ in 0..ATTEMPTS {
            let file = match OpenOptions::new()
                .read(true)
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(file) => file,
                Err(error) if error.kind() == std::io::ErrorKind::AlreadyExists => {
                    match open_existing(&path).map_err(create)? {
                        Some(file) => file,
                        None => continue,
                    }
                }
                Err(error) => return Err(create(error)),
            };
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    return Err(OutputError::Locked {
                        path: target.to_path_buf(),
                        lock: path.clone(),
                        holder: holder(file),
                    })
                }
                Err(TryLockError::Error(error)) => return Err(create(error)),
            }
            // Locked: ours if the path still names this file (a holder that
            // finished may have removed it between our open and our lock).
            if !same_file(&file, &path).map_err(create)? {
                continue;
            }
            let mut lock = OutputLock { file, path };
            lock.record(command_line)
                .map_err(|error| OutputError::Create {
                    path: lock.path.clone(),
                    error,
                })?;
            return Ok(lock);
        }
        Err(create(std::io::Error::other(
            "the lock file kept changing; another run is starting or finishing",
        )))
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn record(&mut self, command_line: &str) -> std::io::Result<()> {
        self.file.set_len(0)?;
        let text = format!("pid {}\ncommand {command_line}\n", std::process::id());
        std::io::Seek::rewind(&mut self.file)?;
        self.file.write_all(text.as_bytes())?;
        self.file.sync_all()
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still locked, so nobody takes over a file on its way
        // out; the lock itself goes with the descriptor.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// `<target>.lock`.
pub fn lock_path(target: &Path) -> PathBuf {
    let mut path = target.as_os_str().to_owned();
    path.push(".lock");
    PathBuf::from(path)
}

/// The existing lock file at `path` opened without following a link; `None`
/// when it vanished or changed meanwhile (try again); an error when it is not
/// a regular file.
fn open_existing(path: &Path) -> std::io::Result<Option<File>> {
    let before = match std::fs::symlink_metadata(path) {
        Ok(metadata) => metadata,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(error) => return Err(error),
    };
    if !before.file_type().is_file() {
        return Err(std::io::Error::other(
            "it exists and is not a regular file (a link, a directory or a special file); remove it",
        ));
    }
    let file = match OpenOptions::new().read(true).write(true).open(path) {
        Ok(file) => file,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(error) => return Err(error),
    };
    if same_identity(&before, &file.metadata()?) {
        Ok(Some(file))
    } else {
        Ok(None)
    }
}

/// Whether `path` (not followed) still names the open `file`.
fn same_file(file: &File, path: &Path) -> std::io::Result<bool> {
    match std::fs::symlink_metadata(path) {
        Ok(metadata) => Ok(same_identity(&metadata, &file.metadata()?)),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(error) => Err(error),
    }
}

#[cfg(unix)]
fn same_identity(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.file_type().is_file() && a.dev() == b.dev() && a.ino() == b.ino()
}

#[cfg(not(unix))]
fn same_identity(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    a.file_type().is_file() && b.file_type().is_file()
}

/// What the holder wrote into its lock file, on one line.
fn holder(mut file: File) -> String {
    let mut text = String::new();
    let _ = (&mut file).take(4096).read_to_string(&mut text);
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if text.is_empty() {
        "a process that has not yet written its pid".to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("gearsweep-lock-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch directory");
        dir
    }

    #[test]
    fn a_second_lock_on_one_file_is_refused_naming_the_holder() {
        let target = scratch("second").join("x.mcap");
        let first = OutputLock::acquire(&target, "first run").expect("free");
        let second = OutputLock::acquire(&target, "second run").expect_err("held");
        let message = second.to_string();
        assert!(matches!(second, OutputError::Locked { .. }), "{message}");
        assert!(
            message.contains(&format!("pid {}", std::process::id()))
                && message.contains("first run"),
            "{message}"
        );
        drop(first);
        assert!(!lock_path(&target).exists(), "released lock file removed");
        OutputLock::acquire(&target, "third run").expect("free again");
    }

    #[test]
    fn a_lock_file_no_process_holds_is_taken_over() {
        let target = scratch("stale").join("x.mcap");
        std::fs::write(lock_path(&target), "pid 999999999\ncommand dead\n").expect("stale");
        let lock = OutputLock::acquire(&target, "new run").expect("stale lock taken over");
        let text = std::fs::read_to_string(lock.path()).expect("lock file");
        assert!(text.contains("new run") && !text.contains("dead"), "{text}");
    }

    #[cfg(unix)]
    #[test]
    fn a_lock_path_that_is_a_link_is_refused_and_its_target_kept() {
        let dir = scratch("link");
        let target = dir.join("x.mcap");
        let victim = dir.join("victim");
        std::fs::write(&victim, "keep").expect("victim");
        std::os::unix::fs::symlink(&victim, lock_path(&target)).expect("link");
        OutputLock::acquire(&target, "run").expect_err("a link is refused");
        assert_eq!(std::fs::read_to_string(&victim).expect("victim"), "keep");
    }
}
