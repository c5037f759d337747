//! `gearsweep sweep`: a grid of members on the chosen backend, streamed to MCAP
//! chunk by chunk, then checked against the CPU f64 reference.

use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

use anyhow::{bail, Result};
use rayon::prelude::*;

use gearsweep::analysis::classify::ResponseClass;
use std::sync::{Arc, Mutex};

use gearsweep::backend::cpu::{reference_twins, sweep_member, CpuBackend};
use gearsweep::model::Variant;
use gearsweep::output::foxglove::LogLevel;
use gearsweep::output::plot::{map_plots, sweep_plots, SweepPoint};
use gearsweep::output::run_file::now_utc;
use gearsweep::output::sweep_file::{
    read_sweep_parts, summary_map_row, Part, Status, SweepIdentity, SweepRecorder,
};
use gearsweep::sweep::check::{check_indices, compare, MemberCheck, Tolerances};
use gearsweep::sweep::maps::MapCollector;
use gearsweep::sweep::{
    jobs, parse_axis, request_stop, run_members, shard_range, Backend, BackendError, Grid,
    MemberRecord, MemberSpec, RunPlan, Selection, SweepAxis,
};

use super::{progress_bar, provenance, select_backend};
use crate::cli::{self, Interrupted, SweepArgs, UsageError};

/// Beyond this many members a sweep is a typing error.
const MAX_MEMBERS: u64 = 1_000_000_000;

fn axis(which: SweepAxis, text: &Option<String>, default: f64) -> Result<Vec<f64>, UsageError> {
    match text {
        Some(text) => parse_axis(which, text).map_err(UsageError::from),
        None => Ok(vec![default]),
    }
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let base = cli::resolve_sweep_base(args)?;
    let speeds = axis(SweepAxis::Speed, &args.speed, base.run.speed_rpm)?;
    let ras = axis(SweepAxis::Ra, &args.ra, base.surface.ra_1_um)?;
    let dims = axis(SweepAxis::Dim, &args.dim, base.surface.dim_1)?;
    let grid =
        Grid::new(args.model.variants(), speeds, ras, dims, &base).map_err(UsageError::from)?;
    if grid.len() > MAX_MEMBERS {
        return Err(UsageError(format!(
            "invalid parameter grid size = {} members: allowed at most {MAX_MEMBERS}",
            grid.len()
        ))
        .into());
    }
    let swept = grid.swept_axes();
    // A 1D sweep (or a single member) keeps the DTE series for its spectra.
    let one_axis = match swept.as_slice() {
        [axis] => Some(*axis),
        [] => Some(SweepAxis::Speed),
        _ => None,
    };
    let time_axis = match swept.as_slice() {
        [axis] => Some(*axis),
        _ => None,
    };
    let plan = RunPlan::new(&base, args.poincare, args.dispatch_cycles)
        .with_lyapunov(&base, args.lyapunov)
        .with_series(&base, one_axis.is_some() || args.spectrum);
    let identity = SweepIdentity::new(&grid, &base, &plan);
    let part = match &args.shard {
        Some(text) => {
            let (k, n) = cli::parse_shard(text)?;
            Part::Shard(k, n)
        }
        None => Part::All,
    };
    let range = match part {
        Part::All => 0..grid.len(),
        Part::Shard(k, n) => shard_range(grid.len(), k, n),
    };
    let out = match (&args.out, &args.resume) {
        (Some(out), Some(resume)) if out != resume => {
            return Err(UsageError(format!(
                "invalid parameter --out = {}: a resumed sweep completes its own file (--resume {}); leave --out out",
                out.display(),
                resume.display()
            ))
            .into())
        }
        (out, resume) => out.clone().or_else(|| resume.clone()),
    };
    let selection = match &args.resume {
        Some(path) => resume_selection(path, &identity, part, range)?,
        None => Selection::Range(range),
    };
    let (primary, notice) = select_backend(args.backend)?;
    let notices = Arc::new(Mutex::new(notice.into_iter().collect::<Vec<String>>()));
    let mut backend = FallbackBackend::new(primary, notices.clone());
    let info = backend.info();
    let total_steps = selection.len() * plan.member_steps();
    println!(
        "gearsweep sweep: {} members ({} models × {} speeds × {} Ra × {} D), {} + {} cycles × {} steps = {:.3e} member-steps{}",
        grid.len(),
        grid.models.len(),
        grid.speeds_rpm.len(),
        grid.ras_um.len(),
        grid.dims.len(),
        plan.transient_cycles,
        plan.recorded_cycles,
        plan.steps_per_cycle,
        total_steps as f64,
        if plan.lyapunov.is_some() { ", with the Lyapunov shadow" } else { "" }
    );
    println!(
        "  backend {}: {} ({})",
        info.backend, info.adapter, info.precision
    );
    if selection.len() != grid.len() {
        println!(
            "  this run: {} of the {} members ({})",
            selection.len(),
            grid.len(),
            match (&args.resume, part) {
                (Some(path), _) => format!("the rest of {}", path.display()),
                (None, Part::Shard(k, n)) => format!("shard {k}/{n}"),
                (None, Part::All) => "all".to_string(),
            }
        );
    }
    check_resources(
        &selection,
        &plan,
        &base,
        one_axis.is_some(),
        args.plot.is_some(),
        out.as_deref(),
    )?;
    // Ctrl-C and SIGTERM: drop the chunk in flight, keep what is done.
    let _ = ctrlc::set_handler(|| {
        eprintln!("\nstopping: dropping the chunk in flight, saving the completed members…");
        request_stop();
    });

    let start_time = now_utc();
    let clock = Instant::now();
    let checked: BTreeSet<u64> = if info.backend == "cpu" {
        if args.check > 0 {
            println!("  check skipped: the CPU backend is the f64 reference");
        }
        BTreeSet::new()
    } else {
        let todo: BTreeSet<u64> = match &selection {
            Selection::Range(r) => check_indices(grid.len(), args.check)
                .into_iter()
                .filter(|i| r.contains(i))
                .collect(),
            Selection::Indices(v) => {
                let set: BTreeSet<u64> = v.iter().copied().collect();
                check_indices(grid.len(), args.check)
                    .into_iter()
                    .filter(|i| set.contains(i))
                    .collect()
            }
        };
        todo
    };
    let tolerance = base.run.poincare_tolerance;
    let limits = base.analysis.clone();
    let mut recorder = match &out {
        Some(path) => Some(SweepRecorder::create(path, &base, time_axis)?),
        None => None,
    };
    if let Some(recorder) = recorder.as_mut() {
        recorder.log(
            LogLevel::Info,
            0,
            format!(
                "sweep of {} members on {} ({}, {})",
                grid.len(),
                info.backend,
                info.adapter,
                info.precision
            ),
        )?;
    }
    let mut kept: BTreeMap<u64, MemberRecord> = BTreeMap::new();
    let mut diverged: Vec<MemberSpec> = Vec::new();
    let mut shadow_failed = 0u64;
    let mut maps = MapCollector::new(&grid, limits.period_limit);
    if let (Some(path), Some(recorder)) = (&args.resume, recorder.as_mut()) {
        let copied = recorder.copy_from(path, |summary| {
            if let Some(maps) = maps.as_mut() {
                maps.add_row(summary.index, summary_map_row(summary));
            }
        })?;
        println!("  kept {copied} members from {}", path.display());
    }
    if args.plot.is_some() && one_axis.is_none() && maps.is_none() {
        println!(
            "  notice: --plot draws sweeps along one axis and maps over two; this grid sweeps {}",
            swept.len()
        );
    }
    let mut plot_points: Vec<SweepPoint> = Vec::new();
    // Along one axis: each member's class and shares, for the summary.
    let mut along: Vec<(Variant, f64, [f64; 3], ResponseClass)> = Vec::new();
    let mut classes: BTreeMap<String, u64> = BTreeMap::new();
    let bar = progress_bar(total_steps);
    let outcome = run_members(
        &grid,
        &base,
        &plan,
        &mut backend,
        &selection,
        args.chunk,
        &|n| bar.inc(n),
        |record| -> Result<()> {
            let spec = record.spec;
            for notice in notices
                .lock()
                .map(|mut n| std::mem::take(&mut *n))
                .unwrap_or_default()
            {
                if let Some(recorder) = recorder.as_mut() {
                    recorder.log(LogLevel::Warning, 0, notice)?;
                }
            }
            let analysed = record.analyse(tolerance, &limits);
            let metrics = analysed.metrics;
            *classes.entry(class_group(metrics.class)).or_default() += 1;
            if record.diverged() {
                diverged.push(spec);
            } else if record.lyapunov_requested && record.lyapunov.is_none() {
                shadow_failed += 1;
            }
            if let Some(recorder) = recorder.as_mut() {
                recorder.write_member(&record, &analysed, &plan)?;
                if record.diverged() && diverged.len() <= MAX_LOGGED_MEMBERS {
                    let t = recorder.log_time(&spec);
                    recorder.log(
                        LogLevel::Warning,
                        t,
                        format!(
                            "member {} ({} model, {} rpm, Ra {} µm, D {}) diverged in mesh cycle {}",
                            spec.index,
                            spec.model.name(),
                            spec.speed_rpm,
                            spec.ra_um,
                            spec.dim,
                            record.diverged_cycle.unwrap_or(0)
                        ),
                    )?;
                }
            }
            if let Some(maps) = maps.as_mut() {
                maps.add(&spec, &metrics);
            }
            if let Some(axis) = one_axis {
                along.push((
                    spec.model,
                    axis.value(&spec),
                    record.shares(),
                    metrics.class,
                ));
                if args.plot.is_some() {
                    plot_points.push(SweepPoint::new(
                        &record,
                        &analysed,
                        axis.value(&spec),
                        &plan,
                    ));
                }
            }
            if checked.contains(&spec.index) {
                kept.insert(spec.index, record);
            }
            Ok(())
        },
    );
    bar.finish_and_clear();
    let stopped = match outcome {
        Ok(()) => false,
        Err(error)
            if matches!(
                error.downcast_ref::<BackendError>(),
                Some(BackendError::Stopped)
            ) =>
        {
            true
        }
        Err(error) => {
            if let Some(recorder) = recorder {
                recorder.abandon();
            }
            return Err(error);
        }
    };
    if stopped {
        return finish_interrupted(recorder, &out, &identity, part, &info, start_time, &grid);
    }
    let info = backend.info();
    let seconds = clock.elapsed().as_secs_f64();
    println!(
        "  integrated in {seconds:.1} s: {:.3e} member-steps/s; {} member(s) diverged",
        total_steps as f64 / seconds,
        diverged.len()
    );
    let counts: Vec<String> = classes.iter().map(|(c, n)| format!("{c} {n}")).collect();
    println!("  response classes: {}", counts.join(", "));
    if shadow_failed > 0 {
        println!("  warning: the Lyapunov shadow left the physical bound for {shadow_failed} member(s): no LLE for them");
    }
    if let Some(recorder) = recorder.as_mut() {
        if diverged.len() > MAX_LOGGED_MEMBERS {
            recorder.log(
                LogLevel::Warning,
                0,
                format!(
                    "{} members diverged in all (the first {MAX_LOGGED_MEMBERS} are logged one by one)",
                    diverged.len()
                ),
            )?;
        }
        if shadow_failed > 0 {
            recorder.log(
                LogLevel::Warning,
                0,
                format!("the Lyapunov shadow left the physical bound for {shadow_failed} member(s): no LLE for them"),
            )?;
        }
    }

    if let Some(axis) = one_axis {
        print_axis_summary(&grid.models, axis, &along);
    }

    let mut failures = 0;
    if !checked.is_empty() {
        let tol = Tolerances::new(
            plan.steps_per_cycle,
            plan.recorded_cycles,
            plan.poincare_k,
            tolerance,
        );
        let check_jobs: Vec<_> = checked
            .iter()
            .flat_map(|&i| jobs(&grid, &base, i..i + 1))
            .collect();
        let references: Vec<(MemberRecord, Vec<MemberRecord>)> = check_jobs
            .par_iter()
            .map(|job| {
                let twins = reference_twins(job, &plan, &tol.perturbations_um);
                (sweep_member::<f64>(job, &plan), twins)
            })
            .collect();
        print_check_header(checked.len(), &tol);
        for (reference, twins) in &references {
            let candidate = kept
                .get(&reference.spec.index)
                .expect("invariant: every checked member was kept");
            let check = compare(candidate, reference, twins, &tol);
            print_check_row(reference, candidate, &check);
            if !check.passed {
                failures += 1;
            }
            if let Some(recorder) = recorder.as_mut() {
                recorder.write_check(&reference.spec, &check, &tol)?;
                if !check.passed {
                    let t = recorder.log_time(&reference.spec);
                    recorder.log(
                        LogLevel::Error,
                        t,
                        format!(
                            "check failed: member {} differs from the CPU f64 reference beyond the tolerances",
                            reference.spec.index
                        ),
                    )?;
                }
            }
        }
        if failures == 0 {
            println!(
                "  check passed: {} of {} members within tolerance",
                references.len(),
                references.len()
            );
        } else {
            eprintln!(
                "CHECK FAILED: {failures} of {} members outside tolerance (rows marked FAIL above)",
                references.len()
            );
        }
    }

    let maps = maps.map(|m| m.maps()).unwrap_or_default();
    if let (Some(mut recorder), Some(path)) = (recorder, &out) {
        for map in &maps {
            recorder.write_map(map)?;
        }
        let provenance = provenance(&info, start_time);
        let (members, checks, logs, map_count) = (
            recorder.members_written,
            recorder.checks_written,
            recorder.logs_written,
            recorder.maps_written,
        );
        recorder.finish(&provenance, &identity, part, Status::Complete)?;
        println!(
            "  wrote {} ({members} members, {checks} checks, {logs} log lines, {map_count} maps)",
            path.display()
        );
    }
    if let Some(dir) = &args.plot {
        let written = match one_axis {
            Some(axis) => sweep_plots(dir, axis.label(), &plot_points)?,
            None => map_plots(dir, &maps, limits.period_limit)?,
        };
        for path in written {
            println!("  wrote {}", path.display());
        }
    }
    if failures > 0 {
        bail!("the CPU reference check failed for {failures} member(s)");
    }
    Ok(())
}

/// Bytes of the MCAP record per member (messages with their record and index
/// overhead, about 40 bytes each): the summary, the Poincaré points and, along
/// one axis, the bifurcation points and the spectrum.
fn record_bytes_per_member(plan: &RunPlan, base: &gearsweep::model::Config, one_axis: bool) -> u64 {
    let k = plan.poincare_k as u64;
    let bins = if plan.series_per_cycle > 0 {
        (base.analysis.spectrum_max_order * plan.recorded_cycles as f64) as u64 + 1
    } else {
        0
    };
    let mut bytes = 450 + (16 * k + 80);
    if one_axis {
        bytes += k * 80 + 4 * bins + 100;
    }
    bytes
}

/// Host bytes the run holds per member until it ends: the map values, the
/// along-axis summary and, with --plot along one axis, the plotted points
/// and spectrum.
fn memory_bytes_per_member(
    plan: &RunPlan,
    base: &gearsweep::model::Config,
    one_axis: bool,
    plot: bool,
) -> u64 {
    let bins = (base.analysis.spectrum_max_order * plan.recorded_cycles as f64) as u64 + 1;
    let mut bytes = 6 * 8 + 8;
    if one_axis {
        bytes += 48;
        if plot {
            bytes += 8 * plan.poincare_k as u64 + 4 * bins + 96;
        }
    }
    bytes
}

/// Free bytes on the file system of `dir` (`df -Pk`), if it can be told.
fn free_disk_bytes(dir: &std::path::Path) -> Option<u64> {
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

fn gigabytes(bytes: u64) -> String {
    if bytes >= 1_000_000_000 {
        format!("{:.2} GB", bytes as f64 / 1e9)
    } else {
        format!("{:.1} MB", bytes as f64 / 1e6)
    }
}

/// Refuses, before any work, a grid whose record would not fit on the disk or
/// whose per-member summaries would not fit in memory; prints the estimate.
fn check_resources(
    selection: &Selection,
    plan: &RunPlan,
    base: &gearsweep::model::Config,
    one_axis: bool,
    plot: bool,
    out: Option<&std::path::Path>,
) -> Result<()> {
    let members = selection.len();
    let memory = members * memory_bytes_per_member(plan, base, one_axis, plot);
    if let Some(available) = available_memory_bytes() {
        if memory > available {
            return Err(UsageError(format!(
                "invalid parameter grid size = {members} members: the run would hold about {} in memory{}, and {} is available; split it with --shard K/N",
                gigabytes(memory),
                if plot && one_axis { " (with --plot: drop it, or split the sweep)" } else { "" },
                gigabytes(available)
            ))
            .into());
        }
    }
    if let Some(path) = out {
        let record = members * record_bytes_per_member(plan, base, one_axis);
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        if let Some(free) = free_disk_bytes(&dir) {
            if record > free {
                return Err(UsageError(format!(
                    "invalid parameter --out = {}: the record of {members} members needs about {}, and {} has {} free",
                    path.display(),
                    gigabytes(record),
                    dir.display(),
                    gigabytes(free)
                ))
                .into());
            }
        }
        println!(
            "  estimate: about {} of record, {} of memory for the members' summaries",
            gigabytes(record),
            gigabytes(memory)
        );
    }
    Ok(())
}

/// The members a resumed sweep still lacks; refuses a file of another sweep.
fn resume_selection(
    path: &std::path::Path,
    identity: &SweepIdentity,
    part: Part,
    range: std::ops::Range<u64>,
) -> Result<Selection> {
    let parts = read_sweep_parts(path).map_err(|e| {
        UsageError(format!(
            "invalid parameter --resume = {}: {e:#}",
            path.display()
        ))
    })?;
    let mut differences = parts.identity.differences(identity);
    if parts.part != part {
        differences.push("--shard".to_string());
    }
    if !differences.is_empty() {
        return Err(UsageError(format!(
            "invalid parameter --resume = {}: it holds another sweep (it differs in {}); resume with the configuration, axes and flags it was started with",
            path.display(),
            differences.join(", ")
        ))
        .into());
    }
    let missing: Vec<u64> = range.filter(|i| !parts.members.contains(i)).collect();
    Ok(Selection::Indices(missing))
}

/// After a stop: the file keeps every completed member, is finished (summary,
/// `sweep` metadata with status "interrupted") and can be resumed.
fn finish_interrupted(
    recorder: Option<SweepRecorder>,
    out: &Option<std::path::PathBuf>,
    identity: &SweepIdentity,
    part: Part,
    info: &gearsweep::sweep::BackendInfo,
    start_time: String,
    grid: &Grid,
) -> Result<()> {
    let (Some(mut recorder), Some(path)) = (recorder, out) else {
        return Err(Interrupted("interrupted: nothing saved (no --out)".to_string()).into());
    };
    let members = recorder.members_written;
    recorder.log(
        LogLevel::Warning,
        0,
        format!(
            "interrupted: {members} of {} members completed and kept",
            grid.len()
        ),
    )?;
    let provenance = provenance(info, start_time);
    recorder.finish(&provenance, identity, part, Status::Interrupted)?;
    Err(Interrupted(format!(
        "interrupted: kept {members} of {} members in {} (continue with --resume {})",
        grid.len(),
        path.display(),
        path.display()
    ))
    .into())
}

/// The chosen backend, falling back to the CPU reference for the rest of the
/// sweep when the device fails (lost, out of memory, a kernel that does not
/// build): the failed chunk is re-run on the CPU, completed chunks are kept,
/// and the notice goes to the terminal and to `notices` (the file's `/log`).
struct FallbackBackend {
    primary: Box<dyn Backend>,
    cpu: Option<CpuBackend>,
    notices: Arc<Mutex<Vec<String>>>,
}

impl FallbackBackend {
    fn new(primary: Box<dyn Backend>, notices: Arc<Mutex<Vec<String>>>) -> FallbackBackend {
        FallbackBackend {
            primary,
            cpu: None,
            notices,
        }
    }
}

impl Backend for FallbackBackend {
    fn info(&self) -> gearsweep::sweep::BackendInfo {
        let mut info = self.primary.info();
        if self.cpu.is_some() {
            info.backend = format!("{}, then cpu after a device fault", info.backend);
            info.precision = format!("{}, then f64", info.precision);
        }
        info
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        match &self.cpu {
            Some(cpu) => cpu.max_chunk_members(plan),
            None => self.primary.max_chunk_members(plan),
        }
    }

    fn integrate(
        &mut self,
        jobs: &[gearsweep::sweep::MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        if let Some(cpu) = self.cpu.as_mut() {
            return cpu.integrate(jobs, plan, progress);
        }
        match self.primary.integrate(jobs, plan, progress) {
            Err(BackendError::Device(error)) => {
                let notice = format!(
                    "device fault ({error}); members from {} on run on the CPU backend (f64)",
                    jobs.first().map(|j| j.spec.index).unwrap_or(0)
                );
                eprintln!("notice: {notice}");
                if let Ok(mut notices) = self.notices.lock() {
                    notices.push(notice);
                }
                let cpu = self.cpu.insert(CpuBackend);
                cpu.integrate(jobs, plan, progress)
            }
            other => other,
        }
    }
}

/// Diverged members logged one by one at most; the rest are counted.
const MAX_LOGGED_MEMBERS: usize = 100;

/// The class for the printed counts: every period-n is counted under its n.
fn class_group(class: ResponseClass) -> String {
    class.name()
}

/// Per model along the axis: the first value classed chaotic, how the classes
/// split, and along speed the contact summary.
fn print_axis_summary(
    models: &[Variant],
    axis: SweepAxis,
    along: &[(Variant, f64, [f64; 3], ResponseClass)],
) {
    for &model in models {
        let mut rows: Vec<&(Variant, f64, [f64; 3], ResponseClass)> =
            along.iter().filter(|c| c.0 == model).collect();
        rows.sort_by(|a, b| a.1.total_cmp(&b.1));
        let onset = rows
            .iter()
            .find(|c| c.3 == ResponseClass::Chaotic)
            .map(|c| format!("first chaotic at {} {}", c.1, axis_unit(axis)))
            .unwrap_or_else(|| "no member classed chaotic".to_string());
        println!("  {}: {onset}", model.name());
    }
    if axis == SweepAxis::Speed {
        let contact: Vec<(Variant, f64, [f64; 3])> =
            along.iter().map(|c| (c.0, c.1, c.2)).collect();
        print_contact_summary(models, &contact);
    }
}

fn axis_unit(axis: SweepAxis) -> &'static str {
    match axis {
        SweepAxis::Speed => "rpm",
        SweepAxis::Ra => "µm Ra",
        SweepAxis::Dim => "(D)",
    }
}

/// Per model along the speed axis: up to which speed the teeth never leave the
/// drive flank, and where back contact first appears (and its share).
fn print_contact_summary(models: &[Variant], contact: &[(Variant, f64, [f64; 3])]) {
    for &model in models {
        let mut rows: Vec<&(Variant, f64, [f64; 3])> =
            contact.iter().filter(|c| c.0 == model).collect();
        rows.sort_by(|a, b| a.1.total_cmp(&b.1));
        let lost = rows.iter().position(|c| c.2[0] < 1.0);
        let full_to = match lost {
            Some(0) => "below the first speed".to_string(),
            Some(i) => format!("up to {} rpm", rows[i - 1].1),
            None => "over the whole sweep".to_string(),
        };
        let back = rows
            .iter()
            .find(|c| c.2[2] > 0.0)
            .map(|c| {
                format!(
                    "first back contact at {} rpm ({:.4} % of the steps)",
                    c.1,
                    100.0 * c.2[2]
                )
            })
            .unwrap_or_else(|| "no back contact".to_string());
        println!(
            "  {}: full tooth-surface contact {full_to}; {back}",
            model.name()
        );
    }
}

fn print_check_header(count: usize, tol: &Tolerances) {
    println!(
        "  check: {count} members re-run on the CPU f64 reference (and from r + {:?} µm); tolerances: periodic (≤ {} distinct points, reproduced by the perturbed runs) Poincaré sets {:.0e} of the range, shares {:.4}, LDMF {:.0}%; otherwise shares {:.3}, LDMF and Poincaré spread (std of q) {:.0}%, or {}× the perturbed runs' largest difference",
        tol.perturbations_um,
        tol.periodic_limit,
        tol.poincare_periodic,
        tol.share_periodic,
        100.0 * tol.ldmf_periodic,
        tol.share_chaotic,
        100.0 * tol.extreme_chaotic,
        tol.reproducibility_factor
    );
    println!(
        "    {:>7}  {:<11} {:>8} {:>5} {:>5}  {:<8} {:>9} {:>9} {:>9} {:>9}  result",
        "member", "model", "rpm", "Ra", "D", "regime", "poincaré", "shares", "LDMF", "spread"
    );
}

fn print_check_row(reference: &MemberRecord, candidate: &MemberRecord, check: &MemberCheck) {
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
    println!(
        "    {:>7}  {:<11} {:>8} {:>5} {:>5}  {:<8} {:>9} {:>9.2e} {:>9.2e} {:>9}  {}{}",
        s.index,
        s.model.name(),
        s.speed_rpm,
        s.ra_um,
        s.dim,
        regime,
        opt(check.poincare_error),
        check.share_error,
        check.ldmf_error,
        opt(check.spread_error),
        if check.passed { "pass" } else { "FAIL" },
        match (candidate.lyapunov, reference.lyapunov) {
            (Some(c), Some(r)) => format!(
                "  (LLE {:.1} /s here, {:.1} /s on the reference)",
                c.per_second, r.per_second
            ),
            _ => String::new(),
        }
    );
}
