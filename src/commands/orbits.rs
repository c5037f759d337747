//! `gearsweep orbits`: periodic orbits by shooting from the brute-force
//! attractor at each speed, their Floquet multipliers (relative and common
//! mode apart where the gears are identical), and with `--locate` the speeds
//! where an orbit loses or gains stability, by bisection.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use gearsweep::model::Variant;
use gearsweep::model::{Config, InvalidParameter};
use gearsweep::output::figure::render;
use gearsweep::output::plot::{Mark, Panel, Plot, Series};
use gearsweep::output::sweep_plot::model_colour;
use gearsweep::output::symbols::SPEED_LABEL;
use gearsweep::sweep::grid::parse_numbers;
use gearsweep::sweep::orbits::{
    self, Afterwards, ContinuationOptions, Crossing, Orbit, OrbitError, OrbitRow, ShootingOptions,
};

use crate::cli::{load_config, BackendChoice, FigureFlags, ModelChoice, OutputFlags, UsageError};
use crate::commands::out::{json, outln};

#[derive(Args, Debug)]
pub struct OrbitsArgs {
    /// Models [default: improved].
    #[arg(long, value_enum, default_value = "improved")]
    pub model: ModelChoice,
    /// Speeds, rpm: A:B:STEP (inclusive) or a comma-separated list [default: the config's speed].
    #[arg(long, value_name = "A:B:STEP|LIST")]
    pub speed: Option<String>,
    /// TOML configuration; every field optional over the defaults (see `gearsweep config`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Periods to try, mesh cycles: N, a list, or A:B (every period from A
    /// to B); each speed stops at the first that converges.
    #[arg(long, value_name = "N|LIST|A:B", default_value = "1")]
    pub period: String,
    /// Mesh cycles integrated from the start to the seed [default: the config's transient].
    #[arg(long, value_name = "N")]
    pub transient: Option<u32>,
    /// RK4 steps per mesh period [default: 128].
    #[arg(long, value_name = "N")]
    pub steps_per_cycle: Option<u32>,
    /// Newton's tolerance on max |Pⁿ(x) − x|, µm (rates over 2π).
    #[arg(long, value_name = "UM", default_value_t = 1.0e-8)]
    pub tolerance: f64,
    /// The central differences' step, µm (rates 2π times it).
    #[arg(long, value_name = "UM", default_value_t = 1.0e-5)]
    pub perturbation: f64,
    /// Newton iterations per period at most.
    #[arg(long, value_name = "N", default_value_t = 30)]
    pub iterations: u32,
    /// Locate, by bisection on the speed, each change of stability between
    /// neighbouring speeds whose orbits have one period, to this width, rpm.
    #[arg(long, value_name = "RPM")]
    pub locate: Option<f64>,
    /// Where the batches run: the CPU f64 reference (the default: the
    /// finite differences need f64) or the GPU (f32: Newton stalls near
    /// 1e-5 µm).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: BackendChoice,
    /// Follow every orbit found at the --speed values along the speed, both
    /// ways, by pseudo-arclength continuation within LOW:HIGH rpm (through
    /// folds, along unstable parts; `branches` with --plot).
    #[arg(long = "continue", value_name = "LOW:HIGH")]
    pub continue_range: Option<String>,
    /// The continuation's first step, rpm (it grows to 5 times this and
    /// halves down to 1/2000 of it).
    #[arg(long, value_name = "RPM", default_value_t = 10.0)]
    pub step: f64,
    /// With --continue: at each located period doubling switch to the
    /// doubled orbit and continue it too.
    #[arg(long)]
    pub switch: bool,
    /// With --continue and --plot: draw the branches over the brute-force
    /// diagram of the same range, run at this speed step (rpm) from each
    /// model's start through its transient, the last 32 Poincaré points
    /// per speed.
    #[arg(long, value_name = "RPM")]
    pub cloud: Option<f64>,
    /// Points per branch and direction at most.
    #[arg(long, value_name = "N", default_value_t = 400)]
    pub max_points: u32,
    /// Write the MCAP record (`/orbits/orbit`, `/orbits/branch`,
    /// `/orbits/event`; docs/OUTPUT.md) here.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Write the stability figure (the largest multiplier of the relative
    /// and of the common-mode block against the speed, per model) here.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figures: FigureFlags,
    #[command(flatten)]
    pub output: OutputFlags,
}

/// `N`, `A,B,…` or `A:B` (every period from A to B).
fn periods(text: &str) -> Result<Vec<u32>, InvalidParameter> {
    let bad = || {
        InvalidParameter::new(
            "--period",
            text,
            "N, a list N1,N2,… or a range A:B of periods from 1 to 64 mesh cycles",
        )
    };
    let number = |s: &str| s.trim().parse::<u32>().map_err(|_| bad());
    let values: Vec<u32> = match text.split_once(':') {
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b)?);
            if a > b {
                return Err(bad());
            }
            (a..=b).collect()
        }
        None => text.split(',').map(number).collect::<Result<_, _>>()?,
    };
    if values.is_empty() || values.iter().any(|&n| n == 0 || n > 64) {
        return Err(bad());
    }
    Ok(values)
}

/// The configurations of every model and speed, checked.
fn configs(args: &OrbitsArgs) -> Result<Vec<Config>, UsageError> {
    let mut base = load_config(args.config.as_deref())?;
    if let Some(n) = args.transient {
        base.run.transient_cycles = n;
    }
    if let Some(n) = args.steps_per_cycle {
        base.run.steps_per_cycle = n;
    }
    let speeds = match &args.speed {
        Some(text) => parse_numbers("--speed", text).map_err(|e| UsageError(e.to_string()))?,
        None => vec![base.run.speed_rpm],
    };
    let mut out = Vec::new();
    for model in args.model.variants() {
        for &speed in &speeds {
            let mut c = base.clone();
            c.run.model = model;
            c.run.speed_rpm = speed;
            c.validate().map_err(UsageError::from)?;
            out.push(c);
        }
    }
    Ok(out)
}

pub fn run(args: &OrbitsArgs) -> Result<()> {
    let options = ShootingOptions {
        periods: periods(&args.period).map_err(UsageError::from)?,
        tolerance_um: args.tolerance,
        max_iterations: args.iterations,
        perturbation_um: args.perturbation,
    };
    let style = args.figures.style()?;
    let configs = configs(args)?;
    let (mut backend, _) = super::open_backend(args.backend)?;
    let started = std::time::Instant::now();
    let start_time = gearsweep::output::run_file::now_utc();
    let compression = super::compression()?;
    if let Some(out) = &args.out {
        gearsweep::output::recorder::check_target(out).map_err(|e| UsageError(e.to_string()))?;
    }
    // Newton's work is not known ahead: a spinner over the member-steps.
    let bar = super::progress_bar(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} {spinner} {pos} member-steps")
            .expect("invariant: the template is valid"),
    );
    let progress = |steps: u64| bar.inc(steps);
    let continuation = continuation_options(args)?;
    let then = Afterwards {
        locate_to: args.locate,
        continuation,
        switch_at_doubling: args.switch,
        stop: super::stop::token(),
        cloud_step_rpm: args.cloud,
    };
    // A Ctrl-C ends the batch in flight; what was found is printed (and
    // recorded with --out) and the command exits 130.
    let saving = super::stop::Saving::begin("keeping the orbits found so far");
    let report =
        orbits::run(&mut backend, &configs, &options, &then, &progress).map_err(|e| match e {
            OrbitError::Invalid(e) => anyhow::Error::from(UsageError::from(e)),
            other => anyhow::Error::from(other),
        })?;
    bar.finish_and_clear();
    if report.interrupted {
        outln!("  interrupted: what was found before the stop follows");
    }
    print_orbits(&report.rows);
    if let Some(width) = args.locate {
        print_crossings(&report.crossings, width);
    }
    if then.continuation.is_some() {
        super::branches::print(&report.branches);
    }
    let mut files = Vec::new();
    if let Some(out) = &args.out {
        let info = gearsweep::sweep::Backend::info(&backend);
        files.push(record(
            out,
            &report,
            &configs,
            info,
            start_time,
            compression,
        )?);
    }
    if let Some(dir) = &args.plot {
        let models = args.model.variants();
        let mut plots = vec![(
            "orbit_stability",
            stability_plot(&report.rows, &report.crossings, models.clone()),
        )];
        if !report.branches.is_empty() {
            let (branches, cloud) = (&report.branches, &report.cloud);
            plots.push((
                "branches",
                super::branches::plot(branches, cloud, &configs, &models),
            ));
            plots.push((
                "branch_multipliers",
                super::branches::multiplier_plot(branches, &models),
            ));
        }
        for (name, plot) in plots {
            for path in render(dir, name, &style, &plot)? {
                outln!("  wrote {}", path.display());
                files.push(path.display().to_string());
            }
        }
    }
    outln!(
        "  {:.1} s on {}; {:.3e} member-steps (shooting {:.2e}, --locate {:.2e}, continuation {:.2e}, grazings {:.2e}, the monodromies' evidence {:.2e})",
        started.elapsed().as_secs_f64(),
        gearsweep::sweep::Backend::info(&backend).backend,
        report.work.total() as f64,
        report.work.shooting as f64,
        report.work.location as f64,
        report.work.continuation as f64,
        report.work.grazings as f64,
        report.work.evidence as f64,
    );
    drop(saving);
    json(&json!({
        "options": report.options,
        "orbits": report.rows,
        "crossings": report.crossings,
        "branches": report.branches,
        "work": report.work,
        "interrupted": report.interrupted,
        "files": files,
    }));
    if report.interrupted {
        return Err(crate::cli::Interrupted(
            "interrupted: the orbits found before the stop were printed".to_string(),
        )
        .into());
    }
    Ok(())
}

/// What `--continue` and its flags ask for.
fn continuation_options(args: &OrbitsArgs) -> Result<Option<ContinuationOptions>, UsageError> {
    Ok(match &args.continue_range {
        Some(text) => Some(ContinuationOptions {
            range_rpm: super::modes::speed_range("--continue", text).map_err(UsageError::from)?,
            step_rpm: args.step,
            min_step_rpm: args.step / 2000.0,
            max_step_rpm: 5.0 * args.step,
            max_points: args.max_points,
            tolerance_um: args.tolerance,
            perturbation_um: args.perturbation,
            ..ContinuationOptions::default()
        }),
        None => None,
    })
}

/// Writes the MCAP record of `report` to `out`; its path.
fn record(
    out: &std::path::Path,
    report: &gearsweep::sweep::orbits::OrbitReport,
    configs: &[Config],
    info: gearsweep::sweep::BackendInfo,
    start_time: String,
    compression: gearsweep::output::recorder::Compression,
) -> Result<String> {
    let provenance = gearsweep::output::run_file::Provenance {
        command_line: super::command_line(),
        backend: info.backend,
        adapter: info.adapter,
        precision: info.precision,
        start_time,
        end_time: gearsweep::output::run_file::now_utc(),
        table1: String::new(),
    };
    let written = gearsweep::output::orbit_file::write_orbits(
        out,
        report,
        configs,
        &provenance,
        compression,
    )?;
    let events: usize = report.branches.iter().map(|b| b.events.len()).sum();
    let points: usize = report.branches.iter().map(|b| b.points.len()).sum();
    outln!(
        "  wrote {} ({} /orbits/orbit, {points} /orbits/branch, {} /orbits/event)",
        written.display(),
        report.rows.iter().filter(|r| r.orbit.is_some()).count(),
        events + report.crossings.len()
    );
    Ok(written.display().to_string())
}

fn print_orbits(rows: &[OrbitRow]) {
    outln!(
        "  {:<11} {:>9}  {:>6}  {:>5}  {:>9}  {:>9}  {:<8}  {:>9}  {:>9}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  loss",
        "model",
        "rpm",
        "period",
        "iter",
        "residual",
        "|μ| max",
        "stable",
        "relative",
        "common",
        "Δ|μ|(10h)",
        "spread",
        "surf gap",
        "back gap",
        "brg gap"
    );
    for row in rows {
        let Some(o) = &row.orbit else {
            outln!(
                "  {:<11} {:>9.1}  the seed diverged in the transient",
                row.model,
                row.speed_rpm
            );
            continue;
        };
        let f = o.floquet.as_ref();
        let block = |b: Option<&Vec<gearsweep::sweep::orbits::Multiplier>>| {
            b.and_then(|v| v.first())
                .map_or("-".to_string(), |m| format!("{:+.4}", signed(m)))
        };
        outln!(
            "  {:<11} {:>9.1}  {:>6}  {:>5}  {:>9.2e}  {:>9}  {:<8}  {:>9}  {:>9}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  {}",
            row.model,
            row.speed_rpm,
            o.period,
            o.iterations,
            o.residual_um,
            f.map_or("-".to_string(), |f| format!("{:.4}", f.largest)),
            if !o.converged {
                "no orbit"
            } else {
                let uncertain = o.step_sensitivity.is_some_and(|d| !d.same_verdict || !d.agrees);
                match (f.is_some_and(|f| f.stable), uncertain) {
                    (true, false) => "yes",
                    (false, false) => "no",
                    (true, true) => "yes?",
                    (false, true) => "no?",
                }
            },
            block(f.and_then(|f| f.relative.as_ref())),
            block(f.and_then(|f| f.common.as_ref())),
            o.step_sensitivity
                .map_or("-".to_string(), |d| format!("{:.1e}", d.largest_change)),
            o.step_sensitivity
                .map_or("-".to_string(), |d| format!("{:.1e}", d.monodromy_spread)),
            gap(o, |c| c.surface_gap_um()),
            gap(o, |c| c.back_gap_um()),
            gap(o, |c| c.bearing_gap_um()),
            match (o.converged, f.and_then(|f| f.loss)) {
                (false, _) => o.failure.clone().unwrap_or_default(),
                (true, Some(loss)) => format!("{loss:?}"),
                (true, None) => String::new(),
            }
        );
    }
}

/// One of the orbit's smallest gaps, µm ("-" where not found).
fn gap(o: &Orbit, pick: impl Fn(&gearsweep::sweep::orbits::Contacts) -> f64) -> String {
    o.contacts
        .as_ref()
        .map_or("-".to_string(), |c| format!("{:+.3}", pick(c)))
}

/// A real multiplier with its sign, a complex one as its modulus.
fn signed(m: &gearsweep::sweep::orbits::Multiplier) -> f64 {
    if m.is_complex() {
        m.modulus
    } else {
        m.re
    }
}

fn print_crossings(crossings: &[Crossing], width: f64) {
    if crossings.is_empty() {
        outln!("  no change of stability between neighbouring speeds of one period");
        return;
    }
    outln!("  changes of stability (to {width} rpm):");
    for c in crossings {
        outln!(
            "    {:<11} {:>11.3} rpm  period {}  {}  ({} bisections)",
            c.model,
            c.speed_rpm,
            c.period,
            c.describe(),
            c.bisections
        );
    }
}

/// The top of the stability figure's axis: a few orbits far from stable
/// (|μ| up to 15) would flatten the rest against the unit line.
const CLAMP: f64 = 2.5;

/// Per model, the largest multiplier's modulus of the relative block (or of
/// the whole monodromy where it does not split) and of the common-mode
/// block against the speed, the unit circle's modulus 1 and the located
/// changes of stability.
pub(crate) fn stability_plot(
    rows: &[OrbitRow],
    crossings: &[Crossing],
    models: Vec<Variant>,
) -> Plot {
    let panels = models
        .iter()
        .map(|&model| {
            let points = |pick: &dyn Fn(&Orbit) -> Option<f64>| -> Vec<(f64, f64)> {
                rows.iter()
                    .filter(|r| r.model == model.name())
                    .filter_map(|r| {
                        r.orbit
                            .as_ref()
                            .filter(|o| o.converged)
                            .and_then(pick)
                            .map(|v| (r.speed_rpm, v.min(CLAMP)))
                    })
                    .collect()
            };
            let relative = points(&|o| {
                let f = o.floquet.as_ref()?;
                Some(
                    f.relative
                        .as_ref()
                        .and_then(|r| r.first())
                        .map_or(f.largest, |m| m.modulus),
                )
            });
            let common = points(&|o| Some(o.floquet.as_ref()?.common.as_ref()?.first()?.modulus));
            let speeds: Vec<f64> = relative.iter().map(|p| p.0).collect();
            let (low, high) = (
                speeds.iter().copied().fold(f64::INFINITY, f64::min),
                speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            );
            let mut series = vec![Series {
                name: "|μ| = 1".to_string(),
                points: if low.is_finite() {
                    vec![(low, 1.0), (high, 1.0)]
                } else {
                    Vec::new()
                },
                colour: [110, 110, 110],
                mark: Mark::Line,
            }];
            series.push(Series {
                name: "relative motion (or all)".to_string(),
                points: relative,
                colour: model_colour(model),
                mark: Mark::Dots(1.6),
            });
            if !common.is_empty() {
                series.push(Series {
                    name: "common mode".to_string(),
                    points: common,
                    colour: [0, 0, 0],
                    mark: Mark::Dots(0.9),
                });
            }
            let located: Vec<(f64, f64)> = crossings
                .iter()
                .filter(|c| c.model == model.name())
                .map(|c| (c.speed_rpm, 1.0))
                .collect();
            if !located.is_empty() {
                series.push(Series {
                    name: "change of stability".to_string(),
                    points: located,
                    colour: [120, 0, 160],
                    mark: Mark::Dots(2.4),
                });
            }
            Panel {
                caption: format!("{} model", model.name()),
                series,
                ..Panel::default()
            }
        })
        .collect();
    Plot {
        title: format!("Periodic orbits (of any period found): the largest Floquet multiplier, drawn at {CLAMP} where larger"),
        y_range: Some((0.0, CLAMP * 1.04)),
        x_label: SPEED_LABEL.to_string(),
        y_label: "largest |μ|".to_string(),
        panels,
        ..Plot::default()
    }
}
