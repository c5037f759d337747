//! The MCAP record of a sweep, streamed member by member (docs/OUTPUT.md):
//! `/sweep/member` and `/sweep/poincare` per member, `/sweep/spectrum` per
//! member with a DTE series, `/sweep/bifurcation` per Poincaré point of a 1D
//! sweep, `/sweep/check` per checked member, `/log` (foxglove.Log) for notices
//! and warnings, and per 2D map and metric a foxglove.RawImage and a
//! foxglove.Grid; the resolved configuration as the attachment `config.toml`,
//! provenance as metadata.
//!
//! Log times: along a 1D sweep a member's messages sit at its swept value in
//! seconds (2000 rpm → 2000 s), and the first `/log` line at 0 s, so a Plot
//! panel's time axis reads as the swept parameter; otherwise at its grid index
//! in milliseconds. Maps sit at 0 s, so they show as soon as a file opens.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::colour::{map_pixels, Scale};
use super::ensemble_plot::BasinImage;
use super::foxglove::{
    log_line, Grid, LogLevel, PackedElementField, Pose, Quaternion, RawImage, Timestamp, Vector2,
    Vector3, NUMERIC_FLOAT64,
};
use super::recorder::{Channel, Chunking, Compression, Recorder};
use super::run_file::Provenance;
use super::schema::{
    BifurcationPoint, CheckResult, MemberPoincare, MemberSpectrum, MemberSummary, PointAttractorSet,
};
use super::OutputError;
use crate::analysis::spectrum::strongest_lines;
use crate::model::params::AnalysisConfig;
use crate::model::Config;
use crate::sweep::check::{MemberCheck, Tolerances};
use crate::sweep::maps::MetricMap;
use crate::sweep::{BackendInfo, MemberAnalysis, MemberRecord, MemberSpec, RunPlan, SweepAxis};

pub use super::sweep_identity::{
    read_sweep_parts, sweep_parts_of, Part, Status, SweepIdentity, SweepParts,
};
pub use super::sweep_read::{
    member_spec, read_sweep_file, read_sweep_records, summary_map_row, sweep_file_of,
    sweep_records_of, SweepFile,
};
pub use super::sweep_recovery::{
    recovered_messages, recovered_parts_of, Recovered, RecoveredMessage,
};

/// Nanoseconds of log time per grid index (sweeps along more than one axis).
pub const NS_PER_MEMBER: u64 = 1_000_000;

/// What a member's `/sweep/member` message depends on beyond the member.
#[derive(Clone, Copy, Debug)]
pub struct MemberLayout<'a> {
    pub plan: &'a RunPlan,
    /// The axis of a 1D sweep (its value is the message's `x`).
    pub time_axis: Option<SweepAxis>,
    /// Axes of the grid (the length of `axis_values`).
    pub axes: usize,
    pub period_limit: u32,
}

/// The `/sweep/member` message of `record` with its analyses, computed on
/// `computed_on` (the record's and every other caller's one builder).
pub fn member_summary(
    record: &MemberRecord,
    analysed: &MemberAnalysis,
    layout: &MemberLayout<'_>,
    computed_on: &BackendInfo,
) -> MemberSummary {
    let spec = &record.spec;
    let x = layout
        .time_axis
        .map_or(spec.index as f64, |a| a.value(spec));
    let shares = record.shares();
    let class = analysed.metrics.class;
    let peak = strongest_lines(&analysed.spectrum, 1)
        .first()
        .copied()
        .unwrap_or((0.0, 0.0));
    let lyapunov = record.lyapunov;
    // A member that diverged has no statistics of its recorded window
    // (its extremes would be ±∞, or ±3.4e38 from the GPU's f32): NaN
    // (docs/OUTPUT.md).
    let stat = |value: f64| if record.diverged() { f64::NAN } else { value };
    MemberSummary {
        index: spec.index,
        model: spec.model.name().to_string(),
        speed_rpm: spec.speed_rpm,
        ra_um: spec.ra_um,
        dim: spec.dim,
        samples: record.samples(),
        surface_share: stat(shares[0]),
        separation_share: stat(shares[1]),
        back_share: stat(shares[2]),
        ldmf: stat(record.ldmf()),
        dte_min_um: stat(record.dte_min_um),
        dte_max_um: stat(record.dte_max_um),
        dte_pp_um: stat(record.dte_pp_um()),
        alpha_pp_deg: stat(record.alpha_pp_deg()),
        poincare_distinct: analysed.distinct as u32,
        diverged: record.diverged(),
        diverged_cycle: record.diverged_cycle.unwrap_or(0),
        dte_rate_min_m_per_s: stat(record.dte_rate_min_m_per_s),
        dte_rate_max_m_per_s: stat(record.dte_rate_max_m_per_s),
        alpha_min_deg: stat(record.alpha_min_rad.to_degrees()),
        alpha_max_deg: stat(record.alpha_max_rad.to_degrees()),
        steps_per_cycle: layout.plan.steps_per_cycle,
        recorded_cycles: layout.plan.recorded_cycles,
        class: class.name(),
        period: class.period(),
        class_code: class.code(layout.period_limit),
        lyapunov_computed: lyapunov.is_some(),
        lyapunov_per_cycle: lyapunov.map_or(f64::NAN, |l| l.per_cycle),
        lyapunov_per_second: lyapunov.map_or(f64::NAN, |l| l.per_second),
        lyapunov_cycles: lyapunov.map_or(0, |l| l.cycles),
        lyapunov_error_per_cycle: lyapunov.map_or(f64::NAN, |l| l.error_per_cycle),
        lyapunov_error_per_second: lyapunov.map_or(f64::NAN, |l| l.error_per_second),
        lyapunov_blocks: lyapunov.map_or(0, |l| l.blocks),
        common_x_max_um: stat(record.common_max_um[0]),
        common_y_max_um: stat(record.common_max_um[1]),
        asymmetric: !analysed.metrics.symmetric,
        spectrum_peak_order: stat(peak.0),
        spectrum_peak_um: stat(peak.1),
        x,
        axis_values: spec.coords[..layout.axes].to_vec(),
        start: spec.start,
        branch: spec.branch,
        start_r_offset_um: record.start.offset().map_or(f64::NAN, |o| o.0),
        start_r_rate_offset: record.start.offset().map_or(f64::NAN, |o| o.1),
        start_offsets: match record.start.offsets() {
            Some(o) if record.start.moves_more_than_r() => o.to_vec(),
            _ => Vec::new(),
        },
        backend: computed_on.backend.clone(),
        precision: computed_on.precision.clone(),
    }
}

/// The `/sweep/check` message of a member's check (the record's and the
/// Python package's one builder).
pub fn check_result(spec: &MemberSpec, check: &MemberCheck, tolerances: &str) -> CheckResult {
    CheckResult {
        index: spec.index,
        model: spec.model.name().to_string(),
        speed_rpm: spec.speed_rpm,
        ra_um: spec.ra_um,
        dim: spec.dim,
        periodic: check.periodic,
        sensitive: check.sensitive,
        reference_distinct: check.reference_distinct as u32,
        poincare_error: check.poincare_error.unwrap_or(-1.0),
        share_error: check.share_error,
        ldmf_error: check.ldmf_error,
        spread_error: check.spread_error.unwrap_or(-1.0),
        passed: check.passed,
        tolerances: tolerances.to_string(),
    }
}

/// Basin images written per sweep at most (one per parameter point).
pub const MAX_BASIN_IMAGES: usize = 64;
/// A chunk is closed at the first member boundary after it holds this many
/// message bytes (1 MiB, the mcap crate's default chunk size), and after each
/// backend chunk's members ([`SweepRecorder::close_chunk`]): a kill loses at
/// most the members written since.
pub const CHUNK_BYTES: usize = 1 << 20;

/// The attachment naming the sweep a file holds, written when it is created
/// (the `sweep` metadata comes only at the end): what lets a `.partial` left
/// by a killed run be resumed.
pub const START_ATTACHMENT: &str = "sweep-start.txt";

/// An open sweep file.
pub struct SweepRecorder {
    recorder: Recorder,
    member: Channel,
    poincare: Channel,
    spectrum: Channel,
    bifurcation: Channel,
    check: Channel,
    log: Channel,
    /// Map channels by topic, added as maps are written.
    maps: BTreeMap<String, Channel>,
    /// With more than one model ([`SweepRecorder::split_by_model`]), the
    /// per-model copies of `/sweep/member` by model name, each channel added
    /// with its model's first member; None with one model.
    model_members: Option<BTreeMap<String, Channel>>,
    /// The axis of a 1D sweep, whose value is the log time.
    time_axis: Option<SweepAxis>,
    /// Axes of the grid (the length of each member's `axis_values`).
    axes: usize,
    analysis: AnalysisConfig,
    pub members_written: u64,
    /// Members written or copied per "backend precision" ("gpu f32"; "not
    /// recorded" for members copied from files older than the field).
    pub members_by_backend: BTreeMap<String, u64>,
    pub checks_written: u64,
    pub logs_written: u64,
    pub maps_written: u64,
}

impl SweepRecorder {
    /// `time_axis`: the swept axis of a 1D sweep (None otherwise); `axes`:
    /// how many axes the grid has.
    pub fn create(
        path: &Path,
        config: &Config,
        time_axis: Option<SweepAxis>,
        axes: usize,
        compression: Compression,
    ) -> Result<SweepRecorder, OutputError> {
        Ok(SweepRecorder::create_with(path, config, time_axis, axes, false, compression)?.0)
    }

    /// [`SweepRecorder::create`]; with `take_partial`, also the bytes of the
    /// `.partial` a dead run left, read before it is replaced
    /// ([`Recorder::create_with`]).
    pub fn create_with(
        path: &Path,
        config: &Config,
        time_axis: Option<SweepAxis>,
        axes: usize,
        take_partial: bool,
        compression: Compression,
    ) -> Result<(SweepRecorder, Option<Vec<u8>>), OutputError> {
        let (mut recorder, left) =
            Recorder::create_with(path, Chunking::ByCaller, take_partial, compression)?;
        let member = recorder.channel::<MemberSummary>("/sweep/member")?;
        let poincare = recorder.channel::<MemberPoincare>("/sweep/poincare")?;
        let spectrum = recorder.channel::<MemberSpectrum>("/sweep/spectrum")?;
        let bifurcation = recorder.channel::<BifurcationPoint>("/sweep/bifurcation")?;
        let check = recorder.channel::<CheckResult>("/sweep/check")?;
        let log = recorder.channel::<super::foxglove::Log>("/log")?;
        recorder.attach(
            "config.toml",
            "application/toml",
            config.to_toml().as_bytes(),
            0,
        )?;
        let sweep_recorder = SweepRecorder {
            recorder,
            member,
            poincare,
            spectrum,
            bifurcation,
            check,
            log,
            maps: BTreeMap::new(),
            model_members: None,
            time_axis,
            axes,
            analysis: config.analysis.clone(),
            members_written: 0,
            members_by_backend: BTreeMap::new(),
            checks_written: 0,
            logs_written: 0,
            maps_written: 0,
        };
        Ok((sweep_recorder, left))
    }

    /// Names the sweep and the part of its grid the file will hold
    /// ([`START_ATTACHMENT`]), so that a `.partial` a kill left can be resumed.
    pub fn begin(&mut self, identity: &SweepIdentity, part: Part) -> Result<(), OutputError> {
        let mut entries = identity.entries();
        entries.insert("part".to_string(), part.text());
        let text: String = entries
            .iter()
            .map(|(key, value)| format!("{key}={value}\n"))
            .collect();
        self.recorder
            .attach(START_ATTACHMENT, "text/plain", text.as_bytes(), 0)
    }

    /// With `models` > 1, each member's summary is also written on
    /// `/sweep/member/<model>`: the members of the models share their log
    /// times (the swept value), and a viewer without message-path filters
    /// (PlotJuggler) would interleave them on one topic.
    pub fn split_by_model(&mut self, models: usize) {
        self.model_members = (models > 1).then(BTreeMap::new);
    }

    /// The per-model copy of one member summary (its encoded bytes), if the
    /// file splits by model.
    fn write_model_copy(
        &mut self,
        model: &str,
        time_ns: u64,
        data: &[u8],
    ) -> Result<(), OutputError> {
        let Some(channels) = self.model_members.as_mut() else {
            return Ok(());
        };
        let channel = match channels.get(model) {
            Some(channel) => *channel,
            None => {
                let channel = self
                    .recorder
                    .channel::<MemberSummary>(&format!("/sweep/member/{model}"))?;
                self.model_members
                    .as_mut()
                    .expect("invariant: checked above")
                    .insert(model.to_string(), channel);
                channel
            }
        };
        self.recorder.write_raw(channel, time_ns, data)
    }

    fn count_backend(&mut self, summary: &MemberSummary) {
        let key = match summary.backend.is_empty() {
            true => "not recorded".to_string(),
            false => format!("{} {}", summary.backend, summary.precision),
        };
        *self.members_by_backend.entry(key).or_default() += 1;
    }

    /// Closes the open chunk: the members written so far survive a kill.
    pub fn close_chunk(&mut self) -> Result<(), OutputError> {
        self.recorder.close_chunk()
    }

    /// Log time of a member's messages.
    pub fn log_time(&self, spec: &MemberSpec) -> u64 {
        match self.time_axis {
            Some(axis) => (axis.value(spec) * 1e9).round().max(0.0) as u64,
            None => spec.index * NS_PER_MEMBER,
        }
    }

    /// One `/log` line.
    pub fn log(
        &mut self,
        level: LogLevel,
        time_ns: u64,
        message: String,
    ) -> Result<(), OutputError> {
        self.recorder.close_chunk_over(CHUNK_BYTES)?;
        self.recorder
            .write(self.log, time_ns, &log_line(level, time_ns, message))?;
        self.logs_written += 1;
        Ok(())
    }

    /// One member's messages; `analysed` is its `MemberRecord::analyse`,
    /// `computed_on` the backend that integrated it.
    pub fn write_member(
        &mut self,
        record: &MemberRecord,
        analysed: &MemberAnalysis,
        plan: &RunPlan,
        computed_on: &BackendInfo,
    ) -> Result<(), OutputError> {
        self.recorder.close_chunk_over(CHUNK_BYTES)?;
        let spec = &record.spec;
        let t = self.log_time(spec);
        let x = self.time_axis.map_or(spec.index as f64, |a| a.value(spec));
        let spectrum = &analysed.spectrum;
        let summary = member_summary(
            record,
            analysed,
            &MemberLayout {
                plan,
                time_axis: self.time_axis,
                axes: self.axes,
                period_limit: self.analysis.period_limit,
            },
            computed_on,
        );
        self.count_backend(&summary);
        self.recorder.write(self.member, t, &summary)?;
        if self.model_members.is_some() {
            use prost::Message;
            self.write_model_copy(&summary.model, t, &summary.encode_to_vec())?;
        }
        let points = MemberPoincare {
            index: spec.index,
            model: spec.model.name().to_string(),
            speed_rpm: spec.speed_rpm,
            ra_um: spec.ra_um,
            dim: spec.dim,
            dte_um: record.poincare.iter().map(|p| p.0).collect(),
            dte_rate_m_per_s: record.poincare.iter().map(|p| p.1).collect(),
        };
        self.recorder.write(self.poincare, t, &points)?;
        if !spectrum.is_empty() {
            let message = MemberSpectrum {
                index: spec.index,
                model: spec.model.name().to_string(),
                speed_rpm: spec.speed_rpm,
                ra_um: spec.ra_um,
                dim: spec.dim,
                order_step: 1.0 / plan.recorded_cycles as f64,
                amplitude_um: spectrum.iter().map(|s| s.1 as f32).collect(),
                window: analysed.spectrum_window.name().to_string(),
            };
            self.recorder.write(self.spectrum, t, &message)?;
        }
        if self.time_axis.is_some() {
            for &(q, v) in &record.poincare {
                let point = BifurcationPoint {
                    index: spec.index,
                    model: spec.model.name().to_string(),
                    x,
                    dte_um: q,
                    dte_rate_m_per_s: v,
                };
                self.recorder.write(self.bifurcation, t, &point)?;
            }
        }
        self.members_written += 1;
        Ok(())
    }

    pub fn write_check(
        &mut self,
        spec: &MemberSpec,
        check: &MemberCheck,
        tolerances: &Tolerances,
    ) -> Result<(), OutputError> {
        self.recorder.close_chunk_over(CHUNK_BYTES)?;
        let message = check_result(spec, check, &tolerances.to_string());
        let t = self.log_time(spec);
        self.recorder.write(self.check, t, &message)?;
        self.checks_written += 1;
        Ok(())
    }

    /// `/map/<model>/<metric>/image` (rgb8, one pixel per member, the largest
    /// y on top) and `/map/<model>/<metric>/grid` (the f64 values, cell size
    /// the axis steps, origin at the first member's cell corner), at 0 s.
    pub fn write_map(&mut self, map: &MetricMap) -> Result<(), OutputError> {
        self.recorder.close_chunk_over(CHUNK_BYTES)?;
        let base = format!("/map/{}/{}", map.model.name(), map.metric.name());
        let scale = Scale::of(map, self.analysis.period_limit);
        let (nx, ny) = (map.xs.len(), map.ys.len());
        let image = RawImage {
            timestamp: Some(Timestamp::from_ns(0)),
            width: nx as u32,
            height: ny as u32,
            encoding: "rgb8".to_string(),
            step: 3 * nx as u32,
            data: map_pixels(map, &scale),
            frame_id: "map".to_string(),
        };
        let image_channel = self.map_channel::<RawImage>(format!("{base}/image"))?;
        self.recorder.write(image_channel, 0, &image)?;
        let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 1.0 };
        let (dx, dy) = (step(&map.xs), step(&map.ys));
        let grid = Grid {
            timestamp: Some(Timestamp::from_ns(0)),
            frame_id: "map".to_string(),
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: map.xs[0] - dx / 2.0,
                    y: map.ys[0] - dy / 2.0,
                    z: 0.0,
                }),
                orientation: Some(Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                }),
            }),
            column_count: nx as u32,
            cell_size: Some(Vector2 { x: dx, y: dy }),
            row_stride: 8 * nx as u32,
            cell_stride: 8,
            fields: vec![PackedElementField {
                name: map.metric.name().to_string(),
                offset: 0,
                r#type: NUMERIC_FLOAT64,
            }],
            data: map.values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        };
        let grid_channel = self.map_channel::<Grid>(format!("{base}/grid"))?;
        self.recorder.write(grid_channel, 0, &grid)?;
        self.maps_written += 1;
        Ok(())
    }

    /// `/sweep/attractors`, one message per parameter point, and with a
    /// regular grid of starts `/basins/<model>/<point>/image` (rgb8, one
    /// pixel per start, Δr along x, the largest Δr′ on top), at 0 s.
    pub fn write_attractors(
        &mut self,
        grid: &crate::sweep::Grid,
        points: &[crate::sweep::attractors::PointAttractors],
    ) -> Result<(), OutputError> {
        let channel = self.map_channel::<PointAttractorSet>("/sweep/attractors".to_string())?;
        for p in points {
            let message = PointAttractorSet {
                model: p.model.name().to_string(),
                point: p.point,
                axis_values: p.coords[..grid.axes.len()].to_vec(),
                branch: p.branch,
                starts: p.starts,
                classes: p.attractors.iter().map(|a| a.label()).collect(),
                start_counts: p.attractors.iter().map(|a| a.starts).collect(),
                first_members: p.attractors.iter().map(|a| a.first_member).collect(),
                basin: p.basin.iter().map(|&b| b as u32).collect(),
            };
            self.recorder.write(channel, 0, &message)?;
        }
        if let crate::sweep::Starts::Regular {
            first,
            second,
            over,
        } = &grid.starts
        {
            for p in points.iter().take(MAX_BASIN_IMAGES) {
                let image = BasinImage::of(p, (first, second), *over, self.analysis.period_limit);
                let message = RawImage {
                    timestamp: Some(Timestamp::from_ns(0)),
                    width: first.len() as u32,
                    height: second.len() as u32,
                    encoding: "rgb8".to_string(),
                    step: 3 * first.len() as u32,
                    data: image.pixels(),
                    frame_id: "basins".to_string(),
                };
                let topic = format!("/basins/{}/{}/image", p.model.name(), p.point);
                let channel = self.map_channel::<RawImage>(topic)?;
                self.recorder.write(channel, 0, &message)?;
            }
        }
        Ok(())
    }

    fn map_channel<M: super::schema::Schema>(
        &mut self,
        topic: String,
    ) -> Result<Channel, OutputError> {
        if let Some(channel) = self.maps.get(&topic) {
            return Ok(*channel);
        }
        let channel = self.recorder.channel::<M>(&topic)?;
        self.maps.insert(topic, channel);
        Ok(channel)
    }

    /// Copies every message of `path` but its maps and attractors (which
    /// are derived again from the whole member set) verbatim, with its log
    /// time, and hands each copied message's topic and data to `member`
    /// (e.g. a [`super::kept::MemberAssembler`]). Returns the members copied.
    pub fn copy_from(
        &mut self,
        path: &Path,
        mut member: impl FnMut(&str, &[u8]) -> Result<(), OutputError>,
    ) -> Result<u64, OutputError> {
        let bytes = super::reader::read_verified(path)?;
        let copied_before = self.members_written;
        for message in mcap::MessageStream::new(&bytes).map_err(not_mcap(path))? {
            let message = message.map_err(damaged(path))?;
            self.copy_message(
                &message.channel.topic,
                message.log_time,
                &message.data,
                &mut member,
            )?;
        }
        Ok(self.members_written - copied_before)
    }

    /// [`SweepRecorder::copy_from`] of what the `.partial` `bytes` left by a
    /// killed run still hold ([`recovered_messages`]).
    pub fn copy_recovered(
        &mut self,
        bytes: &[u8],
        mut member: impl FnMut(&str, &[u8]) -> Result<(), OutputError>,
    ) -> Result<u64, OutputError> {
        let copied_before = self.members_written;
        for message in recovered_messages(bytes).messages {
            self.copy_message(&message.topic, message.log_time, &message.data, &mut member)?;
        }
        Ok(self.members_written - copied_before)
    }

    /// One copied message, on the channel of its topic (maps and unknown
    /// topics are skipped); a member's first message may close the chunk.
    fn copy_message(
        &mut self,
        topic: &str,
        log_time: u64,
        data: &[u8],
        member: &mut impl FnMut(&str, &[u8]) -> Result<(), OutputError>,
    ) -> Result<(), OutputError> {
        use prost::Message;
        let channel = match topic {
            "/sweep/member" => {
                self.recorder.close_chunk_over(CHUNK_BYTES)?;
                let summary = MemberSummary::decode(data)?;
                self.count_backend(&summary);
                self.members_written += 1;
                self.write_model_copy(&summary.model, log_time, data)?;
                self.member
            }
            "/sweep/poincare" => self.poincare,
            "/sweep/spectrum" => self.spectrum,
            "/sweep/bifurcation" => self.bifurcation,
            "/sweep/check" => {
                self.checks_written += 1;
                self.check
            }
            "/log" => {
                self.logs_written += 1;
                self.log
            }
            _ => return Ok(()),
        };
        if matches!(
            topic,
            "/sweep/member" | "/sweep/poincare" | "/sweep/spectrum"
        ) {
            member(topic, data)?;
        }
        self.recorder.write_raw(channel, log_time, data)
    }

    /// Writes provenance and the `sweep` metadata (identity, part, status,
    /// members), the summary, and renames the file into place.
    pub fn finish(
        mut self,
        provenance: &Provenance,
        identity: &SweepIdentity,
        part: Part,
        status: Status,
    ) -> Result<PathBuf, OutputError> {
        self.recorder.metadata("provenance", provenance.entries())?;
        let mut entries = identity.entries();
        entries.insert("part".to_string(), part.text());
        entries.insert("status".to_string(), status.name().to_string());
        entries.insert("members".to_string(), self.members_written.to_string());
        entries.insert(
            "members_by_backend".to_string(),
            backend_counts(&self.members_by_backend),
        );
        self.recorder.metadata("sweep", entries)?;
        self.recorder.finish()
    }

    pub fn abandon(self) {
        self.recorder.abandon();
    }
}

/// "gpu f32: 40, cpu f64: 31": members per backend and precision.
pub fn backend_counts(counts: &BTreeMap<String, u64>) -> String {
    counts
        .iter()
        .map(|(backend, n)| format!("{backend}: {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The error of a record of `path` that ends early or fails its CRC.
pub(super) fn damaged(path: &Path) -> impl Fn(mcap::McapError) -> OutputError + '_ {
    move |error| OutputError::Damaged {
        path: path.to_path_buf(),
        error,
    }
}

/// The error of `path` when it does not open as MCAP.
pub(super) fn not_mcap(path: &Path) -> impl Fn(mcap::McapError) -> OutputError + '_ {
    move |error| OutputError::NotMcap {
        path: path.to_path_buf(),
        error,
    }
}
