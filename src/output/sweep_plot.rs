//! The figures of a sweep. Along one axis: the bifurcation diagrams of the
//! models as small multiples with shared axes, the meshing-state shares as
//! one stacked plot per model (in %), the LDMF, the LLE per mesh period with
//! the chaos threshold, and a DTE spectrum waterfall (dB) per model. Over two
//! axes: a map per model and metric (classes with the legend of those
//! present; the LLE map with the members classed chaotic outlined).

use std::path::{Path, PathBuf};

use super::colour::Scale;
use super::figure::{render, FigureStyle};
use super::plot::{Band, Heat, Mark, Panel, Plot, Series};
use super::run_plot::decibels;
use super::series_style::overlay_stroke;
use super::OutputError;
use crate::model::{Config, Variant};
use crate::sweep::maps::{MapMetric, MetricMap};

/// One member of a 1D sweep, as the sweep plots need it.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    pub model: Variant,
    /// The swept parameter's value.
    pub x: f64,
    /// The member's Poincaré q values, µm.
    pub poincare_q: Vec<f64>,
    /// Tooth-surface, separation, back-contact shares (0–1).
    pub shares: [f64; 3],
    pub ldmf: f64,
    /// Largest Lyapunov exponent per mesh period (with `--lyapunov`).
    pub lle_per_cycle: Option<f64>,
    /// Its standard error from the block means (NaN below two blocks).
    pub lle_error_per_cycle: Option<f64>,
    /// DTE amplitude spectrum, µm, bin k at f/f_m = k × `order_step` (empty
    /// without a series).
    pub spectrum: Vec<f32>,
    pub order_step: f64,
}

impl SweepPoint {
    /// The member at `x` along the swept axis, from its record and analyses.
    pub fn new(
        record: &crate::sweep::MemberRecord,
        analysed: &crate::sweep::MemberAnalysis,
        x: f64,
        plan: &crate::sweep::RunPlan,
    ) -> SweepPoint {
        SweepPoint {
            model: record.spec.model,
            x,
            poincare_q: record.poincare.iter().map(|p| p.0).collect(),
            shares: record.shares(),
            ldmf: record.ldmf(),
            lle_per_cycle: record.lyapunov.map(|l| l.per_cycle),
            lle_error_per_cycle: record.lyapunov.map(|l| l.error_per_cycle),
            spectrum: analysed.spectrum.iter().map(|s| s.1 as f32).collect(),
            order_step: 1.0 / plan.recorded_cycles as f64,
        }
    }
}

impl SweepPoint {
    /// The member as a sweep file holds it: its `/sweep/member` summary,
    /// the q of its `/sweep/poincare` and its `/sweep/spectrum` (if any),
    /// at `x` along the swept axis. The values are those [`SweepPoint::new`]
    /// takes, as stored (f64, the spectrum f32); a diverged member's shares
    /// and LDMF are NaN in the record.
    pub fn recorded(
        summary: &super::schema::MemberSummary,
        poincare_q: Vec<f64>,
        spectrum: Option<&super::schema::MemberSpectrum>,
        x: f64,
    ) -> Option<SweepPoint> {
        Some(SweepPoint {
            model: Variant::from_name(&summary.model)?,
            x,
            poincare_q,
            shares: [
                summary.surface_share,
                summary.separation_share,
                summary.back_share,
            ],
            ldmf: summary.ldmf,
            lle_per_cycle: summary
                .lyapunov_computed
                .then_some(summary.lyapunov_per_cycle),
            lle_error_per_cycle: summary
                .lyapunov_computed
                .then_some(summary.lyapunov_error_per_cycle),
            spectrum: spectrum.map_or_else(Vec::new, |s| s.amplitude_um.clone()),
            order_step: spectrum.map_or(1.0 / summary.recorded_cycles as f64, |s| s.order_step),
        })
    }
}

/// What the figures of a sweep say beside the data.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepContext {
    /// The swept axis with its unit.
    pub axis_label: String,
    /// The values every member shares ("Ra 0.8 µm, D 1.1, 2000 + 300
    /// cycles"), named in every title.
    pub conditions: String,
    /// `analysis.chaos_lle_per_cycle`.
    pub chaos_lle_per_cycle: f64,
    pub style: FigureStyle,
}

/// What every member of `grid` shares of speed, Ra and D (each where it is
/// not swept: the grid's one value, else the base configuration's) and the
/// cycle counts: "Ra 0.8 µm, D 1.1, 2000 + 300 cycles".
pub fn sweep_conditions(grid: &crate::sweep::Grid, base: &crate::model::Config) -> String {
    use crate::sweep::keys;
    let fixed = |key: &crate::sweep::keys::Key, default: f64| match grid.find(key) {
        Some(axis) if grid.values(axis).len() > 1 => None,
        Some(axis) => Some(grid.values(axis)[0]),
        None => Some(default),
    };
    let mut parts = Vec::new();
    if let Some(v) = fixed(keys::SPEED, base.run.speed_rpm) {
        parts.push(format!("{v}\u{a0}rpm"));
    }
    if let Some(v) = fixed(&keys::RA, base.surface.ra_1_um) {
        parts.push(format!("Ra\u{a0}{v}\u{a0}µm"));
    }
    if let Some(v) = fixed(&keys::DIM, base.surface.dim_1) {
        parts.push(format!("D\u{a0}{v}"));
    }
    parts.push(format!(
        "{}\u{a0}+\u{a0}{}\u{a0}cycles",
        base.run.transient_cycles, base.run.recorded_cycles
    ));
    parts.join(", ")
}

/// The order of the models in the figures (traditional, compared,
/// improved): each takes the overlay style of its index
/// ([`overlay_stroke`]), so a model looks the same in every figure.
pub fn model_index(model: Variant) -> usize {
    match model {
        Variant::Traditional => 0,
        Variant::Compared => 1,
        Variant::Improved => 2,
    }
}

/// Okabe–Ito colours of the models.
pub fn model_colour(model: Variant) -> [u8; 3] {
    match model {
        Variant::Traditional => [0, 114, 178],
        Variant::Compared => [213, 94, 0],
        Variant::Improved => [0, 158, 115],
    }
}

fn models_of(points: &[SweepPoint]) -> Vec<Variant> {
    let mut models: Vec<Variant> = Vec::new();
    for p in points {
        if !models.contains(&p.model) {
            models.push(p.model);
        }
    }
    models
}

fn model_names(models: &[Variant]) -> String {
    let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
    match names.len() {
        1 => format!("{} model", names[0]),
        _ => format!("{} models", names.join(", ")),
    }
}

/// One line per model of `value` against the swept parameter (members
/// without a value left out), each in the model's dash pattern and marker
/// ([`model_index`]), so coinciding models stay visible.
fn line_per_model(
    models: &[Variant],
    points: &[SweepPoint],
    value: impl Fn(&SweepPoint) -> Option<f64>,
) -> Vec<Series> {
    models
        .iter()
        .map(|&model| Series {
            name: model.name().to_string(),
            points: points
                .iter()
                .filter(|p| p.model == model)
                .filter_map(|p| value(p).map(|v| (p.x, v)))
                .collect(),
            colour: model_colour(model),
            mark: Mark::Stroke(overlay_stroke(model_index(model))),
        })
        .collect()
}

/// The bifurcation diagrams, one panel per model, shared axes.
fn bifurcation(models: &[Variant], points: &[SweepPoint], context: &SweepContext) -> Plot {
    let panels = models
        .iter()
        .map(|&model| Panel {
            caption: format!("{} model", model.name()),
            series: vec![Series {
                name: String::new(),
                points: points
                    .iter()
                    .filter(|p| p.model == model)
                    .flat_map(|p| p.poincare_q.iter().map(move |&q| (p.x, q)))
                    .collect(),
                colour: model_colour(model),
                mark: Mark::Dots(0.45),
            }],
            ..Panel::default()
        })
        .collect();
    Plot {
        title: format!(
            "Bifurcation diagrams (Poincaré points of q), {}",
            context.conditions
        ),
        x_label: context.axis_label.clone(),
        y_label: "Poincaré q (µm)".to_string(),
        panels,
        ..Plot::default()
    }
}

const SHARE_NAMES: [&str; 3] = ["tooth-surface contact", "separation", "back contact"];
const SHARE_COLOURS: [[u8; 3]; 3] = [[0, 114, 178], [240, 228, 66], [213, 94, 0]];

/// The three meshing-state shares stacked to 100 %, one panel per model.
fn shares(models: &[Variant], points: &[SweepPoint], context: &SweepContext) -> Plot {
    let panels = models
        .iter()
        .map(|&model| {
            let mine: Vec<&SweepPoint> = points.iter().filter(|p| p.model == model).collect();
            let x: Vec<f64> = mine.iter().map(|p| p.x).collect();
            let mut lower = vec![0.0; mine.len()];
            let bands = (0..3)
                .map(|slot| {
                    let upper: Vec<f64> = lower
                        .iter()
                        .zip(&mine)
                        .map(|(l, p)| l + 100.0 * p.shares[slot])
                        .collect();
                    Band {
                        name: SHARE_NAMES[slot].to_string(),
                        x: x.clone(),
                        lower: std::mem::replace(&mut lower, upper.clone()),
                        upper,
                        colour: SHARE_COLOURS[slot],
                        opacity: 1.0,
                    }
                })
                .collect();
            Panel {
                caption: format!("{} model", model.name()),
                bands,
                ..Panel::default()
            }
        })
        .collect();
    Plot {
        title: format!("Meshing-state shares, {}", context.conditions),
        x_label: context.axis_label.clone(),
        y_label: "share of steps (%)".to_string(),
        panels,
        y_range: Some((0.0, 100.0)),
        ..Plot::default()
    }
}

/// The opacity of an error band about a line.
pub const BAND_OPACITY: f64 = 0.3;

fn lyapunov(models: &[Variant], points: &[SweepPoint], context: &SweepContext) -> Plot {
    let mut series = line_per_model(models, points, |p| p.lle_per_cycle);
    let xs = points.iter().map(|p| p.x);
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    let threshold = context.chaos_lle_per_cycle;
    series.push(Series {
        name: format!("chaos threshold, {threshold} per mesh period"),
        points: vec![(lo, threshold), (hi, threshold)],
        colour: [0, 0, 0],
        mark: Mark::Line,
    });
    let mut plot = Plot::single(
        format!(
            "Largest Lyapunov exponent, {}, {}",
            model_names(models),
            context.conditions
        ),
        (&context.axis_label, "LLE (per mesh period)"),
        series,
    );
    plot.panels[0].bands = lle_error_bands(models, points);
    plot
}

/// ± one standard error of the LLE (the spread of its block means) about
/// each model's line, in its colour at [`BAND_OPACITY`] (overlapping bands
/// show each other) with a legend entry per model; only where the model's
/// values rise monotonically along the axis (not over a continuation's two
/// branches) and both are finite.
fn lle_error_bands(models: &[Variant], points: &[SweepPoint]) -> Vec<Band> {
    models
        .iter()
        .filter_map(|&model| {
            let members: Vec<(f64, f64, f64)> = points
                .iter()
                .filter(|p| p.model == model)
                .filter_map(|p| Some((p.x, p.lle_per_cycle?, p.lle_error_per_cycle?)))
                .filter(|(_, lle, error)| lle.is_finite() && error.is_finite())
                .collect();
            let rising = members.windows(2).all(|w| w[0].0 < w[1].0);
            (members.len() >= 2 && rising).then(|| Band {
                name: format!("{} ± standard error (block means)", model.name()),
                x: members.iter().map(|m| m.0).collect(),
                lower: members.iter().map(|m| m.1 - m.2).collect(),
                upper: members.iter().map(|m| m.1 + m.2).collect(),
                colour: model_colour(model),
                opacity: BAND_OPACITY,
            })
        })
        .collect()
}

/// `ldmf`: the LDMF of every model against the swept value, one line per
/// model.
pub fn ldmf_plot(points: &[SweepPoint], context: &SweepContext) -> Plot {
    let models = models_of(points);
    Plot::single(
        format!(
            "Largest dynamic mesh force, {}, {}",
            model_names(&models),
            context.conditions
        ),
        (&context.axis_label, "LDMF = max Fₚ / Fₛ"),
        line_per_model(&models, points, |p| Some(p.ldmf)),
    )
}

/// `lyapunov`: the LLE per mesh period of every model with its error
/// band and the chaos threshold.
pub fn lyapunov_plot(points: &[SweepPoint], context: &SweepContext) -> Plot {
    lyapunov(&models_of(points), points, context)
}

/// The figures of a sweep along one axis into `dir`; returns the files.
pub fn sweep_plots(
    dir: &Path,
    points: &[SweepPoint],
    context: &SweepContext,
) -> Result<Vec<PathBuf>, OutputError> {
    let models = models_of(points);
    let style = &context.style;
    let mut written = render(
        dir,
        "bifurcation",
        style,
        &bifurcation(&models, points, context),
    )?;
    written.extend(render(
        dir,
        "shares",
        style,
        &shares(&models, points, context),
    )?);
    written.extend(render(dir, "ldmf", style, &ldmf_plot(points, context))?);
    if points.iter().any(|p| p.lle_per_cycle.is_some()) {
        written.extend(render(
            dir,
            "lyapunov",
            style,
            &lyapunov_plot(points, context),
        )?);
    }
    for &model in &models {
        let members: Vec<&SweepPoint> = points
            .iter()
            .filter(|p| p.model == model && !p.spectrum.is_empty())
            .collect();
        if members.len() >= 2 {
            let name = format!("waterfall_{}", model.name());
            written.extend(render(
                dir,
                &name,
                style,
                &waterfall(model, context, &members),
            )?);
        }
    }
    Ok(written)
}

/// Rows of a waterfall at most (bins are max-pooled into rows beyond it).
const WATERFALL_ROWS: usize = 600;
/// Decibels below the strongest line that the waterfall's colours span.
const WATERFALL_DB_SPAN: f64 = 60.0;

/// The DTE spectrum of every member against the swept value (the paper's
/// "three-dimensional spectrum" seen from above): dB re 1 µm in colour.
fn waterfall(model: Variant, context: &SweepContext, members: &[&SweepPoint]) -> Heat {
    let bins = members.iter().map(|m| m.spectrum.len()).min().unwrap_or(0);
    let pool = bins.div_ceil(WATERFALL_ROWS).max(1);
    let rows = bins.div_ceil(pool);
    let order_step = members[0].order_step * pool as f64;
    let xs: Vec<f64> = members.iter().map(|m| m.x).collect();
    let ys: Vec<f64> = (0..rows).map(|r| (r as f64 + 0.5) * order_step).collect();
    let mut values = vec![f64::NAN; rows * xs.len()];
    for (ix, m) in members.iter().enumerate() {
        for r in 0..rows {
            let amplitude = m.spectrum[r * pool..((r + 1) * pool).min(bins)]
                .iter()
                .fold(0.0f32, |a, &b| a.max(b)) as f64;
            values[r * xs.len() + ix] = decibels(amplitude, -400.0);
        }
    }
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let scale = Scale::Linear {
        lo: hi - WATERFALL_DB_SPAN,
        hi,
    };
    Heat::of_values(
        format!(
            "DTE spectrum against the swept value, {} model, {}",
            model.name(),
            context.conditions
        ),
        (&context.axis_label, "frequency f / fₘ (mesh orders)"),
        (&xs, &ys),
        &values,
        (scale, "amplitude of q (dB re 1 µm)"),
    )
}

/// A map of `values` over (xs, ys) as `dir/name.<ext>`.
pub fn heatmap(
    (dir, name, style): (&Path, &str, &FigureStyle),
    title: String,
    labels: (&str, &str),
    axes: (&[f64], &[f64]),
    values: &[f64],
    scale: (Scale, &str),
) -> Result<Vec<PathBuf>, OutputError> {
    let heat = Heat::of_values(title, labels, axes, values, scale);
    render(dir, name, style, &heat)
}

/// Every map as `map_<model>_<metric>`; `conditions` names what the members
/// share, `chaos_lle_per_cycle` the threshold the LLE map's outline shows,
/// `base` the configuration the members start from (the LLE map is drawn
/// per mesh period, each cell's period from its speed and teeth).
pub fn map_plots(
    dir: &Path,
    maps: &[MetricMap],
    (period_limit, chaos_lle_per_cycle): (u32, f64),
    (conditions, style, base): (&str, &FigureStyle, &Config),
) -> Result<Vec<PathBuf>, OutputError> {
    let mut written = Vec::new();
    for map in maps {
        let (shown, label) = as_drawn(map, base);
        let scale = figure_scale(&shown, period_limit);
        let mut heat = Heat::of_values(
            format!(
                "{}, {} model, {conditions}",
                capitalised(label),
                map.model.name()
            ),
            (map.x_axis.label(), map.y_axis.label()),
            (&shown.xs, &shown.ys),
            &shown.values,
            (scale, label),
        );
        if map.metric == MapMetric::Lle {
            heat.outline = chaotic_outline(maps, map, period_limit, chaos_lle_per_cycle);
        }
        let name = format!("map_{}_{}", map.model.name(), map.metric.name());
        written.extend(render(dir, &name, style, &heat)?);
    }
    Ok(written)
}

/// The colour scale of a map as drawn: the LLE diverging about 0 whatever
/// its values (its sign is the point of the map), any other as
/// [`Scale::of`] (which the record's images keep).
fn figure_scale(shown: &MetricMap, period_limit: u32) -> Scale {
    match shown.metric {
        MapMetric::Lle => Scale::Symmetric {
            max: shown
                .values
                .iter()
                .filter(|v| v.is_finite())
                .fold(0.0, |m: f64, v| m.max(v.abs()))
                .max(1e-12),
        },
        _ => Scale::of(shown, period_limit),
    }
}

/// The map as drawn: a share in % of the recorded steps (the record keeps
/// 0–1), the LLE per mesh period (the record keeps 1/s: × the cell's mesh
/// period), any other metric as it is; and its label with the unit.
fn as_drawn(map: &MetricMap, base: &Config) -> (MetricMap, &'static str) {
    match map.metric {
        MapMetric::BackShare => (
            MetricMap {
                values: map.values.iter().map(|v| 100.0 * v).collect(),
                ..map.clone()
            },
            "back-contact share (% of recorded steps)",
        ),
        MapMetric::Lle => {
            let nx = map.xs.len();
            let values = map
                .values
                .iter()
                .enumerate()
                .map(|(i, per_second)| {
                    let at = [(map.x_axis, map.xs[i % nx]), (map.y_axis, map.ys[i / nx])];
                    per_second * mesh_period_at(base, at)
                })
                .collect();
            (
                MetricMap {
                    values,
                    ..map.clone()
                },
                "LLE (per mesh period)",
            )
        }
        _ => (map.clone(), map.metric.label()),
    }
}

/// The mesh period (s) of `base` with the axes' values set.
fn mesh_period_at(base: &Config, at: [(crate::sweep::SweepAxis, f64); 2]) -> f64 {
    use crate::sweep::keys::Setter;
    let mut config = base.clone();
    for (axis, value) in at {
        match axis.key.setter {
            Setter::Real(set) => set(&mut config, value),
            Setter::Count(set) => set(&mut config, value.round() as u32),
            Setter::Word(_) => {}
        }
    }
    crate::model::params::mesh_period_s(&config)
}

/// `text` with its first letter upper case.
fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    chars
        .next()
        .map(|c| c.to_uppercase().chain(chars).collect())
        .unwrap_or_default()
}

/// The cells of `lle`'s model classed chaotic (LLE above the threshold and
/// not period-n), from its class map.
fn chaotic_outline(
    maps: &[MetricMap],
    lle: &MetricMap,
    period_limit: u32,
    threshold: f64,
) -> Option<(Vec<bool>, String)> {
    let class = maps
        .iter()
        .find(|m| m.model == lle.model && m.metric == MapMetric::Class)?;
    let chaotic = crate::analysis::classify::ResponseClass::Chaotic.code(period_limit) as f64;
    let inside: Vec<bool> = class.values.iter().map(|&c| c == chaotic).collect();
    inside.iter().any(|&c| c).then(|| {
        (
            inside,
            format!("classed chaotic (LLE > {threshold} per mesh period)"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::SweepAxis;

    /// An LLE map over speed × Ra, in 1/s as the record keeps it.
    fn lle_map(values: Vec<f64>) -> MetricMap {
        MetricMap {
            model: Variant::Improved,
            metric: MapMetric::Lle,
            x_axis: SweepAxis::SPEED,
            y_axis: SweepAxis::RA,
            xs: vec![3000.0, 6000.0],
            ys: vec![0.8],
            values,
        }
    }

    #[test]
    fn the_lle_map_is_drawn_per_mesh_period_on_a_scale_centred_on_zero() {
        let base = Config::default();
        let teeth = base.gear.teeth_1 as f64;
        // 1/s values whose per-mesh-period values are −0.02 and +0.1.
        let period = |rpm: f64| 60.0 / (rpm * teeth);
        let map = lle_map(vec![-0.02 / period(3000.0), 0.1 / period(6000.0)]);
        let (shown, label) = as_drawn(&map, &base);
        assert!((shown.values[0] + 0.02).abs() < 1e-12, "{:?}", shown.values);
        assert!((shown.values[1] - 0.1).abs() < 1e-12, "{:?}", shown.values);
        assert!(label.contains("per mesh period"), "{label}");
        // Lopsided values (−0.02 against 0.1) still centre the scale on 0.
        assert_eq!(figure_scale(&shown, 32), Scale::Symmetric { max: 0.1 });
    }
}
