//! What a sweep will take before it starts: bytes of record on disk and bytes
//! of host memory held until the run ends, against what the machine has, so
//! that a sweep too large is refused before any work (exit 2, with the
//! estimate and the way out).

use std::path::Path;

use super::pipeline::Sweep;
use crate::model::InvalidParameter;

/// The estimate of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Estimate {
    /// Bytes of MCAP record (0 without a file).
    pub record_bytes: u64,
    /// Host bytes of the per-member summaries held until the run ends.
    pub memory_bytes: u64,
}

/// Bytes of the MCAP record per member (messages with their record and index
/// overhead, about 40 bytes each): the summary, the Poincaré points and, along
/// one axis, the bifurcation points and the spectrum.
fn record_bytes_per_member(sweep: &Sweep) -> u64 {
    let plan = &sweep.plan;
    let k = plan.poincare_k as u64;
    let bins = if plan.series_per_cycle > 0 {
        (sweep.base.analysis.spectrum_max_order * plan.recorded_cycles as f64) as u64 + 1
    } else {
        0
    };
    let mut bytes = 450 + (16 * k + 80);
    if sweep.one_axis().is_some() {
        bytes += k * 80 + 4 * bins + 100;
    }
    bytes
}

/// Host bytes the run holds per member until it ends: the map values, the
/// along-axis summary and, with plots along one axis, the plotted points and
/// spectrum.
fn memory_bytes_per_member(sweep: &Sweep, plot: bool) -> u64 {
    let plan = &sweep.plan;
    let bins = (sweep.base.analysis.spectrum_max_order * plan.recorded_cycles as f64) as u64 + 1;
    let mut bytes = 6 * 8 + 8;
    if sweep.one_axis().is_some() {
        bytes += 48;
        if plot {
            bytes += 8 * plan.poincare_k as u64 + 4 * bins + 96;
        }
    }
    bytes
}

/// Free bytes on the file system of `dir` (`df -Pk`), if it can be told.
fn free_disk_bytes(dir: &Path) -> Option<u64> {
    let output = std::process::Command::new("df")
        .arg("-Pk")
        .arg(dir)
        .output()
        .ok()?;
    let text = String::from_utf8(output.stdout).ok()?;
    let kb: u64 = text
        .lines()
        .nth(1)?
        .split_whitespace()
        .nth(3)?
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// Available memory (MemAvailable in /proc/meminfo), if it can be told.
fn available_memory_bytes() -> Option<u64> {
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

/// Bytes as MB or GB, for messages.
pub fn gigabytes(bytes: u64) -> String {
    if bytes >= 1_000_000_000 {
        format!("{:.2} GB", bytes as f64 / 1e9)
    } else {
        format!("{:.1} MB", bytes as f64 / 1e6)
    }
}

/// The estimate of `sweep` (recording to `out`, plotting with `plot`), or
/// the refusal when it would not fit in the available memory or on the disk
/// of `out`.
pub fn check_resources(
    sweep: &Sweep,
    plot: bool,
    out: Option<&Path>,
) -> Result<Estimate, InvalidParameter> {
    let members = sweep.selection.len();
    let memory = members * memory_bytes_per_member(sweep, plot);
    if let Some(available) = available_memory_bytes() {
        if memory > available {
            return Err(InvalidParameter::refused(
                "grid size",
                format!("{members} members"),
                format!(
                    "the run would hold about {} in memory{}, and {} is available; split it with --shard K/N",
                    gigabytes(memory),
                    if plot && sweep.one_axis().is_some() {
                        " (with --plot: drop it, or split the sweep)"
                    } else {
                        ""
                    },
                    gigabytes(available)
                ),
            ));
        }
    }
    let Some(path) = out else {
        return Ok(Estimate {
            record_bytes: 0,
            memory_bytes: memory,
        });
    };
    let record = members * record_bytes_per_member(sweep);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if let Some(free) = free_disk_bytes(&dir) {
        if record > free {
            return Err(InvalidParameter::refused(
                "--out",
                path.display(),
                format!(
                    "the record of {members} members needs about {}, and {} has {} free",
                    gigabytes(record),
                    dir.display(),
                    gigabytes(free)
                ),
            ));
        }
    }
    Ok(Estimate {
        record_bytes: record,
        memory_bytes: memory,
    })
}
