//! What every figure shares: its size in print (one journal column, 3.5 in,
//! or two, 7 in), its files (PNG at 200 dpi, SVG sized in points), the type
//! sizes (8 pt ticks, 9 pt labels and titles, legible at column width), the
//! wrapped title, the legend strip between the title and the axes (so a
//! legend never covers data) and the axes with tick labels that never read
//! "-0.0". A figure is a type that draws itself on any plotters backend
//! ([`Figure`]); [`render`] writes it in every format asked for (a PDF is
//! its SVG converted by svg2pdf, the text kept as text in the embedded font).

use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;

use super::colour::Rgb;
use super::plot::{create_plot_directory, draw_error, register_font, write_whole, FONT};
use super::OutputError;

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
    /// Asked before each figure: once it is requested no further figure is
    /// drawn ([`OutputError::Stopped`]); each figure already written is whole.
    pub stop: Option<crate::sweep::StopToken>,
}

impl Default for FigureStyle {
    fn default() -> Self {
        FigureStyle {
            formats: vec![Format::Png],
            size: Size::TwoColumn,
            stop: None,
        }
    }
}

/// Pixels of a PNG per inch.
pub const PNG_DPI: f64 = 200.0;
/// SVG user units per point (the file says its size in points; the finer
/// unit lets strokes and markers be fractions of a point).
const SVG_UNITS_PER_PT: f64 = 4.0;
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
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pt: Pt) -> Drawn;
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

/// Writes `figure` as `dir/name.<ext>` in every format of `style`, each file
/// whole or not at all ([`write_whole`]). Returns the files written.
pub fn render(
    dir: &Path,
    name: &str,
    style: &FigureStyle,
    figure: &impl Figure,
) -> Result<Vec<PathBuf>, OutputError> {
    if style.stop.as_ref().is_some_and(|s| s.is_requested()) {
        return Err(OutputError::Stopped);
    }
    create_plot_directory(dir)?;
    register_font();
    let width_pt = style.size.width_in() * 72.0;
    let height_pt = (width_pt * figure.aspect(style.size)).round();
    let mut written = Vec::new();
    for &format in &style.formats {
        let path = dir.join(format!("{name}.{}", format.extension()));
        let bytes = match format {
            Format::Png => png_bytes(figure, (width_pt, height_pt)),
            Format::Svg => svg_bytes(figure, (width_pt, height_pt)),
            Format::Pdf => pdf_bytes(figure, (width_pt, height_pt)),
        }
        .map_err(|message| draw_error(&path, &message))?;
        write_whole(&path, |file| std::io::Write::write_all(file, &bytes))?;
        written.push(path);
    }
    Ok(written)
}

/// The figure drawn as its PNG is, at `size`: (width, height, rgb8
/// pixels, row by row from the top). Tests count the pixels of a colour
/// with it (every legend entry visible).
pub fn raster(figure: &impl Figure, size: Size) -> Drawn<(u32, u32, Vec<u8>)> {
    register_font();
    let width_pt = size.width_in() * 72.0;
    let height_pt = (width_pt * figure.aspect(size)).round();
    raster_pt(figure, (width_pt, height_pt))
}

fn raster_pt(
    figure: &impl Figure,
    (width_pt, height_pt): (f64, f64),
) -> Drawn<(u32, u32, Vec<u8>)> {
    let pt = Pt(PNG_DPI / 72.0);
    let (width, height) = (pt.u(width_pt), pt.u(height_pt));
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        root.fill(&WHITE).drawn()?;
        figure.draw(&root, pt)?;
        root.present().drawn()?;
    }
    Ok((width, height, pixels))
}

fn png_bytes(figure: &impl Figure, size_pt: (f64, f64)) -> Drawn<Vec<u8>> {
    let (width, height, pixels) = raster_pt(figure, size_pt)?;
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        &pixels,
        width,
        height,
        image::ColorType::Rgb8,
    )
    .drawn()?;
    Ok(png)
}

fn svg_bytes(figure: &impl Figure, (width_pt, height_pt): (f64, f64)) -> Drawn<Vec<u8>> {
    let pt = Pt(SVG_UNITS_PER_PT);
    let (width, height) = (pt.u(width_pt), pt.u(height_pt));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (width, height)).into_drawing_area();
        root.fill(&WHITE).drawn()?;
        figure.draw(&root, pt)?;
        root.present().drawn()?;
    }
    // The user units stay those of the viewBox; the printed size is in points.
    let units = format!("width=\"{width}\" height=\"{height}\"");
    let printed = format!("width=\"{width_pt}pt\" height=\"{height_pt}pt\"");
    Ok(text.replacen(&units, &printed, 1).into_bytes())
}

/// The figure's SVG as a one-page PDF (svg2pdf): paths stay paths, text
/// stays text in the embedded DejaVu Sans (the font the PNGs are drawn
/// with; no system font is looked up, so a machine without fonts writes the
/// same file), the page `width_pt` × `height_pt`.
#[cfg(feature = "pdf")]
fn pdf_bytes(figure: &impl Figure, size_pt: (f64, f64)) -> Drawn<Vec<u8>> {
    use super::plot::{FONT_BYTES, FONT_FAMILY};
    let svg = svg_bytes(figure, size_pt)?;
    let mut options = svg2pdf::usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        ..svg2pdf::usvg::Options::default()
    };
    let fonts = options.fontdb_mut();
    fonts.load_font_data(FONT_BYTES.to_vec());
    fonts.set_sans_serif_family(FONT_FAMILY);
    let tree = svg2pdf::usvg::Tree::from_data(&svg, &options).drawn()?;
    // usvg reads the SVG's points at its own dpi; the page keeps them points.
    let page = svg2pdf::PageOptions { dpi: options.dpi };
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page).drawn()
}

/// A build without the `pdf` feature draws no PDF.
#[cfg(not(feature = "pdf"))]
fn pdf_bytes(_figure: &impl Figure, _size_pt: (f64, f64)) -> Drawn<Vec<u8>> {
    Err("this build writes no PDF (it was built without the `pdf` feature); use --format png or svg".to_string())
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

/// Points a tick label of `range` takes across (the widest of its ends).
pub fn tick_width_pt(range: (f64, f64)) -> f64 {
    let digits = tick_digits(range);
    let chars = [range.0, range.1]
        .iter()
        .map(|&v| tick_text(v, digits).chars().count())
        .max()
        .unwrap_or(1);
    0.62 * TICK_PT * chars as f64
}

/// Draws `text` centred at the top of `area`, wrapped at its width; returns
/// the rest of the area below it.
pub fn title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    pt: Pt,
) -> Drawn<DrawingArea<DB, Shift>> {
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

/// Draws the entries in rows across the top of `area` (outside the axes);
/// returns the rest of the area below them.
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
        let text_width = area.estimate_text_size(&entry.label, &font).drawn()?.0 as i32;
        let needed = pt.i(16.0) + text_width;
        if x + needed > width - pt.i(4.0) && x > pt.i(10.0) {
            (x, y) = (pt.i(10.0), y + row);
        }
        swatch(area, entry, (x, y + row / 2), pt)?;
        let style = font.pos(text_anchor::Pos::new(
            text_anchor::HPos::Left,
            text_anchor::VPos::Center,
        ));
        area.draw(&Text::new(
            entry.label.clone(),
            (x + pt.i(14.0), y + row / 2),
            style,
        ))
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
        Swatch::Fill(opacity) => area.draw(&Rectangle::new(
            [(x, y - pt.i(3.5)), (x + pt.i(11.0), y + pt.i(3.5))],
            colour.mix(opacity).filled(),
        )),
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

/// Axes over `ranges` in `area` with their descriptions and ticks (the y
/// label area `y_ticks_pt` wide for the tick labels, at least the widest of
/// `y_range`'s, so none is clipped and stacked panels align); the x tick
/// labels and description only where `x_ticks` (the bottom panel of small
/// multiples).
pub fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x_range, y_range): ((f64, f64), (f64, f64)),
    (x_label, y_label): (&str, &str),
    (x_ticks, y_ticks_pt): (bool, f64),
    pt: Pt,
) -> Drawn<Chart<'a, DB>> {
    let y_area = y_ticks_pt.max(tick_width_pt(y_range)) + 2.0 * LABEL_PT;
    let x_area = if x_ticks { 2.6 * LABEL_PT + 2.0 } else { 3.0 };
    let mut chart = ChartBuilder::on(area)
        .margin_right(pt.u(tick_width_pt(x_range) / 2.0 + 4.0))
        .margin_top(pt.u(3.0))
        .margin_left(pt.u(3.0))
        .x_label_area_size(pt.u(x_area))
        .y_label_area_size(pt.u(y_area))
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .drawn()?;
    let (x_digits, y_digits) = (tick_digits(x_range), tick_digits(y_range));
    let x_format = move |v: &f64| tick_text(*v, x_digits);
    let y_format = move |v: &f64| tick_text(*v, y_digits);
    let no_labels = |_: &f64| String::new();
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(6)
        .y_labels(6)
        .y_label_formatter(&y_format)
        .y_desc(y_label)
        .label_style(pt.font(TICK_PT))
        .axis_desc_style(pt.font(LABEL_PT))
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(pt.u(0.4)))
        .light_line_style(TRANSPARENT)
        .axis_style(BLACK.stroke_width(pt.u(0.6)))
        .set_all_tick_mark_size(pt.u(2.5));
    if x_ticks {
        mesh.x_label_formatter(&x_format).x_desc(x_label);
    } else {
        mesh.x_label_formatter(&no_labels);
    }
    mesh.draw().drawn()?;
    Ok(chart)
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
