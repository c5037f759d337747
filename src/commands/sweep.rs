//! `gearsweep sweep`: parses the flags into a library [`Sweep`], runs it on the
//! chosen backend into the record, map, plot and check sinks, and prints what
//! it did; exit codes: 2 for bad input, 130 for an interruption that saved its
//! work, 1 for a failed check or a failure.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Result};

use gearsweep::backend::reference_check::{check_kept, members_to_check, tolerances, Checked};
use gearsweep::backend::FallbackBackend;
use gearsweep::model::{InvalidParameter, Variant};
use gearsweep::output::figure::FigureStyle;
use gearsweep::output::foxglove::LogLevel;
use gearsweep::output::run_file::{now_utc, Provenance};
use gearsweep::output::schema::MemberSummary;
use gearsweep::output::sweep_file::{summary_map_row, Part, Status, SweepIdentity};
use gearsweep::output::sweep_plot::{
    map_plots, sweep_conditions, sweep_plots, SweepContext, SweepPoint,
};
use gearsweep::output::sweep_run::{
    joined_provenance, resume_selection, KeptMember, PlotPoints, RecordSink, Resume, ResumeSource,
};
use gearsweep::sweep::along::{
    chaos_onset, first_back_contact, full_surface_to, AxisPoint, AxisPoints, FullSurface,
};
use gearsweep::sweep::attractors::{AttractorSink, PointAttractors};
use gearsweep::sweep::check::{Kept, MemberCheck};
use gearsweep::sweep::keys;
use gearsweep::sweep::maps::{MapCollector, MetricMap};
use gearsweep::sweep::resources::{check_resources, gigabytes};
use gearsweep::sweep::study::{GridRequest, StudyTable};
use gearsweep::sweep::{
    shard_range, Analysed, Axis, Backend, BackendInfo, Grid, MemberRecord, Outcome, Selection,
    Sink, Sweep, SweepAxis, SweepError, Tally,
};

use super::ensemble;
use super::stop::Saving;
use super::{open_backend, progress_bar, provenance};
use crate::cli::{self, Interrupted, SweepArgs, UsageError};
use serde_json::json;

use crate::commands::out::{errln, json, outln};

/// The grid the flags and the config file's `[sweep]` table ask for: the
/// table's axes, then the shorthands and `--axis` (replacing an axis of the
/// same key, or appended), its initial states and continuation.
fn grid_request(args: &SweepArgs, study: &StudyTable) -> Result<GridRequest, UsageError> {
    let mut axes: Vec<Axis> = Vec::new();
    for (key, text) in [
        (keys::SPEED, &args.speed),
        (&keys::RA, &args.ra),
        (&keys::DIM, &args.dim),
    ] {
        if let Some(text) = text {
            axes.push(Axis::parse(key, text)?);
        }
    }
    for text in &args.axes {
        axes.push(Axis::parse_assignment(text)?);
    }
    let flags = GridRequest {
        models: Vec::new(),
        axes,
        initial: args.initial,
        initial_seed: args.initial_seed,
        initial_grid: args.initial_grid.clone(),
        continuation: args.continuation.clone(),
        continuation_axis: args.continuation_axis.clone(),
    };
    let request = GridRequest::of_table(args.model.variants(), study)?.overlaid(flags)?;
    if request.continuation.is_some() && (args.shard.is_some() || args.resume.is_some()) {
        let flag = if args.shard.is_some() {
            "--shard"
        } else {
            "--resume"
        };
        return Err(InvalidParameter::refused(
            flag,
            args.shard.clone().unwrap_or_else(|| {
                args.resume.as_ref().map(|p| p.display().to_string()).unwrap_or_default()
            }),
            "a continuation sweep runs its axis in order from its first value: run it whole (no --shard or --resume)",
        )
        .into());
    }
    Ok(request)
}

/// What the flags ask for: the sweep (with its selection), its part of the
/// grid and the file it completes.
struct Setup {
    sweep: Sweep,
    part: Part,
    out: Option<PathBuf>,
    resume: Option<Resume>,
}

fn setup(args: &SweepArgs) -> Result<Setup> {
    let (base, study) = cli::resolve_sweep_base(args)?;
    let grid = grid_request(args, &study)?
        .build(&base)
        .map_err(UsageError::from)?;
    let sweep = Sweep::new(grid, base, &args.options()).map_err(UsageError::from)?;
    let part = match &args.shard {
        Some(text) => {
            let (k, n) = cli::parse_shard(text)?;
            Part::Shard(k, n)
        }
        None => Part::All,
    };
    let out = match (&args.out, &args.resume) {
        (Some(out), Some(resume)) if out != resume => {
            return Err(UsageError::from(InvalidParameter::refused(
                "--out",
                out.display(),
                format!(
                    "a resumed sweep completes its own file (--resume {}); leave --out out",
                    resume.display()
                ),
            ))
            .into())
        }
        (out, resume) => out.clone().or_else(|| resume.clone()),
    };
    let resume = match &args.resume {
        Some(path) => Some(resume_selection(path, &sweep, part).map_err(|e| {
            UsageError::from(InvalidParameter::refused("--resume", path.display(), e))
        })?),
        None => None,
    };
    let selection = match &resume {
        Some(resume) => resume.selection.clone(),
        None => Selection::Range(match part {
            Part::All => 0..sweep.grid.len(),
            Part::Shard(k, n) => shard_range(sweep.grid.len(), k, n),
        }),
    };
    // `--resume X.mcap.partial` completes X.mcap.
    let out = resume.as_ref().map(|r| r.target.clone()).or(out);
    Ok(Setup {
        sweep: sweep.with_selection(selection),
        part,
        out,
        resume,
    })
}

fn print_header(setup: &Setup, info: &BackendInfo, args: &SweepArgs) {
    let (grid, plan) = (&setup.sweep.grid, &setup.sweep.plan);
    outln!(
        "gearsweep sweep: {} ({}), {} + {} cycles × {} steps = {:.3e} member-steps{}",
        plural(grid.len() as usize, "member", "members"),
        grid_shape(grid),
        plan.transient_cycles,
        plan.recorded_cycles,
        plan.steps_per_cycle,
        setup.sweep.total_steps() as f64,
        if plan.lyapunov.is_some() {
            ", with the Lyapunov shadow"
        } else {
            ""
        }
    );
    outln!(
        "  backend {}: {} ({})",
        info.backend,
        info.adapter,
        info.precision
    );
    let selected = setup.sweep.selection.len();
    if selected != grid.len() {
        outln!(
            "  this run: {selected} of the {} members ({})",
            grid.len(),
            match (&args.resume, setup.part) {
                (Some(path), _) => format!("the rest of {}", path.display()),
                (None, Part::Shard(k, n)) => format!("shard {k}/{n}"),
                (None, Part::All) => "all".to_string(),
            }
        );
    }
}

/// "1 member", "3 models".
fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// "3 models × 21 run.speed_rpm × 5 mesh.ste_amplitude_um × 64 starts".
fn grid_shape(grid: &Grid) -> String {
    let mut parts = vec![plural(grid.models.len(), "model", "models")];
    parts.extend(
        grid.axes
            .iter()
            .map(|a| format!("{} {}", a.len(), a.key.name)),
    );
    if let Some(slot) = grid.branches.slot() {
        parts.push(format!(
            "{} (continuation along {})",
            plural(grid.branches.len(), "branch", "branches"),
            grid.axes[slot].key.name
        ));
    }
    if grid.starts.is_ensemble() {
        parts.push(plural(grid.starts.len(), "start", "starts"));
    }
    parts.join(" × ")
}

/// Backend notices on the terminal as they arrive.
struct Terminal;

impl Sink for Terminal {
    fn accept(&mut self, _members: &[Analysed]) -> Result<(), SweepError> {
        Ok(())
    }

    fn notice(&mut self, text: &str) -> Result<(), SweepError> {
        errln!("notice: {text}");
        Ok(())
    }
}

/// Every sink a `sweep` run may feed.
struct Sinks {
    record: Option<RecordSink>,
    attractors: Option<AttractorSink>,
    maps: Option<MapCollector>,
    along: Option<AxisPoints>,
    plots: Option<PlotPoints>,
    kept: Kept,
    tally: Tally,
    terminal: Terminal,
}

impl Sinks {
    fn new(
        setup: &Setup,
        args: &SweepArgs,
        info: &BackendInfo,
        notice: Option<String>,
    ) -> Result<Sinks> {
        let sweep = &setup.sweep;
        let kept = if info.backend == "cpu" {
            if args.check > 0 {
                outln!("  check skipped: the CPU backend is the f64 reference");
            }
            Kept::default()
        } else {
            Kept::new(members_to_check(sweep, args.check))
        };
        let maps = MapCollector::new(&sweep.grid, sweep.base.analysis.period_limit);
        // Ensembles and continuation report per parameter point, not per member.
        let per_point = sweep.grid.starts.is_ensemble() || sweep.grid.branches.slot().is_some();
        let one_axis = sweep.one_axis().filter(|_| !per_point);
        let mut counted = Counted {
            maps,
            along: one_axis.map(AxisPoints::new),
            tally: Tally::default(),
            lyapunov_requested: sweep.plan.lyapunov.is_some(),
        };
        let mut record = match (&setup.out, &setup.resume) {
            (Some(path), Some(resume)) => {
                Some(RecordSink::resume(path, sweep, setup.part, resume)?)
            }
            (Some(path), None) => Some(RecordSink::create(path, sweep, setup.part)?),
            (None, _) => None,
        };
        if let Some(sink) = record.as_mut() {
            if let Err(error) = start_record(sink, setup, info, &mut counted, notice) {
                abandon(record);
                return Err(error);
            }
        }
        let Counted {
            maps, along, tally, ..
        } = counted;
        if args.plot.is_some() && one_axis.is_none() && maps.is_none() && !per_point {
            outln!(
                "  notice: --plot draws sweeps along one axis and maps over two; this grid sweeps {}",
                sweep.grid.swept_axes().len()
            );
        }
        Ok(Sinks {
            record,
            attractors: per_point.then(|| AttractorSink::new(&sweep.grid)),
            maps,
            along,
            plots: one_axis
                .filter(|_| args.plot.is_some())
                .map(|axis| PlotPoints::new(axis, sweep.plan)),
            kept,
            tally,
            terminal: Terminal,
        })
    }

    fn list(&mut self) -> Vec<&mut dyn Sink> {
        let mut list: Vec<&mut dyn Sink> =
            vec![&mut self.terminal, &mut self.tally, &mut self.kept];
        if let Some(record) = self.record.as_mut() {
            list.push(record);
        }
        if let Some(maps) = self.maps.as_mut() {
            list.push(maps);
        }
        if let Some(attractors) = self.attractors.as_mut() {
            list.push(attractors);
        }
        if let Some(along) = self.along.as_mut() {
            list.push(along);
        }
        if let Some(plots) = self.plots.as_mut() {
            list.push(plots);
        }
        list
    }
}

/// What the summary of a run counts of the kept members of a resumed file,
/// so that it describes the whole sweep, not only the members run now.
struct Counted {
    maps: Option<MapCollector>,
    along: Option<AxisPoints>,
    tally: Tally,
    lyapunov_requested: bool,
}

impl Counted {
    fn add(&mut self, summary: &MemberSummary) {
        if let Some(maps) = self.maps.as_mut() {
            maps.add_row(summary.index, summary_map_row(summary));
        }
        let Some(kept) = KeptMember::of(summary, self.lyapunov_requested) else {
            return;
        };
        self.tally
            .add(kept.spec, kept.class, kept.diverged, kept.shadow_failed);
        if let Some(along) = self.along.as_mut() {
            along.points.push(AxisPoint {
                model: kept.spec.model,
                value: along.axis.value(&kept.spec),
                shares: kept.shares,
                class: kept.class,
            });
        }
    }
}

/// The record's opening log lines and, on `--resume`, the kept members.
fn start_record(
    record: &mut RecordSink,
    setup: &Setup,
    info: &BackendInfo,
    counted: &mut Counted,
    notice: Option<String>,
) -> Result<()> {
    record.log(
        LogLevel::Info,
        format!(
            "sweep of {} members on {} ({}, {})",
            setup.sweep.grid.len(),
            info.backend,
            info.adapter,
            info.precision
        ),
    )?;
    if let Some(resume) = &setup.resume {
        let copied = record.copy_kept(resume, |summary| counted.add(summary))?;
        match resume.source {
            ResumeSource::File => outln!("  kept {copied} members from {}", resume.path.display()),
            ResumeSource::Partial => outln!(
                "  kept {copied} members from {}, left by a run that was killed (the members it was writing are run again)",
                resume.path.display()
            ),
        }
    }
    if let Some(notice) = notice {
        record.log(LogLevel::Warning, notice)?;
    }
    Ok(())
}

/// A failed run removes its unfinished file.
fn abandon(record: Option<RecordSink>) {
    if let Some(record) = record {
        record.recorder.abandon();
    }
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let setup = setup(args)?;
    let (mut backend, notice) = open_backend(args.backend)?;
    let info = backend.info();
    print_header(&setup, &info, args);
    let sweep = &setup.sweep;
    // A resumed file is written whole: the members kept and those to run.
    let kept = setup.resume.as_ref().map_or(0, |r| r.kept.len() as u64);
    let file_members = sweep.selection.len() + kept;
    let chunk_members = (backend.max_chunk_members(&sweep.plan) as u64)
        .min(sweep.chunk_limit.map_or(u64::MAX, |limit| limit as u64))
        .min(sweep.selection.len());
    let estimate = check_resources(
        sweep,
        args.plot.is_some(),
        setup.out.as_deref(),
        file_members,
        chunk_members,
    )
    .map_err(UsageError::from)?;
    if setup.out.is_some() {
        outln!(
            "  estimate: about {} of record, {} of memory (the members' summaries and the chunk in flight)",
            gigabytes(estimate.record_bytes),
            gigabytes(estimate.memory_bytes)
        );
    }
    // Ctrl-C and SIGTERM from here on: drop the chunk in flight, keep what is done.
    let _saving = Saving::begin("dropping the chunk in flight, saving the completed members");
    let start_time = now_utc();
    let clock = Instant::now();
    let mut sinks = Sinks::new(&setup, args, &info, notice)?;
    let bar = progress_bar(setup.sweep.total_steps());
    let outcome = setup
        .sweep
        .run(&mut backend, &mut sinks.list(), &|n| bar.inc(n));
    bar.finish_and_clear();
    match outcome {
        Ok(Outcome::Complete) => {}
        Ok(Outcome::Interrupted) => return finish_interrupted(sinks, &setup, &info, start_time),
        Err(error) => {
            abandon(sinks.record);
            return Err(error.into());
        }
    }
    let seconds = clock.elapsed().as_secs_f64();
    print_results(&setup, &sinks, seconds);
    let mut doc = document(&setup, &sinks, &info, seconds);
    let finished = finish(setup, sinks, &backend, args, (start_time, &mut doc));
    doc.insert("passed".into(), json!(finished.is_ok()));
    json(&serde_json::Value::Object(doc));
    finished
}

/// The `--json` document of a sweep so far (docs/OUTPUT.md): the grid, the
/// backend, the timing, the classes, the along-axis landmarks.
fn document(
    setup: &Setup,
    sinks: &Sinks,
    info: &BackendInfo,
    seconds: f64,
) -> serde_json::Map<String, serde_json::Value> {
    let sweep = &setup.sweep;
    let tally = &sinks.tally;
    let axes: Vec<&str> = sweep.grid.swept_axes().iter().map(|a| a.key.name).collect();
    let models: Vec<&str> = sweep.grid.models.iter().map(|m| m.name()).collect();
    let onsets: serde_json::Map<String, serde_json::Value> = match &sinks.along {
        Some(along) if sweep.plan.lyapunov.is_some() => sweep
            .grid
            .models
            .iter()
            .map(|&m| (m.name().to_string(), json!(chaos_onset(&along.points, m))))
            .collect(),
        _ => serde_json::Map::new(),
    };
    let doc = json!({
        "command": "sweep",
        "members": sweep.selection.len(),
        "models": models,
        "axes": axes,
        "transient_cycles": sweep.plan.transient_cycles,
        "recorded_cycles": sweep.plan.recorded_cycles,
        "steps_per_cycle": sweep.plan.steps_per_cycle,
        "lyapunov": sweep.plan.lyapunov.is_some(),
        "backend": info.backend,
        "adapter": info.adapter,
        "precision": info.precision,
        "seconds": seconds,
        "member_steps_per_s": sweep.total_steps() as f64 / seconds,
        "diverged": tally.diverged.len(),
        "shadow_failed": tally.shadow_failed,
        "classes": tally.classes,
        "chaos_onset": onsets,
    });
    match doc {
        serde_json::Value::Object(map) => map,
        _ => unreachable!("invariant: json! of an object literal is an object"),
    }
}

/// The counts, the along-axis summary.
fn print_results(setup: &Setup, sinks: &Sinks, seconds: f64) {
    let tally = &sinks.tally;
    outln!(
        "  integrated in {seconds:.1} s: {:.3e} member-steps/s; {} member(s) diverged",
        setup.sweep.total_steps() as f64 / seconds,
        tally.diverged.len()
    );
    let counts: Vec<String> = tally
        .classes
        .iter()
        .map(|(c, n)| format!("{c} {n}"))
        .collect();
    outln!("  response classes: {}", counts.join(", "));
    if tally.shadow_failed > 0 {
        outln!(
            "  warning: the Lyapunov shadow left the physical bound for {} member(s): no LLE for them",
            tally.shadow_failed
        );
    }
    if let Some(along) = &sinks.along {
        let assessed = setup.sweep.plan.lyapunov.is_some();
        print_axis_summary(
            &setup.sweep.grid.models,
            along.axis,
            &along.points,
            assessed,
        );
    }
    if let Some(attractors) = &sinks.attractors {
        let points: Vec<_> = attractors.points().cloned().collect();
        ensemble::print_attractors(&setup.sweep.grid, &points);
        ensemble::print_jumps(&setup.sweep.grid, &points);
    }
}

/// The check, the file's end, the plots; an error when the check failed.
fn finish(
    setup: Setup,
    mut sinks: Sinks,
    backend: &FallbackBackend,
    args: &SweepArgs,
    (start_time, doc): (String, &mut serde_json::Map<String, serde_json::Value>),
) -> Result<()> {
    if let Some(Err(error)) = sinks.record.as_mut().map(|r| r.log_tally(&sinks.tally)) {
        abandon(sinks.record);
        return Err(error.into());
    }
    let checks = run_check(&setup.sweep, &sinks.kept);
    let failures = checks.iter().filter(|c| !c.check.passed).count();
    doc.insert("checked".into(), json!(checks.len()));
    doc.insert("check_failures".into(), json!(failures));
    let mut files: Vec<String> = Vec::new();
    let tol = tolerances(&setup.sweep);
    if let Some(Err(error)) = sinks.record.as_mut().map(|r| r.write_checks(&checks, &tol)) {
        abandon(sinks.record);
        return Err(error.into());
    }
    let maps = sinks.maps.map(|m| m.maps()).unwrap_or_default();
    let points = sinks.attractors.map(AttractorSink::into_points);
    if let (Some(record), Some(points)) = (sinks.record.as_mut(), &points) {
        if let Err(error) = record.write_attractors(&setup.sweep.grid, points) {
            abandon(sinks.record);
            return Err(error.into());
        }
    }
    if let (Some(record), Some(path)) = (sinks.record, &setup.out) {
        let r = &record.recorder;
        let (members, checks, logs, map_count) = (
            r.members_written,
            r.checks_written,
            r.logs_written,
            r.maps_written + maps.len() as u64,
        );
        let identity = SweepIdentity::new(&setup.sweep.grid, &setup.sweep.base, &setup.sweep.plan);
        let by_backend = &record.recorder.members_by_backend;
        let provenance = file_provenance(&setup, &backend.info(), start_time, by_backend);
        record.finish(&maps, &provenance, &identity, setup.part, Status::Complete)?;
        outln!(
            "  wrote {} ({members} members, {checks} checks, {logs} log lines, {map_count} maps)",
            path.display()
        );
        files.push(path.display().to_string());
    }
    if let Some(dir) = &args.plot {
        let figures = Figures {
            points: sinks.plots.as_ref().map(|p| p.points.as_slice()),
            maps: &maps,
            attractors: points.as_deref(),
        };
        let written = draw_figures(dir, &setup.sweep, &figures, args.figures.style()?)?;
        for path in written {
            outln!("  wrote {}", path.display());
            files.push(path.display().to_string());
        }
    }
    doc.insert("files".into(), json!(files));
    if failures > 0 {
        bail!("the CPU reference check failed for {failures} member(s)");
    }
    Ok(())
}

/// What a sweep's figures are drawn from (a run's sinks, or a file read back).
pub struct Figures<'a> {
    /// Along one axis without ensembles or continuation.
    pub points: Option<&'a [SweepPoint]>,
    pub maps: &'a [MetricMap],
    /// Ensembles and continuation.
    pub attractors: Option<&'a [PointAttractors]>,
}

/// The figures of `sweep` into `dir`: along one axis the sweep plots, else
/// the maps (none unless over two axes), and the ensemble or continuation
/// figures. `sweep` and `gearsweep plot` both draw through here.
pub fn draw_figures(
    dir: &Path,
    sweep: &Sweep,
    figures: &Figures<'_>,
    style: FigureStyle,
) -> Result<Vec<PathBuf>> {
    let analysis = &sweep.base.analysis;
    let context = SweepContext {
        axis_label: sweep
            .one_axis()
            .map(|a| a.label())
            .unwrap_or("")
            .to_string(),
        conditions: sweep_conditions(&sweep.grid, &sweep.base),
        chaos_lle_per_cycle: analysis.chaos_lle_per_cycle,
        style,
    };
    let mut written = match (figures.points, sweep.one_axis()) {
        (Some(points), Some(_)) => sweep_plots(dir, points, &context)?,
        _ => map_plots(
            dir,
            figures.maps,
            (analysis.period_limit, analysis.chaos_lle_per_cycle),
            (&context.conditions, &context.style),
        )?,
    };
    if let Some(attractors) = figures.attractors {
        written.extend(ensemble::plots(dir, &sweep.grid, attractors, &context)?);
    }
    Ok(written)
}

/// Re-runs the kept members on the CPU f64 reference and prints the table.
fn run_check(sweep: &Sweep, kept: &Kept) -> Vec<Checked> {
    if kept.records.is_empty() {
        return Vec::new();
    }
    let tol = tolerances(sweep);
    let checks = check_kept(sweep, kept, &tol);
    outln!(
        "  check: {} members re-run on the CPU f64 reference; tolerances: {tol}",
        checks.len()
    );
    for line in check_table(&checks).lines() {
        outln!("   {}", line.trim_end());
    }
    let failures = checks.iter().filter(|c| !c.check.passed).count();
    if failures == 0 {
        outln!(
            "  check passed: {} of {} members within tolerance",
            checks.len(),
            checks.len()
        );
    } else {
        errln!(
            "CHECK FAILED: {failures} of {} members outside tolerance (rows marked FAIL above)",
            checks.len()
        );
    }
    checks
}

/// After a stop: the file keeps every completed member, is finished (summary,
/// `sweep` metadata with status "interrupted") and can be resumed.
fn finish_interrupted(
    sinks: Sinks,
    setup: &Setup,
    info: &BackendInfo,
    start_time: String,
) -> Result<()> {
    let (Some(mut record), Some(path)) = (sinks.record, &setup.out) else {
        return Err(Interrupted("interrupted: nothing saved (no --out)".to_string()).into());
    };
    let members = record.recorder.members_written;
    let grid = &setup.sweep.grid;
    let logged = record.log(
        LogLevel::Warning,
        format!(
            "interrupted: {members} of {} members completed and kept",
            grid.len()
        ),
    );
    if let Err(error) = logged {
        abandon(Some(record));
        return Err(error.into());
    }
    let identity = SweepIdentity::new(grid, &setup.sweep.base, &setup.sweep.plan);
    let by_backend = &record.recorder.members_by_backend;
    let provenance = file_provenance(setup, info, start_time, by_backend);
    record.finish(&[], &provenance, &identity, setup.part, Status::Interrupted)?;
    Err(Interrupted(format!(
        "interrupted: kept {members} of {} members in {} (continue with --resume {})",
        grid.len(),
        path.display(),
        path.display()
    ))
    .into())
}

/// This run's provenance, joined with the resumed file's and with the
/// backends its members record.
fn file_provenance(
    setup: &Setup,
    info: &BackendInfo,
    start_time: String,
    by_backend: &BTreeMap<String, u64>,
) -> Provenance {
    let new = provenance(info, start_time);
    let kept = setup.resume.as_ref().map(|r| r.provenance.clone());
    joined_provenance(new, &kept.unwrap_or_default(), by_backend)
}

/// Per model along the axis: the first value classed chaotic (with the LLE
/// `assessed`; without it no member can be), and along speed up to which
/// speed the teeth never leave the drive flank and where back contact first
/// appears (and its share).
fn print_axis_summary(models: &[Variant], axis: SweepAxis, points: &[AxisPoint], assessed: bool) {
    for &model in models {
        let onset = match chaos_onset(points, model) {
            _ if !assessed => "chaos onset not assessed (no --lyapunov)".to_string(),
            Some(v) => format!("first chaotic at {v} {}", axis.unit()),
            None => "no member classed chaotic".to_string(),
        };
        outln!("  {}: {onset}", model.name());
    }
    if axis != SweepAxis::SPEED {
        return;
    }
    for &model in models {
        let full_to = match full_surface_to(points, model) {
            Some(FullSurface::NotAtFirst) => "below the first speed".to_string(),
            Some(FullSurface::UpTo(v)) => format!("up to {v} rpm"),
            Some(FullSurface::WholeAxis(_)) | None => "over the whole sweep".to_string(),
        };
        let back = first_back_contact(points, model)
            .map(|b| {
                format!(
                    "first back contact at {} rpm ({:.4} % of the steps)",
                    b.value,
                    100.0 * b.share
                )
            })
            .unwrap_or_else(|| "no back contact".to_string());
        outln!(
            "  {}: full tooth-surface contact {full_to}; {back}",
            model.name()
        );
    }
}

/// The check's rows as a table without borders (comfy-table), numbers right-aligned.
fn check_table(checks: &[Checked]) -> comfy_table::Table {
    use comfy_table::CellAlignment::{Left, Right};
    let mut table = comfy_table::Table::new();
    table.load_style(comfy_table::presets::NOTHING);
    table.set_header([
        "member",
        "model",
        "rpm",
        "Ra",
        "D",
        "regime",
        "poincaré",
        "shares",
        "LDMF",
        "spread",
        "result",
        "",
    ]);
    for checked in checks {
        table.add_row(check_row(
            &checked.reference,
            &checked.candidate,
            &checked.check,
        ));
    }
    let alignments = [
        Right, Left, Right, Right, Right, Left, Right, Right, Right, Right, Left, Left,
    ];
    for (column, alignment) in table.column_iter_mut().zip(alignments) {
        column.set_cell_alignment(alignment);
    }
    table
}

fn check_row(
    reference: &MemberRecord,
    candidate: &MemberRecord,
    check: &MemberCheck,
) -> Vec<String> {
    let s = &reference.spec;
    let opt = |v: Option<f64>| {
        v.map(|x| format!("{x:.2e}"))
            .unwrap_or_else(|| "-".to_string())
    };
    let regime = if check.diverged.0 || check.diverged.1 {
        "diverged"
    } else if check.periodic {
        "periodic"
    } else if check.reference_distinct <= 32 {
        "sensitive"
    } else {
        "chaotic"
    };
    let lle = match (candidate.lyapunov, reference.lyapunov) {
        (Some(c), Some(r)) => format!(
            "(LLE {:.1} /s here, {:.1} /s on the reference)",
            c.per_second, r.per_second
        ),
        _ => String::new(),
    };
    vec![
        s.index.to_string(),
        s.model.name().to_string(),
        s.speed_rpm.to_string(),
        s.ra_um.to_string(),
        s.dim.to_string(),
        regime.to_string(),
        opt(check.poincare_error),
        format!("{:.2e}", check.share_error),
        format!("{:.2e}", check.ldmf_error),
        opt(check.spread_error),
        (if check.passed { "pass" } else { "FAIL" }).to_string(),
        lle,
    ]
}
