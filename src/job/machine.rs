//! What this machine has, for the resource estimates of `sweep::resources`:
//! the memory available (`MemAvailable` of `/proc/meminfo`, Linux) and the
//! free space of a file system (`statvfs`: the blocks available to an
//! unprivileged writer times the fragment size).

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
