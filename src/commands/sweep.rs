//! `gearsweep sweep`: parses the flags into a library [`Sweep`], runs it on the
//! chosen backend into the record, map, plot and check sinks, and prints what
//! it did; exit codes: 2 for bad input, 130 for an interruption that saved its
//! work, 1 for a failed check or a failure.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use gearsweep::backend::reference_check::Checked;
use gearsweep::job::{JobError, JobEvent, SweepJob, SweepReport, SweepSpec};
use gearsweep::model::Variant;
use gearsweep::output::figure::FigureStyle;
use gearsweep::output::sweep_file::Part;
use gearsweep::output::sweep_plot::{
    map_plots, sweep_conditions, sweep_plots, SweepContext, SweepPoint,
};
use gearsweep::output::sweep_run::ResumeSource;
use gearsweep::output::OutputError;
use gearsweep::sweep::along::{
    chaos_onset, first_back_contact, full_surface_to, AxisPoint, FullSurface,
};
use gearsweep::sweep::attractors::PointAttractors;
use gearsweep::sweep::check::{MemberCheck, Tolerances};
use gearsweep::sweep::keys;
use gearsweep::sweep::maps::MetricMap;
use gearsweep::sweep::resources::gigabytes;
use gearsweep::sweep::study::{GridRequest, StudyTable};
use gearsweep::sweep::{Axis, Backend, BackendInfo, Grid, MemberRecord, Outcome, Sweep, SweepAxis};

use super::ensemble;
use super::stop::Saving;
use super::{command_line, open_backend_in, progress_bar};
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
        initial_over: args.initial_over.clone(),
        continuation: args.continuation.clone(),
        continuation_axis: args.continuation_axis.clone(),
    };
    Ok(GridRequest::of_table(args.model.variants(), study)?.overlaid(flags)?)
}

/// The library job the flags ask for (`gearsweep::job`): the configuration
/// file and the flags over it, the grid, the part, the file and what a
/// resumed file keeps.
fn prepare(args: &SweepArgs) -> Result<SweepJob> {
    let (base, study) = cli::resolve_sweep_base(args)?;
    let grid = grid_request(args, &study)?
        .build(&base)
        .map_err(UsageError::from)?;
    let part = match &args.shard {
        Some(text) => {
            let (k, n) = cli::parse_shard(text)?;
            Part::Shard(k, n)
        }
        None => Part::All,
    };
    let spec = SweepSpec {
        base,
        grid,
        options: args.options(),
        part,
        out: args.out.clone(),
        resume: args.resume.clone(),
        check: args.check,
        figures: args.plot.is_some(),
        command_line: command_line(),
        stop: super::stop::token(),
        compression: super::compression()?,
        limits: args
            .limits
            .limits(args.out.as_deref().or(args.resume.as_deref())),
    };
    SweepJob::prepare(spec).map_err(job_error)
}

/// A job's error with the exit code its kind asks for (2 for bad input).
pub fn job_error(error: JobError) -> anyhow::Error {
    match error {
        JobError::Input(e) => UsageError::from(e).into(),
        JobError::Model(e) => UsageError::from(e).into(),
        JobError::Output(e) => e.into(),
        JobError::Sweep(e) => e.into(),
        kept @ JobError::Kept { .. } => anyhow::Error::msg(kept.to_string()),
    }
}

fn print_header(job: &SweepJob, info: &BackendInfo, args: &SweepArgs) {
    let (grid, plan) = (&job.sweep.grid, &job.sweep.plan);
    outln!(
        "gearsweep sweep: {} ({}), {} + {} cycles × {} steps = {:.3e} member-steps{}",
        plural(grid.len() as usize, "member", "members"),
        grid_shape(grid),
        plan.transient_cycles,
        plan.recorded_cycles,
        plan.steps_per_cycle,
        job.sweep.total_steps() as f64,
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
    let selected = job.sweep.selection.len();
    if selected != grid.len() {
        outln!(
            "  this run: {selected} of the {} members ({})",
            grid.len(),
            match (&args.resume, job.part) {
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

/// What the job says while it runs, on the terminal.
fn print_event(event: JobEvent<'_>) {
    match event {
        JobEvent::Estimate(estimate) => outln!(
            "  estimate: about {} of record, {} of memory (the members' summaries and the chunk in flight)",
            gigabytes(estimate.record_bytes),
            gigabytes(estimate.memory_bytes)
        ),
        JobEvent::CheckSkipped => {
            outln!("  check skipped: the CPU backend is the f64 reference")
        }
        JobEvent::Kept {
            members,
            path,
            source: ResumeSource::File,
        } => outln!("  kept {members} members from {}", path.display()),
        JobEvent::Kept {
            members,
            path,
            source: ResumeSource::Partial,
        } => outln!(
            "  kept {members} members from {}, left by a run that was killed (the members it was writing are run again)",
            path.display()
        ),
        JobEvent::NothingToDraw { swept } => outln!(
            "  notice: --plot draws sweeps along one axis and maps over two; this grid sweeps {swept}"
        ),
        JobEvent::Notice(text) => errln!("notice: {text}"),
        JobEvent::Checking { .. } => {}
    }
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let mut job = prepare(args)?;
    let swept: Vec<&str> = job
        .sweep
        .grid
        .swept_axes()
        .iter()
        .map(|a| a.key.name)
        .collect();
    job.table1 = gearsweep::paper::table1::sweep_label(&job.sweep.base, &swept);
    if let Some((path, members)) = job.complete_already() {
        // Refused while another run holds the file (it may be rewriting it).
        let _held = gearsweep::output::lock::OutputLock::acquire(path, &super::command_line())?;
        outln!(
            "gearsweep sweep: {} is complete ({members} members): nothing to run, and the file is left as it is (`gearsweep inspect` and `gearsweep plot` read it)",
            path.display()
        );
        return Ok(());
    }
    let (mut backend, notice) = open_backend_in(args.backend, args.precision)?;
    let info = backend.info();
    print_header(&job, &info, args);
    // The Table 1 notices, printed and logged in the record after the
    // backend's.
    job.notices = gearsweep::paper::table1::notices(&job.sweep.base);
    for text in &job.notices {
        errln!("notice: {text}");
    }
    let sweep = job.sweep.clone();
    // Ctrl-C and SIGTERM from here on: drop the chunk in flight, keep what is done.
    let _saving = Saving::begin("dropping the chunk in flight, saving the completed members");
    let bar = progress_bar(sweep.total_steps());
    let ran = job.run(&mut backend, notice, &mut [], &mut print_event, &|n| {
        bar.inc(n)
    });
    bar.finish_and_clear();
    let report = ran.map_err(job_error)?;
    if report.outcome == Outcome::Interrupted {
        return Err(Interrupted(report.interrupted_message("--resume", "--out")).into());
    }
    print_results(&sweep, &report);
    let mut doc = document(&sweep, &report);
    let finished = finish(&sweep, &report, args, &mut doc);
    doc.insert("passed".into(), json!(finished.is_ok()));
    json(&serde_json::Value::Object(doc));
    finished
}

/// The `--json` document of a sweep so far (docs/OUTPUT.md): the grid, the
/// backend, the timing, the classes, the along-axis landmarks.
fn document(sweep: &Sweep, report: &SweepReport) -> serde_json::Map<String, serde_json::Value> {
    let (tally, info, seconds) = (&report.tally, &report.info, report.seconds);
    let axes: Vec<&str> = sweep.grid.swept_axes().iter().map(|a| a.key.name).collect();
    let models: Vec<&str> = sweep.grid.models.iter().map(|m| m.name()).collect();
    let onsets: serde_json::Map<String, serde_json::Value> = match &report.along {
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

/// The counts, the along-axis summary, the attractors.
fn print_results(sweep: &Sweep, report: &SweepReport) {
    let tally = &report.tally;
    outln!(
        "  integrated in {:.1} s: {:.3e} member-steps/s; {} member(s) diverged",
        report.seconds,
        sweep.total_steps() as f64 / report.seconds,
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
    if let Some(along) = &report.along {
        let assessed = sweep.plan.lyapunov.is_some();
        print_axis_summary(&sweep.grid.models, along.axis, &along.points, assessed);
    }
    if let Some(points) = &report.attractors {
        ensemble::print_attractors(&sweep.grid, points);
        ensemble::print_jumps(&sweep.grid, points);
    }
}

/// The check's table, the file written, the plots; an error when the check
/// failed.
fn finish(
    sweep: &Sweep,
    report: &SweepReport,
    args: &SweepArgs,
    doc: &mut serde_json::Map<String, serde_json::Value>,
) -> Result<()> {
    let class_of = |r: &MemberRecord| {
        r.metrics(sweep.base.run.poincare_tolerance, &sweep.base.analysis)
            .class_label()
    };
    print_check(&report.checks, &report.tolerances, &class_of);
    let failures = report.checks.iter().filter(|c| !c.check.passed).count();
    doc.insert("checked".into(), json!(report.checks.len()));
    doc.insert("check_failures".into(), json!(failures));
    let mut files: Vec<String> = Vec::new();
    if let Some(w) = &report.written {
        outln!(
            "  wrote {} ({} members, {} checks, {} log lines, {} maps)",
            w.path.display(),
            w.members,
            w.checks,
            w.logs,
            w.maps
        );
        files.push(w.path.display().to_string());
    }
    if let Some(dir) = &args.plot {
        let figures = Figures {
            points: report.plot_points.as_deref(),
            maps: &report.maps,
            attractors: report.attractors.as_deref(),
        };
        // A stop while the figures are drawn ends the drawing (exit 130).
        let style = FigureStyle {
            stop: Some(super::stop::token()),
            ..args.figures.style()?
        };
        let written = match draw_figures(dir, sweep, &figures, style) {
            Err(e) if matches!(e.downcast_ref(), Some(OutputError::Stopped)) => {
                return Err(Interrupted(format!(
                    "interrupted while the figures were drawn: {} is complete; the figures written are whole, the rest were not drawn (`gearsweep plot` draws them from the file)",
                    report.written.as_ref().map_or("the sweep".to_string(), |w| w.path.display().to_string())
                ))
                .into())
            }
            drawn => drawn?,
        };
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
        paper: None,
    };
    let mut written = match (figures.points, sweep.one_axis()) {
        (Some(points), Some(_)) => sweep_plots(dir, points, &context)?,
        _ => map_plots(
            dir,
            figures.maps,
            (analysis.period_limit, analysis.chaos_lle_per_cycle),
            (&context.conditions, &context.style, &sweep.base),
        )?,
    };
    if let Some(attractors) = figures.attractors {
        written.extend(ensemble::plots(
            dir,
            (&sweep.grid, analysis.period_limit),
            attractors,
            &context,
        )?);
    }
    Ok(written)
}

/// The check's table and verdict (nothing when no member was checked).
fn print_check(checks: &[Checked], tol: &Tolerances, class_of: &dyn Fn(&MemberRecord) -> String) {
    if checks.is_empty() {
        return;
    }
    outln!(
        "  check: {} members re-run on the CPU f64 reference; tolerances: {tol}",
        checks.len()
    );
    for line in check_table(checks, class_of).lines() {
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

/// The check's rows as a table without borders (comfy-table), numbers
/// right-aligned; `class_of` names a record's class as the classifier does
/// (the run's Poincaré tolerance and `[analysis]`).
fn check_table(
    checks: &[Checked],
    class_of: &dyn Fn(&MemberRecord) -> String,
) -> comfy_table::Table {
    use comfy_table::CellAlignment::{Left, Right};
    let mut table = comfy_table::Table::new();
    table.load_style(comfy_table::presets::NOTHING);
    table.set_header([
        "member",
        "model",
        "rpm",
        "Ra",
        "D",
        "class",
        "compared",
        "poincaré",
        "shares",
        "LDMF",
        "spread",
        "result",
        "",
    ]);
    for checked in checks {
        let classes = (class_of(&checked.reference), class_of(&checked.candidate));
        table.add_row(check_row(
            &checked.reference,
            &checked.candidate,
            &checked.check,
            classes,
        ));
    }
    let alignments = [
        Right, Left, Right, Right, Right, Left, Left, Right, Right, Right, Right, Left, Left,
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
    classes: (String, String),
) -> Vec<String> {
    let s = &reference.spec;
    let opt = |v: Option<f64>| {
        v.map(|x| format!("{x:.2e}"))
            .unwrap_or_else(|| "-".to_string())
    };
    let (class, compared) = check_regime(check, classes);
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
        class,
        compared.to_string(),
        opt(check.poincare_error),
        format!("{:.2e}", check.share_error),
        format!("{:.2e}", check.ldmf_error),
        opt(check.spread_error),
        (if check.passed { "pass" } else { "FAIL" }).to_string(),
        lle,
    ]
}

/// A checked member's class and how it was compared. The class is the
/// reference's as the classifier names it (period-n, quasi-periodic,
/// chaotic, aperiodic, unresolved, diverged; "(here: …)" where the
/// candidate's differs), not the check's own split: a member that is not
/// robustly periodic is compared by its statistics whatever it is classed
/// ("statistics, not reproduced" where a perturbed reference run left its
/// orbit), a robustly periodic one by its orbit.
fn check_regime(
    check: &MemberCheck,
    (reference, candidate): (String, String),
) -> (String, &'static str) {
    let class = if candidate == reference {
        reference
    } else {
        format!("{reference} (here: {candidate})")
    };
    let compared = if check.diverged.0 || check.diverged.1 {
        "divergence"
    } else if check.periodic {
        "orbit"
    } else if check.sensitive {
        "statistics, not reproduced"
    } else {
        "statistics"
    };
    (class, compared)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(periodic: bool, sensitive: bool, diverged: (bool, bool)) -> MemberCheck {
        MemberCheck {
            index: 0,
            periodic,
            sensitive,
            reference_distinct: if periodic { 1 } else { 64 },
            poincare_error: None,
            share_error: 0.0,
            ldmf_error: 0.0,
            spread_error: None,
            diverged,
            passed: true,
        }
    }

    /// A member that is not robustly periodic is named by its class (a
    /// quasi-periodic member with a negative LLE is not "chaotic"), and how
    /// it was compared is said apart.
    #[test]
    fn the_check_table_names_each_member_by_its_class() {
        let named = |c: &MemberCheck, r: &str, h: &str| check_regime(c, (r.into(), h.into()));
        let statistics = check(false, false, (false, false));
        for class in [
            "quasi-periodic",
            "unresolved",
            "aperiodic",
            "chaotic",
            "period-3",
        ] {
            assert_eq!(
                named(&statistics, class, class),
                (class.to_string(), "statistics")
            );
        }
        assert_eq!(
            named(&check(false, true, (false, false)), "period-2", "period-2"),
            ("period-2".to_string(), "statistics, not reproduced")
        );
        assert_eq!(
            named(&check(true, false, (false, false)), "period-1", "period-1"),
            ("period-1".to_string(), "orbit")
        );
        assert_eq!(
            named(&statistics, "quasi-periodic", "chaotic"),
            ("quasi-periodic (here: chaotic)".to_string(), "statistics")
        );
        assert_eq!(
            named(&check(false, false, (true, true)), "diverged", "diverged"),
            ("diverged".to_string(), "divergence")
        );
    }
}
