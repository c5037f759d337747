//! `gearsweep modes`: the linear modes of each model about its static
//! equilibrium in each contact state, and the speeds where an order of the
//! mesh frequency meets a natural frequency (the Campbell diagram).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use gearsweep::analysis::modes::{report, ContactState, Modes, Resonance};
use gearsweep::model::{Config, InvalidParameter, Variant};
use gearsweep::output::figure::render;
use gearsweep::output::plot::{Mark, Plot, Series};
use gearsweep::output::sweep_plot::model_colour;
use gearsweep::output::symbols::{FREQUENCY_LABEL, SPEED_LABEL};

use crate::cli::{load_config, FigureFlags, ModelChoice, OutputFlags, UsageError};
use crate::commands::out::{json, outln};

#[derive(Args, Debug)]
pub struct ModesArgs {
    /// Models [default: all].
    #[arg(long, value_enum, default_value = "all")]
    pub model: ModelChoice,
    /// TOML configuration; every field optional over the defaults (see `gearsweep config`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Speed range of the Campbell diagram and its resonance list, rpm.
    #[arg(long, value_name = "LOW:HIGH", default_value = "2000:15000")]
    pub speed: String,
    /// Orders k of the mesh frequency drawn and met (k f_m = f_n): 1 the
    /// primary resonance, 2 and 3 superharmonic, 0.5 the principal
    /// parametric resonance of the mesh stiffness.
    #[arg(long, value_name = "K,…", default_value = "0.5,1,2,3")]
    pub orders: String,
    /// Write the Campbell diagram of each model (teeth and bearings in
    /// contact) into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figures: FigureFlags,
    #[command(flatten)]
    pub output: OutputFlags,
}

/// `LOW:HIGH`, 0 < LOW < HIGH, of the option `flag`.
pub fn speed_range(flag: &str, text: &str) -> Result<(f64, f64), InvalidParameter> {
    let bad = || InvalidParameter::new(flag, text, "LOW:HIGH in rpm, 0 < LOW < HIGH");
    let (low, high) = text.split_once(':').ok_or_else(bad)?;
    let (low, high): (f64, f64) = (
        low.trim().parse().map_err(|_| bad())?,
        high.trim().parse().map_err(|_| bad())?,
    );
    if !(low.is_finite() && high.is_finite() && low > 0.0 && low < high) {
        return Err(bad());
    }
    Ok((low, high))
}

/// A comma-separated list of positive orders, at most 20.
fn orders(text: &str) -> Result<Vec<f64>, InvalidParameter> {
    let bad = || {
        InvalidParameter::new(
            "--orders",
            text,
            "a comma-separated list of 1 to 20 positive numbers (orders of the mesh frequency)",
        )
    };
    let values: Vec<f64> = text
        .split(',')
        .map(|w| w.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if values.is_empty() || values.len() > 20 || values.iter().any(|k| !(k.is_finite() && *k > 0.0))
    {
        return Err(bad());
    }
    Ok(values)
}

pub fn run(args: &ModesArgs) -> Result<()> {
    let base = load_config(args.config.as_deref())?;
    base.validate().map_err(UsageError::from)?;
    let range = speed_range("--speed", &args.speed).map_err(UsageError::from)?;
    let orders = orders(&args.orders).map_err(UsageError::from)?;
    let style = args.figures.style()?;
    let mut files = Vec::new();
    let found = report(&base, &args.model.variants(), &orders, range);
    for (model, entry) in args.model.variants().into_iter().zip(&found) {
        outln!("{} model", entry.model);
        for s in &entry.states {
            match (&s.modes, &s.error) {
                (Some(m), _) => print_modes(m),
                (None, why) => outln!(
                    "  {}: no linearisation ({})",
                    s.describe,
                    why.as_deref().unwrap_or("")
                ),
            }
        }
        print_resonances(&entry.resonances, range);
        let loaded = entry
            .states
            .iter()
            .find(|s| s.state == ContactState::Loaded)
            .and_then(|s| s.modes.as_ref());
        if let (Some(dir), Some(m)) = (&args.plot, loaded) {
            let mut config = base.clone();
            config.run.model = model;
            let plot = campbell(m, &config, &orders, range, &entry.resonances);
            for path in render(dir, &format!("campbell_{}", entry.model), &style, &plot)? {
                outln!("  wrote {}", path.display());
                files.push(path.display().to_string());
            }
        }
    }
    json(&json!({
        "speed_range_rpm": [range.0, range.1],
        "orders": orders,
        "models": found,
        "files": files,
    }));
    Ok(())
}

fn print_modes(m: &Modes) {
    outln!("  {}:", m.state.describe());
    outln!(
        "    {:>10}  {:>10}  {:>7}  {:>4}  {:<11}  shape (x1, y1, x2, y2, r)",
        "f_n, Hz",
        "f_d, Hz",
        "ζ",
        "most",
        "subspace"
    );
    for mode in &m.modes {
        let damped = mode
            .damped_frequency_hz
            .map_or("-".to_string(), |f| format!("{f:.1}"));
        let zeta = mode
            .damping_ratio
            .map_or("-".to_string(), |z| format!("{z:.4}"));
        let shape: Vec<String> = mode.shape.iter().map(|v| format!("{v:+.3}")).collect();
        outln!(
            "    {:>10.1}  {:>10}  {:>7}  {:>4}  {:<11}  {}",
            mode.frequency_hz,
            damped,
            zeta,
            mode.dominant,
            format!("{:?}", mode.subspace).to_lowercase(),
            shape.join(" ")
        );
    }
}

fn print_resonances(found: &[Resonance], (low, high): (f64, f64)) {
    if found.is_empty() {
        outln!("  no resonance speed in {low}–{high} rpm (teeth and bearings in contact)");
        return;
    }
    outln!("  resonance speeds in {low}–{high} rpm (teeth and bearings in contact):");
    for r in found {
        outln!(
            "    {:>9.1} rpm  order {:<4} × f_m = mode at {:.1} Hz",
            r.speed_rpm,
            r.order,
            r.frequency_hz
        );
    }
}

/// The Campbell diagram: each order's line k f_m(n), each natural frequency
/// as a horizontal line, and the resonances as dots.
pub(crate) fn campbell(
    m: &Modes,
    config: &Config,
    orders: &[f64],
    (low, high): (f64, f64),
    found: &[Resonance],
) -> Plot {
    let mesh_hz = |n: f64| config.gear.teeth_1 as f64 * n / 60.0;
    let top = m
        .modes
        .iter()
        .map(|mode| mode.frequency_hz)
        .fold(0.0, f64::max);
    let ceiling = if top > 0.0 { 1.25 * top } else { mesh_hz(high) };
    let grey = [110, 110, 110];
    // Each order's line, cut where it leaves the axes.
    let mut series: Vec<Series> = orders
        .iter()
        .filter(|&&k| k * mesh_hz(low) < ceiling)
        .map(|&k| {
            let end = high.min(60.0 * ceiling / (k * config.gear.teeth_1 as f64));
            Series {
                name: String::new(),
                points: vec![(low, k * mesh_hz(low)), (end, k * mesh_hz(end))],
                colour: grey,
                mark: Mark::Line,
            }
        })
        .collect();
    let colour = model_colour(m.model);
    let mut distinct: Vec<f64> = m
        .modes
        .iter()
        .map(|mode| mode.frequency_hz)
        .filter(|f| *f > 0.0)
        .collect();
    distinct.dedup_by(|a, b| (*a - *b).abs() <= 1e-6 * *b);
    series.extend(distinct.iter().enumerate().map(|(i, &f)| Series {
        name: if i == 0 {
            "natural frequencies".to_string()
        } else {
            String::new()
        },
        points: vec![(low, f), (high, f)],
        colour,
        mark: Mark::Line,
    }));
    series.push(Series {
        name: "resonance speeds".to_string(),
        points: found
            .iter()
            .map(|r| (r.speed_rpm, r.frequency_hz))
            .collect(),
        colour: [0, 0, 0],
        mark: Mark::Dots(2.0),
    });
    let orders_text: Vec<String> = orders.iter().map(|k| k.to_string()).collect();
    let mut plot = Plot::single(
        format!(
            "Campbell diagram, {} model (grey: {} × mesh frequency)",
            Variant::name(m.model),
            orders_text.join(", ")
        ),
        (SPEED_LABEL, FREQUENCY_LABEL),
        series,
    );
    plot.x_range = Some((low, high));
    plot.y_range = Some((0.0, ceiling));
    plot
}
