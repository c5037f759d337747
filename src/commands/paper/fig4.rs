//! Fig. 4: the three models over 2000–15000 rpm with the Lyapunov shadow, one
//! MCAP, the sweep plots, and the claims of Fig. 4 and conclusion 2 scored
//! from the sweep (gearsweep::paper).

use std::path::Path;

use anyhow::{Context, Result};

use gearsweep::model::Config;
use gearsweep::output::figure::FigureStyle;
use gearsweep::output::run_file::now_utc;
use gearsweep::output::sweep_file::{Part, Status, SweepIdentity};
use gearsweep::output::sweep_plot::{sweep_conditions, sweep_plots, SweepContext, SweepPoint};
use gearsweep::output::sweep_run::{PlotPoints, RecordSink};
use gearsweep::paper::observe::SweepRows;
use gearsweep::paper::statements::FIG4_FIRST_SPEED_RPM;
use gearsweep::paper::{claims, Claim, Evidence, Fig4Sweep, SweepRow};
use gearsweep::sweep::{parse_axis, Backend, Grid, Outcome, Sweep, SweepAxis, SweepOptions};

use super::MODELS;
use crate::cli::{Interrupted, UsageError};
use crate::commands::out::outln;
use crate::commands::stop::Saving;
use crate::commands::{progress_bar, provenance};

/// What `--speed-step` and `--speed-max` make of Fig. 4.
pub(super) struct Fig4Settings<'a> {
    pub out: &'a Path,
    pub speed_step: f64,
    pub speed_max: f64,
    /// The configuration the three models share (the defaults, or `--config`).
    pub base: &'a Config,
    pub style: &'a FigureStyle,
}

/// Runs the sweep into `out/fig4/` and returns its claims.
pub(super) fn fig4(settings: &Fig4Settings<'_>, backend: &mut dyn Backend) -> Result<Vec<Claim>> {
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
    let sweep = Sweep::new(grid, base, &options).map_err(UsageError::from)?;
    let info = backend.info();
    outln!(
        "  Fig. 4: {} members (3 models × {} speeds) on {} ({})",
        sweep.grid.len(),
        sweep.grid.points(),
        info.backend,
        info.adapter
    );
    let (rows, points) = fig4_records(&sweep, backend, &dir.join("fig4.mcap"))?;
    let context = SweepContext {
        axis_label: SweepAxis::SPEED.label().to_string(),
        conditions: sweep_conditions(&sweep.grid, &sweep.base),
        chaos_lle_per_cycle: sweep.base.analysis.chaos_lle_per_cycle,
        style: settings.style.clone(),
    };
    sweep_plots(&dir, &points, &context)?;
    let sweep = Fig4Sweep {
        rows: &rows,
        speed_step_rpm: settings.speed_step,
        chaos_lle_per_cycle: sweep.base.analysis.chaos_lle_per_cycle,
    };
    Ok(claims(&Evidence::Fig4(sweep))?)
}

/// The Fig. 4 sweep itself: every member of `sweep` on `backend` into the
/// MCAP at `path` and, in memory, the rows the claims read and the points the
/// plots draw.
fn fig4_records(
    sweep: &Sweep,
    backend: &mut dyn Backend,
    path: &Path,
) -> Result<(Vec<SweepRow>, Vec<SweepPoint>)> {
    let info = backend.info();
    let start_time = now_utc();
    let _saving = Saving::begin("removing the unfinished Fig. 4 record");
    let mut record = RecordSink::create(path, sweep, Part::All)?;
    let mut rows = SweepRows::default();
    let mut points = PlotPoints::new(SweepAxis::SPEED, sweep.plan);
    let bar = progress_bar(sweep.total_steps());
    let outcome = sweep.run(backend, &mut [&mut record, &mut rows, &mut points], &|n| {
        bar.inc(n)
    });
    bar.finish_and_clear();
    match outcome {
        Ok(Outcome::Complete) => {}
        Ok(Outcome::Interrupted) => {
            record.recorder.abandon();
            return Err(Interrupted(format!(
                "interrupted: the Fig. 4 sweep stopped; its unfinished {} was removed",
                path.display()
            ))
            .into());
        }
        Err(error) => {
            record.recorder.abandon();
            return Err(error.into());
        }
    }
    record.finish(
        &[],
        &provenance(&info, start_time),
        &SweepIdentity::new(&sweep.grid, &sweep.base, &sweep.plan),
        Part::All,
        Status::Complete,
    )?;
    Ok((rows.0, points.points))
}
