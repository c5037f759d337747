//! The figures of a sweep. Along one axis: the bifurcation diagrams of the
//! models as small multiples with shared axes, the meshing-state shares as
//! one stacked plot per model (in %), the LDMF, the LLE per mesh period with
//! the chaos threshold, and a DTE spectrum waterfall (dB) per model. Over two
//! axes: a map per model and metric (classes with the legend of those
//! present; the LLE map with the members classed chaotic outlined).

use std::path::{Path, PathBuf};

use super::colour::Scale;
use super::figure::{render, FigureStyle};
use super::figure::{LegendEntry, Swatch};
pub use super::map_plot::{heatmap, map_plots};
use super::plot::{Band, Heat, Mark, Panel, Plot, Rule, Series};
use super::run_plot::decibels;
use super::series_style::overlay_stroke;
use super::symbols::{
    BACK_SHARE_LABEL, DB_LABEL, LDMF_LABEL, LLE_LABEL, ORDER_LABEL, SECTION_Q_LABEL, SHARE_LABEL,
};
use super::ticks::AxisScale;
use super::OutputError;
use crate::analysis::classify::ResponseClass;
use crate::analysis::spectrum::Window;
use crate::model::Variant;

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
    /// The window the spectrum went through (none in older files).
    pub spectrum_window: Window,
    /// Its response class.
    pub class: ResponseClass,
    /// Steps its shares count (recorded cycles × steps per cycle): a share
    /// is a multiple of 1/samples.
    pub samples: u64,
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
            spectrum_window: analysed.spectrum_window,
            class: analysed.metrics.class,
            samples: record.samples(),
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
            spectrum_window: match spectrum {
                Some(s) => Window::from_name(&s.window)?,
                None => Window::default(),
            },
            class: ResponseClass::from_name(&summary.class).unwrap_or(ResponseClass::Unknown),
            samples: summary.samples,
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
    /// The paper's landmarks, marked beside ours (`paper`'s Fig. 4).
    pub paper: Option<Landmarks>,
}

/// Where, along the axis, each model's chaos sets in, its 100 %
/// tooth-surface contact ends and its back contact begins.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Landmarks {
    /// The first value classed chaotic.
    pub chaos_onset: Vec<(Variant, f64)>,
    /// The last value of the run of 100 % tooth-surface contact from the
    /// first value.
    pub full_surface_to: Vec<(Variant, f64)>,
    /// The first value with any back contact.
    pub first_back: Vec<(Variant, f64)>,
}

impl Landmarks {
    /// Ours, from the members (crate::sweep::along, as `sweep` prints
    /// them and `paper` scores them).
    pub fn of(points: &[SweepPoint]) -> Landmarks {
        use crate::sweep::along::{
            chaos_onset, first_back_contact, full_surface_to, AxisPoint, FullSurface,
        };
        let along: Vec<AxisPoint> = points
            .iter()
            .map(|p| AxisPoint {
                model: p.model,
                value: p.x,
                shares: p.shares,
                class: p.class,
            })
            .collect();
        let models = models_of(points);
        let each = |f: &dyn Fn(Variant) -> Option<f64>| -> Vec<(Variant, f64)> {
            models
                .iter()
                .filter_map(|&m| f(m).map(|v| (m, v)))
                .collect()
        };
        Landmarks {
            chaos_onset: each(&|m| chaos_onset(&along, m)),
            full_surface_to: each(&|m| match full_surface_to(&along, m)? {
                FullSurface::UpTo(v) => Some(v),
                FullSurface::NotAtFirst | FullSurface::WholeAxis(_) => None,
            }),
            first_back: each(&|m| first_back_contact(&along, m).map(|b| b.value)),
        }
    }
}

/// `model`'s value in `values`.
fn of_model(values: &[(Variant, f64)], model: Variant) -> Option<f64> {
    values.iter().find(|v| v.0 == model).map(|v| v.1)
}

/// Grey of the paper's landmarks.
const PAPER_GREY: [u8; 3] = [90, 90, 90];

/// The rules of one landmark in a panel of `models`: ours solid in the
/// model's colour (black where the panel is one model's), the paper's
/// dashed, each labelled with its value.
fn landmark_rules(
    models: &[Variant],
    ours: &[(Variant, f64)],
    paper: Option<&[(Variant, f64)]>,
) -> Vec<Rule> {
    let single = models.len() == 1;
    let mut rules = Vec::new();
    for (k, &model) in models.iter().enumerate() {
        let ink = if single {
            [0, 0, 0]
        } else {
            model_colour(model)
        };
        let row = if single { 0 } else { 2 * k };
        if let Some(x) = of_model(ours, model) {
            rules.push(Rule {
                x,
                colour: ink,
                dashed: false,
                label: format!("{x}"),
                row,
            });
        }
        if let Some(x) = paper.and_then(|p| of_model(p, model)) {
            rules.push(Rule {
                x,
                colour: if single { PAPER_GREY } else { ink },
                dashed: true,
                label: format!("{x} (paper)"),
                row: row + 1,
            });
        }
    }
    rules
}

/// What the rules of a figure mean, for its legend.
fn landmark_notes(what: &str, with_paper: bool) -> Vec<LegendEntry> {
    let mut notes = vec![LegendEntry {
        label: format!("{what} (ours)"),
        colour: [0, 0, 0],
        swatch: Swatch::Line,
    }];
    if with_paper {
        notes.push(LegendEntry {
            label: format!("{what} (paper)"),
            colour: PAPER_GREY,
            swatch: Swatch::Stroke(super::series_style::Stroke {
                dash: super::series_style::Dash::Dashed,
                width_pt: 0.6,
                markers: None,
                phase: 0.0,
            }),
        });
    }
    notes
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

/// The bifurcation diagrams, one panel per model, shared axes, each with
/// its model's chaos onset (and the paper's).
fn bifurcation(models: &[Variant], points: &[SweepPoint], context: &SweepContext) -> Plot {
    let ours = Landmarks::of(points);
    let paper = context.paper.as_ref();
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
            rules: landmark_rules(
                &[model],
                &ours.chaos_onset,
                paper.map(|p| p.chaos_onset.as_slice()),
            ),
            ..Panel::default()
        })
        .collect();
    let any = !ours.chaos_onset.is_empty() || paper.is_some();
    Plot {
        title: format!(
            "Bifurcation diagrams (Poincaré points of q), {}",
            context.conditions
        ),
        x_label: context.axis_label.clone(),
        y_label: SECTION_Q_LABEL.to_string(),
        panels,
        notes: match any {
            true => landmark_notes("chaos onset", paper.is_some()),
            false => Vec::new(),
        },
        ..Plot::default()
    }
}

const SHARE_NAMES: [&str; 3] = ["tooth-surface contact", "separation", "back contact"];
const SHARE_COLOURS: [[u8; 3]; 3] = [[0, 114, 178], [240, 228, 66], [213, 94, 0]];

/// The smallest share the members can show: one step of those with the
/// most steps (1/(steps per cycle × recorded cycles)), in %.
fn share_resolution_percent(points: &[SweepPoint]) -> f64 {
    100.0 / points.iter().map(|p| p.samples).max().unwrap_or(1).max(1) as f64
}

/// "1/38400 = 0.0026 %".
pub fn resolution_text(percent: f64) -> String {
    let steps = (100.0 / percent).round();
    format!("1/{steps} = {} %", significant(percent, 2))
}

/// `value` to `digits` significant digits, as decimals.
pub fn significant(value: f64, digits: i32) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let decimals = (digits - 1 - value.abs().log10().floor() as i32).max(0) as usize;
    format!("{value:.decimals$}")
}

/// The meshing-state shares: one panel per model with the three shares
/// stacked to 100 %, then one panel of every model's back-contact share on
/// a log axis (shares of 0.02 % are a fraction of a pixel on the stack),
/// down to the share resolution (one step: 1/(steps per cycle × recorded
/// cycles)), drawn as a dashed line; a member without back contact has no
/// marker there. The stacked panels mark where 100 % tooth-surface contact
/// ends, the log panel where back contact begins (ours, and the paper's).
fn shares(models: &[Variant], points: &[SweepPoint], context: &SweepContext) -> Plot {
    let ours = Landmarks::of(points);
    let paper = context.paper.as_ref();
    let mut panels: Vec<Panel> = models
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
                rules: landmark_rules(
                    &[model],
                    &ours.full_surface_to,
                    paper.map(|p| p.full_surface_to.as_slice()),
                ),
                ..Panel::default()
            }
        })
        .collect();
    let resolution = share_resolution_percent(points);
    panels.push(back_contact_panel(models, points, resolution, context));
    let mut notes = Vec::new();
    if !ours.full_surface_to.is_empty() || paper.is_some() {
        notes.extend(landmark_notes(
            "end of 100 % tooth contact",
            paper.is_some(),
        ));
    }
    Plot {
        title: format!(
            "Meshing-state shares (resolution {}), {}",
            resolution_text(resolution),
            context.conditions
        ),
        x_label: context.axis_label.clone(),
        y_label: SHARE_LABEL.to_string(),
        panels,
        y_range: Some((0.0, 100.0)),
        notes,
        ..Plot::default()
    }
}

/// Every model's back-contact share (%) on a log axis from the share
/// resolution to the largest share, the resolution as a dashed line.
fn back_contact_panel(
    models: &[Variant],
    points: &[SweepPoint],
    resolution: f64,
    context: &SweepContext,
) -> Panel {
    let most = points
        .iter()
        .map(|p| 100.0 * p.shares[2])
        .filter(|v| v.is_finite())
        .fold(resolution, f64::max);
    let lo = 10f64.powf((0.5 * resolution).log10().floor());
    let hi = 10f64.powf(most.log10().ceil()).min(100.0).max(10.0 * lo);
    let mut series: Vec<Series> = models
        .iter()
        .map(|&model| Series {
            name: model.name().to_string(),
            points: points
                .iter()
                .filter(|p| p.model == model && p.shares[2] > 0.0)
                .map(|p| (p.x, 100.0 * p.shares[2]))
                .collect(),
            colour: model_colour(model),
            mark: super::series_style::overlay_marker(model_index(model)),
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let xs = points.iter().map(|p| p.x);
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    series.push(Series {
        name: "one step (the resolution)".to_string(),
        points: vec![(x0, resolution), (x1, resolution)],
        colour: [120, 120, 120],
        mark: Mark::Stroke(super::series_style::Stroke {
            dash: super::series_style::Dash::Dashed,
            width_pt: 0.6,
            markers: None,
            phase: 0.0,
        }),
    });
    let ours = Landmarks::of(points);
    let none = points
        .iter()
        .all(|p| p.shares[2].is_nan() || p.shares[2] <= 0.0);
    Panel {
        caption: match none {
            true => "back contact, every model (log): none at any member".to_string(),
            false => "back contact, every model (log; a member without: no marker)".to_string(),
        },
        series,
        own_y: Some((BACK_SHARE_LABEL.to_string(), (lo, hi))),
        y_scale: AxisScale::Log,
        rules: landmark_rules(
            models,
            &ours.first_back,
            context.paper.as_ref().map(|p| p.first_back.as_slice()),
        ),
        ..Panel::default()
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
        (&context.axis_label, LLE_LABEL),
        series,
    );
    plot.panels[0].bands = lle_error_bands(models, points);
    let ours = Landmarks::of(points);
    let paper = context.paper.as_ref();
    plot.panels[0].rules = landmark_rules(
        models,
        &ours.chaos_onset,
        paper.map(|p| p.chaos_onset.as_slice()),
    );
    if !plot.panels[0].rules.is_empty() {
        plot.notes = landmark_notes("chaos onset, in the model's colour", paper.is_some());
    }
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
        (&context.axis_label, LDMF_LABEL),
        line_per_model(&models, points, |p| Some(p.ldmf)),
    )
}

/// `bifurcation`: the models' bifurcation diagrams as small multiples.
pub fn bifurcation_plot(points: &[SweepPoint], context: &SweepContext) -> Plot {
    bifurcation(&models_of(points), points, context)
}

/// `shares`: the meshing-state shares per model and every model's back
/// contact on a log axis.
pub fn shares_plot(points: &[SweepPoint], context: &SweepContext) -> Plot {
    shares(&models_of(points), points, context)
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

/// What a waterfall's caption says of its members' window: "Hann window",
/// "no window", or both where a file resumed across versions mixes them.
fn window_text(members: &[&SweepPoint]) -> String {
    let first = members[0].spectrum_window;
    match members.iter().all(|m| m.spectrum_window == first) {
        true => first.describe().to_string(),
        false => format!(
            "{} for some members, {} for the others",
            Window::Hann.describe(),
            Window::None.describe()
        ),
    }
}

/// Decibels below the strongest line that the waterfall's colours span.
const WATERFALL_DB_SPAN: f64 = 60.0;
/// PNG pixels a row of the waterfall takes at least.
pub const WATERFALL_ROW_PX: f64 = 2.0;

/// Rows of a waterfall at most at `size`: each row of its plotting area
/// (the figure's height less its title, axis labels and margins, about
/// 60 pt) at least [`WATERFALL_ROW_PX`] PNG pixels high.
pub fn waterfall_rows(size: super::figure::Size) -> usize {
    let height_pt = 72.0 * size.width_in() * Heat::aspect_at(size);
    let plot_px = (height_pt - 60.0) * super::figure::PNG_DPI / 72.0;
    (plot_px / WATERFALL_ROW_PX).floor().max(1.0) as usize
}

/// The DTE spectrum of every member against the swept value (the paper's
/// "three-dimensional spectrum" seen from above): dB re 1 µm in colour.
/// Each row is a bin of Δf = fₘ/M (M recorded cycles; the record's
/// spectrum is one FFT of the recorded series through a Hann window, or in
/// files written before that, unwindowed: the caption says which), or where
/// the bins are more than the rows [`waterfall_rows`] allows, the largest of
/// k neighbouring bins, so that a line is never thinner than two pixels.
pub fn waterfall(model: Variant, context: &SweepContext, members: &[&SweepPoint]) -> Heat {
    let bins = members.iter().map(|m| m.spectrum.len()).min().unwrap_or(0);
    let pool = bins.div_ceil(waterfall_rows(context.style.size)).max(1);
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
    let cycles = (1.0 / members[0].order_step).round();
    let rows_text = match pool {
        1 => "a row per bin".to_string(),
        k => format!("each row the largest of {k} bins"),
    };
    Heat::of_values(
        format!(
            "DTE spectrum against the swept value, {} model, {}; Δf = fₘ/{cycles} (one FFT of the recorded cycles, {}), {rows_text}",
            model.name(),
            context.conditions,
            window_text(members)
        ),
        (&context.axis_label, ORDER_LABEL),
        (&xs, &ys),
        &values,
        (scale, DB_LABEL),
    )
}
