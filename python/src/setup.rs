//! What a Python call asks for, turned into library values the way
//! `gearsweep`'s flags are (src/cli.rs, src/commands/sweep.rs): the
//! configuration (a TOML file, or a dict given as JSON and read as the same
//! TOML), the cycle options, the models, the axes and the grid request, with
//! the CLI's error messages.

use std::path::Path;

use gearsweep::model::{Config, InvalidParameter, ModelError, Variant};
use gearsweep::sweep::study::{read_study, GridRequest, StudyTable};
use gearsweep::sweep::Axis;

/// An error of the input (the CLI's exit 2) or any other (exit 1), with the
/// CLI's message.
#[derive(Debug)]
pub enum Failure {
    Input(String),
    Other(String),
}

impl From<InvalidParameter> for Failure {
    fn from(error: InvalidParameter) -> Failure {
        Failure::Input(error.to_string())
    }
}

impl From<ModelError> for Failure {
    fn from(error: ModelError) -> Failure {
        Failure::Input(error.to_string())
    }
}

/// The records' chunk compression from `GEARSWEEP_MCAP_COMPRESSION` (the
/// package is an edge that reads the environment; the library is not).
pub fn compression() -> Result<gearsweep::output::recorder::Compression, Failure> {
    Ok(gearsweep::output::recorder::Compression::from_vars(
        |name| std::env::var(name).ok(),
    )?)
}

/// Where the configuration comes from.
pub enum ConfigSource {
    Defaults,
    /// A TOML file, as `--config FILE`.
    File(String),
    /// A dict (as JSON text), read as the TOML it stands for.
    Dict(String),
}

/// The configuration and its `[sweep]` table, with `--config`'s messages.
pub fn load_study(source: &ConfigSource) -> Result<(Config, StudyTable), Failure> {
    let (text, name) = match source {
        ConfigSource::Defaults => return Ok((Config::default(), StudyTable::default())),
        ConfigSource::File(path) => {
            let text = gearsweep::output::reader::read_text(Path::new(path))
                .map_err(|e| Failure::Input(format!("cannot read --config: {e}")))?;
            (text, path.clone())
        }
        ConfigSource::Dict(json) => {
            let value: toml::Value = serde_json::from_str(json).map_err(|e| {
                Failure::Input(format!(
                    "invalid config dict: {e} (values must be numbers, strings, booleans, lists or dicts; no None)"
                ))
            })?;
            let text = toml::to_string(&value)
                .map_err(|e| Failure::Input(format!("invalid config dict: {e}")))?;
            (text, "dict".to_string())
        }
    };
    read_study(&text).map_err(|e| {
        let message = gearsweep::model::shortened(&e.message().replace('\n', " "));
        let location = e
            .span()
            .filter(|_| matches!(source, ConfigSource::File(_)))
            .map(|span| {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                format!(" (line {line})")
            })
            .unwrap_or_default();
        Failure::Input(format!("invalid --config {name}{location}: {message}"))
    })
}

/// `--cycles`, `--transient`, `--steps-per-cycle` over the configuration.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunFlags {
    pub cycles: Option<u32>,
    pub transient: Option<u32>,
    pub steps_per_cycle: Option<u32>,
}

impl RunFlags {
    /// The flags over `config`, then validation (as `finish_run_flags`).
    pub fn apply(&self, config: &mut Config) -> Result<(), Failure> {
        if let Some(cycles) = self.cycles {
            config.run.recorded_cycles = cycles;
        }
        if let Some(transient) = self.transient {
            config.run.transient_cycles = transient;
        }
        if let Some(steps) = self.steps_per_cycle {
            config.run.steps_per_cycle = steps;
        }
        config.validate()?;
        Ok(())
    }
}

/// `--model` names: traditional, compared, improved, or all.
pub fn models(names: &[String]) -> Result<Vec<Variant>, Failure> {
    let mut out = Vec::new();
    for name in names {
        match name.as_str() {
            "all" => out.extend([Variant::Traditional, Variant::Compared, Variant::Improved]),
            _ => out.push(Variant::from_name(name).ok_or_else(|| {
                InvalidParameter::new("--model", name, "traditional, compared, improved or all")
            })?),
        }
    }
    if out.is_empty() {
        return Err(
            InvalidParameter::new("--model", "", "traditional, compared, improved or all").into(),
        );
    }
    for (i, m) in out.iter().enumerate() {
        if out[..i].contains(m) {
            return Err(InvalidParameter::refused(
                "--model",
                m.name(),
                "this model is given twice",
            )
            .into());
        }
    }
    Ok(out)
}

/// The grid options of `sweep()`.
pub struct GridOptions {
    /// (key, values as typed) in order; the key as `gearsweep config` prints it.
    pub axes: Vec<(String, String)>,
    pub initial: Option<u64>,
    pub initial_seed: Option<u32>,
    pub initial_grid: Option<String>,
    pub initial_over: Option<String>,
    pub continuation: Option<String>,
    pub continuation_axis: Option<String>,
    /// `points=`: each listed point's position on every axis (the axes
    /// then hold each key's values), or None for the product of the axes.
    pub points: Option<Vec<Vec<usize>>>,
}

/// The grid request of the `[sweep]` table with the options over it
/// (`GridRequest::overlaid`, as the CLI's flags are).
pub fn grid_request(
    models: Vec<Variant>,
    study: &StudyTable,
    options: &GridOptions,
) -> Result<GridRequest, Failure> {
    let axes = options
        .axes
        .iter()
        .map(|(key, text)| Axis::parse_assignment(&format!("{key}={text}")))
        .collect::<Result<Vec<_>, _>>()?;
    let over = GridRequest {
        models: Vec::new(),
        axes,
        initial: options.initial,
        initial_seed: options.initial_seed,
        initial_grid: options.initial_grid.clone(),
        initial_over: options.initial_over.clone(),
        continuation: options.continuation.clone(),
        continuation_axis: options.continuation_axis.clone(),
    };
    Ok(GridRequest::of_table(models, study)?.overlaid(over)?)
}
