//! The brute-force bifurcation diagram a branch diagram is drawn over: each
//! model run from its start (the static equilibrium moved by `[start]`)
//! through the configuration's transient at speeds a fixed step apart, its
//! last Poincaré points q on the section (τ_c = 0, µm) kept — the sweep's
//! `/sweep/bifurcation` points, computed in one batch per model on the
//! backend (`sweep::orbits`).

use serde::Serialize;

use super::{integrate_all, member_job, OrbitError};
use crate::integrate::Start;
use crate::model::{Config, InvalidParameter};
use crate::sweep::{Backend, MemberJob, RunPlan};

/// Poincaré points kept per speed.
pub const CLOUD_POINTS: u32 = 32;

/// One speed of the brute-force diagram.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CloudColumn {
    pub model: &'static str,
    pub speed_rpm: f64,
    /// The last Poincaré points' q, µm, in cycle order (empty where the run
    /// diverged).
    pub dte_um: Vec<f64>,
}

/// The brute-force diagram of each of `models` (their configurations) over
/// `range_rpm` every `step_rpm`, [`CLOUD_POINTS`] recorded cycles per speed
/// after the transient.
pub fn cloud(
    backend: &mut dyn Backend,
    models: &[Config],
    range_rpm: (f64, f64),
    step_rpm: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<CloudColumn>, OrbitError> {
    let (low, high) = range_rpm;
    if !(step_rpm.is_finite() && step_rpm > 0.0 && (high - low) / step_rpm <= 100_000.0) {
        return Err(InvalidParameter::new(
            "--cloud",
            step_rpm,
            "a speed step in rpm > 0, at most 100000 speeds over the range",
        )
        .into());
    }
    let count = ((high - low) / step_rpm).floor() as u64 + 1;
    let speeds: Vec<f64> = (0..count).map(|k| low + k as f64 * step_rpm).collect();
    let mut out = Vec::new();
    for base in models {
        let mut c = base.clone();
        c.run.recorded_cycles = CLOUD_POINTS;
        let plan = RunPlan::new(&c, CLOUD_POINTS, 100);
        let jobs: Vec<MemberJob> = speeds
            .iter()
            .enumerate()
            .map(|(k, &speed)| {
                let mut at = c.clone();
                at.run.speed_rpm = speed;
                member_job(&at, Start::Equilibrium, k as u64, 0)
            })
            .collect();
        let records = integrate_all(backend, &jobs, &plan, progress)?;
        for (record, &speed) in records.iter().zip(&speeds) {
            let dte_um = if record.diverged_cycle.is_some() {
                Vec::new()
            } else {
                record.poincare.iter().map(|&(q, _)| q).collect()
            };
            out.push(CloudColumn {
                model: base.run.model.name(),
                speed_rpm: speed,
                dte_um,
            });
        }
    }
    Ok(out)
}
