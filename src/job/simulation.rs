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

/// The Poincaré points a section figure draws at least ("≥ 5000 where a
/// section figure is asked for"): a chaotic section of a few hundred
/// points is shapeless.
pub const SECTION_POINTS: u32 = 5000;

/// The points of a run's section figure: its recorded cycles' Poincaré
/// points, or where they are fewer than `wanted`, the run integrated again
/// from its start for its transient and `wanted` cycles (the same points
/// first, then more) for the figure alone; the record and the summary keep
/// the recorded cycles.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionPoints {
    pub points: Vec<(f64, f64)>,
    /// Distinct under the run's tolerance, in the trajectory's ranges.
    pub distinct: usize,
    /// "300 recorded cycles" or "300 recorded + 4700 more cycles run for
    /// this figure".
    pub what: String,
}

impl SectionPoints {
    pub fn of(
        config: &Config,
        precision: SimulationPrecision,
        trajectory: &Trajectory,
        wanted: u32,
    ) -> Result<SectionPoints, crate::integrate::Diverged> {
        let recorded = trajectory.poincare();
        let (points, what) = if recorded.len() >= wanted as usize {
            let what = format!("{} recorded cycles", recorded.len());
            (recorded, what)
        } else {
            let points = match precision {
                SimulationPrecision::F64 => section::<f64>(config, wanted)?,
                SimulationPrecision::F32 => section::<f32>(config, wanted)?,
            };
            let what = format!(
                "{} recorded + {} more cycles run for this figure",
                recorded.len(),
                points.len() - recorded.len().min(points.len())
            );
            (points, what)
        };
        let range = |values: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            hi - lo
        };
        let scale = (
            range(&mut trajectory.records.iter().map(|r| r.dte_um)),
            range(&mut trajectory.records.iter().map(|r| r.dte_rate_m_per_s)),
        );
        // The same rule as the run's class (relative to the set's own
        // extent), so the figure's count and the summary's agree.
        let distinct = crate::analysis::trajectory::attractor_distinct_points(
            &points,
            scale,
            config.run.poincare_tolerance,
        );
        Ok(SectionPoints {
            points,
            distinct,
            what,
        })
    }
}

/// The Poincaré points of `config` over `cycles` cycles after its
/// transient, as [`cpu::simulate`] records them (the same start and steps).
fn section<T: crate::model::Real>(
    config: &Config,
    cycles: u32,
) -> Result<Vec<(f64, f64)>, crate::integrate::Diverged> {
    use crate::analysis::Record;
    let params = crate::model::Params::<T>::new(config);
    let mut points = Vec::with_capacity(cycles as usize);
    crate::integrate::run(
        &params,
        crate::integrate::initial_state(&params),
        config.run.transient_cycles as u64,
        cycles as u64,
        None,
        |sample| {
            if sample.step == 0 {
                let r = Record::new(
                    sample.cycle,
                    sample.step,
                    sample.state,
                    sample.snapshot,
                    &params,
                );
                points.push((r.dte_um, r.dte_rate_m_per_s));
            }
        },
    )?;
    Ok(points)
}
