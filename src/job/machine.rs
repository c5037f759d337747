//! What this machine has, for the resource estimates of `sweep::resources`:
//! the memory available (`MemAvailable` of `/proc/meminfo`, Linux) and the
//! free space of a file system (`statvfs`: the blocks available to an
//! unprivileged writer times the fragment size), or the [`Limits`] a user
//! states in place of them ([`Limited`]).

use std::path::Path;

use crate::sweep::resources::Machine;

/// The machine this process runs on.
#[derive(Clone, Copy, Debug, Default)]
pub struct ThisMachine;

impl Machine for ThisMachine {
    fn available_memory_bytes(&self) -> Option<u64> {
        let text = std::fs::read_to_string("/proc/meminfo").ok()?;
        let kb: u64 = text
            .lines()
            .find(|l| l.starts_with("MemAvailable:"))?
            .split_whitespace()
            .nth(1)?
            .parse()
            .ok()?;
        Some(kb * 1024)
    }

    #[cfg(unix)]
    fn free_disk_bytes(&self, dir: &Path) -> Option<u64> {
        use std::os::unix::ffi::OsStrExt;
        let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
        let mut stats = std::mem::MaybeUninit::<libc::statvfs>::uninit();
        // SAFETY: `path` is a NUL-terminated string that outlives the call,
        // and `stats` points to writable memory of the struct's size; the
        // struct is read only when the call reports success.
        let stats = unsafe {
            if libc::statvfs(path.as_ptr(), stats.as_mut_ptr()) != 0 {
                return None;
            }
            stats.assume_init()
        };
        #[allow(clippy::unnecessary_cast)]
        let (available, fragment) = (stats.f_bavail as u64, stats.f_frsize as u64);
        available.checked_mul(fragment)
    }

    #[cfg(not(unix))]
    fn free_disk_bytes(&self, _dir: &Path) -> Option<u64> {
        None
    }
}

/// Limits a user states in place of what the machine reports (`--max-memory`,
/// `--max-disk`): above it at their own risk (a machine that swaps, a file
/// system whose free space `statvfs` misreports), or below it to leave room
/// for other work.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Limits {
    /// Bytes of memory the run may take, in place of `MemAvailable`.
    pub memory_bytes: Option<u64>,
    /// Bytes the record may take on its file system, in place of its free
    /// space.
    pub disk_bytes: Option<u64>,
}

/// `machine` with the figures `limits` states in place of its own.
#[derive(Clone, Copy, Debug)]
pub struct Limited<M> {
    pub machine: M,
    pub limits: Limits,
}

impl<M: Machine> Limited<M> {
    pub fn new(machine: M, limits: Limits) -> Limited<M> {
        Limited { machine, limits }
    }
}

impl<M: Machine> Machine for Limited<M> {
    fn available_memory_bytes(&self) -> Option<u64> {
        self.limits
            .memory_bytes
            .or_else(|| self.machine.available_memory_bytes())
    }

    fn free_disk_bytes(&self, dir: &Path) -> Option<u64> {
        self.limits
            .disk_bytes
            .or_else(|| self.machine.free_disk_bytes(dir))
    }

    fn memory_stated_by(&self) -> Option<&str> {
        match self.limits.memory_bytes {
            Some(_) => Some("--max-memory"),
            None => self.machine.memory_stated_by(),
        }
    }

    fn disk_stated_by(&self) -> Option<&str> {
        match self.limits.disk_bytes {
            Some(_) => Some("--max-disk"),
            None => self.machine.disk_stated_by(),
        }
    }
}
