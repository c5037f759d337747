//! Figs. 5–7: single runs on the CPU reference (f64) with their plots and one
//! MCAP per figure, and the claims of Figs. 5–7 and conclusion 3 scored from
//! them (gearsweep::paper).

use std::path::Path;

use anyhow::{Context, Result};

use gearsweep::analysis::classify::{classify, LleEstimate, ResponseClass};
use gearsweep::analysis::lyapunov::{largest_lyapunov_from, Lyapunov};
use gearsweep::analysis::{Summary, Trajectory};
use gearsweep::backend::cpu;
use gearsweep::job::simulation::{SectionPoints, SimulationPrecision, SECTION_POINTS};
use gearsweep::model::{Config, Variant};
use gearsweep::output::figure::FigureStyle;
use gearsweep::output::run_file::{now_utc, write_simulations, Provenance, SimulationRun};
use gearsweep::output::run_plot::{
    conditions, overlay_plots, simulation_plots, OverlaidRun, Section,
};
use gearsweep::paper::statements::{FIG5_SPEED_RPM, FIG67};
use gearsweep::paper::{claims, statement, Claim, Evidence, SingleRun};
use gearsweep::sweep::starts::Start;

use super::MODELS;
use crate::cli::UsageError;
use crate::commands::command_line;
use crate::commands::out::outln;
use crate::commands::stop::{check, Saving};

/// One single run of Figs. 5–7 with its summary, class and LLE.
pub(super) struct Single {
    label: String,
    config: Config,
    trajectory: Trajectory,
    summary: Summary,
    lyapunov: Option<Lyapunov>,
    class: ResponseClass,
}

impl Single {
    /// The run as the statements read it.
    pub(super) fn measured(&self) -> SingleRun {
        SingleRun::new(
            self.config.run.model,
            &self.summary,
            self.lyapunov,
            self.class,
            self.config.run.poincare_tolerance,
        )
    }
}

/// Where a single run starts, given its configuration: the static
/// equilibrium (with the configuration's `[start]`), or a start of an
/// ensemble (`paper --starts`).
pub(crate) type StartOf<'a> = &'a dyn Fn(&Config) -> Start;

/// The start of every figure run of `paper`.
fn equilibrium(_: &Config) -> Start {
    Start::Equilibrium
}

fn single(label: &str, config: Config, start: StartOf<'_>) -> Result<Single> {
    config.validate().map_err(UsageError::from)?;
    let from = start(&config);
    let trajectory = cpu::simulate_from::<f64>(&config, &from)?;
    let summary = trajectory.summary(config.run.poincare_tolerance);
    let lyapunov = largest_lyapunov_from(&config, config.run.recorded_cycles as u64, &from);
    let class = classify(
        (summary.poincare_distinct, summary.poincare.len()),
        lyapunov.as_ref().map(LleEstimate::from),
        &config.analysis,
    );
    Ok(Single {
        label: label.to_string(),
        config,
        trajectory,
        summary,
        lyapunov,
        class,
    })
}

/// Plots per run in `dir/<label>/`, the overlays of all runs in `dir`
/// (`overlay` names what they compare, `legend` each run), and
/// one MCAP `dir/<name>.mcap` of all runs.
fn write_singles(
    dir: &Path,
    name: &str,
    (runs, paper): (&[Single], &[&'static str]),
    (overlay, legend): (&str, fn(&Config) -> String),
    style: &FigureStyle,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let start_time = now_utc();
    // Each run's section of SECTION_POINTS points, for its own Poincaré map
    // and the overlay's alike.
    let sections = runs
        .iter()
        .map(|run| {
            SectionPoints::of(
                &run.config,
                SimulationPrecision::F64,
                &run.trajectory,
                SECTION_POINTS,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    fn section(s: &SectionPoints) -> Section<'_> {
        Section {
            points: &s.points,
            distinct: s.distinct,
            what: &s.what,
        }
    }
    for ((run, &id), points) in runs.iter().zip(paper).zip(&sections) {
        let title = match period1_note(&[run], &[id]) {
            Some(note) => format!("{}. {note}", conditions(&run.config)),
            None => conditions(&run.config),
        };
        simulation_plots(
            &dir.join(&run.label),
            &title,
            &run.trajectory,
            &section(points),
            style,
        )?;
    }
    let overlaid: Vec<OverlaidRun<'_>> = runs
        .iter()
        .zip(&sections)
        .map(|(r, points)| OverlaidRun {
            label: legend(&r.config),
            trajectory: &r.trajectory,
            section: section(points),
        })
        .collect();
    let every: Vec<&Single> = runs.iter().collect();
    let overlay = match period1_note(&every, paper) {
        Some(note) => format!("{overlay}. {note}"),
        None => overlay.to_string(),
    };
    overlay_plots(dir, &overlay, &overlaid, style)?;
    let records: Vec<SimulationRun<'_>> = runs
        .iter()
        .map(|r| SimulationRun {
            label: &r.label,
            config: &r.config,
            trajectory: &r.trajectory,
            summary: &r.summary,
            lyapunov: r.lyapunov,
        })
        .collect();
    let provenance = Provenance {
        command_line: command_line(),
        backend: "cpu".to_string(),
        adapter: "none (CPU reference, f64)".to_string(),
        precision: "f64".to_string(),
        start_time,
        end_time: now_utc(),
        table1: runs
            .first()
            .map(|r| gearsweep::paper::table1::provenance_label(&r.config))
            .unwrap_or_default(),
    };
    // write_simulations has no safe point: a stop lets the file finish.
    let saving = Saving::begin("finishing the file being written, then stopping");
    let path = dir.join(format!("{name}.mcap"));
    write_simulations(
        &path,
        &records,
        &provenance,
        crate::commands::compression()?,
    )?;
    drop(saving);
    check(|| {
        format!(
            "{} was written whole; the later figures were not run",
            path.display()
        )
    })?;
    Ok(())
}

/// Where `runs` are all period-1 and the paper's statements `paper` (their
/// ids) describe other motion: a sentence for the titles (and caption
/// files) of their figures, so that they do not stand as the paper's.
fn period1_note(runs: &[&Single], paper: &[&'static str]) -> Option<String> {
    if runs.is_empty() || !runs.iter().all(|r| r.class == ResponseClass::Periodic(1)) {
        return None;
    }
    let mut texts: Vec<&str> = Vec::new();
    for text in paper.iter().filter_map(|id| statement(id)).map(|s| s.text) {
        if !texts.contains(&text) {
            texts.push(text);
        }
    }
    if texts.is_empty() {
        return None;
    }
    let who = match runs.len() {
        1 => "this run is period-1",
        _ => "every run is period-1",
    };
    Some(format!(
        "Not the paper's figure: {who}, where the paper finds that {}",
        texts.join(", and that ")
    ))
}

/// The statement of Fig. 5 about `model`'s motion.
fn fig5_statement(model: Variant) -> &'static str {
    match model {
        Variant::Traditional => "fig5.traditional_quasi_periodic",
        Variant::Compared => "fig5.compared_more_dispersed",
        Variant::Improved => "fig5.improved_multi_period",
    }
}

fn measured(runs: &[Single]) -> Vec<SingleRun> {
    runs.iter().map(Single::measured).collect()
}

/// Fig. 5: the three models at 8000 rpm.
pub(super) fn fig5(out: &Path, base: &Config, style: &FigureStyle) -> Result<Vec<Claim>> {
    outln!("  Fig. 5: the three models at {FIG5_SPEED_RPM} rpm (CPU reference)");
    let runs = fig5_runs(base, &equilibrium)?;
    let title = format!(
        "the three models at {FIG5_SPEED_RPM} rpm, {}, {} + {} cycles",
        gearsweep::output::run_plot::surface(&runs[0].config),
        runs[0].config.run.transient_cycles,
        runs[0].config.run.recorded_cycles
    );
    let legend = |c: &Config| format!("{} model", c.run.model.name());
    let paper: Vec<&str> = MODELS.iter().map(|&m| fig5_statement(m)).collect();
    write_singles(
        &out.join("fig5"),
        "fig5",
        (&runs, &paper),
        (&title, legend),
        style,
    )?;
    Ok(claims(&Evidence::Fig5(&measured(&runs)))?)
}

/// The runs of Fig. 5: the three models at 8000 rpm.
fn fig5_runs(base: &Config, start: StartOf<'_>) -> Result<Vec<Single>> {
    MODELS
        .iter()
        .map(|&m| {
            let mut c = base.clone();
            c.run.model = m;
            c.run.speed_rpm = FIG5_SPEED_RPM;
            single(m.name(), c, start)
        })
        .collect()
}

/// The runs of Fig. 6: D = 1.1, 1.5, 1.9 at Ra 0.8 µm.
fn fig6_runs(base: &Config, start: StartOf<'_>) -> Result<Vec<Single>> {
    FIG67
        .fig6_dims
        .iter()
        .map(|&d| {
            single(
                &label("d", d),
                fig67_config(base, FIG67.fig6_ra_um, d),
                start,
            )
        })
        .collect()
}

/// The runs of Fig. 7: Ra = 0.8, 1.6, 3.2 µm at D 1.1.
fn fig7_runs(base: &Config, start: StartOf<'_>) -> Result<Vec<Single>> {
    FIG67
        .fig7_ras_um
        .iter()
        .map(|&ra| {
            single(
                &label("ra", ra),
                fig67_config(base, ra, FIG67.fig7_dim),
                start,
            )
        })
        .collect()
}

/// The claims of Figs. 5–7 and conclusion 3 from their single runs over
/// `base`, nothing written: what `calibrate` scores per candidate beside
/// its Fig. 4 sweep (the same runs and rule as `paper --fig 5/6/7`).
pub(crate) fn claims_5_to_7(base: &Config) -> Result<Vec<Claim>> {
    claims_5_to_7_from(base, &equilibrium)
}

/// [`claims_5_to_7`] with every run started where `start` says.
pub(crate) fn claims_5_to_7_from(base: &Config, start: StartOf<'_>) -> Result<Vec<Claim>> {
    let mut all = claims(&Evidence::Fig5(&measured(&fig5_runs(base, start)?)))?;
    let dims = measured(&fig6_runs(base, start)?);
    let ras = measured(&fig7_runs(base, start)?);
    all.extend(claims(&Evidence::Fig6(&dims))?);
    all.extend(claims(&Evidence::Fig7(&ras))?);
    all.extend(conclusion3(&dims, &ras)?);
    Ok(all)
}

/// The configuration of Figs. 6 and 7 over `base`: b0 = 10 µm, T_M = 30 N m,
/// ξ = 0.1, 7500 rpm, improved model.
fn fig67_config(base: &Config, ra: f64, dim: f64) -> Config {
    let mut c = base.clone();
    c.run.model = Variant::Improved;
    c.run.speed_rpm = FIG67.speed_rpm;
    c.mesh.backlash_half_um = FIG67.backlash_half_um;
    c.load.input_torque_n_m = FIG67.input_torque_n_m;
    c.mesh.damping_ratio = FIG67.damping_ratio;
    c.surface.ra_1_um = ra;
    c.surface.ra_2_um = ra;
    c.surface.dim_1 = dim;
    c.surface.dim_2 = dim;
    c
}

/// The overlay title of Figs. 6–7: what varies (`values`) and what the
/// runs share (of `config`, one of them).
fn study_title(config: &Config, values: &str) -> String {
    format!(
        "{values}, {} model, {} rpm, {} + {} cycles",
        config.run.model.name(),
        config.run.speed_rpm,
        config.run.transient_cycles,
        config.run.recorded_cycles
    )
}

fn label(prefix: &str, v: f64) -> String {
    format!("{prefix}_{}", format!("{v}").replace('.', "_"))
}

/// Fig. 6: D = 1.1, 1.5, 1.9 at 7500 rpm; the runs as the statements read
/// them (for conclusion 3) and the claims.
pub(super) fn fig6(
    out: &Path,
    base: &Config,
    style: &FigureStyle,
) -> Result<(Vec<SingleRun>, Vec<Claim>)> {
    let [d0, d1, d2] = FIG67.fig6_dims;
    outln!(
        "  Fig. 6: D = {d0}, {d1}, {d2} at {} rpm (CPU reference)",
        FIG67.speed_rpm
    );
    let runs = fig6_runs(base, &equilibrium)?;
    let title = study_title(
        &runs[0].config,
        &format!("D = {d0}, {d1}, {d2}, Ra {} µm", FIG67.fig6_ra_um),
    );
    let legend = |c: &Config| format!("D {}", c.surface.dim_1);
    let paper = ["fig6.poincare_disperse"; 3];
    write_singles(
        &out.join("fig6"),
        "fig6",
        (&runs, &paper),
        (&title, legend),
        style,
    )?;
    let runs = measured(&runs);
    let claims = claims(&Evidence::Fig6(&runs))?;
    Ok((runs, claims))
}

/// Fig. 7: Ra = 0.8, 1.6, 3.2 µm at 7500 rpm; as [`fig6`].
pub(super) fn fig7(
    out: &Path,
    base: &Config,
    style: &FigureStyle,
) -> Result<(Vec<SingleRun>, Vec<Claim>)> {
    let [r0, r1, r2] = FIG67.fig7_ras_um;
    outln!(
        "  Fig. 7: Ra = {r0}, {r1}, {r2} µm at {} rpm (CPU reference)",
        FIG67.speed_rpm
    );
    let runs = fig7_runs(base, &equilibrium)?;
    let title = study_title(
        &runs[0].config,
        &format!("Ra = {r0}, {r1}, {r2} µm, D {}", FIG67.fig7_dim),
    );
    let legend = |c: &Config| format!("Ra {} µm", c.surface.ra_1_um);
    let paper = ["fig7.regular_to_chaotic"; 3];
    write_singles(
        &out.join("fig7"),
        "fig7",
        (&runs, &paper),
        (&title, legend),
        style,
    )?;
    let runs = measured(&runs);
    let claims = claims(&Evidence::Fig7(&runs))?;
    Ok((runs, claims))
}

/// Conclusion 3 from the runs of Figs. 6 (`dims`) and 7 (`ras`).
pub(super) fn conclusion3(dims: &[SingleRun], ras: &[SingleRun]) -> Result<Vec<Claim>> {
    Ok(claims(&Evidence::Figs6And7 { dims, ras })?)
}
