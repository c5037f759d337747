//! From a point to its story: the start a `simulate()` integrates from (the
//! static equilibrium, a whole state, or a sweep member's offsets from the
//! equilibrium), and a sweep member's configuration and start rebuilt from
//! its grid (`Grid::from_description`, as a file records it) for
//! `SweepResult.simulate(i)`.

use pyo3::prelude::*;

use gearsweep::integrate::{member_start, Start};
use gearsweep::model::rhs::STATE_DIM;
use gearsweep::model::{Config, InvalidParameter, Params};
use gearsweep::sweep::Grid;

use crate::setup::{self, Failure};
use crate::{raise, ConfigSource};

const ORDER: &str =
    "[x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m'] (µm, then µm per mesh period)";

/// Twelve finite numbers, or an error naming `name`.
fn state(name: &str, values: &[f64]) -> Result<[f64; STATE_DIM], Failure> {
    let shown = || format!("{values:?}");
    if values.len() != STATE_DIM {
        return Err(InvalidParameter::new(
            name,
            format!("{} values", values.len()),
            format!("{STATE_DIM} values: {ORDER}"),
        )
        .into());
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(InvalidParameter::refused(
            name,
            shown(),
            format!("component {i} is not a finite number"),
        )
        .into());
    }
    Ok(std::array::from_fn(|i| values[i]))
}

/// The start of a simulation: a whole state (`initial_state=`), a member's
/// offsets from the equilibrium, or the equilibrium.
pub fn start_of(whole: Option<Vec<f64>>, offsets: Option<Vec<f64>>) -> Result<Start, Failure> {
    match (whole, offsets) {
        (Some(s), _) => Ok(Start::State(state("initial_state", &s)?)),
        (None, Some(o)) => Ok(Start::Offset(state("start_offsets", &o)?)),
        (None, None) => Ok(Start::Equilibrium),
    }
}

/// The state `start` makes on `config`, in the integrator's coordinates.
pub fn start_state(config: &Config, start: &Start) -> Vec<f64> {
    member_start::<f64>(&Params::new(config), start)
        .iter()
        .copied()
        .collect()
}

/// Member `index` of the grid `description` (of `models`, on the base
/// configuration): its configuration as JSON and its start's offset of every
/// component from the equilibrium. A continuation member past its branch's
/// first step starts from its neighbour's final state, which no record
/// keeps: refused.
#[pyfunction]
#[pyo3(signature = (config_json, models, description, index))]
pub fn member_job(
    config_json: String,
    models: Vec<String>,
    description: String,
    index: u64,
) -> PyResult<(String, Vec<f64>)> {
    let (base, _) = setup::load_study(&ConfigSource::Dict(config_json)).map_err(raise)?;
    let models = setup::models(&models).map_err(raise)?;
    let grid =
        Grid::from_description(models, &description, &base).map_err(|e| raise(Failure::from(e)))?;
    if index >= grid.len() {
        return Err(raise(
            InvalidParameter::new(
                "i",
                index,
                format!("a member index from 0 to {}", grid.len().saturating_sub(1)),
            )
            .into(),
        ));
    }
    if let Some(slot) = grid.branches.slot() {
        if grid.continued_from(slot, index).is_some() {
            return Err(raise(
                InvalidParameter::refused(
                    "i",
                    index,
                    "a continuation member starts from its neighbour's final state, which the record does not keep: re-run the sweep, or simulate a branch's first member",
                )
                .into(),
            ));
        }
    }
    let job = grid.job(&base, index);
    let offsets = job
        .start
        .offsets()
        .expect("invariant: a grid's own start is an offset");
    Ok((
        serde_json::to_string(&job.config).expect("invariant: the configuration is serialisable"),
        offsets.to_vec(),
    ))
}
