//! The MCAP record of one `simulate` run: `/gear/state` at every recorded step,
//! `/gear/poincare` once per mesh period, `/run/summary` and `/run/spectrum`
//! once, the resolved
//! configuration as the attachment `config.toml`, provenance as the metadata
//! record `provenance`. Log times are the simulated time since t = 0, in ns.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::OutputError;

use super::recorder::{Compression, Recorder};
use super::schema::{DteSpectrum, GearState, PoincarePoint, RunSummary};
use crate::analysis::lyapunov::Lyapunov;
use crate::analysis::{Summary, Trajectory};
use crate::model::Config;

/// Where and how a run was made.
#[derive(Clone, Debug)]
pub struct Provenance {
    pub command_line: String,
    pub backend: String,
    pub adapter: String,
    pub precision: String,
    pub start_time: String,
    pub end_time: String,
    /// Whether the configuration keeps the printed Table 1: "as printed" or
    /// "contradicts Table 1: …" (gearsweep::paper::table1); empty when the
    /// caller did not say (then not written).
    pub table1: String,
}

impl Provenance {
    pub fn entries(&self) -> BTreeMap<String, String> {
        let mut entries = BTreeMap::from([
            ("tool".to_string(), "gearsweep".to_string()),
            ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
            ("command_line".to_string(), self.command_line.clone()),
            ("backend".to_string(), self.backend.clone()),
            ("adapter".to_string(), self.adapter.clone()),
            ("precision".to_string(), self.precision.clone()),
            ("start_time".to_string(), self.start_time.clone()),
            ("end_time".to_string(), self.end_time.clone()),
        ]);
        if !self.table1.is_empty() {
            entries.insert("table1".to_string(), self.table1.clone());
        }
        entries
    }
}

/// Seconds since the Unix epoch as ISO 8601 UTC (jiff).
pub fn iso8601_utc(unix_seconds: u64) -> String {
    // Whole seconds, so jiff prints no fraction: 2026-12-12T15:36:03Z.
    i64::try_from(unix_seconds)
        .ok()
        .and_then(|s| jiff::Timestamp::from_second(s).ok())
        .unwrap_or(jiff::Timestamp::MAX)
        .to_string()
}

/// The current time as ISO 8601 UTC.
pub fn now_utc() -> String {
    let seconds = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    iso8601_utc(seconds)
}

fn time_ns(time_s: f64) -> u64 {
    (time_s * 1.0e9).round() as u64
}

/// One run of a file that holds several (`gearsweep paper`'s figures).
pub struct SimulationRun<'a> {
    /// Topic prefix without dots, e.g. "traditional": `/traditional/gear/state`;
    /// empty for a file of one run.
    pub label: &'a str,
    pub config: &'a Config,
    pub trajectory: &'a Trajectory,
    pub summary: &'a Summary,
    pub lyapunov: Option<Lyapunov>,
}

/// Writes the run to `path` (via `<path>.partial`); returns the final path.
pub fn write_simulation(
    path: &Path,
    config: &Config,
    trajectory: &Trajectory,
    summary: &Summary,
    lyapunov: Option<Lyapunov>,
    provenance: &Provenance,
    compression: Compression,
) -> Result<PathBuf, OutputError> {
    let run = SimulationRun {
        label: "",
        config,
        trajectory,
        summary,
        lyapunov,
    };
    write_simulations(path, &[run], provenance, compression)
}

/// Writes several runs to one file, each under `/<label>/…` with its
/// configuration as the attachment `config_<label>.toml`.
pub fn write_simulations(
    path: &Path,
    runs: &[SimulationRun<'_>],
    provenance: &Provenance,
    compression: Compression,
) -> Result<PathBuf, OutputError> {
    // An error drops the recorder, which removes the unfinished file.
    let mut recorder = Recorder::create(path, compression)?;
    recorder.metadata("provenance", provenance.entries())?;
    for run in runs {
        fill(&mut recorder, run, &provenance.precision)?;
    }
    recorder.finish()
}

/// The `/gear/state` message of one recorded step (the record's and the
/// Python package's one builder).
pub fn gear_state(r: &crate::analysis::Record) -> GearState {
    let s = &r.state;
    GearState {
        cycle: r.cycle,
        step: r.step,
        time_s: r.time_s,
        x1_um: s[0],
        y1_um: s[1],
        x2_um: s[2],
        y2_um: s[3],
        u1_um: s[4],
        u2_um: s[5],
        x1_rate_m_per_s: s[6],
        y1_rate_m_per_s: s[7],
        x2_rate_m_per_s: s[8],
        y2_rate_m_per_s: s[9],
        u1_rate_m_per_s: s[10],
        u2_rate_m_per_s: s[11],
        dte_um: r.dte_um,
        dte_rate_m_per_s: r.dte_rate_m_per_s,
        alpha_deg: r.alpha_rad.to_degrees(),
        beta_deg: r.beta_rad.to_degrees(),
        centre_distance_um: r.centre_distance_um,
        backlash_half_um: r.backlash_half_um,
        mesh_force_n: r.mesh_force_n,
        friction_force_n: r.friction_force_n,
        mesh_state: r.mesh_state.code(),
    }
}

/// The `/run/summary` message of a run (the record's and the Python
/// package's one builder).
pub fn run_summary(
    config: &Config,
    summary: &Summary,
    precision: &str,
    lyapunov: Option<Lyapunov>,
) -> RunSummary {
    let surface = &config.surface;
    RunSummary {
        model: config.run.model.name().to_string(),
        speed_rpm: config.run.speed_rpm,
        ra_1_um: surface.ra_1_um,
        ra_2_um: surface.ra_2_um,
        dim_1: surface.dim_1,
        dim_2: surface.dim_2,
        samples: summary.samples as u64,
        dte_pp_um: summary.dte_pp_um,
        alpha_pp_deg: summary.alpha_pp_deg,
        surface_share: summary.surface_share,
        separation_share: summary.separation_share,
        back_share: summary.back_share,
        ldmf: summary.ldmf,
        poincare_distinct: summary.poincare_distinct as u32,
        precision: precision.to_string(),
        lyapunov_computed: lyapunov.is_some(),
        lyapunov_per_cycle: lyapunov.map_or(f64::NAN, |l| l.per_cycle),
        lyapunov_per_second: lyapunov.map_or(f64::NAN, |l| l.per_second),
        lyapunov_error_per_cycle: lyapunov.map_or(f64::NAN, |l| l.error_per_cycle),
        lyapunov_error_per_second: lyapunov.map_or(f64::NAN, |l| l.error_per_second),
        lyapunov_blocks: lyapunov.map_or(0, |l| l.blocks),
        common_x_max_um: summary.common_max_um[0],
        common_y_max_um: summary.common_max_um[1],
    }
}

fn fill(
    recorder: &mut Recorder,
    run: &SimulationRun<'_>,
    precision: &str,
) -> Result<(), OutputError> {
    let (config, trajectory, summary, lyapunov) =
        (run.config, run.trajectory, run.summary, run.lyapunov);
    let prefix = if run.label.is_empty() {
        String::new()
    } else {
        format!("/{}", run.label)
    };
    let state_channel = recorder.channel::<GearState>(&format!("{prefix}/gear/state"))?;
    let poincare_channel = recorder.channel::<PoincarePoint>(&format!("{prefix}/gear/poincare"))?;
    let summary_channel = recorder.channel::<RunSummary>(&format!("{prefix}/run/summary"))?;
    let spectrum_channel = recorder.channel::<DteSpectrum>(&format!("{prefix}/run/spectrum"))?;
    let first_ns = trajectory
        .records
        .first()
        .map(|r| time_ns(r.time_s))
        .unwrap_or(0);
    let last_ns = trajectory
        .records
        .last()
        .map(|r| time_ns(r.time_s))
        .unwrap_or(0);

    let attachment = if run.label.is_empty() {
        "config.toml".to_string()
    } else {
        format!("config_{}.toml", run.label)
    };
    recorder.attach(
        &attachment,
        "application/toml",
        config.to_toml().as_bytes(),
        first_ns,
    )?;

    for r in &trajectory.records {
        let t = time_ns(r.time_s);
        let message = gear_state(r);
        recorder.write(state_channel, t, &message)?;
        if r.step == 0 {
            let point = PoincarePoint {
                cycle: r.cycle,
                time_s: r.time_s,
                dte_um: r.dte_um,
                dte_rate_m_per_s: r.dte_rate_m_per_s,
            };
            recorder.write(poincare_channel, t, &point)?;
        }
    }

    let message = run_summary(config, summary, precision, lyapunov);
    recorder.write(summary_channel, last_ns, &message)?;
    let spectrum = DteSpectrum {
        frequency_order: summary.spectrum.iter().map(|s| s.0).collect(),
        amplitude_um: summary.spectrum.iter().map(|s| s.1).collect(),
    };
    recorder.write(spectrum_channel, last_ns, &spectrum)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn iso8601_utc_counts_whole_seconds_from_the_epoch() {
        assert_eq!(super::iso8601_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::iso8601_utc(1_796_830_563), "2026-12-09T15:36:03Z");
        assert_eq!(super::iso8601_utc(951_782_400), "2000-02-29T00:00:00Z");
    }
}
