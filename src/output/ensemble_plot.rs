//! Plots of initial-state ensembles and continuation: the bifurcation
//! diagram with every attractor of every start (or both branches) overlaid,
//! the share of chaotic starts along the axis, and basin-of-attraction images
//! over a regular grid of starts.

use std::path::{Path, PathBuf};

use super::colour::{attractor_shade, class_colour, Rgb};
use super::figure::{render, FigureStyle};
use super::plot::{Heat, Key, Mark, Panel, Plot, Series};
use super::OutputError;
use crate::model::Variant;
use crate::sweep::attractors::{PointAttractors, UNPLACED};

/// Okabe and Ito's colour-blind-safe qualitative palette: attractor i of a
/// point takes colour i (cycling after eight).
pub const ATTRACTOR_COLOURS: [Rgb; 8] = [
    [0, 114, 178],
    [230, 159, 0],
    [0, 158, 115],
    [204, 121, 167],
    [86, 180, 233],
    [213, 94, 0],
    [240, 228, 66],
    [0, 0, 0],
];

/// Where no start arrived.
const NO_START: Rgb = [200, 200, 200];

/// One set of dots of the overlaid bifurcation diagram.
pub struct Branch {
    pub name: String,
    /// (axis value, Poincaré q µm).
    pub points: Vec<(f64, f64)>,
}

/// `bifurcation_overlay_<model>`: the branches' Poincaré q against the axis
/// (`conditions`: what every member shares, for the title).
pub fn branch_plot(
    dir: &Path,
    model: Variant,
    (x_label, conditions): (&str, &str),
    branches: &[Branch],
    style: &FigureStyle,
) -> Result<Vec<PathBuf>, OutputError> {
    let series: Vec<Series> = branches
        .iter()
        .enumerate()
        .map(|(i, b)| Series {
            name: b.name.clone(),
            points: b.points.clone(),
            colour: ATTRACTOR_COLOURS[i % ATTRACTOR_COLOURS.len()],
            mark: Mark::Dots(if branches.len() > 1 {
                0.9 - 0.3 * i as f64
            } else {
                0.5
            }),
        })
        .collect();
    let what = if branches.len() > 1 {
        "up and down continuation branches"
    } else {
        "the attractors of every start"
    };
    let plot = Plot::single(
        format!(
            "Bifurcation diagram, {} model, {conditions}: {what}",
            model.name()
        ),
        (x_label, super::symbols::SECTION_Q_LABEL),
        series,
    );
    render(
        dir,
        &format!("bifurcation_overlay_{}", model.name()),
        style,
        &plot,
    )
}

/// `starts_<model>`: the share of chaotic starts (%) and the number of
/// coexisting attractors along the axis, two panels sharing the axis.
pub fn fraction_plot(
    dir: &Path,
    model: Variant,
    (x_label, conditions): (&str, &str),
    (chaotic_percent, attractors): (&[Point], &[Point]),
    style: &FigureStyle,
) -> Result<Vec<PathBuf>, OutputError> {
    let panel = |label: &str, points: &[(f64, f64)], colour: Rgb, top: f64| Panel {
        series: vec![Series {
            name: String::new(),
            points: points.to_vec(),
            colour,
            mark: Mark::Line,
        }],
        own_y: Some((label.to_string(), (0.0, top))),
        ..Panel::default()
    };
    let most = attractors.iter().map(|p| p.1).fold(1.0, f64::max);
    let plot = Plot {
        title: format!(
            "Initial-state ensemble, {} model, {conditions}: chaotic starts and attractors",
            model.name()
        ),
        x_label: x_label.to_string(),
        panels: vec![
            panel(
                "chaotic starts (%)",
                chaotic_percent,
                ATTRACTOR_COLOURS[5],
                103.0,
            ),
            panel(
                "attractors (count)",
                attractors,
                ATTRACTOR_COLOURS[0],
                most + 0.5,
            ),
        ],
        ..Plot::default()
    };
    render(dir, &format!("starts_{}", model.name()), style, &plot)
}

/// (axis value, y).
pub type Point = (f64, f64);

/// The attractor reached from each start of a regular grid of starts.
#[derive(Clone, Debug, PartialEq)]
pub struct BasinImage {
    /// Offsets of the grid's first coordinate (r by default, µm): the x axis.
    pub xs: Vec<f64>,
    /// Offsets of its second (r′ by default, µm per mesh period): the y axis.
    pub ys: Vec<f64>,
    /// The axes' labels, from the two coordinates.
    pub labels: [String; 2],
    /// Colour slot per cell (the rank of its attractor's basin, the last
    /// slot for the small ones), `cells[iy * xs.len() + ix]`; None where no
    /// start arrived.
    pub cells: Vec<Option<u16>>,
    /// Per colour slot: its label ("period-1, 62.0 %"; "chaotic #2, 5.0 %"
    /// for the second attractor of a class).
    pub legend: Vec<String>,
    /// Per colour slot: its colour in the figure, its attractor's class
    /// colour ([`class_colour`]: a class keeps its colour whatever its
    /// basin's rank), a second or third attractor of the class in a
    /// lighter or darker shade ([`attractor_shade`]); "others" grey.
    pub slot_colours: Vec<Rgb>,
}

/// The "others" slot of a basin figure (attractors past the seventh, and
/// the starts placed in none).
const OTHERS: Rgb = [110, 110, 110];

impl BasinImage {
    /// The basins of `point` over the starts `r_um` × `rate` (rate fastest,
    /// as `Starts::Regular` orders them), the grid spanning the coordinates
    /// `over`. The seven largest basins take a colour each, in order of
    /// size; the rest share the eighth (grey, in the figure and the record) as
    /// "others". `period_limit` names the classes' colours in the figure.
    pub fn of(
        point: &PointAttractors,
        (r_um, rate): (&[f64], &[f64]),
        over: [crate::sweep::starts::Coordinate; 2],
        period_limit: u32,
    ) -> BasinImage {
        let (nx, ny) = (r_um.len(), rate.len());
        let mut by_size: Vec<usize> = (0..point.attractors.len()).collect();
        by_size.sort_by_key(|&a| std::cmp::Reverse(point.attractors[a].starts));
        let own = ATTRACTOR_COLOURS.len() - 1;
        let mut colour_of = vec![own as u16; point.attractors.len()];
        for (rank, &a) in by_size.iter().enumerate().take(own) {
            colour_of[a] = rank as u16;
        }
        let mut cells = vec![None; nx * ny];
        for ix in 0..nx {
            for iy in 0..ny {
                let a = point.basin[ix * ny + iy];
                cells[iy * nx + ix] = match a {
                    u16::MAX => None,
                    UNPLACED => Some(own as u16),
                    a => Some(colour_of[a as usize]),
                };
            }
        }
        let percent = |starts: u32| 100.0 * starts as f64 / point.starts.max(1) as f64;
        let ranked: Vec<(String, u32)> = by_size
            .iter()
            .take(own)
            .map(|&a| {
                let attractor = &point.attractors[a];
                (attractor.label(), attractor.class.code(period_limit))
            })
            .collect();
        let (names, mut slot_colours) = slots(&ranked, period_limit);
        let mut legend: Vec<String> = names
            .into_iter()
            .zip(by_size.iter())
            .map(|(name, &a)| format!("{name}, {:.1} %", percent(point.attractors[a].starts)))
            .collect();
        let small: u32 = by_size
            .iter()
            .skip(own)
            .map(|&a| point.attractors[a].starts)
            .sum::<u32>()
            + point.unplaced;
        if small > 0 {
            legend.push(format!("others, {:.1} %", percent(small)));
        }
        while slot_colours.len() < own {
            slot_colours.push(OTHERS);
        }
        slot_colours.push(OTHERS);
        BasinImage {
            xs: r_um.to_vec(),
            ys: rate.to_vec(),
            labels: over.map(|c| c.label()),
            cells,
            legend,
            slot_colours,
        }
    }

    /// The colour of a cell in the figure.
    pub fn figure_colour(&self, cell: Option<u16>) -> Rgb {
        cell.map_or(NO_START, |slot| {
            self.slot_colours
                .get(slot as usize)
                .copied()
                .unwrap_or(OTHERS)
        })
    }

    /// rgb8 pixels, one per start, row 0 at the top (the largest r′): the
    /// record's image, in the figure's colours ([`BasinImage::figure_colour`];
    /// records written before issue 26 colour by basin rank, in
    /// [`ATTRACTOR_COLOURS`]).
    pub fn pixels(&self) -> Vec<u8> {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        let mut data = Vec::with_capacity(nx * ny * 3);
        for row in 0..ny {
            let iy = ny - 1 - row;
            for ix in 0..nx {
                data.extend_from_slice(&self.figure_colour(self.cells[iy * nx + ix]));
            }
        }
        data
    }
}

/// The names and figure colours of attractors `ranked` by basin size
/// (label, class code): each its class's colour, the k-th of a class
/// (k ≥ 1) a shade of it and named "#k+1".
fn slots(ranked: &[(String, u32)], period_limit: u32) -> (Vec<String>, Vec<Rgb>) {
    let mut names = Vec::new();
    let mut colours = Vec::new();
    for (i, (label, code)) in ranked.iter().enumerate() {
        let k = ranked[..i].iter().filter(|(l, _)| l == label).count();
        colours.push(attractor_shade(class_colour(*code, period_limit), k));
        names.push(match k {
            0 => label.clone(),
            k => format!("{label} #{}", k + 1),
        });
    }
    (names, colours)
}

/// `NAME`: the basin image with its legend.
pub fn basin_plot(
    dir: &Path,
    name: &str,
    title: &str,
    image: &BasinImage,
    style: &FigureStyle,
) -> Result<Vec<PathBuf>, OutputError> {
    let legend = image
        .legend
        .iter()
        .enumerate()
        .map(|(i, label)| (label.clone(), image.figure_colour(Some(i as u16))))
        .collect();
    let heat = Heat {
        title: title.to_string(),
        x_label: image.labels[0].clone(),
        y_label: image.labels[1].clone(),
        xs: image.xs.clone(),
        ys: image.ys.clone(),
        cells: image
            .cells
            .iter()
            .map(|&c| image.figure_colour(c))
            .collect(),
        key: Key::Categories(legend),
        outline: None,
        notes: Vec::new(),
    };
    render(dir, name, style, &heat)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_class_keeps_its_basin_colour_whatever_its_rank() {
        let limit = 32;
        let chaotic = ("chaotic".to_string(), limit + 2);
        let period_1 = ("period-1".to_string(), 1);
        let (_, first) = slots(&[chaotic.clone(), period_1.clone()], limit);
        let (_, second) = slots(&[period_1, chaotic], limit);
        assert_eq!(first[0], second[1], "chaotic");
        assert_eq!(first[1], second[0], "period-1");
        assert_eq!(first[0], class_colour(limit + 2, limit));
    }

    #[test]
    fn two_attractors_of_one_class_are_told_apart() {
        let limit = 32;
        let chaotic = ("chaotic".to_string(), limit + 2);
        let (names, colours) = slots(&[chaotic.clone(), chaotic], limit);
        assert_eq!(names, ["chaotic", "chaotic #2"]);
        assert_ne!(colours[0], colours[1]);
    }
}
