//! What a run will take before it starts: bytes of record on disk and bytes
//! of host memory, against what the machine has, so that a run too large is
//! refused before any work (exit 2, naming the parameter, with the estimate
//! and the way out). For a sweep ([`check_resources`]): the members' summaries
//! held until the end, and for the chunk in flight each member's DTE series
//! and Poincaré ring, the backend's stage tables (2N+1 stage phases each, N
//! steps per cycle: [`crate::sweep::Backend::stage_table_bytes`]) and the
//! samples of W_D for its Ra correction (`surface.wm_ra_samples`); for a
//! single run ([`check_simulation_resources`]): every recorded step and the
//! W_D samples; for a merge ([`check_merge_resources`]): its inputs, read
//! whole. What the machine has comes from a [`Machine`] the caller passes
//! (the job layer measures this one, or takes the limits its user states
//! instead: `job::machine`); this layer probes nothing.
//!
//! Measured (peak RSS, `/usr/bin/time -v`, MB of 10^6 bytes, release
//! build, 2 threads; above the same run at the defaults, 10.5 MB): `sweep
//! --backend cpu --speed 2000:9000:1000 --cycles 2 --transient 0 --check 0
//! --steps-per-cycle 65536` 110.2 MB, 99.7 above (estimated: 109.1 MB of
//! stage tables, two units of four members in lanes at 416 bytes a stage
//! phase; on one thread 54.5 above, 54.5 estimated); the same with
//! `surface.wm_ra_samples = 16777216` at 128 steps 144.1 MB, 133.6 above
//! (estimated: 134.2 MB, one set of samples of 8 bytes each), `simulate`
//! 131.9 above. On lavapipe: `docs/RELIABILITY.md`, `GpuContext::stage_table_bytes`.

use std::path::Path;

use super::keys::Key;
use super::pipeline::Sweep;
use super::Grid;
use crate::model::backlash::WmScaling;
use crate::model::InvalidParameter;

/// What the machine has, as its caller measures it.
pub trait Machine {
    /// Memory available to a new allocation, bytes; None when unknown.
    fn available_memory_bytes(&self) -> Option<u64>;
    /// Free bytes for an unprivileged writer on the file system of `dir`;
    /// None when unknown.
    fn free_disk_bytes(&self, dir: &Path) -> Option<u64>;
    /// The option that stated the memory figure in place of the machine's
    /// (`--max-memory`), if one did.
    fn memory_stated_by(&self) -> Option<&str> {
        None
    }
    /// The option that stated the disk figure in place of the machine's
    /// (`--max-disk`), if one did.
    fn disk_stated_by(&self) -> Option<&str> {
        None
    }
}

/// The memory figure of a refusal and the way past it: what the machine
/// has, or what the user's limit allows.
fn memory_limit_text(machine: &dyn Machine, available: u64) -> (String, String) {
    match machine.memory_stated_by() {
        Some(option) => (
            format!("{option} allows {}", gigabytes(available)),
            format!("raise {option}"),
        ),
        None => (
            format!("{} is available", gigabytes(available)),
            "state a larger limit with --max-memory SIZE (at your own risk)".to_string(),
        ),
    }
}

/// The estimate of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Estimate {
    /// Bytes of MCAP record (0 without a file).
    pub record_bytes: u64,
    /// Host bytes held at the peak: the per-member summaries held until the
    /// run ends and the chunk in flight.
    pub memory_bytes: u64,
}

/// What the backend holds at once for the chunk in flight.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InFlight {
    /// Members integrated at once (the backend's chunk).
    pub members: u64,
    /// Distinct stage tables among them (at most `members`:
    /// [`stage_tables_at_most`]).
    pub tables: u64,
    /// Host bytes of the stage tables the backend holds at once for them
    /// ([`crate::sweep::Backend::stage_table_bytes`]).
    pub table_bytes: u64,
}

/// Whether members that differ in `key` alone may have different stage
/// tables (the excitation at each stage phase: the mesh stiffness and STE
/// over the contact ratio, and the WM heights): the gears' geometry, the
/// mesh stiffness and STE, the surface. The speed, the loads, the bearings,
/// the damping, friction and the start leave the table as it is (checked
/// against the GPU's table key in tests/resources.rs).
pub fn shapes_stage_table(key: &Key) -> bool {
    key.name.starts_with("surface.")
        || matches!(
            key.name,
            "gear.teeth_1"
                | "gear.teeth_2"
                | "gear.module_mm"
                | "gear.pressure_angle_deg"
                | "gear.addendum_coefficient"
                | "mesh.stiffness_mean_n_per_m"
                | "mesh.stiffness_wave"
                | "mesh.stiffness_amplitude"
                | "mesh.ste_amplitude_um"
        )
}

/// The distinct stage tables `grid` can have at most: the product of the
/// lengths of its axes that shape one (1 when none does; the models, starts
/// and branches share tables). A chunk of `members` holds at most the
/// smaller of the two.
pub fn stage_tables_at_most(grid: &Grid) -> u64 {
    grid.axes
        .iter()
        .filter(|axis| shapes_stage_table(axis.key))
        .fold(1u64, |product, axis| {
            product.saturating_mul(axis.len() as u64)
        })
}

/// Host bytes of the samples of W_D its Ra correction holds (`wm_ra_samples`
/// f64s, the largest of an axis of them): one set at a time, since Ra(W_D)
/// is memoised and the backends derive their members' constants one after
/// another; none when the heights are not normalised to Ra.
pub fn wm_sample_bytes(sweep: &Sweep) -> u64 {
    let surface = &sweep.base.surface;
    let axis = |name: &str| sweep.grid.axes.iter().find(|a| a.key.name == name);
    let normalised =
        surface.wm_scaling != WmScaling::Unnormalised || axis("surface.wm_scaling").is_some();
    let samples = axis("surface.wm_ra_samples")
        .and_then(|a| a.values.iter().copied().reduce(f64::max))
        .map_or(surface.wm_ra_samples as u64, |v| v as u64);
    if normalised {
        samples.saturating_mul(8)
    } else {
        0
    }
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

/// Bytes as GB, MB, kB or bytes, for messages.
pub fn gigabytes(bytes: u64) -> String {
    if bytes >= 1_000_000_000 {
        format!("{:.2} GB", bytes as f64 / 1e9)
    } else if bytes >= 1_000_000 {
        format!("{:.1} MB", bytes as f64 / 1e6)
    } else if bytes >= 1_000 {
        format!("{:.1} kB", bytes as f64 / 1e3)
    } else {
        format!("{bytes} bytes")
    }
}

/// The estimate of `sweep` (recording to `out`, plotting with `plot`), or
/// the refusal when it would not fit in the available memory or on the disk
/// of `out`. `file_members`: the members the record and the maps hold at the
/// end (with `--resume`, those kept as well as those run: the new file is
/// written whole beside the old one); `chunk`: what the backend holds at
/// once for the chunk in flight.
pub fn check_resources(
    sweep: &Sweep,
    plot: bool,
    out: Option<&Path>,
    file_members: u64,
    chunk: InFlight,
    machine: &dyn Machine,
) -> Result<Estimate, InvalidParameter> {
    let members = file_members;
    let in_flight = chunk_bytes(sweep, chunk);
    let held = members.saturating_mul(memory_bytes_per_member(sweep, plot));
    let memory = held.saturating_add(in_flight.total());
    if let Some(available) = machine.available_memory_bytes() {
        if in_flight.total() > available {
            return Err(refuse_chunk(sweep, chunk, in_flight, machine, available));
        }
        if memory > available {
            let (have, raise) = memory_limit_text(machine, available);
            return Err(InvalidParameter::refused(
                "grid size",
                format!("{members} members"),
                format!(
                    "the run would hold about {} in memory{}, and {have}; split it with --shard K/N, or {raise}",
                    gigabytes(memory),
                    if plot && sweep.one_axis().is_some() {
                        " (with --plot: drop it, or split the sweep)"
                    } else {
                        ""
                    },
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

/// Host bytes of the chunk in flight, by what holds them.
#[derive(Clone, Copy, Debug)]
struct ChunkBytes {
    /// Each member's DTE series, Poincaré ring and record.
    member: u64,
    members: u64,
    tables: u64,
    wm_samples: u64,
}

impl ChunkBytes {
    fn total(self) -> u64 {
        self.members
            .saturating_add(self.tables)
            .saturating_add(self.wm_samples)
    }
}

fn chunk_bytes(sweep: &Sweep, chunk: InFlight) -> ChunkBytes {
    let member = working_bytes_per_member(sweep);
    ChunkBytes {
        member,
        members: chunk.members.saturating_mul(member),
        tables: chunk.table_bytes,
        wm_samples: wm_sample_bytes(sweep),
    }
}

/// The refusal of a chunk that does not fit, naming what holds the most of
/// it: the members' series (`--cycles`), the stage tables
/// (`--steps-per-cycle`) or the W_D samples (`surface.wm_ra_samples`).
fn refuse_chunk(
    sweep: &Sweep,
    chunk: InFlight,
    bytes: ChunkBytes,
    machine: &dyn Machine,
    available: u64,
) -> InvalidParameter {
    let plan = &sweep.plan;
    let (have, raise) = memory_limit_text(machine, available);
    let chunk_flag = if chunk.members > 1 { " or --chunk" } else { "" };
    let held = format!(
        "the chunk in flight holds about {}: {} members × {} (a DTE series of {} samples, {} Poincaré points), {} of stage tables ({} distinct, of {} stage phases each), {} of W_D samples; and {have}",
        gigabytes(bytes.total()),
        chunk.members,
        gigabytes(bytes.member),
        plan.series_len(),
        plan.poincare_k,
        gigabytes(bytes.tables),
        chunk.tables,
        2 * plan.steps_per_cycle as u64 + 1,
        gigabytes(bytes.wm_samples),
    );
    if bytes.tables >= bytes.members && bytes.tables >= bytes.wm_samples {
        InvalidParameter::refused(
            "--steps-per-cycle",
            plan.steps_per_cycle,
            format!("{held}; lower --steps-per-cycle{chunk_flag}, or {raise}"),
        )
    } else if bytes.wm_samples >= bytes.members {
        InvalidParameter::refused(
            "surface.wm_ra_samples",
            sweep.base.surface.wm_ra_samples,
            format!("{held}; lower surface.wm_ra_samples, or {raise}"),
        )
    } else {
        InvalidParameter::refused(
            "--cycles",
            plan.recorded_cycles,
            format!("{held}; lower --cycles{chunk_flag}, or {raise}"),
        )
    }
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
    let Some(free) = machine.free_disk_bytes(&dir) else {
        return Ok(());
    };
    if bytes <= free {
        return Ok(());
    }
    let (have, raise) = match machine.disk_stated_by() {
        Some(option) => (
            format!("{option} allows {}", gigabytes(free)),
            format!("raise {option}"),
        ),
        None => (
            format!("{} has {} free", dir.display(), gigabytes(free)),
            "state the space with --max-disk SIZE (at your own risk)".to_string(),
        ),
    };
    Err(InvalidParameter::refused(
        flag,
        path.display(),
        format!(
            "{} needs about {}, and {have}; free space, or {raise}",
            what(),
            gigabytes(bytes)
        ),
    ))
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
    let recorded = steps.saturating_mul(SIMULATION_MEMORY_BYTES_PER_STEP);
    let wm_samples = if config.surface.wm_scaling == WmScaling::Unnormalised {
        0
    } else {
        8 * config.surface.wm_ra_samples as u64
    };
    let memory = recorded.saturating_add(wm_samples);
    let cycles_for =
        |bytes: u64, per_step: u64| bytes / per_step / (run.steps_per_cycle as u64).max(1);
    if let Some(available) = machine.available_memory_bytes() {
        if memory > available {
            let (have, raise) = memory_limit_text(machine, available);
            let held = format!(
                "a run keeps every recorded step ({} steps × {} bytes = {}) and {} of W_D samples, and {have}",
                steps,
                SIMULATION_MEMORY_BYTES_PER_STEP,
                gigabytes(recorded),
                gigabytes(wm_samples),
            );
            return Err(if wm_samples > recorded {
                InvalidParameter::refused(
                    "surface.wm_ra_samples",
                    config.surface.wm_ra_samples,
                    format!("{held}; lower surface.wm_ra_samples, or {raise}"),
                )
            } else {
                InvalidParameter::refused(
                    "--cycles",
                    run.recorded_cycles,
                    format!(
                        "{held}: at most about {} cycles at {} steps per cycle; lower --cycles, or {raise}",
                        cycles_for(available.saturating_sub(wm_samples), SIMULATION_MEMORY_BYTES_PER_STEP),
                        run.steps_per_cycle
                    ),
                )
            });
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
            return Err(InvalidParameter::refused("OUT", out.display(), {
                let (have, raise) = memory_limit_text(machine, available);
                format!(
                        "merging reads each input whole (the largest, with its copy, about {}), and {have}; {raise}",
                        gigabytes(memory)
                    )
            }));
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
