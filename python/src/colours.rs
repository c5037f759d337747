//! The colours of `gearsweep.plot`, read from the CLI's own tables
//! (`gearsweep::output::colour`, `ensemble_plot`, `sweep_plot`) as
//! `#rrggbb` strings, so that a figure drawn from Python and the CLI's
//! figure of the same result give a class, an attractor and a model the
//! same colour. Nothing here holds a colour of its own.

use std::collections::HashMap;

use gearsweep::model::Variant;
use gearsweep::output::colour::{attractor_shade, class_colour, class_legend, Rgb, MISSING};
use gearsweep::output::ensemble_plot::{BasinImage, ATTRACTOR_COLOURS};
use gearsweep::output::sweep_plot::model_colour;
use gearsweep::sweep::records::parse_class_label;
use pyo3::prelude::*;

use crate::InvalidParameterError;

fn hex(rgb: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// `analysis.period_limit`'s range, as the configuration checks it.
fn checked_limit(period_limit: u32) -> PyResult<u32> {
    if (1..=1000).contains(&period_limit) {
        Ok(period_limit)
    } else {
        Err(InvalidParameterError::new_err(format!(
            "invalid parameter period_limit = {period_limit}: allowed 1 to 1000 \
             (analysis.period_limit)"
        )))
    }
}

/// The figures' colour of every class code (`ResponseClass::code`): 0
/// unknown, 1 … `period_limit` the periods, then quasi-periodic, chaotic,
/// aperiodic, diverged, unresolved; as (code, colour).
#[pyfunction]
pub fn class_colours(period_limit: u32) -> PyResult<Vec<(u32, String)>> {
    let limit = checked_limit(period_limit)?;
    Ok((0..=limit + 5)
        .map(|code| (code, hex(class_colour(code, limit))))
        .collect())
}

/// The CLI's class legend of the codes among `codes` (NaN ignored): one
/// entry per octave of periods present, one per other class, as (label,
/// colour) in code order.
#[pyfunction]
pub fn class_legend_of(codes: Vec<f64>, period_limit: u32) -> PyResult<Vec<(String, String)>> {
    let limit = checked_limit(period_limit)?;
    Ok(class_legend(&codes, limit)
        .into_iter()
        .map(|(label, rgb)| (label, hex(rgb)))
        .collect())
}

/// The names and colours of a point's attractors `classes` (their
/// `/sweep/attractors` labels, "chaotic", "period-2 (asymmetric)"), ranked
/// by basin size, as the CLI's basin figure gives them: each its class's
/// colour, the k-th attractor of one label (k ≥ 1) a lighter or darker shade
/// of it and named "#k+1".
#[pyfunction]
pub fn attractor_colours(
    classes: Vec<String>,
    period_limit: u32,
) -> PyResult<Vec<(String, String)>> {
    let limit = checked_limit(period_limit)?;
    let mut out = Vec::with_capacity(classes.len());
    for (i, label) in classes.iter().enumerate() {
        let (class, _) = parse_class_label(label).ok_or_else(|| {
            InvalidParameterError::new_err(format!(
                "invalid parameter classes[{i}] = {label:?}: allowed a class label \
                 (\"period-2\", \"chaotic\", \"quasi-periodic (asymmetric)\", …)"
            ))
        })?;
        let code = class.code(limit);
        let k = classes[..i].iter().filter(|l| *l == label).count();
        let name = match k {
            0 => label.clone(),
            k => format!("{label} #{}", k + 1),
        };
        out.push((name, hex(attractor_shade(class_colour(code, limit), k))));
    }
    Ok(out)
}

/// The fixed colours by name: `missing` (no value; the class "unknown"),
/// `no_start` (a basin cell no start reached), `others` (a basin's
/// attractors past the seventh and the starts placed in none), and each
/// model's colour under its name.
#[pyfunction]
pub fn fixed_colours() -> HashMap<&'static str, String> {
    // `BasinImage::figure_colour` of an image with no slots gives the
    // figure's "others" colour for any slot and its no-start colour for a
    // start that did not arrive: the CLI's constants, read through its API.
    let empty = BasinImage {
        xs: Vec::new(),
        ys: Vec::new(),
        labels: [String::new(), String::new()],
        cells: Vec::new(),
        legend: Vec::new(),
        slot_colours: Vec::new(),
    };
    let mut out = HashMap::from([
        ("missing", hex(MISSING)),
        ("no_start", hex(empty.figure_colour(None))),
        ("others", hex(empty.figure_colour(Some(0)))),
    ]);
    for model in [Variant::Traditional, Variant::Compared, Variant::Improved] {
        out.insert(model.name(), hex(model_colour(model)));
    }
    out
}

/// The Okabe–Ito colours of the CLI's overlaid bifurcation diagram: branch
/// (or attractor) i of a point takes colour i, cycling after eight.
#[pyfunction]
pub fn branch_colours() -> Vec<String> {
    ATTRACTOR_COLOURS.iter().map(|&c| hex(c)).collect()
}
