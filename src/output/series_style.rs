//! How series that lie on one another stay readable: each compared run or
//! model takes its own dash pattern (solid, dashed, dotted) and marker shape
//! (filled and open), the markers are drawn after every line and the
//! largest first (so a small marker is never under a large one), and a
//! legend entry says when its series coincides with an earlier one within
//! [`COINCIDES_WITHIN`] of the axes (so a series hidden by an identical one
//! is reported, not lost).

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::figure::{Chart, Drawn, DrawnExt, Pt};
use super::plot::{Mark, Series};

/// A line's dash pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    /// 4 pt dashes, 2.5 pt gaps.
    Dashed,
    /// Round dots 1.2 pt apart.
    Dotted,
}

/// A marker's shape: filled or open, so that coinciding markers show both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A filled circle.
    Disc,
    /// An open circle.
    Ring,
    /// A filled triangle.
    Triangle,
    /// An open square.
    Square,
}

impl Shape {
    /// Open shapes are outlines: what lies inside them stays visible.
    pub fn is_open(self) -> bool {
        matches!(self, Shape::Ring | Shape::Square)
    }
}

/// A styled polyline: its dash pattern, width and the markers along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    pub dash: Dash,
    pub width_pt: f64,
    /// A marker of this shape and radius (pt) at [`LINE_MARKERS`] points
    /// along the line, shifted by `phase` (0–1) of their spacing so the
    /// markers of different series fall at different places.
    pub markers: Option<(Shape, f64)>,
    pub phase: f64,
}

/// Markers along a styled line.
pub const LINE_MARKERS: usize = 16;

/// Two series coincide where every point of each lies within this fraction
/// of the axes' spans of the other's (lines: at the same x; markers: the
/// nearest point). 0.5 %: about the width of a 0.8 pt line on the axes of a
/// one-column figure.
pub const COINCIDES_WITHIN: f64 = 0.005;

/// The style of overlaid series `index` (a run of an overlay, a model):
/// solid with filled discs, dashed with open rings, dotted with filled
/// triangles, dashed with open squares; then again.
pub fn overlay_stroke(index: usize) -> Stroke {
    let (dash, shape, radius_pt) = overlay_look(index);
    Stroke {
        dash,
        width_pt: if dash == Dash::Solid { 1.1 } else { 0.9 },
        markers: Some((shape, radius_pt)),
        phase: (index % 4) as f64 / 4.0,
    }
}

/// The marker of overlaid series `index` drawn alone (Poincaré points,
/// spectral lines): its shape, and a radius that lets a coinciding
/// marker of every other index show (the open ones largest, the filled
/// ones inside them, the triangle smallest).
pub fn overlay_marker(index: usize) -> Mark {
    let (_, shape, radius_pt) = overlay_look(index);
    Mark::Markers(shape, radius_pt)
}

fn overlay_look(index: usize) -> (Dash, Shape, f64) {
    match index % 4 {
        0 => (Dash::Solid, Shape::Disc, 2.0),
        1 => (Dash::Dashed, Shape::Ring, 3.0),
        2 => (Dash::Dotted, Shape::Triangle, 1.7),
        _ => (Dash::Dashed, Shape::Square, 2.2),
    }
}

/// The radius (pt) of the markers a series draws, if any.
pub fn marker_radius(mark: &Mark) -> Option<f64> {
    match *mark {
        Mark::Dots(radius) | Mark::Markers(_, radius) => Some(radius),
        Mark::Stroke(Stroke {
            markers: Some((_, radius)),
            ..
        }) => Some(radius),
        _ => None,
    }
}

/// The indices of `series` in the order their markers are drawn: the
/// largest first, equal radii in their given order.
pub fn marker_order(series: &[Series]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..series.len())
        .filter(|&i| marker_radius(&series[i].mark).is_some())
        .collect();
    order.sort_by(|&a, &b| {
        let radius = |i: usize| marker_radius(&series[i].mark).unwrap_or(0.0);
        radius(b).total_cmp(&radius(a))
    });
    order
}

/// The indices of every LINE_MARKERS-th point of `len` points, shifted by
/// `phase` of the spacing.
pub fn marker_indices(len: usize, phase: f64) -> impl Iterator<Item = usize> {
    let spacing = (len as f64 / LINE_MARKERS as f64).max(1.0);
    let first = spacing * (0.125 + 0.75 * phase.clamp(0.0, 1.0));
    (0..)
        .map(move |k| (first + spacing * k as f64) as usize)
        .take_while(move |&i| i < len)
}

/// Whether the series is drawn as points (markers, dots or a cloud) rather
/// than a line.
fn is_point_set(mark: &Mark) -> bool {
    matches!(mark, Mark::Dots(_) | Mark::Markers(..) | Mark::Cloud(..))
}

/// Whether `a` and `b` coincide within `within` of the spans `(x, y)`.
pub fn coincide(a: &Series, b: &Series, (x_span, y_span): (f64, f64), within: f64) -> bool {
    if a.points.is_empty() || b.points.is_empty() || is_point_set(&a.mark) != is_point_set(&b.mark)
    {
        return false;
    }
    let (dx, dy) = (within * x_span.abs(), within * y_span.abs());
    if !is_point_set(&a.mark) {
        return a.points.len() == b.points.len()
            && a.points
                .iter()
                .zip(&b.points)
                .all(|(p, q)| (p.0 - q.0).abs() <= 1e-9 * x_span.abs() && (p.1 - q.1).abs() <= dy);
    }
    // Point sets: each point has a neighbour of the other set in its box
    // (a sorted sweep over x keeps it near n log n for spread sets).
    let near_all = |from: &[(f64, f64)], to: &[(f64, f64)]| {
        let mut sorted = to.to_vec();
        sorted.sort_by(|p, q| p.0.total_cmp(&q.0));
        from.iter().all(|p| {
            let start = sorted.partition_point(|q| q.0 < p.0 - dx);
            sorted[start..]
                .iter()
                .take_while(|q| q.0 <= p.0 + dx)
                .any(|q| (q.1 - p.1).abs() <= dy)
        })
    };
    near_all(&a.points, &b.points) && near_all(&b.points, &a.points)
}

/// The legend label of series `index` of `series`: its name, and which
/// earlier named series it coincides with (drawn under it otherwise
/// unseen), within [`COINCIDES_WITHIN`].
pub fn label_with_coincidence(series: &[Series], index: usize, spans: (f64, f64)) -> String {
    let me = &series[index];
    let same = series[..index]
        .iter()
        .find(|earlier| !earlier.name.is_empty() && coincide(earlier, me, spans, COINCIDES_WITHIN));
    match same {
        Some(earlier) => format!(
            "{} (coincides with {} within {} % of the axes)",
            me.name,
            earlier.name,
            100.0 * COINCIDES_WITHIN
        ),
        None => me.name.clone(),
    }
}

/// The radius and outline style of a marker in device units.
fn marker_geometry(radius_pt: f64, colour: RGBColor, pt: Pt) -> (i32, i32, ShapeStyle) {
    let r = pt.i(radius_pt).max(1);
    let side = (0.8 * r as f64).round() as i32;
    (r, side, colour.stroke_width(pt.u(0.7)))
}

/// Markers `(shape, radius_pt)` at `points` (data coordinates) on `chart`,
/// open shapes stroked 0.7 pt.
pub fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: impl Iterator<Item = (f64, f64)>,
    (shape, radius_pt): (Shape, f64),
    colour: RGBColor,
    pt: Pt,
) -> Drawn {
    let (r, side, outline) = marker_geometry(radius_pt, colour, pt);
    let square =
        move |p| EmptyElement::at(p) + Rectangle::new([(-side, -side), (side, side)], outline);
    match shape {
        Shape::Disc => chart
            .draw_series(points.map(|p| Circle::new(p, r, colour.filled())))
            .map(|_| ()),
        Shape::Ring => chart
            .draw_series(points.map(|p| Circle::new(p, r, outline)))
            .map(|_| ()),
        Shape::Triangle => chart
            .draw_series(points.map(|p| TriangleMarker::new(p, r, colour.filled())))
            .map(|_| ()),
        Shape::Square => chart.draw_series(points.map(square)).map(|_| ()),
    }
    .drawn()
}

/// One marker at `at` (pixels) on `area`: a legend swatch.
pub fn marker_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    at: (i32, i32),
    (shape, radius_pt): (Shape, f64),
    colour: RGBColor,
    pt: Pt,
) -> Drawn {
    let (r, side, outline) = marker_geometry(radius_pt, colour, pt);
    let (x, y) = at;
    match shape {
        Shape::Disc => area.draw(&Circle::new(at, r, colour.filled())),
        Shape::Ring => area.draw(&Circle::new(at, r, outline)),
        Shape::Triangle => area.draw(&TriangleMarker::new(at, r, colour.filled())),
        Shape::Square => area.draw(&Rectangle::new(
            [(x - side, y - side), (x + side, y + side)],
            outline,
        )),
    }
    .drawn()
}

/// The line of `stroke` through `points` (data coordinates) on `chart`,
/// without its markers (those are drawn after every line).
pub fn draw_stroke<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: Vec<(f64, f64)>,
    stroke: &Stroke,
    colour: RGBColor,
    pt: Pt,
) -> Drawn {
    let style: ShapeStyle = colour.stroke_width(pt.u(stroke.width_pt));
    match stroke.dash {
        Dash::Solid => chart
            .draw_series(LineSeries::new(points, style))
            .map(|_| ()),
        Dash::Dashed => chart
            .draw_series(DashedLineSeries::new(points, pt.u(4.0), pt.u(2.5), style))
            .map(|_| ()),
        Dash::Dotted => {
            let dot = pt.u(stroke.width_pt);
            chart
                .draw_series(DashedLineSeries::new(points, dot, dot + pt.u(1.2), style))
                .map(|_| ())
        }
    }
    .drawn()
}

/// A legend swatch of `stroke`: 11 pt of its line from `(x, y)` (pixels)
/// with its marker in the middle.
pub fn stroke_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x, y): (i32, i32),
    stroke: &Stroke,
    colour: RGBColor,
    pt: Pt,
) -> Drawn {
    let style: ShapeStyle = colour.stroke_width(pt.u(stroke.width_pt.max(1.0)));
    let ends = vec![(x, y), (x + pt.i(11.0), y)];
    match stroke.dash {
        Dash::Solid => area.draw(&PathElement::new(ends, style)),
        Dash::Dashed => area.draw(&DashedPathElement::new(ends, pt.u(3.0), pt.u(1.5), style)),
        Dash::Dotted => {
            let dot = pt.u(stroke.width_pt.max(1.0));
            area.draw(&DashedPathElement::new(ends, dot, dot + pt.u(1.0), style))
        }
    }
    .drawn()?;
    match stroke.markers {
        Some(marker) => marker_swatch(area, (x + pt.i(5.5), y), marker, colour, pt),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(mark: Mark, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: "s".to_string(),
            points,
            colour: [0, 0, 0],
            mark,
        }
    }

    #[test]
    fn lines_coincide_only_within_the_tolerance_of_the_axis() {
        let a = series(Mark::Line, vec![(0.0, 0.0), (1.0, 1.0)]);
        let near = series(Mark::Line, vec![(0.0, 0.004), (1.0, 1.0)]);
        let far = series(Mark::Line, vec![(0.0, 0.006), (1.0, 1.0)]);
        assert!(coincide(&a, &near, (1.0, 1.0), COINCIDES_WITHIN));
        assert!(!coincide(&a, &far, (1.0, 1.0), COINCIDES_WITHIN));
    }

    #[test]
    fn point_sets_coincide_when_each_point_has_a_near_neighbour() {
        let mark = Mark::Markers(Shape::Disc, 1.0);
        let a = series(mark, vec![(0.0, 0.0), (0.5, 0.5), (1.0, 1.0)]);
        let b = series(mark, vec![(1.0, 1.002), (0.0, 0.0), (0.5, 0.5)]);
        let c = series(mark, vec![(0.0, 0.0), (1.0, 1.0)]);
        assert!(coincide(&a, &b, (1.0, 1.0), COINCIDES_WITHIN));
        assert!(
            !coincide(&a, &c, (1.0, 1.0), COINCIDES_WITHIN),
            "(0.5, 0.5) has no twin"
        );
    }

    #[test]
    fn small_markers_are_drawn_after_large_ones() {
        let all: Vec<Series> = (0..4)
            .map(|i| series(overlay_marker(i), vec![(0.0, 0.0)]))
            .collect();
        let radii: Vec<f64> = marker_order(&all)
            .into_iter()
            .map(|i| marker_radius(&all[i].mark).unwrap_or(0.0))
            .collect();
        assert!(radii.windows(2).all(|w| w[0] >= w[1]), "{radii:?}");
    }
}
