//! What a run will take before it starts: bytes of record on disk and bytes
//! of host memory, against what the machine has, so that a run too large is
//! refused before any work (exit 2, naming the parameter, with the estimate
//! and the way out). For a sweep ([`check_resources`]): the members' summaries
//! held until the end, and each member in flight's DTE series and Poincaré
//! ring; for a single run ([`check_simulation_resources`]): every recorded
//! step; for a merge ([`check_merge_resources`]): its inputs, read whole.
//! What the machine has comes from a [`Machine`] the caller passes (the job
//! layer measures this one: `job::machine`); this layer probes nothing.

use std::path::Path;

use super::pipeline::Sweep;
use crate::model::InvalidParameter;

/// What the machine has, as its caller measures it.
pub trait Machine {
    /// Memory available to a new allocation, bytes; None when unknown.
    fn available_memory_bytes(&self) -> Option<u64>;
    /// Free bytes for an unprivileged writer on the file system of `dir`;
    /// None when unknown.
    fn free_disk_bytes(&self, dir: &Path) -> Option<u64>;
}

/// The estimate of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Estimate {
    /// Bytes of MCAP record (0 without a file).
    pub record_bytes: u64,
    /// Host bytes held at the peak: the per-member summaries held until the
    /// run ends and the members in flight.
    pub memory_bytes: u64,
}

/// Host bytes a member holds while its chunk is integrated and analysed: its
/// decimated DTE series (f64 on the CPU; f32 on the device, read back and
/// widened on the GPU) with the spectrum's complex working copy, 32 bytes a
/// sample; its Poincaré ring and record, 32 bytes a point; and the record's
/// fixed part.
fn working_bytes_per_member(sweep: &Sweep) -> u64 {
    let plan = &sweep.plan;
    (plan.series_len() as u64)
        .saturating_mul(32)
        .saturating_add(32 * plan.poincare_k as u64)
        .saturating_add(1024)
}

/// Bytes of the MCAP record per member (messages with their record and index
/// overhead, about 40 bytes each): the summary, the Poincaré points and, along
/// one axis, the bifurcation points and the spectrum.
fn record_bytes_per_member(sweep: &Sweep) -> u64 {
    let plan = &sweep.plan;
    // One Poincaré point per recorded cycle, the last `poincare_k` kept.
    let k = plan.poincare_k.min(plan.recorded_cycles) as u64;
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
            bytes += 8 * plan.poincare_k.min(plan.recorded_cycles) as u64 + 4 * bins + 96;
        }
    }
    bytes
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
/// of `out`. `file_members`: the members the record and the maps hold at the
/// end (with `--resume`, those kept as well as those run: the new file is
/// written whole beside the old one); `chunk_members`: the members in flight
/// at once (the backend's chunk).
pub fn check_resources(
    sweep: &Sweep,
    plot: bool,
    out: Option<&Path>,
    file_members: u64,
    chunk_members: u64,
    machine: &dyn Machine,
) -> Result<Estimate, InvalidParameter> {
    let members = file_members;
    let working = working_bytes_per_member(sweep);
    let in_flight = chunk_members.saturating_mul(working);
    let held = members.saturating_mul(memory_bytes_per_member(sweep, plot));
    let memory = held.saturating_add(in_flight);
    if let Some(available) = machine.available_memory_bytes() {
        if in_flight > available {
            let plan = &sweep.plan;
            return Err(InvalidParameter::refused(
                "--cycles",
                plan.recorded_cycles,
                format!(
                    "each member in flight holds about {} (a DTE series of {} samples, {} Poincaré points), {} for the {chunk_members} members of a chunk, and {} is available; lower --cycles{}",
                    gigabytes(working),
                    plan.series_len(),
                    plan.poincare_k,
                    gigabytes(in_flight),
                    gigabytes(available),
                    if chunk_members > 1 { " or --chunk" } else { "" }
                ),
            ));
        }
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
    let record = members.saturating_mul(record_bytes_per_member(sweep));
    check_disk(machine, "--out", path, record, || {
        format!("the record of {members} members")
    })?;
    Ok(Estimate {
        record_bytes: record,
        memory_bytes: memory,
    })
}

/// Refuses `bytes` of record at `path` (naming `flag`) when its file system
/// has less free.
fn check_disk(
    machine: &dyn Machine,
    flag: &str,
    path: &Path,
    bytes: u64,
    what: impl Fn() -> String,
) -> Result<(), InvalidParameter> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    match machine.free_disk_bytes(&dir) {
        Some(free) if bytes > free => Err(InvalidParameter::refused(
            flag,
            path.display(),
            format!(
                "{} needs about {}, and {} has {} free",
                what(),
                gigabytes(bytes),
                dir.display(),
                gigabytes(free)
            ),
        )),
        _ => Ok(()),
    }
}

/// Host bytes of one recorded step of a single run: its `Record` (192 bytes)
/// and the analyses' copies; 240 bytes a step measured (peak RSS of
/// `simulate --cycles 1200` against `--cycles 4800`).
pub const SIMULATION_MEMORY_BYTES_PER_STEP: u64 = 256;

/// Bytes of MCAP record of one recorded step of a single run (`/gear/state`,
/// zstd-compressed): 251 measured (`simulate --cycles 1200 --out`).
pub const SIMULATION_RECORD_BYTES_PER_STEP: u64 = 260;

/// The estimate of a single run of `config` (recording to `out`), or the
/// refusal, naming `--cycles`, when its recorded steps would not fit in the
/// available memory or on the disk of `out`.
pub fn check_simulation_resources(
    config: &crate::model::Config,
    out: Option<&Path>,
    machine: &dyn Machine,
) -> Result<Estimate, InvalidParameter> {
    let run = &config.run;
    let steps = (run.recorded_cycles as u64).saturating_mul(run.steps_per_cycle as u64);
    let memory = steps.saturating_mul(SIMULATION_MEMORY_BYTES_PER_STEP);
    let cycles_for =
        |bytes: u64, per_step: u64| bytes / per_step / (run.steps_per_cycle as u64).max(1);
    if let Some(available) = machine.available_memory_bytes() {
        if memory > available {
            return Err(InvalidParameter::refused(
                "--cycles",
                run.recorded_cycles,
                format!(
                    "a run keeps every recorded step ({} steps × {} bytes = {}), and {} is available: at most about {} cycles at {} steps per cycle",
                    steps,
                    SIMULATION_MEMORY_BYTES_PER_STEP,
                    gigabytes(memory),
                    gigabytes(available),
                    cycles_for(available, SIMULATION_MEMORY_BYTES_PER_STEP),
                    run.steps_per_cycle
                ),
            ));
        }
    }
    let record = match out {
        Some(path) => {
            let record = steps.saturating_mul(SIMULATION_RECORD_BYTES_PER_STEP);
            // Named as `--out = PATH` (it said `--cycles = PATH`); the reason
            // says which flag makes the record smaller.
            check_disk(machine, "--out", path, record, || {
                format!(
                    "the record of {} cycles ({steps} steps; lower --cycles)",
                    run.recorded_cycles
                )
            })?;
            record
        }
        None => 0,
    };
    Ok(Estimate {
        record_bytes: record,
        memory_bytes: memory,
    })
}

/// The estimate of merging `inputs` (their sizes in bytes) into `out`: each
/// input is read whole (at most the largest at once) and the output is about
/// their sum; refused, naming the output, when it would not fit.
pub fn check_merge_resources(
    out: &Path,
    inputs: &[u64],
    machine: &dyn Machine,
) -> Result<Estimate, InvalidParameter> {
    let record = inputs.iter().fold(0u64, |sum, b| sum.saturating_add(*b));
    let memory = inputs.iter().copied().max().unwrap_or(0).saturating_mul(2);
    if let Some(available) = machine.available_memory_bytes() {
        if memory > available {
            return Err(InvalidParameter::refused(
                "OUT",
                out.display(),
                format!(
                    "merging reads each input whole (the largest, with its copy, about {}), and {} is available",
                    gigabytes(memory),
                    gigabytes(available)
                ),
            ));
        }
    }
    check_disk(machine, "OUT", out, record, || {
        format!("the merged record of {} files", inputs.len())
    })?;
    Ok(Estimate {
        record_bytes: record,
        memory_bytes: memory,
    })
}
