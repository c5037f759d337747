//! What every figure shares: its size in print (one journal column, 3.5 in,
//! or two, 7 in), its files (PNG at 200 dpi, SVG sized in points), the type
//! sizes (7 pt ticks, 8 pt labels and titles, legible at column width), the
//! wrapped title (or none, `--no-title`), the legend strip between the title
//! and the axes (so a legend never covers data) and the axes with their
//! ticks ([`super::ticks`]) and tick labels that never read "-0.0". A
//! figure is a type that draws itself on any plotters backend ([`Figure`]);
//! [`render`] writes it in every format asked for ([`super::figure_files`]:
//! a PNG is its SVG rasterised, a PDF its SVG converted by svg2pdf, the
//! text kept as text in the embedded font).

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;

use super::colour::Rgb;
pub use super::figure_files::{raster, render, svg_of, Canvas, Raster};
use super::plot::FONT;
use super::symbols::typeset;
use super::ticks::{label_width_pt, Along, AxisScale, Ticks};

/// A file format of the figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Raster, 200 dpi.
    Png,
    /// Vector, sized in points.
    Svg,
    /// Vector, one page the figure's size, the font embedded (subset).
    Pdf,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
            Format::Pdf => "pdf",
        }
    }

    /// `png`, `svg`, `pdf` (as typed after `--format`).
    pub fn parse(word: &str) -> Option<Format> {
        match word.trim() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            "pdf" => Some(Format::Pdf),
            _ => None,
        }
    }
}

/// The printed width of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// One column of a two-column journal page, 3.5 in.
    Column,
    /// The full text width, 7 in.
    TwoColumn,
}

impl Size {
    pub fn width_in(self) -> f64 {
        match self {
            Size::Column => 3.5,
            Size::TwoColumn => 7.0,
        }
    }
}

/// Which files a figure becomes and how wide it prints.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FigureStyle {
    pub formats: Vec<Format>,
    pub size: Size,
    /// Titles drawn above the figures; without (`--no-title`) each title
    /// (what the figure shows and the run's parameters) goes to a caption
    /// file beside it, `NAME.caption.txt`.
    pub titles: bool,
    /// Asked before each figure: once it is requested no further figure is
    /// drawn ([`OutputError::Stopped`]); each figure already written is whole.
    pub stop: Option<crate::sweep::StopToken>,
}

impl Default for FigureStyle {
    fn default() -> Self {
        FigureStyle {
            formats: vec![Format::Png],
            size: Size::TwoColumn,
            titles: true,
            stop: None,
        }
    }
}

/// Pixels of a PNG per inch.
pub const PNG_DPI: f64 = 200.0;
/// SVG user units per point (the file says its size in points; the finer
/// unit lets strokes and markers be fractions of a point).
pub const SVG_UNITS_PER_PT: f64 = 4.0;
/// Type sizes, points.
pub const TICK_PT: f64 = 7.0;
pub const LABEL_PT: f64 = 8.0;
pub const TITLE_PT: f64 = 8.0;

/// Device units per point of the figure being drawn.
#[derive(Clone, Copy, Debug)]
pub struct Pt(pub f64);

impl Pt {
    /// `pt` points in device units (at least one).
    pub fn u(self, pt: f64) -> u32 {
        (pt * self.0).round().max(1.0) as u32
    }

    pub fn i(self, pt: f64) -> i32 {
        (pt * self.0).round() as i32
    }

    /// The font at `pt` points to the em (plotters' sizes are 1.24 em).
    pub fn font(self, pt: f64) -> TextStyle<'static> {
        (FONT, 1.24 * pt * self.0).into_font().into()
    }
}

/// Something drawn the same way on every backend.
pub trait Figure {
    /// Height over width at `size`.
    fn aspect(&self, size: Size) -> f64;
    /// Its title: what it shows and the run's parameters (the caption
    /// file's text under `--no-title`).
    fn title(&self) -> &str;
    /// Draws it; a map's cells go to `canvas` ([`Canvas::place`]) rather
    /// than onto the backend cell by cell, and its title only where
    /// [`Canvas::titled`].
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        pt: Pt,
        canvas: &Canvas,
    ) -> Drawn;
}

/// A drawing step: plotters' error as text.
pub type Drawn<T = ()> = Result<T, String>;

/// `.drawn()` on any plotters result.
pub trait DrawnExt<T> {
    fn drawn(self) -> Drawn<T>;
}

impl<T, E: std::fmt::Display> DrawnExt<T> for Result<T, E> {
    fn drawn(self) -> Drawn<T> {
        self.map_err(|e| e.to_string())
    }
}

/// A tick label: `digits` decimals, a true minus sign, never "−0.0".
pub fn tick_text(value: f64, digits: usize) -> String {
    let text = format!("{value:.digits$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        Some(rest) => format!("−{rest}"),
        None => text,
    }
}

/// Decimals that tell the ticks apart over `range` (about five ticks).
pub fn tick_digits((lo, hi): (f64, f64)) -> usize {
    let step = (hi - lo).abs() / 5.0;
    if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        3
    }
}

/// Draws `text` centred at the top of `area`, wrapped at its width; returns
/// the rest of the area below it.
pub fn title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    pt: Pt,
) -> Drawn<DrawingArea<DB, Shift>> {
    if text.is_empty() {
        return Ok(area.split_vertically(pt.i(3.0)).1);
    }
    let font = pt.font(TITLE_PT);
    let width = area.dim_in_pixel().0 as i32 - pt.i(8.0);
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        let joined = match lines.last() {
            Some(line) => format!("{line} {word}"),
            None => word.to_string(),
        };
        let fits = area.estimate_text_size(&joined, &font).drawn()?.0 as i32 <= width;
        match lines.last_mut() {
            Some(line) if fits => *line = joined,
            _ => lines.push(word.to_string()),
        }
    }
    let line_height = pt.i(TITLE_PT * 1.25);
    let centre = area.dim_in_pixel().0 as i32 / 2;
    let style = font.pos(text_anchor::Pos::new(
        text_anchor::HPos::Center,
        text_anchor::VPos::Top,
    ));
    for (i, line) in lines.iter().enumerate() {
        let y = pt.i(4.0) + line_height * i as i32;
        area.draw(&Text::new(line.clone(), (centre, y), style.clone()))
            .drawn()?;
    }
    let used = pt.i(6.0) + line_height * lines.len() as i32;
    Ok(area.split_vertically(used).1)
}

/// How a legend entry shows its series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Swatch {
    Line,
    Dot,
    /// A filled box at this opacity.
    Fill(f64),
    /// A line in its dash pattern with its marker.
    Stroke(super::series_style::Stroke),
    /// A marker (shape, radius pt).
    Marker(super::series_style::Shape, f64),
}

/// One entry of a legend strip.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub colour: Rgb,
    pub swatch: Swatch,
}

/// Draws the entries in rows across the top of `area` (outside the axes),
/// their labels [`typeset`]; returns the rest of the area below them.
pub fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    pt: Pt,
) -> Drawn<DrawingArea<DB, Shift>> {
    if entries.is_empty() {
        return Ok(area.split_vertically(0).1);
    }
    let font = pt.font(TICK_PT);
    let (width, row) = (area.dim_in_pixel().0 as i32, pt.i(TICK_PT * 1.5));
    let (mut x, mut y) = (pt.i(10.0), pt.i(2.0));
    for entry in entries {
        let label = typeset(&entry.label);
        let text_width = area.estimate_text_size(&label, &font).drawn()?.0 as i32;
        let needed = pt.i(16.0) + text_width;
        if x + needed > width - pt.i(4.0) && x > pt.i(10.0) {
            (x, y) = (pt.i(10.0), y + row);
        }
        swatch(area, entry, (x, y + row / 2), pt)?;
        let style = font.pos(text_anchor::Pos::new(
            text_anchor::HPos::Left,
            text_anchor::VPos::Center,
        ));
        area.draw(&Text::new(label, (x + pt.i(14.0), y + row / 2), style))
            .drawn()?;
        x += needed + pt.i(8.0);
    }
    Ok(area.split_vertically(y + row + pt.i(2.0)).1)
}

fn swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entry: &LegendEntry,
    (x, y): (i32, i32),
    pt: Pt,
) -> Drawn {
    let [r, g, b] = entry.colour;
    let colour = RGBColor(r, g, b);
    match entry.swatch {
        Swatch::Line => area.draw(&PathElement::new(
            vec![(x, y), (x + pt.i(11.0), y)],
            colour.stroke_width(pt.u(1.2)),
        )),
        Swatch::Dot => area.draw(&Circle::new((x + pt.i(5.5), y), pt.u(2.2), colour.filled())),
        Swatch::Fill(opacity) => {
            let corners = [(x, y - pt.i(3.5)), (x + pt.i(11.0), y + pt.i(3.5))];
            area.draw(&Rectangle::new(corners, colour.mix(opacity).filled()))
                .drawn()?;
            // A hairline edge, so that a white swatch shows too.
            let edge = RGBColor(150, 150, 150).stroke_width(pt.u(0.3));
            area.draw(&Rectangle::new(corners, edge))
        }
        Swatch::Stroke(stroke) => {
            return super::series_style::stroke_swatch(area, (x, y), &stroke, colour, pt);
        }
        Swatch::Marker(shape, radius_pt) => {
            let marker = (shape, radius_pt.max(1.6));
            return super::series_style::marker_swatch(
                area,
                (x + pt.i(5.5), y),
                marker,
                colour,
                pt,
            );
        }
    }
    .drawn()
}

pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One axis of a chart: its range (log₁₀ of the values on a log axis), its
/// description and how it maps the data.
#[derive(Clone, Copy, Debug)]
pub struct Axis<'s> {
    pub range: (f64, f64),
    pub label: &'s str,
    pub scale: AxisScale,
    /// The length (pt) its ticks are chosen for; None: its own. Panels
    /// sharing a y axis share it, so that they share their ticks.
    pub ticks_for_pt: Option<f64>,
}

impl<'s> Axis<'s> {
    pub fn linear(range: (f64, f64), label: &'s str) -> Axis<'s> {
        Axis {
            range,
            label,
            scale: AxisScale::Linear,
            ticks_for_pt: None,
        }
    }

    /// Whether it is a speed axis (its description in rpm): majors every
    /// 1000 rpm ([`super::ticks`]).
    pub fn is_rpm(&self) -> bool {
        self.label.contains("(rpm)")
    }

    /// Its ticks on an axis `axis_pt` long, `along` x or y.
    pub fn ticks(&self, along: Along, axis_pt: f64) -> Ticks {
        let length = self.ticks_for_pt.unwrap_or(axis_pt);
        Ticks::of(self.range, self.scale, along, length, self.is_rpm())
    }
}

/// Length of a major tick mark (outward), points; minor ones are half.
const TICK_MARK_PT: f64 = 2.5;
/// Points between a tick mark's end and its label.
const TICK_LABEL_GAP_PT: f64 = 1.5;

/// Points the x axis's ticks and description take below the axes.
fn x_area_pt(x_ticks: bool) -> f64 {
    if x_ticks {
        2.6 * LABEL_PT + 2.0
    } else {
        3.0
    }
}

/// Points the plotting area of `area` is high, for its y ticks.
pub fn plot_height_pt<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_ticks: bool,
    pt: Pt,
) -> f64 {
    area.dim_in_pixel().1 as f64 / pt.0 - x_area_pt(x_ticks) - 3.0
}

/// Points the labels of `y` take across on an axis `axis_pt` long.
pub fn y_ticks_width_pt(y: &Axis<'_>, axis_pt: f64) -> f64 {
    y.ticks(Along::Y, axis_pt)
        .widest_label_pt()
        .max(0.64 * TICK_PT)
}

/// Axes `x` × `y` in `area` with their descriptions and ticks
/// ([`super::ticks`]: majors with labels and a light grid line, minors
/// half as long; the y label area `y_ticks_pt` wide for the tick labels,
/// at least the widest of `y`'s, so none is clipped and stacked panels
/// align); the x tick labels and description only where `x_ticks` (the
/// bottom panel of small multiples).
pub fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    xy: (Axis<'_>, Axis<'_>),
    ticks: (bool, f64),
    pt: Pt,
) -> Drawn<Chart<'a, DB>> {
    axes_with(area, xy, ticks, true, pt)
}

/// As [`axes`]; the grid lines only where `with_grid` (not under a map).
pub fn axes_with<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x, y): (Axis<'_>, Axis<'_>),
    (x_ticks, y_ticks_pt): (bool, f64),
    with_grid: bool,
    pt: Pt,
) -> Drawn<Chart<'a, DB>> {
    let y_axis_pt = plot_height_pt(area, x_ticks, pt);
    let y_marks = y.ticks(Along::Y, y_axis_pt);
    let y_area = y_ticks_pt.max(y_marks.widest_label_pt()) + TICK_MARK_PT + 2.0 * LABEL_PT;
    let right_pt = 0.5 * label_width_pt(&tick_text(x.range.1, tick_digits(x.range))) + 4.0;
    let mut chart = ChartBuilder::on(area)
        .margin_right(pt.u(right_pt))
        .margin_top(pt.u(3.0))
        .margin_left(pt.u(3.0))
        .x_label_area_size(pt.u(x_area_pt(x_ticks)))
        .y_label_area_size(pt.u(y_area))
        .build_cartesian_2d(x.range.0..x.range.1, y.range.0..y.range.1)
        .drawn()?;
    let x_axis_pt = chart.plotting_area().dim_in_pixel().0 as f64 / pt.0;
    let x_marks = x.ticks(Along::X, x_axis_pt);
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .y_desc(typeset(y.label))
        .axis_desc_style(pt.font(LABEL_PT))
        .axis_style(BLACK.stroke_width(pt.u(0.6)));
    if x_ticks {
        mesh.x_desc(typeset(x.label));
    }
    mesh.draw().drawn()?;
    if with_grid {
        grid(&chart, (&x_marks, &y_marks), pt)?;
    }
    tick_marks(area, &chart, (&x_marks, x_ticks), &y_marks, pt)?;
    Ok(chart)
}

/// A light line at every major tick, inside the axes.
fn grid<DB: DrawingBackend>(chart: &Chart<'_, DB>, (x, y): (&Ticks, &Ticks), pt: Pt) -> Drawn {
    let style = RGBColor(225, 225, 225).stroke_width(pt.u(0.4));
    let plot = chart.plotting_area();
    let (xr, yr) = (plot.get_x_range(), plot.get_y_range());
    for &(at, _) in &x.major {
        plot.draw(&PathElement::new(vec![(at, yr.start), (at, yr.end)], style))
            .drawn()?;
    }
    for &(at, _) in &y.major {
        plot.draw(&PathElement::new(vec![(xr.start, at), (xr.end, at)], style))
            .drawn()?;
    }
    Ok(())
}

/// The tick marks (outward) and labels of both axes, drawn on `area`
/// around the plotting area of `chart`; x labels only where `x_labels`.
fn tick_marks<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    (x, x_labels): (&Ticks, bool),
    y: &Ticks,
    pt: Pt,
) -> Drawn {
    let (base_x, base_y) = area.get_base_pixel();
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (left, bottom) = (px.start - base_x, py.end - 1 - base_y);
    let style = BLACK.stroke_width(pt.u(0.6));
    let font = pt.font(TICK_PT);
    let at_x = |v: f64| chart.backend_coord(&(v, 0.0)).0 - base_x;
    let at_y = |v: f64| chart.backend_coord(&(0.0, v)).1 - base_y;
    let (major, minor) = (pt.i(TICK_MARK_PT), pt.i(0.5 * TICK_MARK_PT));
    for (v, length) in x
        .major
        .iter()
        .map(|m| (m.0, major))
        .chain(x.minor.iter().map(|&m| (m, minor)))
    {
        let c = at_x(v);
        area.draw(&PathElement::new(
            vec![(c, bottom), (c, bottom + length)],
            style,
        ))
        .drawn()?;
    }
    for (v, length) in y
        .major
        .iter()
        .map(|m| (m.0, major))
        .chain(y.minor.iter().map(|&m| (m, minor)))
    {
        let r = at_y(v);
        area.draw(&PathElement::new(
            vec![(left - length, r), (left, r)],
            style,
        ))
        .drawn()?;
    }
    if x_labels {
        let below = font.pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Top,
        ));
        for (v, label) in &x.major {
            if let Some(label) = label {
                let top = bottom + major + pt.i(TICK_LABEL_GAP_PT);
                area.draw(&Text::new(label.clone(), (at_x(*v), top), below.clone()))
                    .drawn()?;
            }
        }
    }
    let beside = font.pos(text_anchor::Pos::new(
        text_anchor::HPos::Right,
        text_anchor::VPos::Center,
    ));
    for (v, label) in &y.major {
        if let Some(label) = label {
            let right = left - major - pt.i(TICK_LABEL_GAP_PT);
            area.draw(&Text::new(label.clone(), (right, at_y(*v)), beside.clone()))
                .drawn()?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_never_read_minus_zero_and_use_a_true_minus() {
        assert_eq!(tick_text(-0.0001, 1), "0.0");
        assert_eq!(tick_text(-0.0, 0), "0");
        assert_eq!(tick_text(-1.25, 2), "−1.25");
        assert_eq!(tick_text(3.0, 1), "3.0");
    }

    #[test]
    fn tick_digits_tell_five_ticks_apart() {
        assert_eq!(tick_digits((0.0, 10.0)), 0);
        assert_eq!(tick_digits((0.0, 1.0)), 1);
        assert_eq!(tick_digits((31.8, 31.81)), 3);
    }
}
