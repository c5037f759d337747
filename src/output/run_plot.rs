//! The figures of single trajectories (`simulate`, the paper's Figs. 5–7):
//! the DTE history with ±b1, the phase portrait with its Poincaré points,
//! the Poincaré map in the window of the whole trajectory (a period-1 orbit
//! is a point, not an autoscaled cloud), the pressure angle, the DTE
//! spectrum in dB; and the overlays that compare several runs (Figs. 6–7:
//! D and Ra).

use std::path::{Path, PathBuf};

use super::figure::{render, FigureStyle};
use super::plot::{cloud_mark, Extent, Mark, Plot, Series};
use super::series_style::{overlay_marker, overlay_stroke};
use super::symbols::{ALPHA_LABEL, DB_LABEL, ORDER_LABEL, Q_LABEL, RATE_LABEL, TAU_LABEL};
use super::OutputError;
use crate::analysis::spectrum::hann_amplitude_spectrum;
use crate::analysis::{Record, Trajectory};
use crate::model::Config;

/// Cycles shown in the time histories (the last ones recorded).
pub const HISTORY_CYCLES: u64 = 20;
/// Decibels below the strongest line that a spectrum's axis shows.
pub const SPECTRUM_DB_SPAN: f64 = 80.0;

const BLUE: [u8; 3] = [0, 114, 178];
const GREY: [u8; 3] = [120, 120, 120];
/// Okabe–Ito colours of overlaid runs, in order.
pub const RUN_COLOURS: [[u8; 3]; 4] = [[0, 114, 178], [213, 94, 0], [0, 158, 115], [204, 121, 167]];

/// "improved model, 8000 rpm, Ra 0.8 µm, D 1.1, 2000 + 300 cycles": what a
/// run's titles name.
pub fn conditions(config: &Config) -> String {
    format!(
        "{} model, {}\u{a0}rpm, {}, {}\u{a0}+\u{a0}{}\u{a0}cycles",
        config.run.model.name(),
        config.run.speed_rpm,
        surface(config),
        config.run.transient_cycles,
        config.run.recorded_cycles
    )
}

/// "Ra 0.8 µm, D 1.1" (both gears' values where they differ).
pub fn surface(config: &Config) -> String {
    let s = &config.surface;
    let pair = |a: f64, b: f64| {
        if a == b {
            format!("{a}")
        } else {
            format!("{a}/{b}")
        }
    };
    format!(
        "Ra\u{a0}{}\u{a0}µm, D\u{a0}{}",
        pair(s.ra_1_um, s.ra_2_um),
        pair(s.dim_1, s.dim_2)
    )
}

/// Amplitude in dB re 1 µm, floored at `floor`.
pub fn decibels(amplitude_um: f64, floor: f64) -> f64 {
    (20.0 * amplitude_um.max(f64::MIN_POSITIVE).log10()).max(floor)
}

/// The frequency axis of spectra up to `last_order`: from 0, the last line
/// clear of the edge.
fn order_range(last_order: f64) -> (f64, f64) {
    (-0.02 * last_order, 1.02 * last_order)
}

/// The dB axis of spectra whose strongest line is `peak_um`.
fn db_range(peak_um: f64) -> (f64, f64) {
    let top = decibels(peak_um, -400.0);
    (top - SPECTRUM_DB_SPAN, top + 5.0)
}

/// τ = t/T since the recording began, and the records of the last cycles.
fn shown(trajectory: &Trajectory) -> (Vec<&Record>, impl Fn(&Record) -> f64 + '_) {
    let records = &trajectory.records;
    let last_cycle = records.last().map(|r| r.cycle).unwrap_or(0);
    let first_shown = (last_cycle + 1).saturating_sub(HISTORY_CYCLES);
    let start_cycle = records.first().map(|r| r.cycle).unwrap_or(0);
    let tau = move |r: &Record| r.time_s / trajectory.period_s - start_cycle as f64;
    (
        records.iter().filter(|r| r.cycle >= first_shown).collect(),
        tau,
    )
}

fn line(name: &str, points: Vec<(f64, f64)>, colour: [u8; 3]) -> Series {
    Series {
        name: name.to_string(),
        points,
        colour,
        mark: Mark::Line,
    }
}

fn dte_history(trajectory: &Trajectory, label: &str) -> Plot {
    let (shown, tau) = shown(trajectory);
    let series = vec![
        line(
            "q",
            shown.iter().map(|r| (tau(r), r.dte_um)).collect(),
            BLUE,
        ),
        line(
            "±b₁ (dynamic half backlash)",
            shown.iter().map(|r| (tau(r), r.backlash_half_um)).collect(),
            GREY,
        ),
        line(
            "",
            shown
                .iter()
                .map(|r| (tau(r), -r.backlash_half_um))
                .collect(),
            GREY,
        ),
    ];
    Plot::single(
        format!("DTE time history, {label}"),
        (TAU_LABEL, Q_LABEL),
        series,
    )
}

/// The window of the whole trajectory in (q, q̇), padded by 5 %.
fn phase_window(trajectory: &Trajectory) -> ((f64, f64), (f64, f64)) {
    let records = &trajectory.records;
    (
        Extent::of(records.iter().map(|r| r.dte_um)).padded(0.05),
        Extent::of(records.iter().map(|r| r.dte_rate_m_per_s)).padded(0.05),
    )
}

const VERMILION: [u8; 3] = [213, 94, 0];

/// Points of a section as a cloud sized to the count of distinct ones
/// ([`cloud_mark`]: a periodic orbit's points, all on one another, stay a
/// large opaque dot).
fn section_cloud(name: String, points: Vec<(f64, f64)>, distinct: usize) -> Series {
    Series {
        name,
        mark: cloud_mark(distinct.min(points.len())),
        points,
        colour: VERMILION,
    }
}

/// Width (pt) of a phase portrait's strokes.
pub const PORTRAIT_STROKE_PT: f64 = 0.4;

/// The opacity of each cycle's stroke in a phase portrait of `cycles`
/// cycles: where the path passes k times it darkens as 1 − (1 − a)ᵏ, so
/// the density of a chaotic portrait shows (0.17 at 300 cycles; opaque
/// up to 9 cycles).
pub fn portrait_opacity(cycles: usize) -> f64 {
    (3.0 / (cycles.max(1) as f64).sqrt()).clamp(0.08, 1.0)
}

/// The phase portrait: each recorded cycle a thin translucent stroke, so a
/// chaotic one shows where the path is dense rather than a solid mass, and
/// the Poincaré points as a cloud over it.
fn phase_portrait(trajectory: &Trajectory, label: &str, distinct: usize) -> Plot {
    let mut path = Vec::with_capacity(trajectory.records.len() + trajectory.records.len() / 64);
    let mut cycles = 0;
    for pair in trajectory.records.windows(2) {
        if path.is_empty() || pair[0].step == 0 {
            cycles += 1;
            path.push((f64::NAN, f64::NAN));
        }
        path.push((pair[0].dte_um, pair[0].dte_rate_m_per_s));
        if pair[1].step == 0 {
            // Each cycle's stroke ends where the next begins.
            path.push((pair[1].dte_um, pair[1].dte_rate_m_per_s));
        }
    }
    let opacity = portrait_opacity(cycles);
    let poincare = trajectory.poincare();
    Plot::single(
        format!("Phase portrait with Poincaré points, {label}"),
        (Q_LABEL, RATE_LABEL),
        vec![
            Series {
                name: format!(
                    "trajectory, {cycles} cycles ({PORTRAIT_STROKE_PT} pt, each at {:.0} %)",
                    100.0 * opacity
                ),
                points: path,
                colour: BLUE,
                mark: Mark::Strands(PORTRAIT_STROKE_PT, opacity),
            },
            section_cloud(
                format!("Poincaré points ({})", poincare.len()),
                poincare,
                distinct,
            ),
        ],
    )
}

/// The least span of a section's window on each axis, as a fraction of the
/// whole trajectory's: a period-1 point is a dot in a window 5 % of the
/// trajectory's, not an autoscaled cloud of rounding.
pub const SECTION_MIN_SPAN: f64 = 0.05;

/// The window of a section: its points' extent padded by 8 %, each axis at
/// least [`SECTION_MIN_SPAN`] of the trajectory's window, centred on them.
pub fn section_window(
    points: &[(f64, f64)],
    whole: ((f64, f64), (f64, f64)),
) -> ((f64, f64), (f64, f64)) {
    let fit = |values: Vec<f64>, (lo, hi): (f64, f64)| {
        let extent = Extent::of(values);
        if extent.lo > extent.hi {
            return (lo, hi);
        }
        let (a, b) = extent.padded(0.08);
        let least = SECTION_MIN_SPAN * (hi - lo);
        match b - a < least {
            true => {
                let centre = 0.5 * (extent.lo + extent.hi);
                (centre - 0.5 * least, centre + 0.5 * least)
            }
            false => (a, b),
        }
    };
    (
        fit(points.iter().map(|p| p.0).collect(), whole.0),
        fit(points.iter().map(|p| p.1).collect(), whole.1),
    )
}

/// The Poincaré map of `section` (the recorded cycles' points, or more: a
/// run continued for the figure) in a window fitted to them.
fn poincare_map(trajectory: &Trajectory, label: &str, section: &Section<'_>) -> Plot {
    let points = section.points.to_vec();
    let (x_range, y_range) = section_window(&points, phase_window(trajectory));
    let distinct = section.distinct;
    let count = points.len();
    Plot {
        x_range: Some(x_range),
        y_range: Some(y_range),
        ..Plot::single(
            format!(
                "Poincaré map, {label}: {count} points ({}), {distinct} distinct (window fitted to them, at least {:.0} % of the trajectory's)",
                section.what,
                100.0 * SECTION_MIN_SPAN
            ),
            (Q_LABEL, RATE_LABEL),
            vec![section_cloud("Poincaré points".to_string(), points, distinct)],
        )
    }
}

/// The points a Poincaré map draws, how many are distinct and where they
/// come from.
#[derive(Clone, Copy, Debug)]
pub struct Section<'a> {
    pub points: &'a [(f64, f64)],
    pub distinct: usize,
    /// Where they come from ("300 recorded cycles"), for the title.
    pub what: &'a str,
}

fn pressure_angle(trajectory: &Trajectory, label: &str) -> Plot {
    let (shown, tau) = shown(trajectory);
    let points = shown
        .iter()
        .map(|r| (tau(r), r.alpha_rad.to_degrees()))
        .collect();
    Plot::single(
        format!("Dynamic pressure angle, {label}"),
        (TAU_LABEL, ALPHA_LABEL),
        vec![line("α", points, [213, 94, 0])],
    )
}

/// The spectrum the figures draw: the DTE of the recorded cycles through a
/// Hann window ([`hann_amplitude_spectrum`]) up to SPECTRUM_ORDERS, and
/// its resolution "Δf = fₘ/M".
pub fn figure_spectrum(trajectory: &Trajectory) -> (Vec<(f64, f64)>, String) {
    let samples: Vec<f64> = trajectory.records.iter().map(|r| r.dte_um).collect();
    let cycles = samples.len() / trajectory.steps_per_cycle.max(1) as usize;
    let spectrum = hann_amplitude_spectrum(
        &samples,
        trajectory.steps_per_cycle,
        crate::analysis::trajectory::SPECTRUM_ORDERS,
    );
    (spectrum, format!("Hann window, Δf = fₘ/{cycles}"))
}

fn spectrum_plot(trajectory: &Trajectory, label: &str) -> Plot {
    let (spectrum, resolution) = figure_spectrum(trajectory);
    let spectrum = spectrum.as_slice();
    let peak = spectrum.iter().map(|s| s.1).fold(0.0, f64::max);
    let y_range = db_range(peak);
    let points = spectrum
        .iter()
        .map(|&(f, a)| (f, decibels(a, y_range.0)))
        .collect();
    let last = spectrum.last().map_or(1.0, |s| s.0);
    Plot {
        x_range: Some(order_range(last)),
        y_range: Some(y_range),
        ..Plot::single(
            format!("DTE amplitude spectrum ({resolution}), {label}"),
            (ORDER_LABEL, DB_LABEL),
            vec![Series {
                name: "|Q(f)|".to_string(),
                points,
                colour: [0, 114, 178],
                mark: Mark::Stems,
            }],
        )
    }
}

/// The five figures of one run into `dir` (titles name `label`, e.g.
/// [`conditions`]); `section` the points of its Poincaré map. Returns the
/// files written.
pub fn simulation_plots(
    dir: &Path,
    label: &str,
    trajectory: &Trajectory,
    section: &Section<'_>,
    style: &FigureStyle,
) -> Result<Vec<PathBuf>, OutputError> {
    render_all(dir, style, simulation_figures(label, trajectory, section))
}

/// The figures of [`simulation_plots`] by file name.
pub fn simulation_figures(
    label: &str,
    trajectory: &Trajectory,
    section: &Section<'_>,
) -> [(&'static str, Plot); 5] {
    [
        ("dte_history", dte_history(trajectory, label)),
        (
            "phase_portrait",
            phase_portrait(trajectory, label, section.distinct),
        ),
        ("poincare_map", poincare_map(trajectory, label, section)),
        ("pressure_angle", pressure_angle(trajectory, label)),
        ("dte_spectrum", spectrum_plot(trajectory, label)),
    ]
}

/// Every `(name, plot)` as `dir/name.<ext>`; the files written.
fn render_all(
    dir: &Path,
    style: &FigureStyle,
    figures: impl IntoIterator<Item = (&'static str, Plot)>,
) -> Result<Vec<PathBuf>, OutputError> {
    let mut written = Vec::new();
    for (name, plot) in figures {
        written.extend(render(dir, name, style, &plot)?);
    }
    Ok(written)
}

/// One run of an overlay: its legend label, trajectory and the points of
/// its Poincaré section (as many as its own Poincaré map draws:
/// `SECTION_POINTS`, 5000, where the caller ran them, as `paper` does).
pub struct OverlaidRun<'a> {
    pub label: String,
    pub trajectory: &'a Trajectory,
    pub section: Section<'a>,
}

/// Distinct section points up to which a run of an overlay draws its
/// section in its own marker (a few points that may lie on another run's,
/// [`overlay_marker`]); above, as a cloud sized to the count
/// ([`cloud_mark`], whose dots are full size and opaque up to this count).
pub const OVERLAY_MARKERS_UP_TO: usize = 40;

/// How run `index` of an overlay draws a section of `distinct` distinct
/// points.
pub fn overlay_section_mark(index: usize, distinct: usize) -> Mark {
    match distinct <= OVERLAY_MARKERS_UP_TO {
        true => overlay_marker(index),
        false => cloud_mark(distinct),
    }
}

/// Overlays of runs that differ in one value (`title` says which and the
/// conditions they share): `overlay_dte_history`, `overlay_poincare` (in
/// the window of all trajectories) and `overlay_spectrum` (dB).
pub fn overlay_plots(
    dir: &Path,
    title: &str,
    runs: &[OverlaidRun<'_>],
    style: &FigureStyle,
) -> Result<Vec<PathBuf>, OutputError> {
    render_all(dir, style, overlay_figures(title, runs))
}

/// The overlays of [`overlay_plots`] by file name. Run i takes colour i
/// and the dash pattern and marker of overlay index i
/// ([`overlay_stroke`], [`overlay_marker`]), so runs that coincide stay
/// visible and the legend says which coincide.
pub fn overlay_figures(title: &str, runs: &[OverlaidRun<'_>]) -> [(&'static str, Plot); 3] {
    let colour = |i: usize| RUN_COLOURS[i % RUN_COLOURS.len()];
    let history = runs.iter().enumerate().map(|(i, run)| {
        let (shown, tau) = shown(run.trajectory);
        Series {
            mark: Mark::Stroke(overlay_stroke(i)),
            ..line(
                &run.label,
                shown.iter().map(|r| (tau(r), r.dte_um)).collect(),
                colour(i),
            )
        }
    });
    let history = Plot::single(
        format!("DTE time history, {title}"),
        (TAU_LABEL, Q_LABEL),
        history.collect(),
    );
    let distinct = |run: &OverlaidRun<'_>| run.section.distinct.min(run.section.points.len());
    let dots = runs.iter().enumerate().map(|(i, run)| Series {
        colour: colour(i),
        name: run.label.clone(),
        mark: overlay_section_mark(i, distinct(run)),
        points: run.section.points.to_vec(),
    });
    let counts = |count: &dyn Fn(&OverlaidRun<'_>) -> usize| {
        let counts: Vec<String> = runs.iter().map(|r| count(r).to_string()).collect();
        counts.join(", ")
    };
    let points = match runs
        .windows(2)
        .all(|w| w[0].section.points.len() == w[1].section.points.len())
    {
        true => format!(
            "{} points each",
            runs.first().map_or(0, |r| r.section.points.len())
        ),
        false => format!("{} points", counts(&|r| r.section.points.len())),
    };
    let mut poincare = Plot::single(
        format!(
            "Poincaré maps, {points} ({} distinct; up to {OVERLAY_MARKERS_UP_TO} a run's marker, above a cloud; window fitted to the points, at least {:.0} % of the trajectories'), {title}",
            counts(&distinct),
            100.0 * SECTION_MIN_SPAN
        ),
        (Q_LABEL, RATE_LABEL),
        dots.collect(),
    );
    let mut q = Extent::default();
    let mut rate = Extent::default();
    for run in runs {
        let (q_window, rate_window) = phase_window(run.trajectory);
        [q_window.0, q_window.1].into_iter().for_each(|v| q.add(v));
        [rate_window.0, rate_window.1]
            .into_iter()
            .for_each(|v| rate.add(v));
    }
    let every: Vec<(f64, f64)> = runs
        .iter()
        .flat_map(|r| r.section.points.iter().copied())
        .collect();
    let (x_range, y_range) = section_window(&every, ((q.lo, q.hi), (rate.lo, rate.hi)));
    poincare.x_range = Some(x_range);
    poincare.y_range = Some(y_range);
    [
        ("overlay_dte_history", history),
        ("overlay_poincare", poincare),
        ("overlay_spectrum", spectrum_overlay(title, runs)),
    ]
}

fn spectrum_overlay(title: &str, runs: &[OverlaidRun<'_>]) -> Plot {
    let spectra: Vec<(Vec<(f64, f64)>, String)> =
        runs.iter().map(|r| figure_spectrum(r.trajectory)).collect();
    let resolution = spectra.first().map_or(String::new(), |s| s.1.clone());
    let peak = spectra
        .iter()
        .flat_map(|s| s.0.iter().map(|l| l.1))
        .fold(0.0, f64::max);
    let y_range = db_range(peak);
    // A marker per line above the floor, in each run's shape, so lines
    // the runs share show every run.
    let dots = runs
        .iter()
        .zip(&spectra)
        .enumerate()
        .map(|(i, (run, spectrum))| {
            let points = spectrum
                .0
                .iter()
                .map(|&(f, a)| (f, decibels(a, y_range.0)))
                .filter(|&(_, db)| db > y_range.0)
                .collect();
            Series {
                name: run.label.clone(),
                points,
                colour: RUN_COLOURS[i % RUN_COLOURS.len()],
                mark: overlay_marker(i),
            }
        });
    let last = spectra
        .iter()
        .filter_map(|s| s.0.last().map(|l| l.0))
        .fold(1.0, f64::max);
    Plot {
        x_range: Some(order_range(last)),
        y_range: Some(y_range),
        ..Plot::single(
            format!("DTE amplitude spectra ({resolution}), {title}"),
            (ORDER_LABEL, DB_LABEL),
            dots.collect(),
        )
    }
}
