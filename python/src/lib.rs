//! `gearsweep._native`: the Rust side of the Python package. Each function
//! turns its arguments into library values as the CLI's flags are turned
//! (src/cli.rs), runs the library without the GIL, and returns plain
//! columns (see [`columns`]) that `gearsweep/__init__.py` wraps in numpy
//! arrays. Errors carry the CLI's messages: `InvalidParameterError` where
//! the CLI exits 2, `GearsweepError` where it exits 1.

mod analyses;
mod colours;
mod columns;
mod member;
mod read;
mod run;
mod setup;

use pyo3::create_exception;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use gearsweep::analysis::{Summary, Trajectory};
use gearsweep::job::simulation::{SimulationJob, SimulationPrecision, SimulationSpec};
use gearsweep::model::{Config, InvalidParameter, Variant};
use gearsweep::output::schema::{CheckResult, GearState, RunSummary};
use gearsweep::sweep::{Grid, SweepOptions};

use columns::{member_table, Column, Table};
use setup::{ConfigSource, Failure, GridOptions, RunFlags};

create_exception!(_native, GearsweepError, pyo3::exceptions::PyException);
create_exception!(_native, InvalidParameterError, GearsweepError);

fn raise(failure: Failure) -> PyErr {
    match failure {
        Failure::Input(message) => InvalidParameterError::new_err(message),
        Failure::Other(message) => GearsweepError::new_err(message),
    }
}

fn source(config_json: Option<String>, config_path: Option<String>) -> ConfigSource {
    match (config_json, config_path) {
        (Some(json), _) => ConfigSource::Dict(json),
        (None, Some(path)) => ConfigSource::File(path),
        (None, None) => ConfigSource::Defaults,
    }
}

/// The default configuration as JSON (what `gearsweep config` prints, as TOML).
#[pyfunction]
fn config_defaults() -> String {
    serde_json::to_string(&Config::default()).expect("invariant: the configuration is serialisable")
}

/// Every key a sweep can vary (`section.key`, the label with its unit, the
/// unit alone), as `gearsweep config` prints them, then `surface.ra_um` and
/// `surface.dim` (both gears).
#[pyfunction]
fn axis_keys() -> Vec<(&'static str, &'static str, &'static str)> {
    use gearsweep::sweep::keys::{DIM, KEYS, RA};
    KEYS.iter()
        .chain([&RA, &DIM])
        .map(|k| (k.name, k.label, k.unit))
        .collect()
}

/// The resolved, validated configuration of a dict or file, as JSON.
#[pyfunction]
#[pyo3(signature = (config_json=None, config_path=None))]
fn resolve_config(config_json: Option<String>, config_path: Option<String>) -> PyResult<String> {
    let (config, _) = setup::load_study(&source(config_json, config_path)).map_err(raise)?;
    config.validate().map_err(|e| raise(e.into()))?;
    Ok(serde_json::to_string(&config).expect("invariant: the configuration is serialisable"))
}

/// A trajectory's records as `/gear/state` messages (as `run_file::fill`).
pub fn gear_states(trajectory: &Trajectory) -> Vec<GearState> {
    trajectory
        .records
        .iter()
        .map(gearsweep::output::run_file::gear_state)
        .collect()
}

/// `/gear/state` messages as columns named after their fields.
pub fn state_table(states: &[GearState]) -> Table {
    let mut t = Table::default();
    let f = |get: fn(&GearState) -> f64| Column::f64(states.iter().map(get).collect());
    t.push(
        "cycle",
        Column::U64(states.iter().map(|s| s.cycle).collect()),
    );
    t.push(
        "step",
        Column::U64(states.iter().map(|s| s.step as u64).collect()),
    );
    t.push("time_s", f(|s| s.time_s));
    t.push("x1_um", f(|s| s.x1_um));
    t.push("y1_um", f(|s| s.y1_um));
    t.push("x2_um", f(|s| s.x2_um));
    t.push("y2_um", f(|s| s.y2_um));
    t.push("u1_um", f(|s| s.u1_um));
    t.push("u2_um", f(|s| s.u2_um));
    t.push("x1_rate_m_per_s", f(|s| s.x1_rate_m_per_s));
    t.push("y1_rate_m_per_s", f(|s| s.y1_rate_m_per_s));
    t.push("x2_rate_m_per_s", f(|s| s.x2_rate_m_per_s));
    t.push("y2_rate_m_per_s", f(|s| s.y2_rate_m_per_s));
    t.push("u1_rate_m_per_s", f(|s| s.u1_rate_m_per_s));
    t.push("u2_rate_m_per_s", f(|s| s.u2_rate_m_per_s));
    t.push("dte_um", f(|s| s.dte_um));
    t.push("dte_rate_m_per_s", f(|s| s.dte_rate_m_per_s));
    t.push("alpha_deg", f(|s| s.alpha_deg));
    t.push("beta_deg", f(|s| s.beta_deg));
    t.push("centre_distance_um", f(|s| s.centre_distance_um));
    t.push("backlash_half_um", f(|s| s.backlash_half_um));
    t.push("mesh_force_n", f(|s| s.mesh_force_n));
    t.push("friction_force_n", f(|s| s.friction_force_n));
    t.push(
        "mesh_state",
        Column::I64(states.iter().map(|s| s.mesh_state as i64).collect()),
    );
    t
}

/// The `/run/summary` message's fields as a dict.
pub fn summary_dict<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("model", &s.model)?;
    d.set_item("speed_rpm", s.speed_rpm)?;
    d.set_item("ra_1_um", s.ra_1_um)?;
    d.set_item("ra_2_um", s.ra_2_um)?;
    d.set_item("dim_1", s.dim_1)?;
    d.set_item("dim_2", s.dim_2)?;
    d.set_item("samples", s.samples)?;
    d.set_item("dte_pp_um", s.dte_pp_um)?;
    d.set_item("alpha_pp_deg", s.alpha_pp_deg)?;
    d.set_item("surface_share", s.surface_share)?;
    d.set_item("separation_share", s.separation_share)?;
    d.set_item("back_share", s.back_share)?;
    d.set_item("ldmf", s.ldmf)?;
    d.set_item("poincare_distinct", s.poincare_distinct)?;
    d.set_item("precision", &s.precision)?;
    d.set_item("lyapunov_computed", s.lyapunov_computed)?;
    d.set_item("lyapunov_per_cycle", s.lyapunov_per_cycle)?;
    d.set_item("lyapunov_per_second", s.lyapunov_per_second)?;
    d.set_item("lyapunov_error_per_cycle", s.lyapunov_error_per_cycle)?;
    d.set_item("lyapunov_error_per_second", s.lyapunov_error_per_second)?;
    d.set_item("lyapunov_blocks", s.lyapunov_blocks)?;
    d.set_item("common_x_max_um", s.common_x_max_um)?;
    d.set_item("common_y_max_um", s.common_y_max_um)?;
    Ok(d)
}

/// One simulate run for Python: states, summary, spectrum, configuration.
pub fn simulation_dict<'py>(
    py: Python<'py>,
    states: &[GearState],
    summary: &RunSummary,
    spectrum: (Vec<f64>, Vec<f64>),
    config_toml: Option<String>,
    provenance: Option<std::collections::BTreeMap<String, String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", "simulate")?;
    d.set_item("states", state_table(states).to_py(py)?)?;
    d.set_item("summary", summary_dict(py, summary)?)?;
    let mut s = Table::default();
    s.push("frequency_order", Column::f64(spectrum.0));
    s.push("amplitude_um", Column::f64(spectrum.1));
    d.set_item("spectrum", s.to_py(py)?)?;
    d.set_item("config_json", config_toml.map(|t| toml_to_json(&t)))?;
    d.set_item("provenance", provenance)?;
    Ok(d)
}

fn toml_to_json(text: &str) -> Option<String> {
    Config::from_toml(text)
        .ok()
        .and_then(|c| serde_json::to_string(&c).ok())
}

/// `gearsweep simulate` with the flags as keywords; returns the states,
/// the summary and the spectrum.
#[pyfunction]
#[pyo3(signature = (config_json=None, config_path=None, model=None, speed=None, ra=None, dim=None,
    cycles=None, transient=None, steps_per_cycle=None, precision="f64", lyapunov=false, out=None,
    command_line=String::new(), initial_state=None, start_offsets=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    config_json: Option<String>,
    config_path: Option<String>,
    model: Option<String>,
    speed: Option<f64>,
    ra: Option<f64>,
    dim: Option<f64>,
    cycles: Option<u32>,
    transient: Option<u32>,
    steps_per_cycle: Option<u32>,
    precision: &str,
    lyapunov: bool,
    out: Option<String>,
    command_line: String,
    initial_state: Option<Vec<f64>>,
    start_offsets: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let start = member::start_of(initial_state, start_offsets).map_err(raise)?;
    let (mut config, _) = setup::load_study(&source(config_json, config_path)).map_err(raise)?;
    if let Some(model) = model {
        config.run.model = Variant::from_name(&model).ok_or_else(|| {
            raise(
                InvalidParameter::new("--model", &model, "traditional, compared or improved")
                    .into(),
            )
        })?;
    }
    if let Some(speed) = speed {
        config.run.speed_rpm = speed;
    }
    if let Some(ra) = ra {
        config.surface.ra_1_um = ra;
        config.surface.ra_2_um = ra;
    }
    if let Some(dim) = dim {
        config.surface.dim_1 = dim;
        config.surface.dim_2 = dim;
    }
    RunFlags {
        cycles,
        transient,
        steps_per_cycle,
    }
    .apply(&mut config)
    .map_err(raise)?;
    let precision = match precision {
        "f64" => SimulationPrecision::F64,
        "f32" => SimulationPrecision::F32,
        _ => {
            return Err(raise(
                InvalidParameter::new("--precision", precision, "f64 or f32").into(),
            ))
        }
    };
    // As `gearsweep simulate`: the resources checked before any work.
    let start_state = member::start_state(&config, &start);
    let job = SimulationJob::prepare(SimulationSpec {
        config,
        precision,
        start,
        lyapunov,
        out: out.map(std::path::PathBuf::from),
        command_line,
        compression: setup::compression().map_err(raise)?,
        limits: Default::default(),
    })
    .map_err(|e| match e.is_input() {
        true => raise(setup::Failure::Input(e.to_string())),
        false => GearsweepError::new_err(e.to_string()),
    })?;
    let mut run = py
        .detach(|| job.integrate())
        .map_err(|e| GearsweepError::new_err(e.to_string()))?;
    // As `gearsweep simulate`: the Table 1 label in the provenance.
    run.table1 = gearsweep::paper::table1::provenance_label(&run.config);
    let (config, trajectory, lle) = (&run.config, &run.trajectory, run.lyapunov);
    let precision = run.precision.name();
    let summary: &Summary = &run.summary;
    let run_summary = gearsweep::output::run_file::run_summary(config, summary, precision, lle);
    // The written file's provenance, or without `out=` the run's own (it
    // was None: `Simulation.provenance` said nothing of how the run was made).
    let provenance = run
        .write()
        .map_err(|e| GearsweepError::new_err(e.to_string()))?
        .map(|(_, p)| p.entries())
        .unwrap_or_else(|| run.provenance().entries());
    let spectrum = summary.spectrum.iter().copied().unzip();
    let d = simulation_dict(
        py,
        &gear_states(trajectory),
        &run_summary,
        spectrum,
        Some(config.to_toml()),
        Some(provenance),
    )?;
    d.set_item("start_state", start_state)?;
    Ok(d)
}

/// The grid's models, axes, branches and starts, for shaping the arrays.
pub fn grid_dict<'py>(py: Python<'py>, grid: &Grid) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "models",
        grid.models.iter().map(|m| m.name()).collect::<Vec<_>>(),
    )?;
    let axes = PyList::empty(py);
    for axis in &grid.axes {
        let a = PyDict::new(py);
        a.set_item("key", axis.key.name)?;
        a.set_item("label", axis.key.label)?;
        a.set_item("unit", axis.key.unit)?;
        a.set_item("values", axis.values.clone())?;
        a.set_item("words", axis.words.clone())?;
        axes.append(a)?;
    }
    d.set_item("axes", axes)?;
    let branches: Vec<&str> = (0..grid.branches.len() as u32)
        .filter_map(|b| grid.branches.direction(b).map(|d| d.name()))
        .collect();
    d.set_item("branches", branches)?;
    d.set_item(
        "continuation_axis",
        grid.branches.slot().map(|s| grid.axes[s].key.name),
    )?;
    d.set_item("starts", grid.starts.len())?;
    d.set_item("starts_description", grid.starts.describe())?;
    if let gearsweep::sweep::Starts::Regular {
        first,
        second,
        over,
    } = &grid.starts
    {
        // The grid's first and second sides (r and r′ by default).
        d.set_item("start_r_um", first.clone())?;
        d.set_item("start_rate", second.clone())?;
        d.set_item("start_grid_over", over.map(|c| c.name()).to_vec())?;
        // The CLI's basin-figure axis labels of the two coordinates.
        d.set_item("start_grid_labels", over.map(|c| c.label()).to_vec())?;
    }
    d.set_item("members", grid.len())?;
    // What `SweepResult.simulate(i)` rebuilds the member from.
    d.set_item("description", grid.describe())?;
    d.set_item("points", grid.listed.clone())?;
    Ok(d)
}

/// `/sweep/check` messages as dicts.
pub fn check_list<'py>(py: Python<'py>, checks: &[CheckResult]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for c in checks {
        let d = PyDict::new(py);
        d.set_item("index", c.index)?;
        d.set_item("model", &c.model)?;
        d.set_item("speed_rpm", c.speed_rpm)?;
        d.set_item("ra_um", c.ra_um)?;
        d.set_item("dim", c.dim)?;
        d.set_item("periodic", c.periodic)?;
        d.set_item("sensitive", c.sensitive)?;
        d.set_item("reference_distinct", c.reference_distinct)?;
        d.set_item("poincare_error", c.poincare_error)?;
        d.set_item("share_error", c.share_error)?;
        d.set_item("ldmf_error", c.ldmf_error)?;
        d.set_item("spread_error", c.spread_error)?;
        d.set_item("passed", c.passed)?;
        d.set_item("tolerances", &c.tolerances)?;
        list.append(d)?;
    }
    Ok(list)
}

/// The sweep's parts as the dict `gearsweep/__init__.py` reads.
#[allow(clippy::too_many_arguments)]
pub fn sweep_dict<'py>(
    py: Python<'py>,
    grid: &Grid,
    rows: &[columns::MemberRow],
    attractors: &[gearsweep::output::schema::PointAttractorSet],
    checks: &[CheckResult],
    order_step: f64,
    config_toml: Option<String>,
    provenance: std::collections::BTreeMap<String, String>,
    notices: Vec<String>,
    status: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", "sweep")?;
    d.set_item("grid", grid_dict(py, grid)?)?;
    d.set_item("members", member_table(rows).to_py(py)?)?;
    d.set_item("attractors", columns::attractor_list(py, attractors)?)?;
    d.set_item("checks", check_list(py, checks)?)?;
    d.set_item("order_step", order_step)?;
    d.set_item("config_json", config_toml.and_then(|t| toml_to_json(&t)))?;
    d.set_item("provenance", provenance)?;
    d.set_item("notices", notices)?;
    d.set_item("status", status)?;
    Ok(d)
}

/// `gearsweep sweep` with the flags as keywords.
#[pyfunction]
#[pyo3(signature = (config_json=None, config_path=None, models=vec!["improved".to_string()],
    axes=Vec::new(), initial=None, initial_seed=None, initial_grid=None, initial_over=None, continuation=None,
    continuation_axis=None, backend="auto".to_string(), check=8, out=None, poincare=100,
    lyapunov=false, spectrum=false, cycles=None, transient=None, steps_per_cycle=None, chunk=None,
    dispatch_cycles=100, progress=None, command_line=String::new(), points=None,
    precision="auto".to_string()))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    config_json: Option<String>,
    config_path: Option<String>,
    models: Vec<String>,
    axes: Vec<(String, String)>,
    initial: Option<u64>,
    initial_seed: Option<u32>,
    initial_grid: Option<String>,
    initial_over: Option<String>,
    continuation: Option<String>,
    continuation_axis: Option<String>,
    backend: String,
    check: usize,
    out: Option<String>,
    poincare: u32,
    lyapunov: bool,
    spectrum: bool,
    cycles: Option<u32>,
    transient: Option<u32>,
    steps_per_cycle: Option<u32>,
    chunk: Option<usize>,
    dispatch_cycles: u32,
    progress: Option<Py<PyAny>>,
    command_line: String,
    points: Option<Vec<Vec<usize>>>,
    precision: String,
) -> PyResult<Bound<'py, PyDict>> {
    let request = run::SweepRequest {
        config: source(config_json, config_path),
        models,
        grid: GridOptions {
            axes,
            initial,
            initial_seed,
            initial_grid,
            initial_over,
            continuation,
            continuation_axis,
            points,
        },
        backend,
        precision,
        check,
        out,
        options: SweepOptions {
            poincare_k: poincare,
            dispatch_cycles,
            lyapunov,
            spectrum,
            chunk_limit: chunk,
        },
        run: RunFlags {
            cycles,
            transient,
            steps_per_cycle,
        },
        command_line: command_line.clone(),
    };
    let result = match run::sweep(py, request, progress) {
        Ok(result) => result,
        Err(run::Stopped::Failed(failure)) => return Err(raise(failure)),
        Err(run::Stopped::Interrupted(message, error)) => {
            if error.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
                return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(message));
            }
            return Err(error);
        }
    };
    let provenance = result.provenance.entries();
    let d = sweep_dict(
        py,
        &result.grid,
        &result.rows,
        &result.attractors,
        &result.checks,
        result.order_step,
        None,
        provenance,
        result.notices.clone(),
        "complete",
    )?;
    // The base configuration (a file read back carries it as its attachment).
    d.set_item("config_json", result.config_json.clone())?;
    d.set_item("out", result.out.as_ref().map(|p| p.display().to_string()))?;
    Ok(d)
}

/// Opens a gearsweep MCAP file (simulate or sweep) through the verified
/// reader.
#[pyfunction(name = "read")]
fn read_path<'py>(py: Python<'py>, path: String) -> PyResult<Bound<'py, PyAny>> {
    read::read(py, &path)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("GearsweepError", m.py().get_type::<GearsweepError>())?;
    m.add(
        "InvalidParameterError",
        m.py().get_type::<InvalidParameterError>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SOFTWARE_NOTICE", run::SOFTWARE_NOTICE)?;
    m.add_function(wrap_pyfunction!(config_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_config, m)?)?;
    m.add_function(wrap_pyfunction!(axis_keys, m)?)?;
    m.add_function(wrap_pyfunction!(member::member_job, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(read_path, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::modes_json, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::orbits_json, m)?)?;
    m.add_function(wrap_pyfunction!(colours::class_colours, m)?)?;
    m.add_function(wrap_pyfunction!(colours::class_legend_of, m)?)?;
    m.add_function(wrap_pyfunction!(colours::attractor_colours, m)?)?;
    m.add_function(wrap_pyfunction!(colours::fixed_colours, m)?)?;
    m.add_function(wrap_pyfunction!(colours::branch_colours, m)?)?;
    Ok(())
}
