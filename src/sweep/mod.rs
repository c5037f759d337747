//! Sweep orchestration: the grid of members, chunks that fit the backend, and
//! the records streamed out chunk by chunk. Knows nothing of wgpu or files: a
//! [`Backend`] integrates a chunk, a sink takes the records.

pub mod along;
pub mod attractors;
pub mod check;
pub mod grid;
pub mod keys;
pub mod maps;
pub mod orbits;
pub mod pipeline;
pub mod points;
pub mod records;
pub mod resources;
pub mod starts;
pub mod study;

pub use grid::{member_config, parse_axis, Axis, Grid, MemberSpec, SweepAxis};
pub use pipeline::{Analysed, Outcome, Sink, Sweep, SweepError, SweepOptions, SweepTable, Tally};
pub use records::{MemberAnalysis, MemberRecord, RawAccumulator};
pub use starts::{Branches, Start, Starts};

use crate::analysis::lyapunov::ShadowPlan;
use crate::model::Config;

/// How every member of a sweep is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunPlan {
    pub transient_cycles: u32,
    pub recorded_cycles: u32,
    pub steps_per_cycle: u32,
    /// Poincaré points kept per member (the last K).
    pub poincare_k: u32,
    /// Mesh cycles per GPU dispatch (bounds the length of one dispatch).
    pub dispatch_cycles: u32,
    /// The Lyapunov shadow (`--lyapunov`), if any.
    pub lyapunov: Option<ShadowPlan>,
    /// Samples per mesh period of the decimated DTE series kept for spectra
    /// (block means); 0 keeps none.
    pub series_per_cycle: u32,
}

impl RunPlan {
    pub fn new(config: &Config, poincare_k: u32, dispatch_cycles: u32) -> RunPlan {
        RunPlan {
            transient_cycles: config.run.transient_cycles,
            recorded_cycles: config.run.recorded_cycles,
            steps_per_cycle: config.run.steps_per_cycle,
            poincare_k,
            dispatch_cycles: dispatch_cycles.max(1),
            lyapunov: None,
            series_per_cycle: 0,
        }
    }

    /// With the Lyapunov shadow of `config.analysis`.
    pub fn with_lyapunov(mut self, config: &Config, on: bool) -> RunPlan {
        self.lyapunov = on.then(|| ShadowPlan::new(config));
        self
    }

    /// With the decimated DTE series of `config.analysis`: the largest divisor
    /// of the steps per cycle not above `spectrum_samples_per_cycle` samples
    /// per cycle (16 of 128 by default), so blocks never straddle a cycle.
    pub fn with_series(mut self, config: &Config, on: bool) -> RunPlan {
        let wanted = config
            .analysis
            .spectrum_samples_per_cycle
            .min(self.steps_per_cycle);
        self.series_per_cycle = if on {
            (1..=wanted)
                .rev()
                .find(|d| self.steps_per_cycle.is_multiple_of(*d))
                .unwrap_or(1)
        } else {
            0
        };
        self
    }

    /// Steps averaged into one series sample (0 without a series).
    pub fn series_decimation(&self) -> u32 {
        self.steps_per_cycle
            .checked_div(self.series_per_cycle)
            .unwrap_or(0)
    }

    /// Samples of the decimated series of one member.
    pub fn series_len(&self) -> usize {
        self.series_per_cycle as usize * self.recorded_cycles as usize
    }

    pub fn total_cycles(&self) -> u64 {
        self.transient_cycles as u64 + self.recorded_cycles as u64
    }

    /// RK4 steps of one member.
    pub fn member_steps(&self) -> u64 {
        self.total_cycles() * self.steps_per_cycle as u64
    }
}

/// One member to integrate: where it sits in the grid, its configuration and
/// its initial state.
#[derive(Clone, Debug)]
pub struct MemberJob {
    pub spec: MemberSpec,
    pub config: Config,
    pub start: Start,
}

/// What ran a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct BackendInfo {
    /// "cpu" or "gpu".
    pub backend: String,
    /// Adapter name and driver, or a description of the CPU.
    pub adapter: String,
    /// "f64" or "f32".
    pub precision: String,
}

/// A backend failed in a way that is not the input's fault, or was stopped.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    #[error("GPU: {0}")]
    Device(String),
    /// The device cannot hold what a chunk needs: an error, not a fault to
    /// move to the CPU for (the CPU would need the same in host memory).
    #[error("GPU: {0}; lower --cycles or --chunk")]
    OutOfMemory(String),
    #[error("{0}")]
    Unsupported(String),
    /// The run's [`StopToken`] was requested (Ctrl-C, SIGTERM): the chunk was
    /// dropped.
    #[error("interrupted")]
    Stopped,
    /// The stop was requested while the chunk ran: these of its members had
    /// finished (in chunk order), the others were dropped.
    #[error("interrupted")]
    StoppedAfter(Vec<MemberRecord>),
}

/// A request to stop one run, shared between whoever may ask (a signal
/// handler, a Python poll) and the run that looks at it: the pipeline between
/// chunks, the backends between lane units and dispatches. Each job has its
/// own, so two runs in one process stop separately; the library holds no
/// process-wide flag.
#[derive(Clone, Debug, Default)]
pub struct StopToken(std::sync::Arc<std::sync::atomic::AtomicBool>);

/// Two tokens are equal when they are one token (clones of it).
impl PartialEq for StopToken {
    fn eq(&self, other: &StopToken) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for StopToken {}

impl StopToken {
    /// A token no one has asked to stop yet.
    pub fn new() -> StopToken {
        StopToken::default()
    }

    /// Asks the run to drop the chunk in flight and end
    /// ([`Outcome::Interrupted`]).
    pub fn request(&self) {
        self.0.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    pub fn is_requested(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::SeqCst)
    }
}

/// Integrates chunks of members. Records come back in the order of `jobs`.
pub trait Backend {
    fn info(&self) -> BackendInfo;
    /// Largest chunk this backend takes for `plan`.
    fn max_chunk_members(&self, plan: &RunPlan) -> usize;
    /// Host bytes of the stage tables (`integrate::StageTable`: 2N+1 stage
    /// phases, N steps per cycle) the backend holds at once while it
    /// integrates a chunk of `members` members with `tables` distinct tables
    /// among them, for the memory estimate (`resources::InFlight`); none
    /// unless a backend says.
    fn stage_table_bytes(&self, plan: &RunPlan, members: u64, tables: u64) -> u64 {
        let _ = (plan, members, tables);
        0
    }
    /// `progress` is called with member-steps done since its last call.
    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError>;
    /// [`Backend::integrate`], ending with [`BackendError::Stopped`] once
    /// `stop` is requested (a backend that can look at it between its units
    /// of work overrides this; the default looks only before it starts).
    fn integrate_until(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
        stop: &StopToken,
    ) -> Result<Vec<MemberRecord>, BackendError> {
        if stop.is_requested() {
            return Err(BackendError::Stopped);
        }
        self.integrate(jobs, plan, progress)
    }
    /// Notices since the last call (e.g. a device fault and the fall-back to
    /// the CPU), for the run's log.
    fn take_notices(&mut self) -> Vec<String> {
        Vec::new()
    }
}

/// Jobs for members `range` of `grid`.
pub fn jobs(grid: &Grid, base: &Config, range: std::ops::Range<u64>) -> Vec<MemberJob> {
    jobs_for(grid, base, range)
}

/// Jobs for the members `indices` of `grid`, in that order.
pub fn jobs_for(
    grid: &Grid,
    base: &Config,
    indices: impl IntoIterator<Item = u64>,
) -> Vec<MemberJob> {
    indices
        .into_iter()
        .map(|index| grid.job(base, index))
        .collect()
}

/// Runs the whole grid in chunks of at most `chunk_limit` members (and what the
/// backend takes), handing each raw record (no host analyses) to `sink` as its
/// chunk completes: the loop of [`pipeline::Sweep::run`], for callers that
/// want the bare records (benches, tests).
pub fn run_sweep<E: From<BackendError>>(
    grid: &Grid,
    base: &Config,
    plan: &RunPlan,
    backend: &mut dyn Backend,
    chunk_limit: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
    mut sink: impl FnMut(MemberRecord) -> Result<(), E>,
) -> Result<(), E> {
    let all = Selection::Range(0..grid.len());
    let chunks = Chunks::new(grid, base, plan, &all, backend, chunk_limit);
    for jobs in chunks {
        for record in backend.integrate(&jobs, plan, progress)? {
            sink(record)?;
        }
    }
    Ok(())
}

/// The jobs of `selection`, chunk by chunk, each at most what the backend
/// takes for the plan and `chunk_limit`.
pub struct Chunks<'a> {
    grid: &'a Grid,
    base: &'a Config,
    selection: &'a Selection,
    chunk: u64,
    start: u64,
}

impl<'a> Chunks<'a> {
    pub fn new(
        grid: &'a Grid,
        base: &'a Config,
        plan: &RunPlan,
        selection: &'a Selection,
        backend: &dyn Backend,
        chunk_limit: Option<usize>,
    ) -> Chunks<'a> {
        let chunk = backend
            .max_chunk_members(plan)
            .min(chunk_limit.unwrap_or(usize::MAX))
            .max(1) as u64;
        Chunks {
            grid,
            base,
            selection,
            chunk,
            start: 0,
        }
    }
}

impl Iterator for Chunks<'_> {
    type Item = Vec<MemberJob>;

    fn next(&mut self) -> Option<Vec<MemberJob>> {
        if self.start >= self.selection.len() {
            return None;
        }
        let end = (self.start + self.chunk).min(self.selection.len());
        let jobs = jobs_for(self.grid, self.base, self.selection.slice(self.start, end));
        self.start = end;
        Some(jobs)
    }
}

/// Which members of a grid a run integrates.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// A contiguous block of indices (the whole grid, or a shard).
    Range(std::ops::Range<u64>),
    /// Sorted indices (what a resumed sweep still lacks).
    Indices(Vec<u64>),
}

impl Selection {
    pub fn len(&self) -> u64 {
        match self {
            Selection::Range(r) => r.end - r.start,
            Selection::Indices(v) => v.len() as u64,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Members `from..to` of the selection (positions, not indices).
    fn slice(&self, from: u64, to: u64) -> Vec<u64> {
        match self {
            Selection::Range(r) => (r.start + from..r.start + to).collect(),
            Selection::Indices(v) => v[from as usize..to as usize].to_vec(),
        }
    }
}

/// Shard `k` of `n` (0-based): the k-th of n contiguous, near-equal blocks of
/// the grid's indices; the n shards are disjoint and cover the grid.
pub fn shard_range(members: u64, k: u64, n: u64) -> std::ops::Range<u64> {
    let bound = |i: u64| ((members as u128 * i as u128) / n as u128) as u64;
    bound(k)..bound(k + 1)
}
