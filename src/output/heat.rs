//! [`Heat`]: a map of coloured cells (one raster image in every file
//! format, [`super::figure::Canvas`]) with a colour bar — linear, diverging
//! or log — or a legend of categories, and an optional outline of cells.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;

use super::colour::{Rgb, Scale};
use super::figure::{
    axes_with, legend, plot_height_pt, title, y_ticks_width_pt, Axis, Canvas, Drawn, DrawnExt,
    Figure, LegendEntry, Pt, Raster, Size, Swatch, LABEL_PT, TICK_PT,
};
use super::ticks::{Along, AxisScale};

fn colour(rgb: Rgb) -> RGBColor {
    RGBColor(rgb[0], rgb[1], rgb[2])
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
    /// Legend entries beyond the categories and the outline (a colour the
    /// bar does not show, as 0 on a log scale).
    pub notes: Vec<LegendEntry>,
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
            notes: Vec::new(),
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
        entries.extend(self.notes.iter().cloned());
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

impl Heat {
    /// Height over width of every map at `size`.
    pub fn aspect_at(size: Size) -> f64 {
        match size {
            Size::Column => 0.9,
            Size::TwoColumn => 0.6,
        }
    }
}

impl Figure for Heat {
    fn title(&self) -> &str {
        &self.title
    }

    fn aspect(&self, size: Size) -> f64 {
        Heat::aspect_at(size)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        pt: Pt,
        canvas: &Canvas,
    ) -> Drawn {
        let rest = title(root, canvas.title(&self.title), pt)?;
        let rest = legend(&rest, &self.entries(), pt)?;
        let (main, bar) = match &self.key {
            Key::Bar { scale, label } => {
                let width = rest.dim_in_pixel().0 as i32;
                let bar_width = pt.i(16.0 + 2.0 * LABEL_PT + bar_tick_pt(scale, &rest, pt));
                let (main, side) = rest.split_horizontally(width - bar_width);
                (main, Some((side, scale, label)))
            }
            Key::Categories(_) => (rest.clone(), None),
        };
        let (xe, ye) = (edges(&self.xs), edges(&self.ys));
        let ranges = ((xe[0], xe[xe.len() - 1]), (ye[0], ye[ye.len() - 1]));
        let x = Axis::linear(ranges.0, self.x_label.as_str());
        let y = Axis::linear(ranges.1, self.y_label.as_str());
        let mut chart = axes_with(&main, (x, y), (true, 0.0), false, pt)?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (w, h) = (cells_across(&xe), cells_across(&ye));
        let raster = Raster {
            rect: (
                px.start as f64,
                py.start as f64,
                px.end as f64,
                py.end as f64,
            ),
            width: w as u32,
            height: h as u32,
            rgb: self.resampled((&xe, &ye), (w, h)),
        };
        if canvas.place(raster).is_some() {
            // Drawn inline: a rectangle per cell.
            let nx = self.xs.len();
            let rect = |ix: usize, iy: usize| [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])];
            chart
                .draw_series(
                    (0..self.cells.len()).map(|i| {
                        Rectangle::new(rect(i % nx, i / nx), colour(self.cells[i]).filled())
                    }),
                )
                .drawn()?;
        }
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
            Some((side, scale, label)) => colour_bar(&side, scale, label, pt, canvas),
            None => Ok(()),
        }
    }
}

/// Image pixels across cells of `edges`: one per cell where the cells are
/// equal, else enough that the narrowest cell takes one (at most 4096).
fn cells_across(edges: &[f64]) -> usize {
    let n = edges.len() - 1;
    let span = edges[n] - edges[0];
    let narrowest = edges
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let even = edges
        .windows(2)
        .all(|w| ((w[1] - w[0]).abs() - span.abs() / n as f64).abs() <= 1e-6 * span.abs());
    match even {
        true => n,
        false => ((span.abs() / narrowest).ceil() as usize).clamp(n, 4096),
    }
}

impl Heat {
    /// The cells as a `w` × `h` image, row 0 at the top (the largest y),
    /// each pixel the cell under its centre.
    fn resampled(&self, (xe, ye): (&[f64], &[f64]), (w, h): (usize, usize)) -> Vec<u8> {
        let cell = |edges: &[f64], t: f64| {
            let v = edges[0] + t * (edges[edges.len() - 1] - edges[0]);
            let k = edges.partition_point(|&e| e <= v);
            k.saturating_sub(1).min(edges.len() - 2)
        };
        let nx = self.xs.len();
        let mut rgb = Vec::with_capacity(3 * w * h);
        for row in 0..h {
            let iy = cell(ye, 1.0 - (row as f64 + 0.5) / h as f64);
            for col in 0..w {
                let ix = cell(xe, (col as f64 + 0.5) / w as f64);
                rgb.extend_from_slice(&self.cells[iy * nx + ix]);
            }
        }
        rgb
    }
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

/// The axis of `scale`'s colour bar.
fn bar_axis<'s>(scale: &Scale, label: &'s str) -> Axis<'s> {
    let (lo, hi) = scale.range().unwrap_or((0.0, 1.0));
    match scale {
        Scale::Log { .. } => Axis {
            range: (lo.log10(), hi.log10()),
            label,
            scale: AxisScale::Log,
            ticks_for_pt: None,
        },
        _ => Axis::linear((lo, hi), label),
    }
}

/// Points the colour bar's tick labels take across.
fn bar_tick_pt<DB: DrawingBackend>(scale: &Scale, area: &DrawingArea<DB, Shift>, pt: Pt) -> f64 {
    let axis = bar_axis(scale, "");
    y_ticks_width_pt(&axis, plot_height_pt(area, true, pt))
}

fn colour_bar<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    scale: &Scale,
    label: &str,
    pt: Pt,
    canvas: &Canvas,
) -> Drawn {
    let axis = bar_axis(scale, "");
    let (lo, hi) = axis.range;
    let ticks_pt = bar_tick_pt(scale, side, pt);
    let mut bar = ChartBuilder::on(side)
        .margin_top(pt.u(3.0))
        .margin_bottom(pt.u(2.6 * LABEL_PT + 2.0))
        .margin_left(pt.u(4.0))
        .margin_right(pt.u(2.0 * LABEL_PT))
        .y_label_area_size(pt.u(ticks_pt + 5.0))
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .drawn()?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(0)
        .axis_style(BLACK.stroke_width(pt.u(0.6)))
        .draw()
        .drawn()?;
    // The bar: one pixel per step of its colours, top to bottom.
    const STEPS: usize = 256;
    let value = |t: f64| match scale {
        Scale::Log { .. } => 10f64.powf(lo + (hi - lo) * t),
        _ => lo + (hi - lo) * t,
    };
    let rgb: Vec<u8> = (0..STEPS)
        .flat_map(|i| scale.colour(value(1.0 - (i as f64 + 0.5) / STEPS as f64)))
        .collect();
    let (px, py) = bar.plotting_area().get_pixel_range();
    let raster = Raster {
        rect: (
            px.start as f64,
            py.start as f64,
            px.end as f64,
            py.end as f64,
        ),
        width: 1,
        height: STEPS as u32,
        rgb,
    };
    if canvas.place(raster).is_some() {
        bar.draw_series((0..STEPS).map(|i| {
            let v0 = lo + (hi - lo) * i as f64 / STEPS as f64;
            let v1 = lo + (hi - lo) * (i + 1) as f64 / STEPS as f64;
            let t = (i as f64 + 0.5) / STEPS as f64;
            Rectangle::new(
                [(0.0, v0), (1.0, v1)],
                colour(scale.colour(value(t))).filled(),
            )
        }))
        .drawn()?;
    }
    let marks = axis.ticks(Along::Y, py.len() as f64 / pt.0);
    bar_ticks(side, &bar, &marks, pt)?;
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
        super::symbols::typeset(label),
        (width as i32 - pt.i(LABEL_PT), height as i32 / 2),
        style,
    ))
    .drawn()
}

/// The colour bar's ticks on its left, labels beside them.
fn bar_ticks<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    bar: &super::figure::Chart<'_, DB>,
    marks: &super::ticks::Ticks,
    pt: Pt,
) -> Drawn {
    let (base_x, base_y) = side.get_base_pixel();
    let left = bar.plotting_area().get_pixel_range().0.start - base_x;
    let style = BLACK.stroke_width(pt.u(0.6));
    let beside = pt.font(TICK_PT).pos(text_anchor::Pos::new(
        text_anchor::HPos::Right,
        text_anchor::VPos::Center,
    ));
    let at = |v: f64| bar.backend_coord(&(0.0, v)).1 - base_y;
    for &v in &marks.minor {
        side.draw(&PathElement::new(
            vec![(left - pt.i(1.2), at(v)), (left, at(v))],
            style,
        ))
        .drawn()?;
    }
    for (v, label) in &marks.major {
        let y = at(*v);
        side.draw(&PathElement::new(
            vec![(left - pt.i(2.5), y), (left, y)],
            style,
        ))
        .drawn()?;
        if let Some(label) = label {
            side.draw(&Text::new(
                label.clone(),
                (left - pt.i(4.0), y),
                beside.clone(),
            ))
            .drawn()?;
        }
    }
    Ok(())
}
