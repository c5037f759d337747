//! The MCAP record of `gearsweep orbits --out`: the orbits shot at each
//! speed (`/orbits/orbit`), the points of every continued branch
//! (`/orbits/branch`) and the events on them or between neighbouring speeds
//! (`/orbits/event`), each at log time = its speed in seconds (as
//! `/sweep/bifurcation`), with the provenance in the `provenance` metadata
//! and the base configuration as the attachment `config.toml`.

use std::path::{Path, PathBuf};

use super::recorder::{Compression, Recorder};
use super::run_file::Provenance;
use super::schema::{OrbitBranchPoint, OrbitEvent, PeriodicOrbit};
use super::OutputError;
use crate::model::Config;
use crate::sweep::orbits::{section_dte_um, Contacts, Floquet, OrbitReport};

fn time_ns(speed_rpm: f64) -> u64 {
    (speed_rpm * 1e9).round().max(0.0) as u64
}

fn gap(c: Option<&Contacts>, pick: fn(&Contacts) -> f64) -> f64 {
    c.map_or(f64::NAN, pick)
}

fn loss_name(f: Option<&Floquet>) -> String {
    f.and_then(|f| f.loss)
        .and_then(|l| serde_json::to_value(l).ok())
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Writes `report` (of the configurations `configs`, one model's speeds
/// after another's, whose first is the base configuration) to `path`
/// through its `.partial`.
pub fn write_orbits(
    path: &Path,
    report: &OrbitReport,
    configs: &[Config],
    provenance: &Provenance,
    compression: Compression,
) -> Result<PathBuf, OutputError> {
    // An error drops the recorder, which removes the unfinished file.
    let mut recorder = Recorder::create(path, compression)?;
    recorder.metadata("provenance", provenance.entries())?;
    if let Some(base) = configs.first() {
        let first = time_ns(base.run.speed_rpm);
        recorder.attach(
            "config.toml",
            "application/toml",
            base.to_toml().as_bytes(),
            first,
        )?;
    }
    let orbits = recorder.channel::<PeriodicOrbit>("/orbits/orbit")?;
    let branches = recorder.channel::<OrbitBranchPoint>("/orbits/branch")?;
    let events = recorder.channel::<OrbitEvent>("/orbits/event")?;
    for row in &report.rows {
        let Some(o) = &row.orbit else { continue };
        let f = o.floquet.as_ref();
        let block = |b: Option<&Vec<crate::sweep::orbits::Multiplier>>| {
            b.and_then(|v| v.first()).map_or(-1.0, |m| m.modulus)
        };
        let message = PeriodicOrbit {
            model: row.model.to_string(),
            speed_rpm: row.speed_rpm,
            period: o.period,
            converged: o.converged,
            iterations: o.iterations,
            residual_um: o.residual_um,
            stable: o.converged && f.is_some_and(|f| f.stable),
            largest_multiplier: f.map_or(-1.0, |f| f.largest),
            relative_largest: block(f.and_then(|f| f.relative.as_ref())),
            common_largest: block(f.and_then(|f| f.common.as_ref())),
            loss: loss_name(f),
            multiplier_re: f
                .map_or_else(Vec::new, |f| f.multipliers.iter().map(|m| m.re).collect()),
            multiplier_im: f
                .map_or_else(Vec::new, |f| f.multipliers.iter().map(|m| m.im).collect()),
            state: o.state.to_vec(),
            step_change: o.step_sensitivity.map_or(-1.0, |s| s.largest_change),
            surface_gap_um: gap(o.contacts.as_ref(), Contacts::surface_gap_um),
            back_gap_um: gap(o.contacts.as_ref(), Contacts::back_gap_um),
            bearing_gap_um: gap(o.contacts.as_ref(), Contacts::bearing_gap_um),
            monodromy_spread: o.step_sensitivity.map_or(f64::NAN, |s| s.monodromy_spread),
        };
        recorder.write(orbits, time_ns(row.speed_rpm), &message)?;
    }
    for c in &report.crossings {
        let message = OrbitEvent {
            branch: 0,
            model: c.model.clone(),
            period: c.period,
            kind: c.describe(),
            speed_rpm: c.speed_rpm,
            source: "bisection".to_string(),
        };
        recorder.write(events, time_ns(c.speed_rpm), &message)?;
    }
    for (index, b) in report.branches.iter().enumerate() {
        let config = configs.iter().find(|c| c.run.model.name() == b.model);
        for p in &b.points {
            let message = OrbitBranchPoint {
                branch: index as u32,
                model: b.model.to_string(),
                period: b.period,
                direction: b.direction,
                speed_rpm: p.speed_rpm,
                dte_um: config.map_or(f64::NAN, |c| section_dte_um(c, p.speed_rpm, &p.state)),
                stable: p.stable(),
                largest_multiplier: p.floquet.as_ref().map_or(-1.0, |f| f.largest),
                smooth: p.smooth,
                state: p.state.to_vec(),
                surface_gap_um: gap(p.contacts.as_ref(), Contacts::surface_gap_um),
                back_gap_um: gap(p.contacts.as_ref(), Contacts::back_gap_um),
                bearing_gap_um: gap(p.contacts.as_ref(), Contacts::bearing_gap_um),
                monodromy_spread: p.step_sensitivity.map_or(f64::NAN, |s| s.monodromy_spread),
            };
            recorder.write(branches, time_ns(p.speed_rpm), &message)?;
        }
        for e in &b.events {
            let message = OrbitEvent {
                branch: index as u32,
                model: b.model.to_string(),
                period: b.period,
                kind: e.kind.clone(),
                speed_rpm: e.speed_rpm,
                source: "branch".to_string(),
            };
            recorder.write(events, time_ns(e.speed_rpm), &message)?;
        }
    }
    recorder.finish()
}
