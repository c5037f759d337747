//! The two kinds of figure every plot of the tool is made of, drawn with an
//! embedded font (DejaVu Sans, `assets/`) so they render on a machine without
//! system fonts: [`Plot`], curves, dots, stems and stacked bands over one or
//! more panels sharing their axes (small multiples), and [`Heat`], a map of
//! coloured cells with a colour bar or a legend of categories and an optional
//! outline. The files, sizes and type are those of [`super::figure`].

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;
use plotters::style::FontStyle;

use super::colour::{Rgb, Scale};
use super::figure::{
    axes, legend, tick_digits, tick_text, tick_width_pt, title, Drawn, DrawnExt, Figure,
    LegendEntry, Pt, Size, Swatch, LABEL_PT, TICK_PT,
};
use super::series_style::{
    draw_markers, draw_stroke, label_with_coincidence, marker_indices, marker_order, Shape, Stroke,
};
use super::OutputError;

pub(super) const FONT: &str = "sans-serif";
/// The family name inside `FONT_BYTES` (what a PDF's text is set in).
#[cfg(feature = "pdf")]
pub(super) const FONT_FAMILY: &str = "DejaVu Sans";
pub(super) static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

pub(super) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES)
            .unwrap_or_else(|_| panic!("invariant: the embedded font is a valid TrueType file"));
    });
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// A polyline, 0.8 pt.
    Line,
    /// Filled dots of this radius, points.
    Dots(f64),
    /// A vertical line from the bottom of the axes to each point.
    Stems,
    /// A polyline in a dash pattern, with markers along it
    /// ([`series_style`]): one per compared run or model.
    Stroke(Stroke),
    /// A marker of this shape and radius (pt) at every point.
    Markers(Shape, f64),
}

/// A named set of points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Its legend entry; empty for none.
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub colour: Rgb,
    pub mark: Mark,
}

/// The area between two curves over the same x values (a layer of a stack).
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub name: String,
    pub x: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub colour: Rgb,
    /// 1 for a layer of a stack; about 0.3 for a band about a line, so
    /// bands that overlap show each other and the lines through them.
    pub opacity: f64,
}

/// One set of axes of a [`Plot`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Above the axes (the model of a small multiple); empty for none.
    pub caption: String,
    pub bands: Vec<Band>,
    pub series: Vec<Series>,
    /// Its own y axis (description, range) instead of the plot's shared one.
    pub own_y: Option<(String, (f64, f64))>,
}

/// One panel, or small multiples stacked vertically with shared axes (x
/// ticks on the bottom panel only), a title and one legend above them all.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub panels: Vec<Panel>,
    /// The axes' ranges; None: the data's, padded.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

impl Plot {
    /// One panel of `series`.
    pub fn single(title: String, (x_label, y_label): (&str, &str), series: Vec<Series>) -> Plot {
        Plot {
            title,
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            panels: vec![Panel {
                series,
                ..Panel::default()
            }],
            ..Plot::default()
        }
    }

    fn entries(&self) -> Vec<LegendEntry> {
        let mut entries: Vec<LegendEntry> = Vec::new();
        let panels = self.panels.iter();
        let bands = panels.clone().flat_map(|p| &p.bands).map(|b| LegendEntry {
            label: b.name.clone(),
            colour: b.colour,
            swatch: Swatch::Fill(b.opacity),
        });
        let ((x_lo, x_hi), (y_lo, y_hi)) = self.ranges();
        let spans = (x_hi - x_lo, y_hi - y_lo);
        let series = panels.flat_map(|p| {
            p.series.iter().enumerate().map(move |(i, s)| LegendEntry {
                label: if s.name.is_empty() {
                    String::new()
                } else {
                    label_with_coincidence(&p.series, i, spans)
                },
                colour: s.colour,
                swatch: match s.mark {
                    Mark::Dots(_) => Swatch::Dot,
                    Mark::Line | Mark::Stems => Swatch::Line,
                    Mark::Stroke(stroke) => Swatch::Stroke(stroke),
                    Mark::Markers(shape, radius) => Swatch::Marker(shape, radius),
                },
            })
        });
        for entry in bands.chain(series) {
            if !entry.label.is_empty() && !entries.iter().any(|e| e.label == entry.label) {
                entries.push(entry);
            }
        }
        if entries.len() == 1 && self.panels.len() == 1 {
            entries.clear();
        }
        entries
    }

    /// The x and y ranges of every point of every panel, padded (x by 2 %,
    /// y by 5 % of the span), or as set.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut x = Extent::default();
        let mut y = Extent::default();
        for panel in &self.panels {
            for s in &panel.series {
                s.points.iter().for_each(|&(px, py)| {
                    x.add(px);
                    y.add(py);
                });
            }
            for b in &panel.bands {
                b.x.iter().for_each(|&v| x.add(v));
                b.lower.iter().chain(&b.upper).for_each(|&v| y.add(v));
            }
        }
        (
            self.x_range.unwrap_or_else(|| x.padded(0.02)),
            self.y_range.unwrap_or_else(|| y.padded(0.05)),
        )
    }
}

/// The least and largest finite value seen.
#[derive(Clone, Copy, Debug)]
pub struct Extent {
    pub lo: f64,
    pub hi: f64,
}

impl Default for Extent {
    fn default() -> Self {
        Extent {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
}

impl Extent {
    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    pub fn of(values: impl IntoIterator<Item = f64>) -> Extent {
        let mut extent = Extent::default();
        values.into_iter().for_each(|v| extent.add(v));
        extent
    }

    /// The range widened by `fraction` of its span each side (a single value:
    /// by 1e-3 of its size, at least 1e-3; none: 0–1).
    pub fn padded(self, fraction: f64) -> (f64, f64) {
        if self.lo > self.hi {
            return (0.0, 1.0);
        }
        let span = if self.hi > self.lo {
            self.hi - self.lo
        } else {
            self.lo.abs().max(1.0) * 1e-3 / fraction
        };
        (self.lo - fraction * span, self.hi + fraction * span)
    }
}

impl Figure for Plot {
    fn aspect(&self, size: Size) -> f64 {
        let per_panel = match size {
            Size::Column => 0.45,
            Size::TwoColumn => 0.22,
        };
        (0.35 + per_panel * self.panels.len() as f64).min(1.6)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pt: Pt) -> Drawn {
        let rest = title(root, &self.title, pt)?;
        let rest = legend(&rest, &self.entries(), pt)?;
        let ranges = self.ranges();
        let last = self.panels.len().saturating_sub(1);
        let y_ticks_pt = self
            .panels
            .iter()
            .map(|p| tick_width_pt(p.own_y.as_ref().map_or(ranges.1, |y| y.1)))
            .fold(0.0, f64::max);
        let areas = rest.split_evenly((self.panels.len().max(1), 1));
        for (i, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let area = caption(area, &panel.caption, pt)?;
            let (y_label, y_range) = match &panel.own_y {
                Some((label, range)) => (label.as_str(), *range),
                None => (self.y_label.as_str(), ranges.1),
            };
            let labels = (self.x_label.as_str(), y_label);
            let ticks = (i == last, y_ticks_pt);
            let mut chart = axes(&area, (ranges.0, y_range), labels, ticks, pt)?;
            draw_panel(&mut chart, panel, y_range.0, pt)?;
        }
        Ok(())
    }
}

/// `text` in small type at the top left of `area`; the rest below it.
fn caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    pt: Pt,
) -> Drawn<DrawingArea<DB, Shift>> {
    if text.is_empty() {
        return Ok(area.split_vertically(0).1);
    }
    area.draw(&Text::new(
        text.to_string(),
        (pt.i(2.0 * LABEL_PT + 4.0), pt.i(1.0)),
        pt.font(TICK_PT),
    ))
    .drawn()?;
    Ok(area.split_vertically(pt.i(TICK_PT * 1.3)).1)
}

fn colour(rgb: Rgb) -> RGBColor {
    RGBColor(rgb[0], rgb[1], rgb[2])
}

/// The bands, then the lines, then every marker (the largest first, so a
/// small marker is never under a large one).
fn draw_panel<DB: DrawingBackend>(
    chart: &mut super::figure::Chart<'_, DB>,
    panel: &Panel,
    y_bottom: f64,
    pt: Pt,
) -> Drawn {
    for band in &panel.bands {
        let upper = band.x.iter().copied().zip(band.upper.iter().copied());
        let lower = band.x.iter().copied().zip(band.lower.iter().copied());
        let outline: Vec<(f64, f64)> = upper.chain(lower.rev()).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                colour(band.colour).mix(band.opacity).filled(),
            )))
            .drawn()?;
    }
    let finite = |s: &Series| -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect()
    };
    for s in &panel.series {
        let style = colour(s.colour);
        match s.mark {
            Mark::Line => chart
                .draw_series(LineSeries::new(finite(s), style.stroke_width(pt.u(0.8))))
                .map(|_| ())
                .drawn()?,
            Mark::Stroke(stroke) => draw_stroke(chart, finite(s), &stroke, style, pt)?,
            Mark::Stems => chart
                .draw_series(finite(s).into_iter().map(|(x, y)| {
                    PathElement::new(vec![(x, y_bottom), (x, y)], style.stroke_width(pt.u(0.8)))
                }))
                .map(|_| ())
                .drawn()?,
            Mark::Dots(_) | Mark::Markers(..) => {}
        }
    }
    for i in marker_order(&panel.series) {
        let s = &panel.series[i];
        let style = colour(s.colour);
        let points = finite(s);
        match s.mark {
            Mark::Dots(radius_pt) => chart
                .draw_series(
                    points
                        .into_iter()
                        .map(|p| Circle::new(p, pt.u(radius_pt), style.filled())),
                )
                .map(|_| ()),
            Mark::Markers(shape, radius) => {
                draw_markers(chart, points.into_iter(), (shape, radius), style, pt)?;
                Ok(())
            }
            Mark::Stroke(Stroke {
                markers: Some(marker),
                phase,
                ..
            }) => {
                let along = marker_indices(points.len(), phase).map(|k| points[k]);
                draw_markers(chart, along, marker, style, pt)?;
                Ok(())
            }
            _ => Ok(()),
        }
        .drawn()?;
    }
    Ok(())
}

/// What explains the colours of a [`Heat`].
#[derive(Clone, Debug, PartialEq)]
pub enum Key {
    /// A colour bar of `scale` on the right, described by `label`.
    Bar { scale: Scale, label: String },
    /// A legend of categories above the map.
    Categories(Vec<(String, Rgb)>),
}

/// Coloured cells centred on (xs, ys), `cells[iy * xs.len() + ix]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Heat {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub cells: Vec<Rgb>,
    pub key: Key,
    /// Cells whose border with the others is drawn, and the legend entry
    /// that says what they are.
    pub outline: Option<(Vec<bool>, String)>,
}

impl Heat {
    /// `values` coloured by `scale`: with a colour bar, or with the legend of
    /// the classes present for a class scale.
    pub fn of_values(
        title: String,
        (x_label, y_label): (&str, &str),
        (xs, ys): (&[f64], &[f64]),
        values: &[f64],
        (scale, colour_label): (Scale, &str),
    ) -> Heat {
        let key = match scale {
            Scale::Classes { period_limit } => {
                Key::Categories(super::colour::class_legend(values, period_limit))
            }
            _ => Key::Bar {
                scale,
                label: colour_label.to_string(),
            },
        };
        Heat {
            title,
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            xs: xs.to_vec(),
            ys: ys.to_vec(),
            cells: values.iter().map(|&v| scale.colour(v)).collect(),
            key,
            outline: None,
        }
    }

    fn entries(&self) -> Vec<LegendEntry> {
        let mut entries = match &self.key {
            Key::Categories(items) => items
                .iter()
                .map(|(label, colour)| LegendEntry {
                    label: label.clone(),
                    colour: *colour,
                    swatch: Swatch::Fill(1.0),
                })
                .collect(),
            Key::Bar { .. } => Vec::new(),
        };
        if let Some((_, label)) = &self.outline {
            entries.push(LegendEntry {
                label: label.clone(),
                colour: [0, 0, 0],
                swatch: Swatch::Line,
            });
        }
        entries
    }
}

/// Cell edges of centres `v` (midpoints; the ends mirror their neighbours).
pub fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[v.len() - 1] + 0.5 * (v[v.len() - 1] - v[v.len() - 2]));
    e
}

impl Figure for Heat {
    fn aspect(&self, size: Size) -> f64 {
        match size {
            Size::Column => 0.9,
            Size::TwoColumn => 0.6,
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, pt: Pt) -> Drawn {
        let rest = title(root, &self.title, pt)?;
        let rest = legend(&rest, &self.entries(), pt)?;
        let (main, bar) = match &self.key {
            Key::Bar { scale, label } => {
                let width = rest.dim_in_pixel().0 as i32;
                let bar_width = pt.i(16.0 + 2.0 * LABEL_PT) + pt.i(bar_tick_pt(scale));
                let (main, side) = rest.split_horizontally(width - bar_width);
                (main, Some((side, scale, label)))
            }
            Key::Categories(_) => (rest.clone(), None),
        };
        let (xe, ye) = (edges(&self.xs), edges(&self.ys));
        let ranges = ((xe[0], xe[xe.len() - 1]), (ye[0], ye[ye.len() - 1]));
        let labels = (self.x_label.as_str(), self.y_label.as_str());
        let mut chart = axes(&main, ranges, labels, (true, 0.0), pt)?;
        let nx = self.xs.len();
        let rect = |ix: usize, iy: usize| [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])];
        chart
            .draw_series(
                (0..self.cells.len())
                    .map(|i| Rectangle::new(rect(i % nx, i / nx), colour(self.cells[i]).filled())),
            )
            .drawn()?;
        if let Some((inside, _)) = &self.outline {
            let segments = outline_segments(inside, (&xe, &ye));
            let style = BLACK.stroke_width(pt.u(0.9));
            chart
                .draw_series(
                    segments
                        .into_iter()
                        .map(|s| PathElement::new(s.to_vec(), style)),
                )
                .drawn()?;
        }
        match bar {
            Some((side, scale, label)) => colour_bar(&side, scale, label, pt),
            None => Ok(()),
        }
    }
}

fn bar_tick_pt(scale: &Scale) -> f64 {
    tick_width_pt(scale.range().unwrap_or((0.0, 1.0)))
}

/// The edges between cells inside and outside (or the map's border), in
/// data coordinates.
fn outline_segments(inside: &[bool], (xe, ye): (&[f64], &[f64])) -> Vec<[(f64, f64); 2]> {
    let (nx, ny) = (xe.len() - 1, ye.len() - 1);
    let at = |ix: isize, iy: isize| {
        ix >= 0
            && iy >= 0
            && (ix as usize) < nx
            && (iy as usize) < ny
            && inside[iy as usize * nx + ix as usize]
    };
    let mut segments = Vec::new();
    for iy in 0..ny {
        for ix in 0..nx {
            if !inside[iy * nx + ix] {
                continue;
            }
            let (x0, x1, y0, y1) = (xe[ix], xe[ix + 1], ye[iy], ye[iy + 1]);
            let (i, j) = (ix as isize, iy as isize);
            if !at(i - 1, j) {
                segments.push([(x0, y0), (x0, y1)]);
            }
            if !at(i + 1, j) {
                segments.push([(x1, y0), (x1, y1)]);
            }
            if !at(i, j - 1) {
                segments.push([(x0, y0), (x1, y0)]);
            }
            if !at(i, j + 1) {
                segments.push([(x0, y1), (x1, y1)]);
            }
        }
    }
    segments
}

fn colour_bar<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    scale: &Scale,
    label: &str,
    pt: Pt,
) -> Drawn {
    let (lo, hi) = scale.range().unwrap_or((0.0, 1.0));
    let mut bar = ChartBuilder::on(side)
        .margin_top(pt.u(3.0))
        .margin_bottom(pt.u(2.6 * LABEL_PT + 2.0))
        .margin_left(pt.u(4.0))
        .margin_right(pt.u(2.0 * LABEL_PT))
        .y_label_area_size(pt.u(bar_tick_pt(scale) + 4.0))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .drawn()?;
    let digits = tick_digits((lo, hi));
    let format = move |v: &f64| tick_text(*v, digits);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&format)
        .label_style(pt.font(TICK_PT))
        .axis_style(BLACK.stroke_width(pt.u(0.6)))
        .draw()
        .drawn()?;
    const STEPS: usize = 200;
    bar.draw_series((0..STEPS).map(|i| {
        let v0 = lo + (hi - lo) * i as f64 / STEPS as f64;
        let v1 = lo + (hi - lo) * (i + 1) as f64 / STEPS as f64;
        Rectangle::new(
            [(0.0, v0), (1.0, v1)],
            colour(scale.colour(0.5 * (v0 + v1))).filled(),
        )
    }))
    .drawn()?;
    // The description, rotated, to the right of the bar.
    let (width, height) = side.dim_in_pixel();
    let style = pt
        .font(LABEL_PT)
        .transform(FontTransform::Rotate90)
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Center,
        ));
    side.draw(&Text::new(
        label.to_string(),
        (width as i32 - pt.i(LABEL_PT), height as i32 / 2),
        style,
    ))
    .drawn()
}

/// Writes `path` through `<path>.partial` in the same directory (created
/// exclusively, never through a link; a regular one left by a dead run, or
/// a link, is removed first — the link itself, never its target — so that it
/// cannot fail the run after its work), renamed into place once `write`
/// succeeded and removed when it failed.
pub fn write_whole(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let partial = super::recorder::partial_path(path);
    let create = |error| OutputError::Create {
        path: partial.clone(),
        error,
    };
    if std::fs::symlink_metadata(&partial)
        .is_ok_and(|m| m.file_type().is_file() || m.file_type().is_symlink())
    {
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

/// Writes `text` as the whole of `path` through [`write_whole`]: never
/// through a link at `path` (the link is replaced, not its target), never
/// half-written.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    use std::io::Write;
    write_whole(path, |file| file.write_all(text.as_bytes()))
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
