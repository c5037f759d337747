//! The sweep job: one [`SweepSpec`] (what was asked, as library values) is
//! prepared into a [`SweepJob`] (every option checked, the part and the
//! members a resumed file still lacks chosen) and run on a backend into its
//! file and a [`SweepReport`]. `gearsweep sweep`, `paper --fig 4` and the
//! Python package's `sweep()` all run through here.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::backend::reference_check::{check_kept, members_to_check, tolerances, Checked};
use crate::model::{Config, InvalidParameter, ModelError};
use crate::output::foxglove::LogLevel;
use crate::output::kept::MemberAssembler;
use crate::output::recorder::{partial_path, Compression};
use crate::output::run_file::{now_utc, Provenance};
use crate::output::sweep_file::{Part, Status, SweepIdentity};
use crate::output::sweep_plot::SweepPoint;
use crate::output::sweep_run::{
    joined_provenance, resume_selection, PlotPoints, RecordSink, Resume, ResumeSource,
};
use crate::output::OutputError;
use crate::sweep::along::AxisPoints;
use crate::sweep::attractors::{AttractorSink, PointAttractors};
use crate::sweep::check::{Kept, Tolerances};
use crate::sweep::maps::{MapCollector, MetricMap};
use crate::sweep::resources::{check_resources, stage_tables_at_most, Estimate, InFlight, Machine};

use super::machine::{Limited, Limits, ThisMachine};
use crate::sweep::{
    shard_range, Analysed, Backend, BackendInfo, Grid, Outcome, Selection, Sink, StopToken, Sweep,
    SweepError, SweepOptions, Tally,
};

/// Poincaré points kept per member at most (`--poincare`).
pub const MAX_POINCARE_K: u32 = 100_000;

/// What a front door asks of a sweep, as library values.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// The configuration every member starts from (file, then flags, validated).
    pub base: Config,
    /// The grid (e.g. a [`crate::sweep::study::GridRequest`] built: the
    /// `[sweep]` table with the flags over it).
    pub grid: Grid,
    pub options: SweepOptions,
    /// The whole grid or one shard of it.
    pub part: Part,
    /// The record (none: the run keeps only what its sinks hold).
    pub out: Option<PathBuf>,
    /// Complete this file (`X.mcap` or its `.partial`) instead of starting anew.
    pub resume: Option<PathBuf>,
    /// Members re-run on the CPU f64 reference after a GPU run.
    pub check: usize,
    /// The figures will be drawn (their points are collected, and the
    /// estimate counts them).
    pub figures: bool,
    /// The command as its user typed it, for provenance.
    pub command_line: String,
    /// The caller asks the run to stop through it (its signal handler, a
    /// Python poll); each job may have its own.
    pub stop: StopToken,
    /// The record's chunk compression.
    pub compression: Compression,
    /// Memory and disk the estimate takes in place of this machine's
    /// (`--max-memory`, `--max-disk`; none: what the machine reports).
    pub limits: Limits,
}

/// Why a job did not run or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// Bad input: a value out of range, a file that cannot be resumed, a
    /// sweep too large for the disk or memory.
    #[error(transparent)]
    Input(#[from] InvalidParameter),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The record could not be written on (a full disk, the file size
    /// limit): its complete chunks are kept in its `.partial` for `--resume`.
    #[error("{error}; the members of its complete chunks are kept in {}: free space (or raise the file size limit), then continue with --resume {}", partial.display(), target.display())]
    Kept {
        error: Box<JobError>,
        partial: PathBuf,
        target: PathBuf,
    },
}

impl JobError {
    /// Whether the input was at fault (exit 2; Python's ValueError): a bad
    /// value, or an output another run holds or that is not safe to write.
    pub fn is_input(&self) -> bool {
        use OutputError::{Locked, UnsafeOutput};
        match self {
            JobError::Input(_) | JobError::Model(_) => true,
            JobError::Kept { .. } => false,
            _ => self
                .output()
                .is_some_and(|e| matches!(e, Locked { .. } | UnsafeOutput { .. })),
        }
    }

    /// The file side's error, directly or from a sink of the run.
    fn output(&self) -> Option<&OutputError> {
        match self {
            JobError::Output(e) => Some(e),
            JobError::Sweep(e) => e.sink_error::<OutputError>(),
            _ => None,
        }
    }

    /// A write of the record failed (rather than a refusal or a backend error).
    fn is_write_failure(&self) -> bool {
        self.output()
            .is_some_and(|e| matches!(e, OutputError::McapWrite { .. } | OutputError::Flush { .. }))
    }
}

/// What a job says while it runs, for its caller to show.
#[derive(Debug)]
pub enum JobEvent<'a> {
    /// Before any work: the record's and the memory's estimate.
    Estimate(&'a Estimate),
    /// Members kept from a resumed file.
    Kept {
        members: u64,
        path: &'a Path,
        source: ResumeSource,
    },
    /// No check: the CPU backend is the f64 reference.
    CheckSkipped,
    /// Figures were asked for a grid that has none (neither one axis nor a
    /// map over two, nor ensembles): how many axes it sweeps.
    NothingToDraw { swept: usize },
    /// A backend notice (e.g. a device fault and the fall-back to the CPU).
    Notice(&'a str),
    /// The CPU reference check is starting on this many members.
    Checking { members: usize },
}

/// The finished record.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    pub path: PathBuf,
    pub members: u64,
    pub checks: u64,
    pub logs: u64,
    pub maps: u64,
}

/// What a run found, over every member of its file (a resumed file's kept
/// members included) where it has one.
pub struct SweepReport {
    pub outcome: Outcome,
    /// The backend the run started on.
    pub info: BackendInfo,
    pub tally: Tally,
    /// Along one axis without ensembles or continuation.
    pub along: Option<AxisPoints>,
    /// Over two axes.
    pub maps: Vec<MetricMap>,
    /// Ensembles and continuation: every parameter point's attractors.
    pub attractors: Option<Vec<PointAttractors>>,
    /// The points of the plots along one axis (with [`SweepSpec::figures`]).
    pub plot_points: Option<Vec<SweepPoint>>,
    pub checks: Vec<Checked>,
    pub tolerances: Tolerances,
    /// The file's provenance as written (the record's or, without one, what
    /// it would have been).
    pub provenance: Provenance,
    pub written: Option<Written>,
    /// Members integrated by this run.
    pub members_run: u64,
    /// Members kept from a resumed file.
    pub members_kept: u64,
    /// Seconds the integration took.
    pub seconds: f64,
    /// Members of the whole grid.
    pub grid_members: u64,
    /// The grid runs along continuation branches.
    pub continuation: bool,
}

impl SweepReport {
    /// What a stopped run kept and how to go on, with the caller's words for
    /// resuming (`--resume`) and for the record (`--out`): a continuation
    /// sweep runs whole or not at all (each member starts from its
    /// neighbour's end), so it is run again rather than resumed.
    pub fn interrupted_message(&self, resume: &str, out: &str) -> String {
        match &self.written {
            Some(w) if self.continuation => format!(
                "interrupted: kept {} of {} members in {} (a continuation sweep cannot be resumed: run it again)",
                w.members,
                self.grid_members,
                w.path.display()
            ),
            Some(w) => format!(
                "interrupted: kept {} of {} members in {} (continue with {resume} {})",
                w.members,
                self.grid_members,
                w.path.display(),
                w.path.display()
            ),
            None => format!("interrupted: nothing saved (no {out})"),
        }
    }
}

/// A sweep ready to run: the library [`Sweep`] with this run's selection,
/// its part, its file and what a resumed file keeps.
#[derive(Clone, Debug)]
pub struct SweepJob {
    pub sweep: Sweep,
    pub part: Part,
    /// The file this run completes (`--resume X.partial` completes `X`).
    pub out: Option<PathBuf>,
    pub resume: Option<Resume>,
    check: usize,
    figures: bool,
    command_line: String,
    compression: Compression,
    limits: Limits,
    /// The provenance's Table 1 label (gearsweep::paper::table1), set by
    /// the caller; empty: not written.
    pub table1: String,
    /// The caller's notices about the configuration (Table 1's), logged in
    /// the record after the backend's, one line each.
    pub notices: Vec<String>,
}

impl SweepJob {
    /// Checks every option, builds the grid and the plan, and chooses the
    /// members this run integrates (the part, less what `resume` keeps).
    pub fn prepare(spec: SweepSpec) -> Result<SweepJob, JobError> {
        let options = &spec.options;
        if options.poincare_k > MAX_POINCARE_K {
            return Err(InvalidParameter::new(
                "--poincare",
                options.poincare_k,
                format!("0 to {MAX_POINCARE_K}"),
            )
            .into());
        }
        if options.dispatch_cycles == 0 {
            return Err(InvalidParameter::new("--dispatch-cycles", 0, ">= 1").into());
        }
        if options.chunk_limit == Some(0) {
            return Err(InvalidParameter::new("--chunk", 0, ">= 1").into());
        }
        if spec.grid.branches.slot().is_some() && (spec.part != Part::All || spec.resume.is_some())
        {
            let (flag, value) = match (&spec.resume, spec.part) {
                (Some(path), _) => ("--resume", path.display().to_string()),
                (None, Part::Shard(k, n)) => ("--shard", format!("{k}/{n}")),
                (None, Part::All) => unreachable!("invariant: a shard or a resume"),
            };
            return Err(InvalidParameter::refused(
                flag,
                value,
                "a continuation sweep runs its axis in order from its first value: run it whole (no --shard or --resume)",
            )
            .into());
        }
        let sweep = Sweep::new(spec.grid, spec.base, options)?;
        let out = match (&spec.out, &spec.resume) {
            (Some(out), Some(resume)) if out != resume => {
                return Err(InvalidParameter::refused(
                    "--out",
                    out.display(),
                    format!(
                        "a resumed sweep completes its own file (--resume {}); leave --out out",
                        resume.display()
                    ),
                )
                .into())
            }
            (out, resume) => out.clone().or_else(|| resume.clone()),
        };
        let resume = match &spec.resume {
            Some(path) => Some(
                resume_selection(path, &sweep, spec.part)
                    .map_err(|e| InvalidParameter::refused("--resume", path.display(), e))?,
            ),
            None => None,
        };
        let selection = match &resume {
            Some(resume) => resume.selection.clone(),
            None => Selection::Range(match spec.part {
                Part::All => 0..sweep.grid.len(),
                Part::Shard(k, n) => shard_range(sweep.grid.len(), k, n),
            }),
        };
        let out = resume.as_ref().map(|r| r.target.clone()).or(out);
        Ok(SweepJob {
            sweep: sweep.with_selection(selection).with_stop(spec.stop),
            part: spec.part,
            out,
            resume,
            check: spec.check,
            figures: spec.figures,
            command_line: spec.command_line,
            compression: spec.compression,
            limits: spec.limits,
            table1: String::new(),
            notices: Vec::new(),
        })
    }

    /// Whether the members report per parameter point (ensembles of starts,
    /// continuation) rather than one by one.
    pub fn per_point(&self) -> bool {
        let grid = &self.sweep.grid;
        grid.starts.is_ensemble() || grid.branches.slot().is_some()
    }

    /// A `--resume` of a complete file that lacks no member: the file and its
    /// members, which a run would only rewrite (its command line, its start
    /// and end times); the caller leaves it as it is and runs nothing.
    pub fn complete_already(&self) -> Option<(&std::path::Path, usize)> {
        self.resume
            .as_ref()
            .filter(|r| r.complete && self.sweep.selection.is_empty())
            .map(|r| (r.target.as_path(), r.kept.len()))
    }

    /// The record's and memory's estimate on `backend`, refused where it will
    /// not fit (before any file is created), on this machine with the limits
    /// the spec states in place of its own.
    pub fn estimate(&self, backend: &dyn Backend) -> Result<Estimate, JobError> {
        self.estimate_on(backend, &Limited::new(ThisMachine, self.limits))
    }

    /// [`SweepJob::estimate`] on `machine`: the members' summaries, and the
    /// chunk in flight with the stage tables the backend holds for it.
    pub fn estimate_on(
        &self,
        backend: &dyn Backend,
        machine: &dyn Machine,
    ) -> Result<Estimate, JobError> {
        let sweep = &self.sweep;
        // A resumed file is written whole: the members kept and those to run.
        let kept = self.resume.as_ref().map_or(0, |r| r.kept.len() as u64);
        let members = (backend.max_chunk_members(&sweep.plan) as u64)
            .min(sweep.chunk_limit.map_or(u64::MAX, |limit| limit as u64))
            .min(sweep.selection.len());
        let tables = stage_tables_at_most(&sweep.grid).min(members);
        let chunk = InFlight {
            members,
            tables,
            table_bytes: backend.stage_table_bytes(&sweep.plan, members, tables),
        };
        Ok(check_resources(
            sweep,
            self.figures,
            self.out.as_deref(),
            sweep.selection.len() + kept,
            chunk,
            machine,
        )?)
    }

    /// Runs the job on `backend` (whose opening `notice`, if any, the record
    /// logs): the estimate, the record, the members kept from a resumed file,
    /// the pipeline into the record, the derived sinks and `extra` (a
    /// caller's own; they receive the kept members too), the check and the
    /// file's end. A stop (the pipeline's [`Outcome::Interrupted`]) finishes
    /// the file as interrupted and resumable. An error removes the
    /// unfinished file, except after a failed write of the record, which
    /// keeps its complete chunks for `--resume` ([`JobError::Kept`]).
    pub fn run(
        self,
        backend: &mut dyn Backend,
        notice: Option<String>,
        extra: &mut [&mut dyn Sink],
        events: &mut dyn FnMut(JobEvent<'_>),
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<SweepReport, JobError> {
        let target = self.out.clone();
        match self.run_with(backend, notice, extra, events, progress) {
            Err(error) if error.is_write_failure() => {
                let kept = target.map(|t| (partial_path(&t), t));
                match kept.filter(|(partial, _)| partial.exists()) {
                    Some((partial, target)) => Err(JobError::Kept {
                        error: Box::new(error),
                        partial,
                        target,
                    }),
                    None => Err(error),
                }
            }
            ran => ran,
        }
    }

    fn run_with(
        self,
        backend: &mut dyn Backend,
        notice: Option<String>,
        extra: &mut [&mut dyn Sink],
        events: &mut dyn FnMut(JobEvent<'_>),
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<SweepReport, JobError> {
        let estimate = self.estimate(&*backend)?;
        if self.out.is_some() {
            events(JobEvent::Estimate(&estimate));
        }
        let info = backend.info();
        let start_time = now_utc();
        let sweep = &self.sweep;
        let mut kept = if info.backend == "cpu" {
            if self.check > 0 {
                events(JobEvent::CheckSkipped);
            }
            Kept::default()
        } else {
            Kept::new(members_to_check(sweep, self.check))
        };
        let mut derived = Derived::new(&self);
        let mut record = match &self.out {
            Some(path) => Some(self.open_record(path, &info, notice.as_deref())?),
            None => None,
        };
        let mut members_kept = 0;
        if let (Some(record), Some(resume)) = (record.as_mut(), &self.resume) {
            members_kept = copy_kept(record, resume, &mut derived, extra, sweep)?;
            events(JobEvent::Kept {
                members: members_kept,
                path: &resume.path,
                source: resume.source,
            });
        }
        if self.figures && !derived.drawable(&self) {
            events(JobEvent::NothingToDraw {
                swept: sweep.grid.swept_axes().len(),
            });
        }
        let clock = Instant::now();
        let outcome = {
            let mut told = Told(&mut *events);
            let mut sinks: Vec<&mut dyn Sink> = vec![&mut told, &mut kept];
            if let Some(record) = record.as_mut() {
                sinks.push(record);
            }
            derived.push_into(&mut sinks);
            for sink in extra.iter_mut() {
                sinks.push(&mut **sink);
            }
            sweep.run(backend, &mut sinks, progress)?
        };
        let seconds = clock.elapsed().as_secs_f64();
        let tolerances = tolerances(sweep, &backend.info().precision);
        let members_run = derived.tally.classes.values().sum::<u64>() - members_kept;
        let (checks, maps, attractors) = match outcome {
            Outcome::Interrupted => (Vec::new(), Vec::new(), None),
            Outcome::Complete => {
                if let Some(record) = record.as_mut() {
                    record.log_tally(&derived.tally)?;
                }
                let checks = if kept.records.is_empty() {
                    Vec::new()
                } else {
                    events(JobEvent::Checking {
                        members: kept.records.len(),
                    });
                    check_kept(sweep, &kept, &tolerances)
                };
                let maps = derived.maps.as_ref().map(|m| m.maps()).unwrap_or_default();
                let attractors = derived.attractors.take().map(AttractorSink::into_points);
                (checks, maps, attractors)
            }
        };
        let provenance = self.file_provenance(&info, start_time, record.as_ref());
        let ends = Ends {
            checks: &checks,
            tolerances: &tolerances,
            attractors: attractors.as_deref(),
            maps: &maps,
            provenance: &provenance,
        };
        let written = self.finish_record(record, outcome, &ends)?;
        let mut report = derived.report(DerivedEnd {
            outcome,
            info,
            checks,
            tolerances,
            provenance,
            written,
            members_run,
            members_kept,
            seconds,
            grid_members: sweep.grid.len(),
            continuation: sweep.grid.branches.slot().is_some(),
        });
        report.maps = maps;
        report.attractors = attractors;
        Ok(report)
    }

    /// This run's provenance, joined with a resumed file's and with the
    /// backends its members record ("gpu | cpu").
    fn file_provenance(
        &self,
        info: &BackendInfo,
        start_time: String,
        record: Option<&RecordSink>,
    ) -> Provenance {
        let by_backend = record
            .map(|r| r.recorder.members_by_backend.clone())
            .unwrap_or_default();
        let kept = self
            .resume
            .as_ref()
            .map(|r| r.provenance.clone())
            .unwrap_or_default();
        let mut new = provenance(info, start_time, &self.command_line);
        new.table1 = self.table1.clone();
        joined_provenance(new, &kept, &by_backend)
    }

    /// Finishes `record` (if any): after a stop with the interruption's line
    /// and status, else with the checks, attractors and maps; its counts.
    fn finish_record(
        &self,
        record: Option<RecordSink>,
        outcome: Outcome,
        ends: &Ends<'_>,
    ) -> Result<Option<Written>, JobError> {
        let (Some(mut record), Some(path)) = (record, &self.out) else {
            return Ok(None);
        };
        let sweep = &self.sweep;
        let identity = SweepIdentity::new(&sweep.grid, &sweep.base, &sweep.plan);
        let status = match outcome {
            Outcome::Interrupted => {
                let members = record.recorder.members_written;
                record.log(
                    LogLevel::Warning,
                    format!(
                        "interrupted: {members} of {} members completed and kept",
                        sweep.grid.len()
                    ),
                )?;
                Status::Interrupted
            }
            Outcome::Complete => {
                record.write_checks(ends.checks, ends.tolerances)?;
                if let Some(points) = ends.attractors {
                    record.write_attractors(&sweep.grid, points)?;
                }
                Status::Complete
            }
        };
        let written = record_counts(&record, path, ends.maps.len() as u64);
        record.finish(ends.maps, ends.provenance, &identity, self.part, status)?;
        Ok(Some(written))
    }

    /// The record at `path` (resumed or new) with its opening log lines.
    fn open_record(
        &self,
        path: &Path,
        info: &BackendInfo,
        notice: Option<&str>,
    ) -> Result<RecordSink, JobError> {
        let sweep = &self.sweep;
        let mut record = match &self.resume {
            Some(resume) => RecordSink::resume(path, sweep, self.part, resume, self.compression)?,
            None => RecordSink::create(path, sweep, self.part, self.compression)?,
        };
        record.log(
            LogLevel::Info,
            format!(
                "sweep of {} members on {} ({}, {})",
                sweep.grid.len(),
                info.backend,
                info.adapter,
                info.precision
            ),
        )?;
        if let Some(notice) = notice {
            record.log(LogLevel::Warning, notice.to_string())?;
        }
        for notice in &self.notices {
            record.log(LogLevel::Warning, notice.clone())?;
        }
        Ok(record)
    }
}

/// The counts of a record about to be finished with `maps` more maps.
fn record_counts(record: &RecordSink, path: &Path, maps: u64) -> Written {
    let r = &record.recorder;
    Written {
        path: path.to_path_buf(),
        members: r.members_written,
        checks: r.checks_written,
        logs: r.logs_written,
        maps: r.maps_written + maps,
    }
}

/// Copies the members `resume` keeps into `record` and hands each, read
/// back, to the derived sinks and `extra`. Returns the members copied.
fn copy_kept(
    record: &mut RecordSink,
    resume: &Resume,
    derived: &mut Derived,
    extra: &mut [&mut dyn Sink],
    sweep: &Sweep,
) -> Result<u64, JobError> {
    let mut assembler = MemberAssembler::new(sweep.plan.lyapunov.is_some());
    let mut failed: Option<SweepError> = None;
    let copied = record.copy_kept(resume, |topic, data| {
        assembler.message(topic, data)?;
        let ready = assembler.take_ready();
        if failed.is_none() && !ready.is_empty() {
            failed = derived.accept_kept(&ready, extra).err();
        }
        Ok(())
    })?;
    if let Some(error) = failed {
        return Err(error.into());
    }
    derived.accept_kept(&assembler.finish(), extra)?;
    Ok(copied)
}

/// The provenance of a run on `info` from `start_time` to now.
pub fn provenance(info: &BackendInfo, start_time: String, command_line: &str) -> Provenance {
    Provenance {
        command_line: command_line.to_string(),
        backend: info.backend.clone(),
        adapter: info.adapter.clone(),
        precision: info.precision.clone(),
        start_time,
        end_time: now_utc(),
        table1: String::new(),
    }
}

/// Backend notices to the caller's events.
struct Told<'a>(&'a mut dyn FnMut(JobEvent<'_>));

impl Sink for Told<'_> {
    fn accept(&mut self, _members: &[Analysed]) -> Result<(), SweepError> {
        Ok(())
    }

    fn notice(&mut self, text: &str) -> Result<(), SweepError> {
        (self.0)(JobEvent::Notice(text));
        Ok(())
    }
}

/// The records derived from members, fed every member of the file: those
/// integrated now and those kept from a resumed file.
struct Derived {
    tally: Tally,
    maps: Option<MapCollector>,
    along: Option<AxisPoints>,
    attractors: Option<AttractorSink>,
    plots: Option<PlotPoints>,
}

/// What a complete record ends with.
struct Ends<'a> {
    checks: &'a [Checked],
    tolerances: &'a Tolerances,
    attractors: Option<&'a [PointAttractors]>,
    maps: &'a [MetricMap],
    provenance: &'a Provenance,
}

/// What ends a report besides the derived records.
struct DerivedEnd {
    outcome: Outcome,
    info: BackendInfo,
    checks: Vec<Checked>,
    tolerances: Tolerances,
    provenance: Provenance,
    written: Option<Written>,
    members_run: u64,
    members_kept: u64,
    seconds: f64,
    grid_members: u64,
    continuation: bool,
}

impl Derived {
    fn new(job: &SweepJob) -> Derived {
        let sweep = &job.sweep;
        let per_point = job.per_point();
        let one_axis = sweep.one_axis().filter(|_| !per_point);
        Derived {
            tally: Tally::default(),
            maps: MapCollector::new(&sweep.grid, sweep.base.analysis.period_limit),
            along: one_axis.map(AxisPoints::new),
            attractors: per_point.then(|| AttractorSink::new(&sweep.grid)),
            plots: one_axis
                .filter(|_| job.figures)
                .map(|axis| PlotPoints::new(axis, sweep.plan)),
        }
    }

    /// Whether the figures have anything to draw.
    fn drawable(&self, job: &SweepJob) -> bool {
        self.along.is_some() || self.maps.is_some() || job.per_point()
    }

    fn push_into<'a>(&'a mut self, sinks: &mut Vec<&'a mut dyn Sink>) {
        sinks.push(&mut self.tally);
        if let Some(maps) = self.maps.as_mut() {
            sinks.push(maps);
        }
        if let Some(attractors) = self.attractors.as_mut() {
            sinks.push(attractors);
        }
        if let Some(along) = self.along.as_mut() {
            sinks.push(along);
        }
        if let Some(plots) = self.plots.as_mut() {
            sinks.push(plots);
        }
    }

    /// Members kept from a file: to every derived sink and `extra`.
    fn accept_kept(
        &mut self,
        members: &[Analysed],
        extra: &mut [&mut dyn Sink],
    ) -> Result<(), SweepError> {
        let mut sinks: Vec<&mut dyn Sink> = Vec::new();
        self.push_into(&mut sinks);
        for sink in extra.iter_mut() {
            sinks.push(&mut **sink);
        }
        for sink in sinks {
            sink.accept(members)?;
        }
        Ok(())
    }

    fn report(self, end: DerivedEnd) -> SweepReport {
        SweepReport {
            outcome: end.outcome,
            info: end.info,
            tally: self.tally,
            along: self.along,
            maps: Vec::new(),
            attractors: None,
            plot_points: self.plots.map(|p| p.points),
            checks: end.checks,
            tolerances: end.tolerances,
            provenance: end.provenance,
            written: end.written,
            members_run: end.members_run,
            members_kept: end.members_kept,
            seconds: end.seconds,
            grid_members: end.grid_members,
            continuation: end.continuation,
        }
    }
}
