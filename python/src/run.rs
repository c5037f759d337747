//! A sweep from Python: the library's sweep job (`gearsweep::job`, what
//! `gearsweep sweep` runs: the options checked, the resource estimate, the
//! record, the check, provenance, the attractors) with one more sink that
//! keeps every member's `MemberSummary` row, on a backend opened once per
//! process and kind. The integration runs without the GIL; after each chunk
//! the row sink takes it back for a moment ([`Poll`]) to report progress and
//! to look for Ctrl-C, and a Ctrl-C requests this call's own stop token: the
//! sweep ends at that chunk boundary (the pipeline's `Outcome::Interrupted`),
//! and the next call starts afresh.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use pyo3::prelude::*;

use gearsweep::backend::gpu::Precision;
use gearsweep::backend::reference_check::Checked;
use gearsweep::backend::{open_with, BackendKind, FallbackBackend, OpenOptions};
use gearsweep::job::{JobError, SweepJob, SweepSpec};
use gearsweep::model::InvalidParameter;
use gearsweep::output::run_file::Provenance;
use gearsweep::output::schema::{CheckResult, PointAttractorSet};
use gearsweep::output::sweep_file::{check_result, member_summary, MemberLayout, Part};
use gearsweep::sweep::attractors::PointAttractors;
use gearsweep::sweep::{
    Analysed, Backend, BackendInfo, Grid, Outcome, RunPlan, Sink, StopToken, SweepAxis, SweepError,
    SweepOptions,
};

use crate::columns::MemberRow;
use crate::setup::{
    grid_request, load_study, models, ConfigSource, Failure, GridOptions, RunFlags,
};

/// What `sweep()` was asked for.
pub struct SweepRequest {
    pub config: ConfigSource,
    pub models: Vec<String>,
    pub grid: GridOptions,
    pub backend: String,
    /// The GPU kernel's scalar: "auto", "f32" or "f64" (`--precision`).
    pub precision: String,
    pub check: usize,
    pub out: Option<String>,
    pub options: SweepOptions,
    pub run: RunFlags,
    pub command_line: String,
}

/// What a sweep returns to Python.
pub struct SweepResult {
    pub grid: Grid,
    pub rows: Vec<MemberRow>,
    pub attractors: Vec<PointAttractorSet>,
    pub checks: Vec<CheckResult>,
    /// The run's provenance, as its file records it.
    pub provenance: Provenance,
    /// The base configuration as JSON.
    pub config_json: String,
    pub notices: Vec<String>,
    pub order_step: f64,
    pub out: Option<PathBuf>,
}

/// A sweep that ended before its last member.
pub enum Stopped {
    Failed(Failure),
    /// Ctrl-C: the message, and the Python error that carried it.
    Interrupted(String, PyErr),
}

impl From<Failure> for Stopped {
    fn from(f: Failure) -> Stopped {
        Stopped::Failed(f)
    }
}

impl From<SweepError> for Stopped {
    fn from(e: SweepError) -> Stopped {
        Stopped::Failed(Failure::Other(e.to_string()))
    }
}

impl From<gearsweep::output::OutputError> for Stopped {
    fn from(e: gearsweep::output::OutputError) -> Stopped {
        use gearsweep::output::OutputError::{Locked, UnsafeOutput};
        Stopped::Failed(match e {
            Locked { .. } | UnsafeOutput { .. } => Failure::Input(e.to_string()),
            _ => Failure::Other(e.to_string()),
        })
    }
}

/// `auto`, `gpu` or `cpu`.
fn backend_kind(name: &str) -> Result<BackendKind, Failure> {
    match name {
        "auto" => Ok(BackendKind::Auto),
        "gpu" => Ok(BackendKind::Gpu),
        "cpu" => Ok(BackendKind::Cpu),
        _ => Err(InvalidParameter::new("--backend", name, "auto, gpu or cpu").into()),
    }
}

thread_local! {
    /// One backend (one GPU context) per kind, opened on first use.
    static BACKENDS: RefCell<HashMap<String, (FallbackBackend, Option<String>)>> =
        RefCell::new(HashMap::new());
}

/// Runs `f` with the backend of `name`, opening it on first use; the notice
/// of an `auto` that found no adapter comes with it.
pub(crate) fn with_backend<T>(
    name: &str,
    f: impl FnOnce(&mut FallbackBackend, Option<String>) -> T,
) -> Result<T, Failure> {
    with_backend_in(name, "auto", f)
}

/// The GPU kernel's precision `precision` names (None: the adapter's auto
/// rule), refused naming `precision` otherwise.
fn precision_of(precision: &str) -> Result<Option<Precision>, Failure> {
    match precision {
        "auto" => Ok(None),
        "f32" => Ok(Some(Precision::F32)),
        "f64" => Ok(Some(Precision::F64)),
        _ => Err(InvalidParameter::new("precision", precision, "auto, f32 or f64").into()),
    }
}

/// [`with_backend`] with the GPU kernel in `precision` ("auto", "f32" or
/// "f64"): one backend per kind and precision.
pub(crate) fn with_backend_in<T>(
    name: &str,
    precision: &str,
    f: impl FnOnce(&mut FallbackBackend, Option<String>) -> T,
) -> Result<T, Failure> {
    let kind = backend_kind(name)?;
    let asked = precision_of(precision)?;
    let key = format!("{name} {precision}");
    BACKENDS.with(|cell| {
        let mut backends = cell.borrow_mut();
        if !backends.contains_key(&key) {
            // The package is an edge: it reads the environment the library
            // does not (`WGPU_ADAPTER_NAME`, `GEARSWEEP_WM_TERMS`, …).
            let mut options = OpenOptions::from_vars(|name| std::env::var(name).ok())?;
            options.device.precision = asked;
            let mut opened = open_with(kind, &options).map_err(|e| match e {
                gearsweep::backend::OpenError::NoAdapter => Failure::Input(e.to_string()),
                gearsweep::backend::OpenError::F32OnCpu => Failure::Input(format!(
                    "invalid parameter precision = f32: allowed f64 or auto with backend=\"cpu\" ({e})"
                )),
                gearsweep::backend::OpenError::Backend(
                    gearsweep::sweep::BackendError::Unsupported(why),
                ) => Failure::Input(format!("invalid parameter precision = {precision}: {why}")),
                _ => Failure::Other(e.to_string()),
            })?;
            if kind == BackendKind::Auto && opened.1.is_none() {
                opened.1 = software_notice(&opened.0.info(), &options);
            }
            backends.insert(key.clone(), opened);
        }
        let (backend, notice) = backends.get_mut(&key).expect("invariant: inserted above");
        // A device fault of an earlier call moved that call to the CPU; this
        // one tries the device again.
        backend.retry_primary();
        Ok(f(backend, notice.clone()))
    })
}

/// What `auto` says when the adapter it took is a software rasteriser
/// (lavapipe, SwiftShader, WARP): the sweep runs in f32 on the CPU through
/// the driver, where `backend="cpu"` runs the f64 reference.
pub const SOFTWARE_NOTICE: &str = "backend=\"auto\" took a software adapter";

fn software_notice(info: &BackendInfo, options: &OpenOptions) -> Option<String> {
    if info.backend != "gpu" {
        return None;
    }
    let adapters = gearsweep::backend::gpu::list_adapters(&options.device);
    let taken = adapters
        .iter()
        .find(|a| info.adapter.starts_with(&a.name))?;
    taken.is_software().then(|| {
        format!(
            "{SOFTWARE_NOTICE}, {}: the members run in f32 on the CPU through its driver; backend=\"cpu\" runs the f64 reference (python/README.md, \"Agreement\")",
            taken.name
        )
    })
}

/// Sends a value to `Python::detach` on the same thread. `detach` runs its
/// closure on the calling thread (it only releases the GIL), so values that
/// are not `Send` (the backend, which holds the GPU context) never cross a
/// thread.
struct SameThread<T>(T);
// SAFETY: see the type's comment: the value stays on the thread that made it.
unsafe impl<T> Send for SameThread<T> {}

impl<T> SameThread<T> {
    /// The value (a method, so that a closure captures the whole wrapper).
    fn into_inner(self) -> T {
        self.0
    }
}

/// The Python side's poll point, after each chunk (from the row sink, on
/// the calling thread): it takes the GIL, reports the steps done to
/// `progress` and looks for a pending signal; a KeyboardInterrupt (or any
/// error a signal handler or the callback raises) requests this call's stop
/// token, so the sweep ends at that chunk boundary, keeping every member
/// done. No state outlives the call.
struct Poll {
    progress: Option<Py<PyAny>>,
    total: u64,
    /// Member-steps done, counted by the job's progress callback.
    done: Arc<AtomicU64>,
    reported: u64,
    raised: Option<PyErr>,
    stop: StopToken,
}

impl Poll {
    /// Reports progress and, with `signals`, checks for a pending signal.
    fn poll(&mut self, signals: bool) {
        if self.raised.is_some() {
            return;
        }
        Python::attach(|py| {
            let done = self.done.load(Ordering::Relaxed);
            if let Some(progress) = &self.progress {
                if let Err(error) = progress.call1(py, (done - self.reported, self.total)) {
                    self.raised = Some(error);
                    return;
                }
            }
            self.reported = done;
            if signals {
                if let Err(error) = py.check_signals() {
                    self.raised = Some(error);
                }
            }
        });
        if self.raised.is_some() {
            self.stop.request();
        }
    }
}

/// Every member's `MemberSummary`, as the record writes it
/// (`gearsweep::output::sweep_file::member_summary`), with its Poincaré
/// points and spectrum.
struct Rows {
    time_axis: Option<SweepAxis>,
    axes: usize,
    plan: RunPlan,
    period_limit: u32,
    rows: Vec<MemberRow>,
    notices: Vec<String>,
    /// The backend of the chunk being accepted.
    computed_on: BackendInfo,
    poll: Poll,
}

impl Rows {
    fn row(&self, analysed: &Analysed) -> MemberRow {
        let Analysed { record, analysis } = analysed;
        let layout = MemberLayout {
            plan: &self.plan,
            time_axis: self.time_axis,
            axes: self.axes,
            period_limit: self.period_limit,
        };
        MemberRow {
            summary: member_summary(record, analysis, &layout, &self.computed_on),
            poincare_q_um: record.poincare.iter().map(|p| p.0).collect(),
            poincare_rate_m_per_s: record.poincare.iter().map(|p| p.1).collect(),
            spectrum_um: analysis.spectrum.iter().map(|s| s.1 as f32).collect(),
        }
    }
}

impl Sink for Rows {
    fn computed_on(&mut self, info: &BackendInfo) -> Result<(), SweepError> {
        self.computed_on = info.clone();
        Ok(())
    }

    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        let rows: Vec<MemberRow> = members.iter().map(|m| self.row(m)).collect();
        self.rows.extend(rows);
        self.poll.poll(true);
        Ok(())
    }

    fn notice(&mut self, text: &str) -> Result<(), SweepError> {
        self.notices.push(text.to_string());
        Ok(())
    }
}

/// The `/sweep/attractors` messages of `points` (as `write_attractors`).
pub fn attractor_messages(grid: &Grid, points: &[PointAttractors]) -> Vec<PointAttractorSet> {
    points
        .iter()
        .map(|p| PointAttractorSet {
            model: p.model.name().to_string(),
            point: p.point,
            axis_values: p.coords[..grid.axes.len()].to_vec(),
            branch: p.branch,
            starts: p.starts,
            classes: p.attractors.iter().map(|a| a.label()).collect(),
            start_counts: p.attractors.iter().map(|a| a.starts).collect(),
            first_members: p.attractors.iter().map(|a| a.first_member).collect(),
            basin: p.basin.iter().map(|&b| b as u32).collect(),
        })
        .collect()
}

/// The sweep job (`gearsweep::job`, as `gearsweep sweep` runs it) with one
/// more sink that keeps every member's row.
pub fn sweep(
    py: Python<'_>,
    request: SweepRequest,
    progress: Option<Py<PyAny>>,
) -> Result<SweepResult, Stopped> {
    let (mut base, study) = load_study(&request.config)?;
    request.run.apply(&mut base)?;
    let grid_request = grid_request(models(&request.models)?, &study, &request.grid)?;
    let grid = match &request.grid.points {
        Some(points) => grid_request.build_points(&base, points.clone()),
        None => grid_request.build(&base),
    }
    .map_err(Failure::from)?;
    let job = SweepJob::prepare(SweepSpec {
        base,
        grid,
        options: request.options,
        part: Part::All,
        out: request.out.as_ref().map(PathBuf::from),
        resume: None,
        check: request.check,
        figures: false,
        command_line: request.command_line.clone(),
        stop: StopToken::new(),
        compression: crate::setup::compression()?,
        limits: Default::default(),
    })
    .map_err(job_failure)?;
    // As `gearsweep sweep`: the Table 1 label in the provenance, its
    // notices logged with the backend's.
    let mut job = job;
    let swept: Vec<&str> = job
        .sweep
        .grid
        .swept_axes()
        .iter()
        .map(|a| a.key.name)
        .collect();
    job.table1 = gearsweep::paper::table1::sweep_label(&job.sweep.base, &swept);
    job.notices = gearsweep::paper::table1::notices(&job.sweep.base);
    let backend_name = request.backend.clone();
    with_backend_in(&backend_name, &request.precision, |backend, notice| {
        run_opened(py, job, backend, notice, progress)
    })?
}

/// A job's error as the CLI's exit code would class it.
fn job_failure(error: JobError) -> Failure {
    match error.is_input() {
        true => Failure::Input(error.to_string()),
        false => Failure::Other(error.to_string()),
    }
}

fn run_opened(
    py: Python<'_>,
    job: SweepJob,
    backend: &mut FallbackBackend,
    notice: Option<String>,
    progress: Option<Py<PyAny>>,
) -> Result<SweepResult, Stopped> {
    let sweep = job.sweep.clone();
    let info = backend.info();
    let done = Arc::new(AtomicU64::new(0));
    let mut rows = Rows {
        time_axis: sweep.time_axis(),
        axes: sweep.grid.axes.len(),
        plan: sweep.plan,
        period_limit: sweep.base.analysis.period_limit,
        rows: Vec::with_capacity(sweep.selection.len() as usize),
        notices: notice.iter().chain(&job.notices).cloned().collect(),
        computed_on: info,
        poll: Poll {
            progress,
            total: sweep.total_steps(),
            done: done.clone(),
            reported: 0,
            raised: None,
            stop: sweep.stop.clone(),
        },
    };
    let ran = {
        let work = SameThread((job, backend, &mut rows, notice));
        py.detach(move || {
            let (job, backend, rows, notice) = work.into_inner();
            let progress = |n: u64| {
                done.fetch_add(n, Ordering::Relaxed);
            };
            SameThread(job.run(
                backend,
                notice,
                &mut [rows as &mut dyn Sink],
                &mut |_| {},
                &progress,
            ))
        })
        .0
    };
    // The last chunk's steps; a signal from here on is Python's to raise.
    rows.poll.poll(false);
    let raised = rows.poll.raised.take();
    let report = ran.map_err(job_failure)?;
    if report.outcome == Outcome::Interrupted || raised.is_some() {
        let error =
            raised.unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"));
        let message = report.interrupted_message("gearsweep sweep --resume", "out=");
        return Err(Stopped::Interrupted(message, error));
    }
    let tol = format!("{:?}", report.tolerances);
    let checks = report
        .checks
        .iter()
        .map(|c| check_message(c, &tol))
        .collect();
    let mut member_rows = rows.rows;
    member_rows.sort_by_key(|r| r.summary.index);
    Ok(SweepResult {
        attractors: report
            .attractors
            .as_ref()
            .map(|p| attractor_messages(&sweep.grid, p))
            .unwrap_or_default(),
        grid: sweep.grid.clone(),
        rows: member_rows,
        checks,
        provenance: report.provenance.clone(),
        config_json: serde_json::to_string(&sweep.base)
            .expect("invariant: the configuration is serialisable"),
        notices: rows.notices,
        order_step: 1.0 / sweep.plan.recorded_cycles as f64,
        out: report.written.map(|w| w.path),
    })
}

/// A check as `/sweep/check` holds it (`sweep_file::check_result`).
pub fn check_message(checked: &Checked, tolerances: &str) -> CheckResult {
    check_result(&checked.reference.spec, &checked.check, tolerances)
}
