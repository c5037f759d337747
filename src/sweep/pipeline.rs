//! The sweep as a library value: a [`Sweep`] (grid, base configuration, run
//! plan, which members) is run against a [`Backend`] into [`Sink`]s, chunk by
//! chunk. Every caller — the `sweep` and `paper` commands, a calibration, the
//! Python package, a test — builds a `Sweep` and chooses its sinks: the MCAP
//! recorder and the plots (in `output::sweep_run`), the map collector
//! ([`super::maps::MapCollector`]), the members kept for the reference check
//! ([`super::check::Kept`]), the class counts ([`Tally`]) or the in-memory
//! [`SweepTable`]. Knows nothing of wgpu or files.
//!
//! ```text
//! Sweep::new(grid, base, options) ─► sweep.run(backend, sinks, progress)
//!   per chunk: backend.integrate(jobs) ─► MemberRecord::analyse (once)
//!              ─► every sink's notice(..) for the backend's notices
//!              ─► every sink's accept(&[Analysed])
//! ```

use std::collections::{BTreeMap, HashMap};

use rayon::prelude::*;

use super::grid::{Grid, MemberSpec, SweepAxis};
use super::records::{MemberAnalysis, MemberRecord};
use super::starts::carried;
use super::{jobs_for, Backend, BackendError, BackendInfo, Chunks, MemberJob, RunPlan, Selection};
use crate::analysis::classify::ResponseClass;
use crate::model::rhs::STATE_DIM;
use crate::model::{Config, InvalidParameter, Variant};

/// Beyond this many members a sweep is a typing error.
pub const MAX_MEMBERS: u64 = 1_000_000_000;

/// What a run keeps per member and how it is cut into work, beyond the
/// configuration's `[run]` table (what `gearsweep sweep`'s flags add).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    /// Poincaré points kept per member (the last K).
    pub poincare_k: u32,
    /// Mesh cycles per GPU dispatch at most.
    pub dispatch_cycles: u32,
    /// Run the Lyapunov shadow of `config.analysis`.
    pub lyapunov: bool,
    /// Keep the decimated DTE series for spectra even when more than one axis
    /// is swept (a sweep along one axis always keeps it).
    pub spectrum: bool,
    /// Members per chunk at most (the backend's own limit applies too).
    pub chunk_limit: Option<usize>,
}

impl Default for SweepOptions {
    /// The `sweep` command's defaults: 100 Poincaré points, 100 cycles per
    /// dispatch, no shadow, series only along one axis, the backend's chunks.
    fn default() -> SweepOptions {
        SweepOptions {
            poincare_k: 100,
            dispatch_cycles: 100,
            lyapunov: false,
            spectrum: false,
            chunk_limit: None,
        }
    }
}

/// A sweep that stopped with an error (an interruption is not one: see
/// [`Outcome`]).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Backend(BackendError),
    /// A sink failed (e.g. the record could not be written: the file side's
    /// error, which this layer does not name; [`SweepError::sink_error`]
    /// gives it back).
    #[error(transparent)]
    Sink(Box<dyn std::error::Error + Send + Sync>),
}

impl SweepError {
    /// A sink's own error.
    pub fn sink(error: impl std::error::Error + Send + Sync + 'static) -> SweepError {
        SweepError::Sink(Box::new(error))
    }

    /// The sink's error, when it is an `E`.
    pub fn sink_error<E: std::error::Error + 'static>(&self) -> Option<&E> {
        match self {
            SweepError::Sink(error) => error.downcast_ref::<E>(),
            SweepError::Backend(_) => None,
        }
    }
}

impl From<BackendError> for SweepError {
    fn from(error: BackendError) -> SweepError {
        SweepError::Backend(error)
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every selected member was integrated and handed to the sinks.
    Complete,
    /// A stop was requested (the sweep's [`super::StopToken`]): the chunk in flight was
    /// dropped; the sinks hold every completed chunk.
    Interrupted,
}

/// One member's record with its host-side analyses, as the sinks receive it.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysed {
    pub record: MemberRecord,
    pub analysis: MemberAnalysis,
}

/// Receives the members of a sweep chunk by chunk, in the order of the
/// sweep's selection.
pub trait Sink {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError>;
    /// A backend notice (e.g. a device fault and the fall-back to the CPU),
    /// delivered before the chunk it concerns.
    fn notice(&mut self, _text: &str) -> Result<(), SweepError> {
        Ok(())
    }
    /// The backend that computed the chunk about to be accepted (after a
    /// device fault, the CPU that took over), delivered before each chunk.
    fn computed_on(&mut self, _info: &BackendInfo) -> Result<(), SweepError> {
        Ok(())
    }
}

/// A grid of members, the configuration they share and how each is integrated.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub grid: Grid,
    pub base: Config,
    pub plan: RunPlan,
    /// The members this run integrates (the whole grid, a shard, or what a
    /// resumed file lacks).
    pub selection: Selection,
    pub chunk_limit: Option<usize>,
    /// Looked at before each chunk and by the backend within it: a request
    /// ends the run with [`Outcome::Interrupted`] (a fresh token by default:
    /// give the run its caller's with [`Sweep::with_stop`]).
    pub stop: super::StopToken,
}

impl Sweep {
    /// The whole grid; a sweep along one axis (or of one member) keeps the DTE
    /// series for its spectra.
    pub fn new(
        grid: Grid,
        base: Config,
        options: &SweepOptions,
    ) -> Result<Sweep, InvalidParameter> {
        if grid.len() > MAX_MEMBERS {
            return Err(InvalidParameter::new(
                "grid size",
                format!("{} members", grid.len()),
                format!("at most {MAX_MEMBERS}"),
            ));
        }
        let along_one = grid.swept_axes().len() <= 1;
        let plan = RunPlan::new(&base, options.poincare_k, options.dispatch_cycles)
            .with_lyapunov(&base, options.lyapunov)
            .with_series(&base, along_one || options.spectrum);
        Ok(Sweep {
            selection: Selection::Range(0..grid.len()),
            grid,
            base,
            plan,
            chunk_limit: options.chunk_limit,
            stop: super::StopToken::new(),
        })
    }

    /// The whole grid with a plan of the caller's own (e.g. no DTE series
    /// along an axis whose spectra are not wanted).
    pub fn from_plan(grid: Grid, base: Config, plan: RunPlan) -> Result<Sweep, InvalidParameter> {
        let mut sweep = Sweep::new(grid, base, &SweepOptions::default())?;
        sweep.plan = plan;
        Ok(sweep)
    }

    /// This sweep for the members of `selection` only.
    pub fn with_selection(mut self, selection: Selection) -> Sweep {
        self.selection = selection;
        self
    }

    /// The run stops when `stop` is requested.
    pub fn with_stop(mut self, stop: super::StopToken) -> Sweep {
        self.stop = stop;
        self
    }

    /// The axis of a sweep along one axis; for a single parameter point its
    /// first axis, or speed; None over two or more axes.
    pub fn one_axis(&self) -> Option<SweepAxis> {
        match self.grid.swept_axes().as_slice() {
            [axis] => Some(*axis),
            [] if !self.grid.axes.is_empty() => Some(self.grid.axis(0)),
            [] => Some(SweepAxis::SPEED),
            _ => None,
        }
    }

    /// The swept axis of a sweep along exactly one axis (the record's time axis).
    pub fn time_axis(&self) -> Option<SweepAxis> {
        match self.grid.swept_axes().as_slice() {
            [axis] => Some(*axis),
            _ => None,
        }
    }

    /// RK4 steps of every selected member together.
    pub fn total_steps(&self) -> u64 {
        self.selection.len() * self.plan.member_steps()
    }

    /// Integrates the selected members in chunks of at most what `backend`
    /// and `chunk_limit` take, analyses each record once and hands every
    /// chunk to every sink; only one chunk is held at a time. `progress` is
    /// called with member-steps done.
    pub fn run(
        &self,
        backend: &mut dyn Backend,
        sinks: &mut [&mut dyn Sink],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Outcome, SweepError> {
        if let Some(slot) = self.grid.branches.slot() {
            return self.run_continuation(slot, backend, sinks, progress);
        }
        let chunks = Chunks::new(
            &self.grid,
            &self.base,
            &self.plan,
            &self.selection,
            backend,
            self.chunk_limit,
        );
        for jobs in chunks {
            if self.run_chunk(&jobs, backend, sinks, progress)?.is_none() {
                return Ok(Outcome::Interrupted);
            }
        }
        Ok(Outcome::Complete)
    }

    /// Continuation along the axis in `slot`: one step per value of the axis
    /// (both branches, every other axis, model and start of the step in one
    /// go, chunked as the backend takes them); from the second step on each
    /// member starts from its neighbour's final state ([`carried`]), or from
    /// its own start when the neighbour diverged. Runs the whole grid.
    fn run_continuation(
        &self,
        slot: usize,
        backend: &mut dyn Backend,
        sinks: &mut [&mut dyn Sink],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Outcome, SweepError> {
        let chunk = backend
            .max_chunk_members(&self.plan)
            .min(self.chunk_limit.unwrap_or(usize::MAX))
            .max(1);
        // Final states of the last step's members, with their configurations.
        let mut previous: HashMap<u64, ([f64; STATE_DIM], Config)> = HashMap::new();
        for step in 0..self.grid.axes[slot].len() {
            let indices = self.grid.continuation_step(slot, step);
            let mut finals = HashMap::with_capacity(indices.len());
            for block in indices.chunks(chunk) {
                let mut jobs = jobs_for(&self.grid, &self.base, block.iter().copied());
                for job in &mut jobs {
                    let from = self.grid.continued_from(slot, job.spec.index);
                    if let Some((state, config)) = from.and_then(|i| previous.get(&i)) {
                        job.start = carried(*state, config, &job.config);
                    }
                }
                let Some(records) = self.run_chunk(&jobs, backend, sinks, progress)? else {
                    return Ok(Outcome::Interrupted);
                };
                for (job, record) in jobs.into_iter().zip(records) {
                    if let Some(state) = record.final_state {
                        finals.insert(job.spec.index, (state, job.config));
                    }
                }
            }
            previous = finals;
        }
        Ok(Outcome::Complete)
    }

    /// Integrates `jobs`, passes the backend's notices on, analyses each
    /// record once and hands them to every sink; returns the records, or None
    /// when a stop was requested.
    fn run_chunk(
        &self,
        jobs: &[MemberJob],
        backend: &mut dyn Backend,
        sinks: &mut [&mut dyn Sink],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Option<Vec<MemberRecord>>, SweepError> {
        if self.stop.is_requested() {
            return Ok(None);
        }
        let integrated = backend.integrate_until(jobs, &self.plan, progress, &self.stop);
        for text in backend.take_notices() {
            for sink in sinks.iter_mut() {
                sink.notice(&text)?;
            }
        }
        let (records, stopped) = match integrated {
            Ok(records) => (records, false),
            Err(BackendError::Stopped) => return Ok(None),
            // The members that finished before the stop are kept.
            Err(BackendError::StoppedAfter(done)) => (done, true),
            Err(error) => return Err(error.into()),
        };
        let tolerance = self.base.run.poincare_tolerance;
        let limits = &self.base.analysis;
        let members: Vec<Analysed> = records
            .into_par_iter()
            .map(|record| Analysed {
                analysis: record.analyse(tolerance, limits),
                record,
            })
            .collect();
        let info = backend.info();
        for sink in sinks.iter_mut() {
            sink.computed_on(&info)?;
            sink.accept(&members)?;
        }
        if stopped {
            return Ok(None);
        }
        Ok(Some(members.into_iter().map(|m| m.record).collect()))
    }
}

/// Counts of a run: members per response class (every period-n under its
/// n), the members that diverged, and those whose Lyapunov shadow failed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    pub classes: BTreeMap<String, u64>,
    pub diverged: Vec<MemberSpec>,
    pub shadow_failed: u64,
}

impl Tally {
    /// Counts one member known only by its class (a member kept from a
    /// resumed file).
    pub fn add(
        &mut self,
        spec: MemberSpec,
        class: crate::analysis::classify::ResponseClass,
        diverged: bool,
        shadow_failed: bool,
    ) {
        *self.classes.entry(class.name()).or_default() += 1;
        if diverged {
            self.diverged.push(spec);
        } else if shadow_failed {
            self.shadow_failed += 1;
        }
    }
}

impl Sink for Tally {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for Analysed { record, analysis } in members {
            *self
                .classes
                .entry(analysis.metrics.class_label())
                .or_default() += 1;
            if record.diverged() {
                self.diverged.push(record.spec);
            } else if record.lyapunov_requested && record.lyapunov.is_none() {
                self.shadow_failed += 1;
            }
        }
        Ok(())
    }
}

/// A sweep's results in memory, one entry per member in the order they
/// arrived (grid order for a whole grid), as columns a caller reads as arrays.
/// Values a member does not have are NaN (the LLE without `lyapunov`, or of a
/// member whose shadow failed).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepTable {
    pub index: Vec<u64>,
    pub model: Vec<Variant>,
    pub speed_rpm: Vec<f64>,
    pub ra_um: Vec<f64>,
    pub dim: Vec<f64>,
    pub class: Vec<ResponseClass>,
    /// Distinct Poincaré points (within `run.poincare_tolerance`).
    pub distinct: Vec<usize>,
    pub lle_per_cycle: Vec<f64>,
    pub lle_per_second: Vec<f64>,
    /// max F_p / F_s (Eq. 30).
    pub ldmf: Vec<f64>,
    /// Tooth-surface contact, separation, back contact: shares of the steps.
    pub shares: Vec<[f64; 3]>,
    pub dte_pp_um: Vec<f64>,
    pub alpha_pp_deg: Vec<f64>,
    /// Mesh cycle of divergence, if the member diverged.
    pub diverged_cycle: Vec<Option<u64>>,
    /// The last K Poincaré points (q µm, q' m/s) in cycle order.
    pub poincare: Vec<Vec<(f64, f64)>>,
    /// DTE amplitude spectrum (f/f_m, µm); empty without a series.
    pub spectrum: Vec<Vec<(f64, f64)>>,
}

impl SweepTable {
    pub fn len(&self) -> usize {
        self.index.len()
    }

    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Row of grid member `index`, if it arrived.
    pub fn row_of(&self, index: u64) -> Option<usize> {
        self.index.iter().position(|&i| i == index)
    }
}

impl Sink for SweepTable {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for Analysed { record, analysis } in members {
            let spec = &record.spec;
            self.index.push(spec.index);
            self.model.push(spec.model);
            self.speed_rpm.push(spec.speed_rpm);
            self.ra_um.push(spec.ra_um);
            self.dim.push(spec.dim);
            self.class.push(analysis.metrics.class);
            self.distinct.push(analysis.distinct);
            self.lle_per_cycle
                .push(record.lyapunov.map_or(f64::NAN, |l| l.per_cycle));
            self.lle_per_second.push(analysis.metrics.lle_per_second);
            self.ldmf.push(analysis.metrics.ldmf);
            self.shares.push(record.shares());
            self.dte_pp_um.push(analysis.metrics.dte_pp_um);
            self.alpha_pp_deg.push(analysis.metrics.alpha_pp_deg);
            self.diverged_cycle.push(record.diverged_cycle);
            self.poincare.push(record.poincare.clone());
            self.spectrum.push(analysis.spectrum.clone());
        }
        Ok(())
    }
}

/// Every member's record and analyses, in arrival order (what a caller that
/// needs the whole records, e.g. a reproduction report, keeps).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Collected(pub Vec<Analysed>);

impl Sink for Collected {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        self.0.extend_from_slice(members);
        Ok(())
    }
}
