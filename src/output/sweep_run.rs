//! The file side of a sweep run (docs/ARCHITECTURE.md): the MCAP record as a
//! [`Sink`] of the library pipeline ([`RecordSink`]), the points of the
//! one-axis plots ([`PlotPoints`]), the end of a record (the run's warnings,
//! the check, the maps, provenance) and the members a resumed file still lacks.

use std::path::Path;

use super::foxglove::LogLevel;
use super::plot::SweepPoint;
use super::run_file::Provenance;
use super::sweep_file::{
    read_sweep_parts, summary_map_row, Part, Status, SweepIdentity, SweepRecorder,
};
use super::OutputError;
use crate::backend::reference_check::Checked;
use crate::sweep::check::Tolerances;
use crate::sweep::maps::{MapCollector, MetricMap};
use crate::sweep::{Analysed, RunPlan, Selection, Sink, Sweep, SweepError, Tally};

/// Diverged members logged one by one at most; the rest are counted.
pub const MAX_LOGGED_MEMBERS: usize = 100;

/// The MCAP record of a sweep as a pipeline sink: every member's messages,
/// a `/log` warning per diverged member (the first [`MAX_LOGGED_MEMBERS`])
/// and per backend notice.
pub struct RecordSink {
    pub recorder: SweepRecorder,
    plan: RunPlan,
    diverged: usize,
}

impl RecordSink {
    /// Creates the file of `sweep` at `path` (written as `path.partial` until
    /// it is finished).
    pub fn create(path: &Path, sweep: &Sweep) -> Result<RecordSink, OutputError> {
        Ok(RecordSink {
            recorder: SweepRecorder::create(
                path,
                &sweep.base,
                sweep.time_axis(),
                sweep.grid.axes.len(),
            )?,
            plan: sweep.plan,
            diverged: 0,
        })
    }

    /// A `/log` line at 0 s.
    pub fn log(&mut self, level: LogLevel, message: String) -> Result<(), OutputError> {
        self.recorder.log(level, 0, message)
    }

    /// Copies the members of the resumed file `path` (maps are recomputed),
    /// adding their map values to `maps`. Returns the members copied.
    pub fn copy_from(
        &mut self,
        path: &Path,
        maps: Option<&mut MapCollector>,
    ) -> Result<u64, OutputError> {
        let mut maps = maps;
        self.recorder.copy_from(path, |summary| {
            if let Some(maps) = maps.as_mut() {
                maps.add_row(summary.index, summary_map_row(summary));
            }
        })
    }

    /// The run's closing warnings: how many members diverged beyond those
    /// logged one by one, and whose Lyapunov shadow failed.
    pub fn log_tally(&mut self, tally: &Tally) -> Result<(), OutputError> {
        if tally.diverged.len() > MAX_LOGGED_MEMBERS {
            self.log(
                LogLevel::Warning,
                format!(
                    "{} members diverged in all (the first {MAX_LOGGED_MEMBERS} are logged one by one)",
                    tally.diverged.len()
                ),
            )?;
        }
        if tally.shadow_failed > 0 {
            self.log(
                LogLevel::Warning,
                format!(
                    "the Lyapunov shadow left the physical bound for {} member(s): no LLE for them",
                    tally.shadow_failed
                ),
            )?;
        }
        Ok(())
    }

    /// The attractors of every parameter point and the basin images.
    pub fn write_attractors(
        &mut self,
        grid: &crate::sweep::Grid,
        points: &[crate::sweep::attractors::PointAttractors],
    ) -> Result<(), OutputError> {
        self.recorder.write_attractors(grid, points)
    }

    /// `/sweep/check` per checked member, and an error line per failure.
    pub fn write_checks(
        &mut self,
        checks: &[Checked],
        tol: &Tolerances,
    ) -> Result<(), OutputError> {
        for Checked {
            reference, check, ..
        } in checks
        {
            self.recorder.write_check(&reference.spec, check, tol)?;
            if !check.passed {
                let t = self.recorder.log_time(&reference.spec);
                self.recorder.log(
                    LogLevel::Error,
                    t,
                    format!(
                        "check failed: member {} differs from the CPU f64 reference beyond the tolerances",
                        reference.spec.index
                    ),
                )?;
            }
        }
        Ok(())
    }

    /// Writes the maps, provenance and the `sweep` metadata, and moves the
    /// file into place.
    pub fn finish(
        mut self,
        maps: &[MetricMap],
        provenance: &Provenance,
        identity: &SweepIdentity,
        part: Part,
        status: Status,
    ) -> Result<(), OutputError> {
        for map in maps {
            if let Err(error) = self.recorder.write_map(map) {
                self.recorder.abandon();
                return Err(error);
            }
        }
        self.recorder.finish(provenance, identity, part, status)?;
        Ok(())
    }
}

impl Sink for RecordSink {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for Analysed { record, analysis } in members {
            let spec = record.spec;
            self.recorder.write_member(record, analysis, &self.plan)?;
            if record.diverged() {
                self.diverged += 1;
                if self.diverged <= MAX_LOGGED_MEMBERS {
                    let t = self.recorder.log_time(&spec);
                    self.recorder
                        .log(
                            LogLevel::Warning,
                            t,
                            format!(
                                "member {} ({} model, {} rpm, Ra {} µm, D {}) diverged in mesh cycle {}",
                                spec.index,
                                spec.model.name(),
                                spec.speed_rpm,
                                spec.ra_um,
                                spec.dim,
                                record.diverged_cycle.unwrap_or(0)
                            ),
                        )
                        ?;
                }
            }
        }
        Ok(())
    }

    fn notice(&mut self, text: &str) -> Result<(), SweepError> {
        Ok(self.log(LogLevel::Warning, text.to_string())?)
    }
}

/// The points of the plots along one axis (bifurcation diagrams, shares,
/// LDMF, LLE, waterfall), collected as a pipeline sink.
pub struct PlotPoints {
    axis: crate::sweep::SweepAxis,
    plan: RunPlan,
    pub points: Vec<SweepPoint>,
}

impl PlotPoints {
    pub fn new(axis: crate::sweep::SweepAxis, plan: RunPlan) -> PlotPoints {
        PlotPoints {
            axis,
            plan,
            points: Vec::new(),
        }
    }
}

impl Sink for PlotPoints {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for Analysed { record, analysis } in members {
            let x = self.axis.value(&record.spec);
            self.points
                .push(SweepPoint::new(record, analysis, x, &self.plan));
        }
        Ok(())
    }
}

/// Why a file cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    #[error("{0:#}")]
    Unreadable(#[from] OutputError),
    /// The file holds another sweep; the phrases name what differs.
    #[error("it holds another sweep (it differs in {}); resume with the configuration, axes and flags it was started with", .0.join(", "))]
    Different(Vec<String>),
}

/// The members of `part` of `sweep` that the file `path` lacks; refuses a
/// file of another sweep or another part.
pub fn resume_selection(path: &Path, sweep: &Sweep, part: Part) -> Result<Selection, ResumeError> {
    let parts = read_sweep_parts(path)?;
    let identity = SweepIdentity::new(&sweep.grid, &sweep.base, &sweep.plan);
    let mut differences = parts.identity.differences(&identity);
    if parts.part != part {
        differences.push("--shard".to_string());
    }
    if !differences.is_empty() {
        return Err(ResumeError::Different(differences));
    }
    let range = match part {
        Part::All => 0..sweep.grid.len(),
        Part::Shard(k, n) => crate::sweep::shard_range(sweep.grid.len(), k, n),
    };
    Ok(Selection::Indices(
        range.filter(|i| !parts.members.contains(i)).collect(),
    ))
}
