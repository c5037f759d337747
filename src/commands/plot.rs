//! `gearsweep plot FILE.mcap --plot DIR`: the figures of a sweep file drawn
//! again from its records (nothing is integrated), in any `--format` and
//! `--size`: the same files, byte for byte, that `sweep --plot` wrote with
//! the same style. A file that is not a finished sweep file, or does not
//! verify, is refused naming it (exit 2) before any figure is written.

use std::path::Path;

use anyhow::Result;
use serde_json::json;

use gearsweep::output::recorded_sweep::{read_recorded_sweep, RecordedSweep};

use super::sweep::{draw_figures, Figures};
use crate::cli::{self, PlotArgs, UsageError};
use crate::commands::out::{json, outln};

pub fn run(args: &PlotArgs) -> Result<()> {
    let style = args.figures.style()?;
    cli::check_plot_target(&args.plot)?;
    let recorded = read_recorded_sweep(&args.file).map_err(|error| refused(&args.file, error))?;
    if !has_figures(&recorded) {
        return Err(UsageError(format!(
            "{}: nothing to draw (no members along one axis, no maps, no attractors)",
            args.file.display()
        ))
        .into());
    }
    let figures = Figures {
        points: (!recorded.points.is_empty()).then_some(recorded.points.as_slice()),
        maps: &recorded.maps,
        attractors: recorded.attractors.as_deref(),
    };
    outln!(
        "gearsweep plot: {} ({} models, {} axes)",
        args.file.display(),
        recorded.sweep.grid.models.len(),
        recorded.sweep.grid.swept_axes().len()
    );
    let written = draw_figures(&args.plot, &recorded.sweep, &figures, style)?;
    let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    for file in &files {
        outln!("  wrote {file}");
    }
    json(&json!({
        "command": "plot",
        "file": args.file.display().to_string(),
        "files": files,
    }));
    Ok(())
}

/// Whether the file holds anything its figures are drawn from.
fn has_figures(recorded: &RecordedSweep) -> bool {
    !recorded.points.is_empty()
        || !recorded.maps.is_empty()
        || recorded.attractors.as_ref().is_some_and(|a| !a.is_empty())
}

/// A file that cannot be drawn from: bad input (exit 2), its name in the line.
fn refused(file: &Path, error: gearsweep::output::OutputError) -> anyhow::Error {
    let message = error.to_string();
    let named = file.display().to_string();
    match message.contains(&named) {
        true => UsageError(format!("cannot plot: {message}")),
        false => UsageError(format!("cannot plot {named}: {message}")),
    }
    .into()
}
