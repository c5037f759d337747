//! What `sweep` prints and draws for initial-state ensembles and
//! continuation: per parameter point the attractors and their basin
//! fractions, the landmarks along the axis as fractions of the starts, the
//! jump points where the up and down branches differ, the overlaid
//! bifurcation diagram and the basin images.

use std::path::{Path, PathBuf};

use anyhow::Result;

use gearsweep::analysis::classify::ResponseClass;
use gearsweep::output::ensemble_plot::{
    basin_plot, branch_plot, fraction_plot, BasinImage, Branch,
};
use gearsweep::output::sweep_plot::SweepContext;
use gearsweep::sweep::attractors::PointAttractors;
use gearsweep::sweep::starts::Direction;
use gearsweep::sweep::{Grid, Starts, SweepAxis};

use crate::commands::out::outln;

/// Parameter points printed one per line at most.
const MAX_PRINTED_POINTS: usize = 120;

/// The axis the report reads along: the continuation axis, else the one swept
/// axis (None over several axes without continuation).
pub fn report_axis(grid: &Grid) -> Option<SweepAxis> {
    if let Some(slot) = grid.branches.slot() {
        return Some(grid.axis(slot));
    }
    match grid.swept_axes().as_slice() {
        [axis] => Some(*axis),
        [] if !grid.axes.is_empty() => Some(grid.axis(0)),
        _ => None,
    }
}

/// "2020 rpm" or "mesh.stiffness_wave = sine".
fn at(grid: &Grid, axis: SweepAxis, value: f64) -> String {
    let text = grid.text_of(axis, value);
    if axis.key.is_word() || axis.unit().is_empty() {
        format!("{} = {text}", axis.key.name)
    } else {
        format!("{text} {}", axis.unit())
    }
}

fn branch_name(grid: &Grid, branch: u32) -> &'static str {
    grid.branches.direction(branch).map_or("", Direction::name)
}

/// Per point its attractors; along an axis, per model the landmarks as
/// fractions of the starts.
pub fn print_attractors(grid: &Grid, points: &[PointAttractors]) {
    let axis = report_axis(grid);
    let starts = grid.starts.len();
    if grid.starts.is_ensemble() {
        outln!(
            "  attractors per parameter point ({starts} starts each; grouped by class and Poincaré set, docs/MODEL.md):"
        );
    } else {
        outln!("  attractor per member along the branches:");
    }
    for p in points.iter().take(MAX_PRINTED_POINTS) {
        let place = match axis {
            Some(axis) => at(grid, axis, p.coords[axis.slot]),
            None => format!("point {}", p.point),
        };
        let branch = branch_name(grid, p.branch);
        let branch = if branch.is_empty() {
            String::new()
        } else {
            format!(" ({branch})")
        };
        outln!("    {} at {place}{branch}: {}", p.model.name(), p.summary());
    }
    if points.len() > MAX_PRINTED_POINTS {
        outln!(
            "    … {} more points in the record (/sweep/attractors)",
            points.len() - MAX_PRINTED_POINTS
        );
    }
    if let (Some(axis), true) = (axis, grid.starts.is_ensemble()) {
        print_fraction_landmarks(grid, axis, points);
    }
}

/// Per model: the first value with a chaotic start and with a majority of
/// chaotic starts, and the values where more than one attractor coexists.
fn print_fraction_landmarks(grid: &Grid, axis: SweepAxis, points: &[PointAttractors]) {
    let chaotic = |c: ResponseClass| c == ResponseClass::Chaotic;
    for &model in &grid.models {
        let mine: Vec<&PointAttractors> = points.iter().filter(|p| p.model == model).collect();
        let first = mine.iter().find(|p| p.starts_of(chaotic) > 0);
        let majority = mine.iter().find(|p| 2 * p.starts_of(chaotic) > p.starts);
        let multistable = mine.iter().filter(|p| p.attractors.len() > 1).count();
        let describe = |p: Option<&&PointAttractors>| match p {
            Some(p) => format!(
                "{} ({} of {} starts)",
                at(grid, axis, p.coords[axis.slot]),
                p.starts_of(chaotic),
                p.starts
            ),
            None => "none".to_string(),
        };
        outln!(
            "  {}: first chaotic start: {}; chaotic in most starts from: {}; {} of {} points multistable",
            model.name(),
            describe(first),
            describe(majority),
            multistable,
            mine.len()
        );
    }
}

/// Along the continuation axis, per model (and per value of the other axes
/// and start): the values where the up and down branches reach different
/// attractors, as ranges.
pub fn print_jumps(grid: &Grid, points: &[PointAttractors]) -> Vec<(String, Vec<f64>)> {
    let Some(axis) = grid.branches.slot().map(|s| grid.axis(s)) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    // Up and down points of the same model and other coordinates.
    for up in points
        .iter()
        .filter(|p| branch_name(grid, p.branch) == "up")
    {
        let down = points.iter().find(|d| {
            branch_name(grid, d.branch) == "down" && d.model == up.model && d.coords == up.coords
        });
        let Some(down) = down else { continue };
        let differ = up.attractors.len() != down.attractors.len()
            || up
                .attractors
                .iter()
                .any(|a| !down.attractors.iter().any(|b| a.matches(b)));
        if differ {
            let label = format!("{}{}", up.model.name(), other_axes(grid, axis, &up.coords));
            match out
                .iter_mut()
                .find(|(l, _): &&mut (String, Vec<f64>)| *l == label)
            {
                Some((_, values)) => values.push(up.coords[axis.slot]),
                None => out.push((label, vec![up.coords[axis.slot]])),
            }
        }
    }
    if matches!(
        grid.branches,
        gearsweep::sweep::Branches::Along {
            up: true,
            down: true,
            ..
        }
    ) {
        if out.is_empty() {
            outln!("  up and down branches reach the same attractor at every value: no jump, no hysteresis");
        }
        for (label, values) in &out {
            outln!(
                "  {label}: up and down branches differ at {} (jumps and hysteresis)",
                ranges(grid, axis, values)
            );
        }
    }
    out
}

/// ", at mesh.ste_amplitude_um = 15" for the axes other than `axis`.
fn other_axes(grid: &Grid, axis: SweepAxis, coords: &[f64]) -> String {
    let parts: Vec<String> = grid
        .swept_axes()
        .into_iter()
        .filter(|a| *a != axis)
        .map(|a| format!("{} = {}", a.key.name, grid.text_of(a, coords[a.slot])))
        .collect();
    if parts.is_empty() {
        String::new()
    } else {
        format!(" at {}", parts.join(", "))
    }
}

/// "2040–2100, 2300 rpm": consecutive axis values joined into ranges.
fn ranges(grid: &Grid, axis: SweepAxis, values: &[f64]) -> String {
    let all = grid.values(axis);
    let mut positions: Vec<usize> = values
        .iter()
        .filter_map(|v| all.iter().position(|a| a == v))
        .collect();
    positions.sort_unstable();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < positions.len() {
        let mut j = i;
        while j + 1 < positions.len() && positions[j + 1] == positions[j] + 1 {
            j += 1;
        }
        let (a, b) = (
            grid.text_of(axis, all[positions[i]]),
            grid.text_of(axis, all[positions[j]]),
        );
        parts.push(if i == j { a } else { format!("{a}–{b}") });
        i = j + 1;
    }
    format!("{} {}", parts.join(", "), axis.unit())
}

/// The overlaid bifurcation diagram per model (every attractor of every
/// start, or both branches), the chaotic fraction along the axis, and a basin
/// image per point of a regular grid of starts.
pub fn plots(
    dir: &Path,
    (grid, period_limit): (&Grid, u32),
    points: &[PointAttractors],
    context: &SweepContext,
) -> Result<Vec<PathBuf>> {
    let style = &context.style;
    let labels = |axis: gearsweep::sweep::SweepAxis| (axis.label(), context.conditions.as_str());
    let mut written = Vec::new();
    let single_value = report_axis(grid).filter(|&axis| grid.values(axis).len() < 2);
    if let Some(axis) = single_value {
        // One value along the axis: a figure against it would be one column
        // of points (or one point of a line).
        let names: Vec<String> = grid
            .models
            .iter()
            .flat_map(|m| {
                let mut names = vec![format!("bifurcation_overlay_{}", m.name())];
                if grid.starts.is_ensemble() {
                    names.push(format!("starts_{}", m.name()));
                }
                names
            })
            .collect();
        outln!(
            "  notice: not drawn: {} (a single {} value, {}: a figure of one point)",
            names.join(", "),
            axis.label(),
            at(grid, axis, grid.values(axis)[0])
        );
    }
    if let Some(axis) = report_axis(grid).filter(|_| single_value.is_none()) {
        for &model in &grid.models {
            let mine: Vec<&PointAttractors> = points.iter().filter(|p| p.model == model).collect();
            let branches: Vec<Branch> = (0..grid.branches.len() as u32)
                .map(|b| Branch {
                    name: match branch_name(grid, b) {
                        "" => "all starts".to_string(),
                        name => format!("{name} branch"),
                    },
                    points: mine
                        .iter()
                        .filter(|p| p.branch == b)
                        .flat_map(|p| {
                            let x = p.coords[axis.slot];
                            p.attractors
                                .iter()
                                .flat_map(move |a| a.poincare.iter().map(move |q| (x, q.0)))
                        })
                        .collect(),
                })
                .collect();
            written.extend(branch_plot(dir, model, labels(axis), &branches, style)?);
            if grid.starts.is_ensemble() {
                let chaotic: Vec<(f64, f64)> = mine
                    .iter()
                    .map(|p| {
                        let share = p.starts_of(|c| c == ResponseClass::Chaotic) as f64
                            / p.starts.max(1) as f64;
                        (p.coords[axis.slot], 100.0 * share)
                    })
                    .collect();
                let multistable: Vec<(f64, f64)> = mine
                    .iter()
                    .map(|p| (p.coords[axis.slot], p.attractors.len() as f64))
                    .collect();
                let series = (chaotic.as_slice(), multistable.as_slice());
                written.extend(fraction_plot(dir, model, labels(axis), series, style)?);
            }
        }
    }
    if let Starts::Regular {
        first,
        second,
        over,
    } = &grid.starts
    {
        for p in points
            .iter()
            .take(gearsweep::output::sweep_file::MAX_BASIN_IMAGES)
        {
            let image = BasinImage::of(p, (first, second), *over, period_limit);
            let title = format!(
                "Basins of attraction, {} model{}, {}",
                p.model.name(),
                report_axis(grid)
                    .filter(|a| grid.values(*a).len() > 1)
                    .map(|a| format!(", {}", at(grid, a, p.coords[a.slot])))
                    .unwrap_or_default(),
                context.conditions
            );
            let name = format!("basins_{}_{}", p.model.name(), p.point);
            written.extend(basin_plot(dir, &name, &title, &image, style)?);
        }
    }
    Ok(written)
}
