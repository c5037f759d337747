//! The simulation job: one configuration integrated on the CPU reference
//! (in f64, or in f32 to see the GPU's precision), its summary, its largest
//! Lyapunov exponent when asked, and its record. `gearsweep simulate` and the
//! Python package's `simulate()` both run through here, so both check the
//! run's resources before any work and write the same provenance.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::analysis::lyapunov::{largest_lyapunov_from, Lyapunov};
use crate::analysis::trajectory::{Summary, Trajectory};
use crate::backend::cpu;
use crate::integrate::Start;
use crate::model::Config;
use crate::output::recorder::Compression;
use crate::output::run_file::{now_utc, write_simulation, Provenance};
use crate::output::OutputError;
use crate::sweep::resources::{check_simulation_resources, Estimate};

use super::JobError;

/// The precision of the CPU integration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimulationPrecision {
    F64,
    F32,
}

impl SimulationPrecision {
    pub fn name(self) -> &'static str {
        match self {
            SimulationPrecision::F64 => "f64",
            SimulationPrecision::F32 => "f32",
        }
    }
}

/// What a front door asks of a simulation.
#[derive(Clone, Debug)]
pub struct SimulationSpec {
    /// The resolved configuration (file, then flags, validated).
    pub config: Config,
    pub precision: SimulationPrecision,
    /// The state to integrate from: the static equilibrium (what
    /// `gearsweep simulate` runs), a sweep member's offset from it, or a
    /// whole state ([x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m'], µm
    /// and µm per mesh period).
    pub start: Start,
    /// Estimate the largest Lyapunov exponent over the recorded cycles.
    pub lyapunov: bool,
    /// The record (written by [`Simulated::write`]).
    pub out: Option<PathBuf>,
    /// The command as its user typed it, for provenance.
    pub command_line: String,
    /// The record's chunk compression.
    pub compression: Compression,
    /// Memory and disk the estimate takes in place of this machine's
    /// (`--max-memory`, `--max-disk`; none: what the machine reports).
    pub limits: super::machine::Limits,
}

/// A simulation ready to run: its resources checked.
#[derive(Clone, Debug)]
pub struct SimulationJob {
    spec: SimulationSpec,
    pub estimate: Estimate,
}

/// A simulation integrated, before its record is written.
pub struct Simulated {
    pub config: Config,
    pub precision: SimulationPrecision,
    pub trajectory: Trajectory,
    pub summary: Summary,
    /// With [`SimulationSpec::lyapunov`]: None when the shadow left its bound.
    pub lyapunov: Option<Lyapunov>,
    /// Seconds the integration took (without the Lyapunov estimate).
    pub seconds: f64,
    pub out: Option<PathBuf>,
    start_time: String,
    command_line: String,
    compression: Compression,
    /// The provenance's Table 1 label (gearsweep::paper::table1), set by
    /// the caller; empty: not written.
    pub table1: String,
}

impl SimulationJob {
    /// Checks the memory the run holds and the disk its record takes before
    /// any work.
    pub fn prepare(spec: SimulationSpec) -> Result<SimulationJob, JobError> {
        let machine = super::machine::Limited::new(super::machine::ThisMachine, spec.limits);
        let estimate = check_simulation_resources(&spec.config, spec.out.as_deref(), &machine)?;
        Ok(SimulationJob { spec, estimate })
    }

    /// Integrates the configuration, summarises it and (if asked) estimates
    /// the largest Lyapunov exponent.
    pub fn integrate(self) -> Result<Simulated, crate::integrate::Diverged> {
        let spec = self.spec;
        let config = &spec.config;
        let start_time = now_utc();
        let clock = Instant::now();
        let trajectory = match spec.precision {
            SimulationPrecision::F64 => cpu::simulate_from::<f64>(config, &spec.start)?,
            SimulationPrecision::F32 => cpu::simulate_from::<f32>(config, &spec.start)?,
        };
        let seconds = clock.elapsed().as_secs_f64();
        let summary = trajectory.summary(config.run.poincare_tolerance);
        let lyapunov = spec
            .lyapunov
            .then(|| largest_lyapunov_from(config, config.run.recorded_cycles as u64, &spec.start))
            .flatten();
        Ok(Simulated {
            config: spec.config,
            precision: spec.precision,
            trajectory,
            summary,
            lyapunov,
            seconds,
            out: spec.out,
            start_time,
            command_line: spec.command_line,
            compression: spec.compression,
            table1: String::new(),
        })
    }
}

impl Simulated {
    /// The run's provenance, ending now.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            command_line: self.command_line.clone(),
            backend: "cpu".to_string(),
            adapter: "none (CPU reference)".to_string(),
            precision: self.precision.name().to_string(),
            start_time: self.start_time.clone(),
            end_time: now_utc(),
            table1: self.table1.clone(),
        }
    }

    /// Writes the record to the spec's `out` (nothing without one); returns
    /// its path and the provenance it carries.
    pub fn write(&self) -> Result<Option<(PathBuf, Provenance)>, OutputError> {
        let Some(path) = &self.out else {
            return Ok(None);
        };
        let provenance = self.provenance();
        let written = self.write_to(path, &provenance)?;
        Ok(Some((written, provenance)))
    }

    fn write_to(&self, path: &Path, provenance: &Provenance) -> Result<PathBuf, OutputError> {
        write_simulation(
            path,
            &self.config,
            &self.trajectory,
            &self.summary,
            self.lyapunov,
            provenance,
            self.compression,
        )
    }
}
