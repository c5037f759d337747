//! Fig. 4: the three models over 2000–15000 rpm with the Lyapunov shadow, one
//! MCAP, the sweep plots, and the claims of Fig. 4 and conclusion 2 scored
//! from the sweep (gearsweep::paper).

use std::path::Path;

use anyhow::{Context, Result};

use gearsweep::job::{JobEvent, SweepJob, SweepSpec};
use gearsweep::model::Config;
use gearsweep::output::figure::FigureStyle;
use gearsweep::output::sweep_file::Part;
use gearsweep::output::sweep_plot::{
    sweep_conditions, sweep_plots, Landmarks, SweepContext, SweepPoint,
};
use gearsweep::paper::observe::SweepRows;
use gearsweep::paper::statements::FIG4_FIRST_SPEED_RPM;
use gearsweep::paper::{claims, Claim, Evidence, Fig4Sweep, SweepRow};
use gearsweep::sweep::{parse_axis, Backend, Grid, Outcome, SweepAxis, SweepOptions};

use super::MODELS;
use crate::cli::{Interrupted, UsageError};
use crate::commands::out::{errln, outln};
use crate::commands::stop::Saving;
use crate::commands::sweep::job_error;
use crate::commands::{command_line, progress_bar};

/// Members of the Fig. 4 sweep re-run on the CPU f64 reference after a GPU
/// run (as `sweep --check`'s default).
const FIG4_CHECKED_MEMBERS: usize = 8;

/// What `--speed-step` and `--speed-max` make of Fig. 4.
pub(super) struct Fig4Settings<'a> {
    pub out: &'a Path,
    pub speed_step: f64,
    pub speed_max: f64,
    /// The configuration the three models share (the defaults, or `--config`).
    pub base: &'a Config,
    pub style: &'a FigureStyle,
}

/// Runs the sweep into `out/fig4/` and returns its claims and its rows.
pub(super) fn fig4(
    settings: &Fig4Settings<'_>,
    backend: &mut dyn Backend,
) -> Result<(Vec<Claim>, Vec<SweepRow>)> {
    let dir = settings.out.join("fig4");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let base = settings.base.clone();
    let speeds = parse_axis(
        SweepAxis::SPEED,
        &format!(
            "{FIG4_FIRST_SPEED_RPM}:{}:{}",
            settings.speed_max, settings.speed_step
        ),
    )
    .map_err(UsageError::from)?;
    let grid = Grid::along_speed(MODELS.to_vec(), speeds, &base).map_err(UsageError::from)?;
    let options = SweepOptions {
        poincare_k: 100,
        dispatch_cycles: 100,
        lyapunov: true,
        spectrum: true,
        chunk_limit: None,
    };
    let mut job = SweepJob::prepare(SweepSpec {
        base,
        grid,
        options,
        part: Part::All,
        out: Some(dir.join("fig4.mcap")),
        resume: None,
        check: FIG4_CHECKED_MEMBERS,
        figures: true,
        command_line: command_line(),
        stop: crate::commands::stop::token(),
        compression: crate::commands::compression()?,
        limits: Default::default(),
    })
    .map_err(job_error)?;
    job.table1 = gearsweep::paper::table1::provenance_label(&job.sweep.base);
    job.notices = gearsweep::paper::table1::notices(&job.sweep.base);
    let sweep = job.sweep.clone();
    let info = backend.info();
    outln!(
        "  Fig. 4: {} members (3 models × {} speeds) on {} ({})",
        sweep.grid.len(),
        sweep.grid.points(),
        info.backend,
        info.adapter
    );
    let (rows, points) = fig4_records(job, backend)?;
    let context = SweepContext {
        axis_label: SweepAxis::SPEED.label().to_string(),
        conditions: sweep_conditions(&sweep.grid, &sweep.base),
        chaos_lle_per_cycle: sweep.base.analysis.chaos_lle_per_cycle,
        style: settings.style.clone(),
        paper: Some(paper_landmarks()),
    };
    sweep_plots(&dir, &points, &context)?;
    let sweep = Fig4Sweep {
        rows: &rows,
        speed_step_rpm: settings.speed_step,
        chaos_lle_per_cycle: sweep.base.analysis.chaos_lle_per_cycle,
    };
    let claims = claims(&Evidence::Fig4(sweep))?;
    Ok((claims, rows))
}

/// The paper's Fig. 4 landmarks (its statements' numbers), marked in the
/// figures beside ours: the chaos onsets, where 100 % tooth-surface
/// contact ends, where back contact first appears.
fn paper_landmarks() -> Landmarks {
    use gearsweep::paper::{Measure, STATEMENTS};
    let mut landmarks = Landmarks::default();
    for statement in STATEMENTS {
        let Some(&value) = statement.numbers().first() else {
            continue;
        };
        match statement.measure {
            Measure::ChaosOnset(model) => landmarks.chaos_onset.push((model, value)),
            Measure::FullSurfaceTo(model) => landmarks.full_surface_to.push((model, value)),
            Measure::FirstBackContact(model) => landmarks.first_back.push((model, value)),
            _ => {}
        }
    }
    landmarks
}

/// The Fig. 4 sweep itself: every member of `job` on `backend` into its
/// MCAP (with the CPU reference check of a GPU run) and, in memory, the rows
/// the claims read and the points the plots draw.
fn fig4_records(
    job: SweepJob,
    backend: &mut dyn Backend,
) -> Result<(Vec<SweepRow>, Vec<SweepPoint>)> {
    let _saving = Saving::begin("saving the completed Fig. 4 members");
    let mut rows = SweepRows::default();
    let bar = progress_bar(job.sweep.total_steps());
    let grid_len = job.sweep.grid.len();
    let ran = job.run(
        backend,
        None,
        &mut [&mut rows],
        &mut |event| {
            if let JobEvent::Notice(text) = event {
                errln!("notice: {text}");
            }
        },
        &|n| bar.inc(n),
    );
    bar.finish_and_clear();
    let report = ran.map_err(job_error)?;
    if report.outcome == Outcome::Interrupted {
        return Err(Interrupted(match &report.written {
            Some(w) => format!(
                "interrupted: the Fig. 4 sweep stopped; {} of {grid_len} members kept in {}",
                w.members,
                w.path.display()
            ),
            None => "interrupted: the Fig. 4 sweep stopped".to_string(),
        })
        .into());
    }
    let failed = report.checks.iter().filter(|c| !c.check.passed).count();
    if !report.checks.is_empty() {
        outln!(
            "  Fig. 4 check: {} of {} members within tolerance of the CPU f64 reference",
            report.checks.len() - failed,
            report.checks.len()
        );
    }
    if failed > 0 {
        anyhow::bail!("the CPU reference check of the Fig. 4 sweep failed for {failed} member(s)");
    }
    Ok((rows.0, report.plot_points.unwrap_or_default()))
}
