//! Plots of initial-state ensembles and continuation: the bifurcation
//! diagram with every attractor of every start (or both branches) overlaid,
//! the share of chaotic starts along the axis, and basin-of-attraction images
//! over a regular grid of starts.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::colour::Rgb;
use super::plot::{
    create_plot_directory, draw_error, labelled_chart, register_font, xy_plot, Series, FONT,
};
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

/// `bifurcation_overlay_<model>.png`: the branches' Poincaré q against the axis.
pub fn branch_plot(
    dir: &Path,
    model: Variant,
    x_label: &str,
    branches: &[Branch],
) -> Result<PathBuf, OutputError> {
    create_plot_directory(dir)?;
    let path = dir.join(format!("bifurcation_overlay_{}.png", model.name()));
    let series: Vec<Series<'_>> = branches
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let [r, g, bl] = ATTRACTOR_COLOURS[i % ATTRACTOR_COLOURS.len()];
            Series {
                name: &b.name,
                points: b.points.clone(),
                color: RGBColor(r, g, bl),
                marker_px: Some(if branches.len() > 1 { 2 - i as u32 } else { 1 }),
            }
        })
        .collect();
    let what = if branches.len() > 1 {
        "up and down continuation branches"
    } else {
        "the attractors of every start"
    };
    xy_plot(
        &path,
        &format!("Bifurcation diagram, {} model: {what}", model.name()),
        x_label,
        "DTE q at the Poincaré section (µm)",
        &series,
    )?;
    Ok(path)
}

/// `starts_<model>.png`: the share of chaotic starts (%) and the number of
/// coexisting attractors along the axis.
pub fn fraction_plot(
    dir: &Path,
    model: Variant,
    x_label: &str,
    chaotic_percent: &[(f64, f64)],
    attractors: &[(f64, f64)],
) -> Result<PathBuf, OutputError> {
    create_plot_directory(dir)?;
    let path = dir.join(format!("starts_{}.png", model.name()));
    let [r, g, b] = ATTRACTOR_COLOURS[5];
    let [r2, g2, b2] = ATTRACTOR_COLOURS[0];
    xy_plot(
        &path,
        &format!(
            "Initial-state ensemble, {} model: chaotic starts and attractors",
            model.name()
        ),
        x_label,
        "chaotic starts (%) / attractors found",
        &[
            Series {
                name: "chaotic starts (%)",
                points: chaotic_percent.to_vec(),
                color: RGBColor(r, g, b),
                marker_px: None,
            },
            Series {
                name: "attractors found",
                points: attractors.to_vec(),
                color: RGBColor(r2, g2, b2),
                marker_px: None,
            },
        ],
    )?;
    Ok(path)
}

/// The attractor reached from each start of a regular grid of starts.
#[derive(Clone, Debug, PartialEq)]
pub struct BasinImage {
    /// Offsets of r from the equilibrium, µm (the x axis).
    pub r_um: Vec<f64>,
    /// Offsets of r′, µm per mesh period (the y axis).
    pub rate: Vec<f64>,
    /// Colour slot per cell (the rank of its attractor's basin, the last
    /// slot for the small ones), `cells[iy * r_um.len() + ix]`; None where no
    /// start arrived.
    pub cells: Vec<Option<u16>>,
    /// Per colour slot: its label ("period-1, 62.0 %").
    pub legend: Vec<String>,
}

impl BasinImage {
    /// The basins of `point` over the starts `r_um` × `rate` (rate fastest,
    /// as `Starts::Regular` orders them). The seven largest basins take a
    /// colour each, in order of size; the rest share the eighth (black) as
    /// "others".
    pub fn of(point: &PointAttractors, r_um: &[f64], rate: &[f64]) -> BasinImage {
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
        let mut legend: Vec<String> = by_size
            .iter()
            .take(own)
            .map(|&a| {
                let attractor = &point.attractors[a];
                format!(
                    "{}, {:.1} %",
                    attractor.class.name(),
                    percent(attractor.starts)
                )
            })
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
        BasinImage {
            r_um: r_um.to_vec(),
            rate: rate.to_vec(),
            cells,
            legend,
        }
    }

    /// The colour of a cell.
    pub fn colour(cell: Option<u16>) -> Rgb {
        cell.map_or(NO_START, |a| {
            ATTRACTOR_COLOURS[a as usize % ATTRACTOR_COLOURS.len()]
        })
    }

    /// rgb8 pixels, one per start, row 0 at the top (the largest r′).
    pub fn pixels(&self) -> Vec<u8> {
        let (nx, ny) = (self.r_um.len(), self.rate.len());
        let mut data = Vec::with_capacity(nx * ny * 3);
        for row in 0..ny {
            let iy = ny - 1 - row;
            for ix in 0..nx {
                data.extend_from_slice(&BasinImage::colour(self.cells[iy * nx + ix]));
            }
        }
        data
    }
}

/// Cell edges of centres `v`.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[v.len() - 1] + 0.5 * (v[v.len() - 1] - v[v.len() - 2]));
    e
}

/// `NAME.png`: the basin image with its legend.
pub fn basin_plot(
    dir: &Path,
    name: &str,
    title: &str,
    image: &BasinImage,
) -> Result<PathBuf, OutputError> {
    create_plot_directory(dir)?;
    register_font();
    let file = dir.join(format!("{name}.png"));
    draw_basins(&file, title, image)?;
    Ok(file)
}

fn draw_basins(path: &Path, title: &str, image: &BasinImage) -> Result<(), OutputError> {
    let plot_error = |e: &dyn std::fmt::Display| draw_error(path, e);
    let root = BitMapBackend::new(path, (1400, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(&e))?;
    let (main, side) = root.split_horizontally(1100);
    let (xe, ye) = (edges(&image.r_um), edges(&image.rate));
    let mut chart = labelled_chart(
        &main,
        (title, 26, 110),
        ((xe[0], xe[xe.len() - 1]), (ye[0], ye[ye.len() - 1])),
        (
            "initial Δr from the static equilibrium (µm)",
            "initial Δr′ (µm per mesh period)",
        ),
        false,
        path,
    )?;
    let nx = image.r_um.len();
    chart
        .draw_series((0..image.rate.len()).flat_map(|iy| {
            let (xe, ye) = (&xe, &ye);
            (0..nx).map(move |ix| {
                let [r, g, b] = BasinImage::colour(image.cells[iy * nx + ix]);
                Rectangle::new(
                    [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                    RGBColor(r, g, b).filled(),
                )
            })
        }))
        .map_err(|e| plot_error(&e))?;
    for (i, label) in image.legend.iter().enumerate().take(20) {
        let y = 100 + 40 * i as i32;
        let [r, g, b] = BasinImage::colour(Some(i as u16));
        side.draw(&Rectangle::new(
            [(10, y), (40, y + 28)],
            RGBColor(r, g, b).filled(),
        ))
        .map_err(|e| plot_error(&e))?;
        side.draw(&Text::new(label.clone(), (50, y + 4), (FONT, 18)))
            .map_err(|e| plot_error(&e))?;
    }
    root.present().map_err(|e| plot_error(&e))?;
    Ok(())
}
