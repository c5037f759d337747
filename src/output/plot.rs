//! PNG plots with an embedded font (DejaVu Sans, `assets/`), so they render on a
//! machine without system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::colour::{class_legend, Scale};
use super::OutputError;
use crate::analysis::Trajectory;
use crate::sweep::maps::MetricMap;

pub(super) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

pub(super) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES)
            .unwrap_or_else(|_| panic!("invariant: the embedded font is a valid TrueType file"));
    });
}

/// A named polyline, marker set or stem plot.
pub struct Series<'a> {
    pub name: &'a str,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Draw as markers of this radius (px) instead of a line.
    pub marker_px: Option<u32>,
}

impl Series<'_> {
    /// Marker radius 0 means stems: a vertical line from zero to each point.
    fn is_stems(&self) -> bool {
        self.marker_px == Some(0)
    }
}

fn bounds(series: &[Series<'_>]) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(px, py) in &s.points {
            if px.is_finite() && py.is_finite() {
                x = (x.0.min(px), x.1.max(px));
                y = (y.0.min(py), y.1.max(py));
            }
        }
    }
    let pad = |(lo, hi): (f64, f64)| {
        let span = if hi > lo {
            hi - lo
        } else {
            lo.abs().max(1.0) * 1e-3
        };
        (lo - 0.05 * span, hi + 0.05 * span)
    };
    (pad(x), pad(y))
}

/// Decimals that tell ten ticks apart over `range`.
fn label_digits((lo, hi): (f64, f64)) -> usize {
    let step = (hi - lo).abs() / 10.0;
    if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        3
    }
}

pub(super) type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart over `ranges` with a caption (title, font size, y label area
/// width), axis descriptions and tick labels with the decimals that tell ten
/// ticks apart, and grid lines with `grid`.
pub(super) fn labelled_chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    (title, title_size, y_area): (&str, u32, u32),
    (x_range, y_range): ((f64, f64), (f64, f64)),
    (x_label, y_label): (&str, &str),
    grid: bool,
    path: &Path,
) -> Result<Chart<'a, 'b>, OutputError> {
    let plot_error = |e: &dyn std::fmt::Display| draw_error(path, e);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, title_size))
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(|e| plot_error(&e))?;
    let x_digits = label_digits(x_range);
    let y_digits = label_digits(y_range);
    let x_format = move |v: &f64| format!("{v:.x_digits$}");
    let y_format = move |v: &f64| format!("{v:.y_digits$}");
    let mut mesh = chart.configure_mesh();
    if !grid {
        mesh.disable_mesh();
    }
    mesh.x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 20))
        .axis_desc_style((FONT, 24))
        .draw()
        .map_err(|e| plot_error(&e))?;
    Ok(chart)
}

/// Draws `series` into a 1200×800 PNG with a title, axis labels and a legend.
pub fn xy_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<(), OutputError> {
    register_font();
    let (x_range, y_range) = bounds(series);
    let plot_error = |e: &dyn std::fmt::Display| draw_error(path, e);
    write_png(path, (1200, 800), |root| {
        root.fill(&WHITE).map_err(|e| plot_error(&e))?;
        let mut chart = labelled_chart(
            root,
            (title, 30, 130),
            (x_range, y_range),
            (x_label, y_label),
            true,
            path,
        )?;
        for s in series {
            let color = s.color;
            match s.marker_px {
                Some(_) if s.is_stems() => chart
                    .draw_series(s.points.iter().map(|&(x, y)| {
                        PathElement::new(vec![(x, 0.0), (x, y)], color.stroke_width(2))
                    }))
                    .map_err(|e| plot_error(&e))?
                    .label(s.name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                    }),
                Some(radius) => chart
                    .draw_series(
                        s.points
                            .iter()
                            .map(|&p| Circle::new(p, radius, color.filled())),
                    )
                    .map_err(|e| plot_error(&e))?
                    .label(s.name)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled())),
                None => chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| plot_error(&e))?
                    .label(s.name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                    }),
            };
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 20))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| plot_error(&e))?;
        Ok(())
    })
}

/// Cycles shown in the time histories (the last ones recorded).
pub const HISTORY_CYCLES: u64 = 20;

/// q against τ over the last cycles shown, with the dynamic half backlash ±b1.
fn dte_history_plot(
    path: &Path,
    label: &str,
    shown: &[&crate::analysis::Record],
    tau: &dyn Fn(&crate::analysis::Record) -> f64,
) -> Result<(), OutputError> {
    xy_plot(
        path,
        &format!("DTE time history, {label}"),
        "τ = t / T (mesh periods since recording start)",
        "DTE q (µm)",
        &[
            Series {
                name: "q",
                points: shown.iter().map(|r| (tau(r), r.dte_um)).collect(),
                color: BLUE,
                marker_px: None,
            },
            Series {
                name: "+b1",
                points: shown.iter().map(|r| (tau(r), r.backlash_half_um)).collect(),
                color: RGBColor(120, 120, 120),
                marker_px: None,
            },
            Series {
                name: "−b1",
                points: shown
                    .iter()
                    .map(|r| (tau(r), -r.backlash_half_um))
                    .collect(),
                color: RGBColor(180, 180, 180),
                marker_px: None,
            },
        ],
    )
}

/// DTE time history, phase portrait with Poincaré points, the Poincaré map alone
/// (scaled to its points), pressure-angle history, DTE amplitude spectrum.
/// Returns the files written.
pub fn simulation_plots(
    dir: &Path,
    label: &str,
    trajectory: &Trajectory,
    spectrum: &[(f64, f64)],
) -> Result<Vec<std::path::PathBuf>, OutputError> {
    create_plot_directory(dir)?;
    let records = &trajectory.records;
    let last_cycle = records.last().map(|r| r.cycle).unwrap_or(0);
    let first_shown = (last_cycle + 1).saturating_sub(HISTORY_CYCLES);
    let period = trajectory.period_s;
    let start_cycle = records.first().map(|r| r.cycle).unwrap_or(0);
    let tau = |r: &crate::analysis::Record| r.time_s / period - start_cycle as f64;
    let shown: Vec<_> = records.iter().filter(|r| r.cycle >= first_shown).collect();
    let mut written = Vec::new();

    let path = dir.join("dte_history.png");
    dte_history_plot(&path, label, &shown, &tau)?;
    written.push(path);

    let path = dir.join("phase_portrait.png");
    xy_plot(
        &path,
        &format!("Phase portrait with Poincaré points, {label}"),
        "DTE q (µm)",
        "dq/dt (m/s)",
        &[
            Series {
                name: "trajectory",
                points: records
                    .iter()
                    .map(|r| (r.dte_um, r.dte_rate_m_per_s))
                    .collect(),
                color: RGBColor(70, 110, 200),
                marker_px: None,
            },
            Series {
                name: "Poincaré points",
                points: trajectory.poincare(),
                color: RGBColor(0, 160, 60),
                marker_px: Some(4),
            },
        ],
    )?;
    written.push(path);

    let path = dir.join("poincare_map.png");
    xy_plot(
        &path,
        &format!("Poincaré map (one point per mesh period), {label}"),
        "DTE q (µm)",
        "dq/dt (m/s)",
        &[Series {
            name: "Poincaré points",
            points: trajectory.poincare(),
            color: RGBColor(0, 140, 50),
            marker_px: Some(3),
        }],
    )?;
    written.push(path);

    let path = dir.join("pressure_angle.png");
    xy_plot(
        &path,
        &format!("Dynamic pressure angle, {label}"),
        "τ = t / T (mesh periods since recording start)",
        "α (°)",
        &[Series {
            name: "α",
            points: shown
                .iter()
                .map(|r| (tau(r), r.alpha_rad.to_degrees()))
                .collect(),
            color: RGBColor(200, 60, 30),
            marker_px: None,
        }],
    )?;
    written.push(path);
    let path = dir.join("dte_spectrum.png");
    xy_plot(
        &path,
        &format!("DTE amplitude spectrum, {label}"),
        "frequency f / f_m (mesh orders)",
        "amplitude of q (µm)",
        &[Series {
            name: "|Q(f)|",
            points: spectrum.to_vec(),
            color: RGBColor(90, 60, 160),
            marker_px: Some(0),
        }],
    )?;
    written.push(path);
    Ok(written)
}

/// One member of a 1D sweep, as the sweep plots need it.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    pub model: crate::model::Variant,
    /// The swept parameter's value.
    pub x: f64,
    /// The member's Poincaré q values, µm.
    pub poincare_q: Vec<f64>,
    /// Tooth-surface, separation, back-contact shares.
    pub shares: [f64; 3],
    pub ldmf: f64,
    /// Largest Lyapunov exponent, 1/s (with `--lyapunov`).
    pub lle_per_second: Option<f64>,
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
            lle_per_second: record.lyapunov.map(|l| l.per_second),
            spectrum: analysed.spectrum.iter().map(|s| s.1 as f32).collect(),
            order_step: 1.0 / plan.recorded_cycles as f64,
        }
    }
}

const MODEL_COLORS: [RGBColor; 3] = [
    RGBColor(30, 90, 200),
    RGBColor(200, 60, 30),
    RGBColor(20, 140, 60),
];

fn model_color(model: crate::model::Variant) -> RGBColor {
    match model {
        crate::model::Variant::Traditional => MODEL_COLORS[0],
        crate::model::Variant::Compared => MODEL_COLORS[1],
        crate::model::Variant::Improved => MODEL_COLORS[2],
    }
}

/// One line per model of `value` against the swept parameter (members
/// without a value left out).
fn line_per_model<'a>(
    models: &[crate::model::Variant],
    points: &[SweepPoint],
    value: impl Fn(&SweepPoint) -> Option<f64>,
) -> Vec<Series<'a>> {
    models
        .iter()
        .map(|&model| Series {
            name: model.name(),
            points: points
                .iter()
                .filter(|p| p.model == model)
                .filter_map(|p| value(p).map(|v| (p.x, v)))
                .collect(),
            color: model_color(model),
            marker_px: None,
        })
        .collect()
}

/// Plots of a sweep along one axis: a bifurcation diagram (Poincaré q against
/// the swept parameter, one column of dots per member) per model, the
/// meshing-state shares and the LDMF against the parameter.
pub fn sweep_plots(
    dir: &Path,
    axis_label: &str,
    points: &[SweepPoint],
) -> Result<Vec<std::path::PathBuf>, OutputError> {
    create_plot_directory(dir)?;
    let mut models: Vec<crate::model::Variant> = Vec::new();
    for p in points {
        if !models.contains(&p.model) {
            models.push(p.model);
        }
    }
    let mut written = Vec::new();
    for &model in &models {
        let dots: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.model == model)
            .flat_map(|p| p.poincare_q.iter().map(move |&q| (p.x, q)))
            .collect();
        let path = dir.join(format!("bifurcation_{}.png", model.name()));
        xy_plot(
            &path,
            &format!(
                "Bifurcation diagram, {} model (Poincaré points of q)",
                model.name()
            ),
            axis_label,
            "DTE q at the Poincaré section (µm)",
            &[Series {
                name: model.name(),
                points: dots,
                color: model_color(model),
                marker_px: Some(1),
            }],
        )?;
        written.push(path);
    }
    let share_names = ["tooth-surface contact", "separation", "back contact"];
    for (slot, name) in share_names.iter().enumerate() {
        let series = line_per_model(&models, points, |p| Some(100.0 * p.shares[slot]));
        let path = dir.join(format!("share_{}.png", name.replace([' ', '-'], "_")));
        xy_plot(
            &path,
            &format!("Share of {name}"),
            axis_label,
            &format!("{name} (% of recorded steps)"),
            &series,
        )?;
        written.push(path);
    }
    let series = line_per_model(&models, points, |p| Some(p.ldmf));
    let path = dir.join("ldmf.png");
    xy_plot(
        &path,
        "Largest dynamic mesh force",
        axis_label,
        "LDMF = max F_p / F_s",
        &series,
    )?;
    written.push(path);
    if points.iter().any(|p| p.lle_per_second.is_some()) {
        let series = line_per_model(&models, points, |p| p.lle_per_second);
        let path = dir.join("lyapunov.png");
        xy_plot(
            &path,
            "Largest Lyapunov exponent (> 0: chaotic)",
            axis_label,
            "largest Lyapunov exponent (1/s)",
            &series,
        )?;
        written.push(path);
    }
    for &model in &models {
        let members: Vec<&SweepPoint> = points
            .iter()
            .filter(|p| p.model == model && !p.spectrum.is_empty())
            .collect();
        if members.len() < 2 {
            continue;
        }
        let path = dir.join(format!("waterfall_{}.png", model.name()));
        waterfall(&path, model, axis_label, &members)?;
        written.push(path);
    }
    Ok(written)
}

/// Rows of a waterfall at most (bins are max-pooled into rows beyond it).
const WATERFALL_ROWS: usize = 600;
/// Decades of amplitude below the largest that the waterfall's colours span.
const WATERFALL_DECADES: f64 = 3.0;

/// The DTE spectrum of every member against the swept value (the paper's
/// "three-dimensional spectrum" seen from above): log10 amplitude in colour.
fn waterfall(
    path: &Path,
    model: crate::model::Variant,
    axis_label: &str,
    members: &[&SweepPoint],
) -> Result<(), OutputError> {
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
            values[r * xs.len() + ix] = amplitude.max(f64::MIN_POSITIVE).log10();
        }
    }
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let scale = Scale::Linear {
        lo: hi - WATERFALL_DECADES,
        hi,
    };
    heatmap(
        path,
        &format!(
            "DTE spectrum against the swept parameter, {} model",
            model.name()
        ),
        axis_label,
        "frequency f / f_m",
        (&xs, &ys),
        &values,
        &scale,
        "log10 DTE amplitude (µm)",
    )
}

/// Cell edges of centres `v` (midpoints; the ends mirror their neighbours).
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(v[v.len() - 1] + 0.5 * (v[v.len() - 1] - v[v.len() - 2]));
    e
}

/// A map: `values[iy * xs.len() + ix]` coloured by `scale` over cells centred
/// on (xs, ys), with a colour bar (or the class legend) on the right.
#[allow(clippy::too_many_arguments)]
pub fn heatmap(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    (xs, ys): (&[f64], &[f64]),
    values: &[f64],
    scale: &Scale,
    colour_label: &str,
) -> Result<(), OutputError> {
    register_font();
    let plot_error = |e: &dyn std::fmt::Display| draw_error(path, e);
    write_png(path, (1400, 800), |root| {
        root.fill(&WHITE).map_err(|e| plot_error(&e))?;
        let (main, side) = root.split_horizontally(1150);
        let (xe, ye) = (edges(xs), edges(ys));
        let x_range = (xe[0], xe[xe.len() - 1]);
        let y_range = (ye[0], ye[ye.len() - 1]);
        let mut chart = labelled_chart(
            &main,
            (title, 28, 110),
            (x_range, y_range),
            (x_label, y_label),
            false,
            path,
        )?;
        let nx = xs.len();
        chart
            .draw_series((0..ys.len()).flat_map(|iy| {
                let (xe, ye) = (&xe, &ye);
                (0..nx).map(move |ix| {
                    let [r, g, b] = scale.colour(values[iy * nx + ix]);
                    Rectangle::new(
                        [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                        RGBColor(r, g, b).filled(),
                    )
                })
            }))
            .map_err(|e| plot_error(&e))?;
        match scale.range() {
            Some((lo, hi)) => {
                let mut bar = ChartBuilder::on(&side)
                    .margin_top(70)
                    .margin_bottom(90)
                    .margin_right(10)
                    .y_label_area_size(110)
                    .build_cartesian_2d(0.0..1.0, lo..hi)
                    .map_err(|e| plot_error(&e))?;
                let digits = label_digits((lo, hi));
                let format = move |v: &f64| format!("{v:.digits$}");
                bar.configure_mesh()
                    .disable_mesh()
                    .disable_x_axis()
                    .y_label_formatter(&format)
                    .y_desc(colour_label)
                    .label_style((FONT, 18))
                    .axis_desc_style((FONT, 20))
                    .draw()
                    .map_err(|e| plot_error(&e))?;
                const STEPS: usize = 200;
                bar.draw_series((0..STEPS).map(|i| {
                    let v0 = lo + (hi - lo) * i as f64 / STEPS as f64;
                    let v1 = lo + (hi - lo) * (i + 1) as f64 / STEPS as f64;
                    let [r, g, b] = scale.colour(0.5 * (v0 + v1));
                    Rectangle::new([(0.0, v0), (1.0, v1)], RGBColor(r, g, b).filled())
                }))
                .map_err(|e| plot_error(&e))?;
            }
            None => {
                let Scale::Classes { period_limit } = *scale else {
                    unreachable!("invariant: only class scales have no range")
                };
                for (i, (label, [r, g, b])) in class_legend(period_limit).into_iter().enumerate() {
                    let y = 100 + 40 * i as i32;
                    side.draw(&Rectangle::new(
                        [(10, y), (40, y + 28)],
                        RGBColor(r, g, b).filled(),
                    ))
                    .map_err(|e| plot_error(&e))?;
                    side.draw(&Text::new(label, (50, y + 4), (FONT, 20)))
                        .map_err(|e| plot_error(&e))?;
                }
            }
        }
        Ok(())
    })
}

/// Every map as a PNG, `map_<model>_<metric>.png`.
pub fn map_plots(
    dir: &Path,
    maps: &[MetricMap],
    period_limit: u32,
) -> Result<Vec<std::path::PathBuf>, OutputError> {
    create_plot_directory(dir)?;
    let mut written = Vec::new();
    for map in maps {
        let path = dir.join(format!(
            "map_{}_{}.png",
            map.model.name(),
            map.metric.name()
        ));
        heatmap(
            &path,
            &format!("{}, {} model", map.metric.label(), map.model.name()),
            map.x_axis.label(),
            map.y_axis.label(),
            (&map.xs, &map.ys),
            &map.values,
            &Scale::of(map, period_limit),
            map.metric.label(),
        )?;
        written.push(path);
    }
    Ok(written)
}

/// Draws a `(width, height)` image with `draw` in memory, encodes it as PNG and
/// writes it to `path` whole or not at all ([`write_whole`]): a failed plot
/// (a full disk) leaves no truncated PNG, and an earlier one stays as it was.
fn write_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(
        &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| draw_error(path, &e))?;
    }
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        &pixels,
        width,
        height,
        image::ColorType::Rgb8,
    )
    .map_err(|e| draw_error(path, &e))?;
    write_whole(path, |file| std::io::Write::write_all(file, &png))
}

/// Writes `path` through `<path>.partial` in the same directory (created
/// exclusively, never through a link; a regular one left by a dead run is
/// replaced), renamed into place once `write` succeeded and removed when it
/// failed.
pub fn write_whole(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let partial = super::recorder::partial_path(path);
    let create = |error| OutputError::Create {
        path: partial.clone(),
        error,
    };
    if std::fs::symlink_metadata(&partial).is_ok_and(|m| m.file_type().is_file()) {
        std::fs::remove_file(&partial).map_err(create)?;
    }
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&partial)
        .map_err(create)?;
    let written = write(&mut file).and_then(|()| file.sync_data());
    drop(file);
    if let Err(error) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(OutputError::WritePlot {
            path: path.to_path_buf(),
            error,
        });
    }
    std::fs::rename(&partial, path).map_err(|error| {
        let _ = std::fs::remove_file(&partial);
        OutputError::Rename {
            from: partial.clone(),
            to: path.to_path_buf(),
            error,
        }
    })
}

/// plotters' error while drawing `path`.
pub(super) fn draw_error(path: &Path, error: &dyn std::fmt::Display) -> OutputError {
    OutputError::Draw {
        path: path.to_path_buf(),
        message: error.to_string(),
    }
}

pub(super) fn create_plot_directory(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|error| OutputError::CreatePlotDirectory {
        path: dir.to_path_buf(),
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The write fails halfway (as on a full disk: some bytes written, then an
    /// error): no truncated file under either name, and the plot drawn before
    /// is unchanged; a write that succeeds replaces it whole.
    #[test]
    fn a_plot_whose_write_fails_halfway_leaves_no_truncated_png() {
        let dir = std::env::temp_dir().join(format!("gearsweep-plot-write-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("ldmf.png");
        std::fs::write(&path, b"the plot drawn before").expect("earlier plot");
        let failed = write_whole(&path, |file| {
            std::io::Write::write_all(file, b"\x89PNG half of it")?;
            Err(std::io::Error::from_raw_os_error(28)) // ENOSPC
        });
        assert!(
            matches!(failed, Err(OutputError::WritePlot { .. })),
            "{failed:?}"
        );
        assert_eq!(
            std::fs::read(&path).expect("kept"),
            b"the plot drawn before"
        );
        let names: Vec<_> = std::fs::read_dir(&dir)
            .expect("dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names, ["ldmf.png"], "nothing but the earlier plot");

        write_whole(&path, |file| std::io::Write::write_all(file, b"new")).expect("writes");
        assert_eq!(std::fs::read(&path).expect("written"), b"new");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
