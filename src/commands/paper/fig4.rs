//! Fig. 4: the three models over 2000–15000 rpm with the Lyapunov shadow, one
//! MCAP, the sweep plots, and the claims of Fig. 4 and conclusion 2 scored
//! from the sweep (gearsweep::paper).

use std::path::Path;

use anyhow::{Context, Result};

use gearsweep::model::Config;
use gearsweep::output::plot::{sweep_plots, SweepPoint};
use gearsweep::output::run_file::now_utc;
use gearsweep::output::sweep_file::{Part, Status, SweepIdentity, SweepRecorder};
use gearsweep::paper::statements::FIG4_FIRST_SPEED_RPM;
use gearsweep::paper::{claims, Claim, Evidence, Fig4Sweep, SweepRow};
use gearsweep::sweep::along::AxisPoint;
use gearsweep::sweep::{parse_axis, run_sweep, Backend, Grid, RunPlan, SweepAxis};

use super::MODELS;
use crate::cli::UsageError;
use crate::commands::{progress_bar, provenance};

/// What `--speed-step` and `--speed-max` make of Fig. 4.
pub(super) struct Fig4Settings<'a> {
    pub out: &'a Path,
    pub speed_step: f64,
    pub speed_max: f64,
}

/// Runs the sweep into `out/fig4/` and returns its claims.
pub(super) fn fig4(settings: &Fig4Settings<'_>, backend: &mut dyn Backend) -> Result<Vec<Claim>> {
    let dir = settings.out.join("fig4");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let base = Config::default();
    let speeds = parse_axis(
        SweepAxis::Speed,
        &format!(
            "{FIG4_FIRST_SPEED_RPM}:{}:{}",
            settings.speed_max, settings.speed_step
        ),
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let grid = Grid::new(
        MODELS.to_vec(),
        speeds,
        vec![base.surface.ra_1_um],
        vec![base.surface.dim_1],
        &base,
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let plan = RunPlan::new(&base, 100, 100)
        .with_lyapunov(&base, true)
        .with_series(&base, true);
    let info = backend.info();
    println!(
        "  Fig. 4: {} members (3 models × {} speeds) on {} ({})",
        grid.len(),
        grid.speeds_rpm.len(),
        info.backend,
        info.adapter
    );
    let (rows, points) = fig4_records(&grid, &base, &plan, backend, &dir.join("fig4.mcap"))?;
    sweep_plots(&dir, SweepAxis::Speed.label(), &points)?;
    let sweep = Fig4Sweep {
        rows: &rows,
        speed_step_rpm: settings.speed_step,
        chaos_lle_per_cycle: base.analysis.chaos_lle_per_cycle,
    };
    Ok(claims(&Evidence::Fig4(sweep))?)
}

/// The Fig. 4 sweep itself: every member of `grid` on `backend` into the MCAP
/// at `path` and, in memory, the rows the claims read and the points the
/// plots draw.
fn fig4_records(
    grid: &Grid,
    base: &Config,
    plan: &RunPlan,
    backend: &mut dyn Backend,
    path: &Path,
) -> Result<(Vec<SweepRow>, Vec<SweepPoint>)> {
    let info = backend.info();
    let start_time = now_utc();
    let mut recorder = SweepRecorder::create(path, base, Some(SweepAxis::Speed))?;
    let mut rows = Vec::new();
    let mut points = Vec::new();
    let tolerance = base.run.poincare_tolerance;
    let bar = progress_bar(grid.len() * plan.member_steps());
    run_sweep(
        grid,
        base,
        plan,
        backend,
        None,
        &|n| bar.inc(n),
        |record| -> Result<()> {
            let analysed = record.analyse(tolerance, &base.analysis);
            recorder.write_member(&record, &analysed, plan)?;
            rows.push(SweepRow {
                point: AxisPoint {
                    model: record.spec.model,
                    value: record.spec.speed_rpm,
                    shares: record.shares(),
                    class: analysed.metrics.class,
                },
                ldmf: record.ldmf(),
                dte_pp_um: record.dte_pp_um(),
                dte_rate_pp_m_per_s: record.dte_rate_max_m_per_s - record.dte_rate_min_m_per_s,
                alpha_pp_deg: record.alpha_pp_deg(),
            });
            points.push(SweepPoint::new(
                &record,
                &analysed,
                record.spec.speed_rpm,
                plan,
            ));
            Ok(())
        },
    )?;
    bar.finish_and_clear();
    recorder.finish(
        &provenance(&info, start_time),
        &SweepIdentity::new(grid, base, plan),
        Part::All,
        Status::Complete,
    )?;
    Ok((rows, points))
}
