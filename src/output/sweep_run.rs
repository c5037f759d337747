//! The file side of a sweep run (docs/ARCHITECTURE.md): the MCAP record as a
//! [`Sink`] of the library pipeline ([`RecordSink`]), the points of the
//! one-axis plots ([`PlotPoints`]), the end of a record (the run's warnings,
//! the check, the maps, provenance) and the members a resumed file still lacks.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::foxglove::LogLevel;
use super::reader::read_bounded;
use super::recorder::{partial_path, Compression};
use super::run_file::Provenance;
use super::schema::MemberSummary;
use super::sweep_file::{
    read_sweep_parts, recovered_parts_of, Part, Status, SweepIdentity, SweepParts, SweepRecorder,
};
use super::sweep_plot::SweepPoint;
use super::OutputError;
use crate::analysis::classify::ResponseClass;
use crate::backend::reference_check::Checked;
use crate::sweep::check::Tolerances;
use crate::sweep::maps::MetricMap;
use crate::sweep::{
    Analysed, BackendInfo, MemberSpec, RunPlan, Selection, Sink, Sweep, SweepError, Tally,
};

/// Diverged members logged one by one at most; the rest are counted.
pub const MAX_LOGGED_MEMBERS: usize = 100;

/// The MCAP record of a sweep as a pipeline sink: every member's messages,
/// a `/log` warning per diverged member (the first [`MAX_LOGGED_MEMBERS`])
/// and per backend notice.
pub struct RecordSink {
    pub recorder: SweepRecorder,
    plan: RunPlan,
    diverged: usize,
    /// The backend of the chunk being accepted ([`Sink::computed_on`]).
    computed_on: BackendInfo,
    /// The `.partial` of a killed run being resumed, read under the lock.
    left: Option<Vec<u8>>,
}

impl RecordSink {
    /// Creates the file of `part` of `sweep` at `path` (written as
    /// `path.partial` until it is finished).
    pub fn create(
        path: &Path,
        sweep: &Sweep,
        part: Part,
        compression: Compression,
    ) -> Result<RecordSink, OutputError> {
        RecordSink::create_with(path, sweep, part, false, compression)
    }

    /// [`RecordSink::create`] for `--resume` from `resume`: a `.partial` left by a
    /// killed run is read under the lock before it is replaced, and must
    /// still hold the members [`resume_selection`] found in it.
    pub fn resume(
        path: &Path,
        sweep: &Sweep,
        part: Part,
        resume: &Resume,
        compression: Compression,
    ) -> Result<RecordSink, OutputError> {
        let from_partial = resume.source == ResumeSource::Partial;
        let sink = RecordSink::create_with(path, sweep, part, from_partial, compression)?;
        if !from_partial {
            return Ok(sink);
        }
        let parts = sink
            .left
            .as_deref()
            .map(|bytes| super::sweep_file::recovered_parts_of(bytes, &resume.path));
        match parts {
            Some(Ok(parts)) if parts.members == resume.kept => Ok(sink),
            // Dropping the sink removes the file it began.
            _ => Err(OutputError::ChangedWhileStarting {
                path: resume.path.clone(),
            }),
        }
    }

    fn create_with(
        path: &Path,
        sweep: &Sweep,
        part: Part,
        take_partial: bool,
        compression: Compression,
    ) -> Result<RecordSink, OutputError> {
        let (mut recorder, left) = SweepRecorder::create_with(
            path,
            &sweep.base,
            sweep.time_axis(),
            sweep.grid.axes.len(),
            take_partial,
            compression,
        )?;
        recorder.split_by_model(sweep.grid.models.len());
        let identity = SweepIdentity::new(&sweep.grid, &sweep.base, &sweep.plan);
        recorder.begin(&identity, part)?;
        Ok(RecordSink {
            recorder,
            plan: sweep.plan,
            diverged: 0,
            computed_on: BackendInfo {
                backend: String::new(),
                adapter: String::new(),
                precision: String::new(),
            },
            left,
        })
    }

    /// A `/log` line at 0 s.
    pub fn log(&mut self, level: LogLevel, message: String) -> Result<(), OutputError> {
        self.recorder.log(level, 0, message)
    }

    /// Copies the members `resume` keeps (maps and attractors are derived
    /// again), handing each copied member message's topic and data to `add`.
    /// Returns the members copied.
    pub fn copy_kept(
        &mut self,
        resume: &Resume,
        add: impl FnMut(&str, &[u8]) -> Result<(), OutputError>,
    ) -> Result<u64, OutputError> {
        let copied = match self.left.take() {
            Some(bytes) => self.recorder.copy_recovered(&bytes, add)?,
            None => self.recorder.copy_from(&resume.path, add)?,
        };
        self.recorder.close_chunk()?;
        Ok(copied)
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
            self.recorder.write_map(map)?;
        }
        self.recorder.finish(provenance, identity, part, status)?;
        Ok(())
    }
}

impl Sink for RecordSink {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for Analysed { record, analysis } in members {
            let spec = record.spec;
            self.recorder
                .write_member(record, analysis, &self.plan, &self.computed_on)?;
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
        // A kill from here on loses none of these members.
        Ok(self.recorder.close_chunk()?)
    }

    fn notice(&mut self, text: &str) -> Result<(), SweepError> {
        Ok(self.log(LogLevel::Warning, text.to_string())?)
    }

    fn computed_on(&mut self, info: &BackendInfo) -> Result<(), SweepError> {
        self.computed_on = info.clone();
        Ok(())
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
    /// A finished file cut short: what it can keep is said by `inspect`
    /// (moved aside as the `.partial` of a killed run, `--resume` keeps its
    /// complete chunks).
    #[error("{0:#}; `gearsweep inspect {path}` says how many members of its complete chunks `--resume` keeps once it is moved aside as {partial}", path = .1.display(), partial = partial_path(.1).display())]
    Cut(OutputError, PathBuf),
    #[error("{0:#}")]
    Unreadable(#[from] OutputError),
    /// The file holds another sweep; the phrases name what differs.
    #[error("it holds another sweep ({}); resume with the configuration, axes and flags it was started with", .0.join("; "))]
    Different(Vec<String>),
}

/// A kept member of a resumed file, as the run's summary counts it.
pub struct KeptMember {
    pub spec: MemberSpec,
    pub class: ResponseClass,
    pub shares: [f64; 3],
    pub diverged: bool,
    /// The Lyapunov shadow was run (`lyapunov_requested`) and failed.
    pub shadow_failed: bool,
}

impl KeptMember {
    /// None for a summary naming an unknown model or class.
    pub fn of(summary: &MemberSummary, lyapunov_requested: bool) -> Option<KeptMember> {
        Some(KeptMember {
            spec: super::sweep_file::member_spec(summary)?,
            class: ResponseClass::from_name(&summary.class)?,
            shares: [
                summary.surface_share,
                summary.separation_share,
                summary.back_share,
            ],
            diverged: summary.diverged,
            shadow_failed: lyapunov_requested && !summary.diverged && !summary.lyapunov_computed,
        })
    }
}

/// `new` with the backend, adapter and precision of the kept file's
/// provenance, and the backends and precisions its members record
/// (`by_backend`, "gpu f32" → members), joined in ("gpu | cpu") where they
/// differ: a resumed file records every backend that computed its members.
pub fn joined_provenance(
    mut new: Provenance,
    kept: &BTreeMap<String, String>,
    by_backend: &BTreeMap<String, u64>,
) -> Provenance {
    let join = |field: &mut String, others: Vec<&str>| {
        let mut all: Vec<&str> = others
            .into_iter()
            .flat_map(|other| other.split(" | "))
            .filter(|part| !part.is_empty())
            .collect();
        all.push(field.as_str());
        let mut distinct: Vec<&str> = Vec::new();
        for part in all {
            if !distinct.contains(&part) {
                distinct.push(part);
            }
        }
        *field = distinct.join(" | ");
    };
    let recorded = |at: usize| -> Vec<&str> {
        by_backend
            .keys()
            .filter_map(|key| key.split(' ').nth(at).filter(|_| key != "not recorded"))
            .collect()
    };
    let old = |name: &str| {
        kept.get(name)
            .map(String::as_str)
            .into_iter()
            .collect::<Vec<_>>()
    };
    join(&mut new.backend, [old("backend"), recorded(0)].concat());
    join(&mut new.adapter, old("adapter"));
    join(&mut new.precision, [old("precision"), recorded(1)].concat());
    new
}

/// Where a resumed sweep's kept members come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResumeSource {
    /// A finished (complete or interrupted) file.
    File,
    /// The `.partial` a killed run left: its complete chunks.
    Partial,
}

/// What `--resume` keeps and what it runs.
#[derive(Clone, Debug)]
pub struct Resume {
    /// The file the resumed run completes (never a `.partial`).
    pub target: PathBuf,
    /// The file the kept members are read from: `target` or its `.partial`.
    pub path: PathBuf,
    pub source: ResumeSource,
    /// The kept file is finished and complete (status "complete").
    pub complete: bool,
    pub kept: BTreeSet<u64>,
    /// The kept file's `provenance` metadata (none in a `.partial`).
    pub provenance: BTreeMap<String, String>,
    /// The members of the part still to run.
    pub selection: Selection,
}

/// The members of `part` of `sweep` that `--resume path` keeps, and those
/// still to run. `path` names the file (`X.mcap`) or its `.partial`; of the
/// finished file and the `.partial` a killed run left (its complete chunks),
/// the one holding more members of this sweep is kept (the file on a tie).
/// Refuses a file of another sweep or another part.
pub fn resume_selection(path: &Path, sweep: &Sweep, part: Part) -> Result<Resume, ResumeError> {
    let target = match path.to_str().and_then(|p| p.strip_suffix(".partial")) {
        Some(stripped) if !stripped.is_empty() => PathBuf::from(stripped),
        _ => path.to_path_buf(),
    };
    let partial = partial_path(&target);
    let identity = SweepIdentity::new(&sweep.grid, &sweep.base, &sweep.plan);
    let check = |parts: SweepParts| -> Result<SweepParts, ResumeError> {
        let mut differences = parts
            .identity
            .differences(&identity, ["in the file", "given"]);
        if parts.part != part {
            let shard = |part: Part| match part {
                Part::All => "none (the whole grid)".to_string(),
                Part::Shard(k, n) => format!("{k}/{n}"),
            };
            differences.push(format!(
                "--shard: {} in the file, {} given",
                shard(parts.part),
                shard(part)
            ));
        }
        match differences.is_empty() {
            true => Ok(parts),
            false => Err(ResumeError::Different(differences)),
        }
    };
    let file = (target.exists() || !partial.exists()).then(|| {
        read_sweep_parts(&target)
            .map_err(|e| match e {
                damaged @ OutputError::Damaged { .. } => ResumeError::Cut(damaged, target.clone()),
                other => ResumeError::from(other),
            })
            .and_then(check)
    });
    let left = std::fs::symlink_metadata(&partial)
        .is_ok_and(|m| m.file_type().is_file())
        .then(|| {
            read_bounded(&partial)
                .and_then(|bytes| recovered_parts_of(&bytes, &partial))
                .map_err(ResumeError::from)
                .and_then(check)
        });
    let (source, parts) = match (file, left) {
        (Some(Ok(file)), Some(Ok(left))) if left.members.len() > file.members.len() => {
            (ResumeSource::Partial, left)
        }
        (Some(Ok(file)), _) => (ResumeSource::File, file),
        (_, Some(Ok(left))) => (ResumeSource::Partial, left),
        (Some(Err(error)), _) | (None, Some(Err(error))) => return Err(error),
        (None, None) => unreachable!("invariant: the file is read when no .partial exists"),
    };
    let range = match part {
        Part::All => 0..sweep.grid.len(),
        Part::Shard(k, n) => crate::sweep::shard_range(sweep.grid.len(), k, n),
    };
    let selection = Selection::Indices(range.filter(|i| !parts.members.contains(i)).collect());
    Ok(Resume {
        path: match source {
            ResumeSource::File => target.clone(),
            ResumeSource::Partial => partial,
        },
        target,
        source,
        complete: source == ResumeSource::File && parts.status == Status::Complete,
        kept: parts.members,
        provenance: parts.provenance,
        selection,
    })
}
