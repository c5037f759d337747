//! `modes` and `orbits` for the Python package: the library's reports
//! (`analysis::modes::report`, `sweep::orbits::run`) as JSON, which
//! `gearsweep/__init__.py` turns into dicts and numpy arrays.

use pyo3::prelude::*;

use gearsweep::analysis::modes::report;
use gearsweep::model::InvalidParameter;
use gearsweep::sweep::orbits::{
    self, Afterwards, ContinuationOptions, OrbitError, ShootingOptions,
};

use crate::run::with_backend;
use crate::setup::{self, Failure};
use crate::{raise, source};

/// The linear modes of each model in each contact state and the resonance
/// speeds in `speed_range` (rpm) of the mesh-frequency `orders`, as JSON.
#[pyfunction]
#[pyo3(signature = (config_json=None, config_path=None, models=vec!["traditional".to_string(), "compared".to_string(), "improved".to_string()],
    orders=vec![0.5, 1.0, 2.0, 3.0], speed_range=(2000.0, 15000.0)))]
pub fn modes_json(
    config_json: Option<String>,
    config_path: Option<String>,
    models: Vec<String>,
    orders: Vec<f64>,
    speed_range: (f64, f64),
) -> PyResult<String> {
    let (config, _) = setup::load_study(&source(config_json, config_path)).map_err(raise)?;
    config.validate().map_err(|e| raise(e.into()))?;
    let models = setup::models(&models).map_err(raise)?;
    if orders.is_empty() || orders.iter().any(|k| !(k.is_finite() && *k > 0.0)) {
        return Err(raise(
            InvalidParameter::new(
                "orders",
                format!("{orders:?}"),
                "a list of positive numbers",
            )
            .into(),
        ));
    }
    let (low, high) = speed_range;
    if !(low.is_finite() && high.is_finite() && low > 0.0 && low < high) {
        return Err(raise(
            InvalidParameter::new(
                "speed_range",
                format!("({low}, {high})"),
                "(low, high) rpm with 0 < low < high",
            )
            .into(),
        ));
    }
    let found = report(&config, &models, &orders, speed_range);
    Ok(serde_json::to_string(&found).expect("invariant: the report serialises"))
}

/// Periodic orbits shot from the attractor at each of `speeds` for each
/// model, their Floquet multipliers, and with `locate` (rpm) the changes of
/// stability, as JSON.
#[pyfunction]
#[pyo3(signature = (config_json=None, config_path=None, models=vec!["improved".to_string()], speeds=Vec::new(),
    periods=vec![1], tolerance=1.0e-8, perturbation=1.0e-5, iterations=30, locate=None, transient=None,
    steps_per_cycle=None, backend="cpu".to_string(), continue_range=None, step=10.0, max_points=400,
    switch=false))]
#[allow(clippy::too_many_arguments)]
pub fn orbits_json(
    py: Python<'_>,
    config_json: Option<String>,
    config_path: Option<String>,
    models: Vec<String>,
    speeds: Vec<f64>,
    periods: Vec<u32>,
    tolerance: f64,
    perturbation: f64,
    iterations: u32,
    locate: Option<f64>,
    transient: Option<u32>,
    steps_per_cycle: Option<u32>,
    backend: String,
    continue_range: Option<(f64, f64)>,
    step: f64,
    max_points: u32,
    switch: bool,
) -> PyResult<String> {
    let (mut base, _) = setup::load_study(&source(config_json, config_path)).map_err(raise)?;
    if let Some(n) = transient {
        base.run.transient_cycles = n;
    }
    if let Some(n) = steps_per_cycle {
        base.run.steps_per_cycle = n;
    }
    let speeds = if speeds.is_empty() {
        vec![base.run.speed_rpm]
    } else {
        speeds
    };
    let mut configs = Vec::new();
    for model in setup::models(&models).map_err(raise)? {
        for &speed in &speeds {
            let mut c = base.clone();
            c.run.model = model;
            c.run.speed_rpm = speed;
            c.validate().map_err(|e| raise(e.into()))?;
            configs.push(c);
        }
    }
    let options = ShootingOptions {
        periods,
        tolerance_um: tolerance,
        max_iterations: iterations,
        perturbation_um: perturbation,
    };
    let then = Afterwards {
        locate_to: locate,
        continuation: continue_range.map(|range_rpm| ContinuationOptions {
            range_rpm,
            step_rpm: step,
            min_step_rpm: step / 2000.0,
            max_step_rpm: 5.0 * step,
            max_points,
            tolerance_um: tolerance,
            perturbation_um: perturbation,
            ..ContinuationOptions::default()
        }),
        switch_at_doubling: switch,
        ..Afterwards::default()
    };
    let ran = py.detach(|| {
        with_backend(&backend, |b, _| {
            orbits::run(b, &configs, &options, &then, &|_| {}).map_err(|e| match e {
                OrbitError::Invalid(e) => Failure::from(e),
                other => Failure::Other(other.to_string()),
            })
        })
    });
    let report = ran.and_then(|r| r).map_err(raise)?;
    Ok(serde_json::to_string(&report).expect("invariant: the report serialises"))
}
