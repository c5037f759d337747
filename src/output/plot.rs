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
use plotters::style::FontStyle;

use super::colour::Rgb;
use super::figure::{
    axes, legend, plot_height_pt, title, y_ticks_width_pt, Axis, Canvas, Drawn, DrawnExt, Figure,
    LegendEntry, Pt, Size, Swatch, LABEL_PT, TICK_PT,
};
pub use super::heat::{edges, Heat, Key};
use super::series_style::{
    draw_markers, draw_stroke, label_with_coincidence, marker_indices, marker_order, Shape, Stroke,
};
use super::ticks::AxisScale;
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
    /// Filled dots of this radius (pt) at this opacity: a dense cloud
    /// ([`cloud_mark`] sizes both to the count), drawn before the markers.
    Cloud(f64, f64),
    /// A polyline per run of points between NaN separators, this wide (pt)
    /// at this opacity, so that strokes that overlap darken where the path
    /// is dense (a phase portrait of chaos).
    Strands(f64, f64),
}

/// Dots for `count` points: radius (pt) and opacity falling as 1/√count,
/// so that a chaotic section of thousands of points shows its density
/// and a periodic one of a few points stays a visible dot: 1.2 pt and
/// opaque up to 40 points, 0.5 pt at 45 % from about 1000 on.
pub fn cloud_mark(count: usize) -> Mark {
    let n = count.max(1) as f64;
    let radius = (7.6 / n.sqrt()).clamp(0.5, 1.2);
    let opacity = (14.0 / n.sqrt()).clamp(0.45, 1.0);
    Mark::Cloud(radius, opacity)
}

/// A vertical line across a panel at `x` (an onset), its `label` written
/// at its top in row `row` (0 at the top; rows keep close labels apart).
#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    pub x: f64,
    pub colour: Rgb,
    pub dashed: bool,
    pub label: String,
    pub row: usize,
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
    /// Its own y axis (description, range in data units) instead of the
    /// plot's shared one.
    pub own_y: Option<(String, (f64, f64))>,
    /// Log: the y axis is logarithmic; points at or below 0 are not drawn.
    pub y_scale: AxisScale,
    /// Vertical lines across it (onsets).
    pub rules: Vec<Rule>,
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
    /// Legend entries beyond those of the series and bands (what the
    /// rules mean).
    pub notes: Vec<LegendEntry>,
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
                    Mark::Cloud(..) => Swatch::Dot,
                    Mark::Strands(..) => Swatch::Line,
                },
            })
        });
        for entry in bands.chain(series).chain(self.notes.iter().cloned()) {
            if !entry.label.is_empty() && !entries.iter().any(|e| e.label == entry.label) {
                entries.push(entry);
            }
        }
        if entries.len() == 1 && self.panels.len() == 1 && self.notes.is_empty() {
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
    fn title(&self) -> &str {
        &self.title
    }

    fn aspect(&self, size: Size) -> f64 {
        let per_panel = match size {
            Size::Column => 0.45,
            Size::TwoColumn => 0.22,
        };
        (0.35 + per_panel * self.panels.len() as f64).min(1.6)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        pt: Pt,
        canvas: &Canvas,
    ) -> Drawn {
        let rest = title(root, canvas.title(&self.title), pt)?;
        let rest = legend(&rest, &self.entries(), pt)?;
        let ranges = self.ranges();
        let last = self.panels.len().saturating_sub(1);
        let letters = self.panels.len() > 1;
        let areas = rest.split_evenly((self.panels.len().max(1), 1));
        let mut prepared = Vec::new();
        for (i, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let text = match letters {
                true => panel_caption(i, &panel.caption),
                false => panel.caption.clone(),
            };
            let area = caption(area, &text, pt)?;
            let (y_label, y_range) = match &panel.own_y {
                Some((label, range)) => (label.as_str(), *range),
                None => (self.y_label.as_str(), ranges.1),
            };
            let y = Axis {
                range: match panel.y_scale {
                    AxisScale::Linear => y_range,
                    AxisScale::Log => (y_range.0.log10(), y_range.1.log10()),
                },
                label: y_label,
                scale: panel.y_scale,
                ticks_for_pt: None,
            };
            prepared.push((area, y));
        }
        // Panels on the plot's shared y axis take the ticks of the shortest.
        let shared_pt = prepared
            .iter()
            .zip(&self.panels)
            .enumerate()
            .filter(|(_, (_, panel))| panel.own_y.is_none())
            .map(|(i, ((area, _), _))| plot_height_pt(area, i == last, pt))
            .fold(f64::INFINITY, f64::min);
        for ((_, y), panel) in prepared.iter_mut().zip(&self.panels) {
            if panel.own_y.is_none() && shared_pt.is_finite() {
                y.ticks_for_pt = Some(shared_pt);
            }
        }
        let y_ticks_pt = prepared
            .iter()
            .enumerate()
            .map(|(i, (area, y))| y_ticks_width_pt(y, plot_height_pt(area, i == last, pt)))
            .fold(0.0, f64::max);
        for (i, ((area, y), panel)) in prepared.iter().zip(&self.panels).enumerate() {
            let x = Axis::linear(ranges.0, self.x_label.as_str());
            let mut chart = axes(area, (x, *y), (i == last, y_ticks_pt), pt)?;
            draw_panel(&mut chart, panel, y.range.0, pt)?;
        }
        Ok(())
    }
}

/// "(a) traditional model": panel `i`'s letter before its caption.
pub fn panel_caption(i: usize, caption: &str) -> String {
    let letter = char::from(b'a' + (i % 26) as u8);
    match caption.is_empty() {
        true => format!("({letter})"),
        false => format!("({letter}) {caption}"),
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

/// The bands, then the lines, then the clouds and every marker (the
/// largest first, so a small marker is never under a large one), then the
/// rules with their labels.
fn draw_panel<DB: DrawingBackend>(
    chart: &mut super::figure::Chart<'_, DB>,
    panel: &Panel,
    y_bottom: f64,
    pt: Pt,
) -> Drawn {
    // The y the axis holds: log₁₀ on a log axis (NaN at or below 0).
    let fy = |y: f64| match panel.y_scale {
        AxisScale::Linear => y,
        AxisScale::Log if y > 0.0 => y.log10(),
        AxisScale::Log => f64::NAN,
    };
    for band in &panel.bands {
        let upper = band
            .x
            .iter()
            .copied()
            .zip(band.upper.iter().map(|&y| fy(y)));
        let lower = band
            .x
            .iter()
            .copied()
            .zip(band.lower.iter().map(|&y| fy(y)));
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
            .map(|&(x, y)| (x, fy(y)))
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
            Mark::Strands(width_pt, opacity) => {
                let line = style.mix(opacity).stroke_width(pt.u(width_pt));
                let points: Vec<(f64, f64)> = s.points.iter().map(|&(x, y)| (x, fy(y))).collect();
                chart
                    .draw_series(
                        points
                            .split(|p| !(p.0.is_finite() && p.1.is_finite()))
                            .filter(|strand| strand.len() > 1)
                            .map(|strand| PathElement::new(strand.to_vec(), line)),
                    )
                    .map(|_| ())
                    .drawn()?
            }
            Mark::Dots(_) | Mark::Markers(..) | Mark::Cloud(..) => {}
        }
    }
    for s in &panel.series {
        if let Mark::Cloud(radius_pt, opacity) = s.mark {
            let fill = colour(s.colour).mix(opacity).filled();
            let radius = (radius_pt * pt.0).max(0.5);
            chart
                .draw_series(
                    finite(s)
                        .into_iter()
                        .map(|p| Circle::new(p, radius.round().max(1.0) as u32, fill)),
                )
                .drawn()?;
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
    draw_rules(chart, &panel.rules, pt)
}

/// Each rule as a thin vertical line over the whole panel (dashed for
/// another source's value) with its label at the top, right of the line.
fn draw_rules<DB: DrawingBackend>(
    chart: &mut super::figure::Chart<'_, DB>,
    rules: &[Rule],
    pt: Pt,
) -> Drawn {
    let plot = chart.plotting_area();
    let (xr, yr) = (plot.get_x_range(), plot.get_y_range());
    for rule in rules {
        if !(rule.x >= xr.start && rule.x <= xr.end) {
            continue;
        }
        let style = colour(rule.colour).stroke_width(pt.u(0.6));
        let line = vec![(rule.x, yr.start), (rule.x, yr.end)];
        match rule.dashed {
            true => plot
                .draw(&plotters::element::DashedPathElement::new(
                    line,
                    pt.u(2.0),
                    pt.u(1.5),
                    style,
                ))
                .drawn()?,
            false => plot.draw(&PathElement::new(line, style)).drawn()?,
        }
        if !rule.label.is_empty() {
            let dy = pt.i(1.0 + 1.15 * TICK_PT * rule.row as f64);
            let ink = colour(rule.colour);
            let font = pt.font(0.85 * TICK_PT).color(&ink);
            let text = Text::new(rule.label.clone(), (pt.i(1.2), dy), font);
            plot.draw(&(EmptyElement::at((rule.x, yr.end)) + text))
                .drawn()?;
        }
    }
    Ok(())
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
