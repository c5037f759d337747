//! The evidence for a finite-difference monodromy: taken again with ten
//! times the differences' step h, and at the orbit shot again with twice
//! the RK4 steps per cycle N (`sweep::orbits`).
//!
//! Where the field is smooth along the orbit the central differences err
//! by O(h²) and the fixed-step map by O(Δτ⁴) (RK4), so the three largest
//! moduli agree to well under [`MONODROMY_TOLERANCE`]. Where a stage of the
//! orbit lies within 10 h of a contact switch (the bearing damping of
//! Eq. 22 jumps at |x| = b) the differences straddle the jump and the 10 h
//! monodromy moves; where the orbit's contact times sit close to a step the
//! 2N map switches at other stages and its monodromy moves. Either says the
//! multipliers there are the method's, not the orbit's.

use super::continuation::Branch;
use super::{
    floquet, integrate_all, iteration_jobs, map_and_jacobian, plan_for, reduced, shoot_newton,
    Floquet, OrbitError, Seed, ShootingOptions, StepSensitivity,
};
use crate::model::{Config, STATE_DIM};
use crate::sweep::{Backend, MemberJob};

/// The largest spread of max |μ| over the three monodromies that still
/// counts as agreement: a thousandth of the unit circle's radius (fixed
/// before any measurement: an orbit whose |μ| is that uncertain and that
/// close to 1 has no trustworthy verdict).
pub const MONODROMY_TOLERANCE: f64 = 1.0e-3;

/// One converged orbit to check: its configuration, period, section state
/// and multipliers at (h, N); None for an orbit not found.
#[derive(Clone, Debug)]
pub struct Item {
    pub config: Config,
    pub period: u32,
    pub state: [f64; STATE_DIM],
    pub floquet: Option<Floquet>,
}

/// The step sensitivity of every item (None for one without multipliers),
/// one batch per period for the 10 h monodromies and Newton's batches at 2N.
pub fn step_sensitivity(
    backend: &mut dyn Backend,
    items: &[Item],
    options: &ShootingOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Option<StepSensitivity>>, OrbitError> {
    let mut out = vec![None; items.len()];
    let periods: std::collections::BTreeSet<u32> = items
        .iter()
        .filter(|i| i.floquet.is_some())
        .map(|i| i.period)
        .collect();
    let h = 10.0 * options.perturbation_um;
    for period in periods {
        let chosen: Vec<usize> = (0..items.len())
            .filter(|&k| items[k].floquet.is_some() && items[k].period == period)
            .collect();
        // Batch runs share their steps per cycle: one group per N.
        let mut by_steps = chosen.clone();
        by_steps.sort_by_key(|&k| items[k].config.run.steps_per_cycle);
        let mut coarse: Vec<Option<f64>> = vec![None; items.len()];
        for group in by_steps.chunk_by(|&a, &b| {
            items[a].config.run.steps_per_cycle == items[b].config.run.steps_per_cycle
        }) {
            let jobs: Vec<MemberJob> = group
                .iter()
                .flat_map(|&k| {
                    iteration_jobs(&items[k].config, &reduced(&items[k].state), h, k as u64)
                })
                .collect();
            let plan = plan_for(&items[group[0]].config, period);
            let records = integrate_all(backend, &jobs, &plan, progress)?;
            for (n, &k) in group.iter().enumerate() {
                let finals: Vec<_> = records[21 * n..21 * (n + 1)]
                    .iter()
                    .map(|r| r.final_state)
                    .collect();
                coarse[k] = map_and_jacobian(&finals, h)
                    .and_then(|(_, j)| floquet(&j, &reduced(&items[k].state)))
                    .map(|f| f.largest);
            }
        }
        // The orbit again at 2N, from this one.
        let seeds: Vec<Seed> = chosen
            .iter()
            .map(|&k| {
                let mut config = items[k].config.clone();
                config.run.steps_per_cycle *= 2;
                Seed {
                    config,
                    state: items[k].state,
                }
            })
            .collect();
        let shooting = ShootingOptions {
            periods: vec![period],
            max_iterations: options.max_iterations.min(10),
            ..options.clone()
        };
        let finer = shoot_newton(backend, &seeds, &shooting, progress)?;
        for (&k, fine) in chosen.iter().zip(finer) {
            let Some(base) = items[k].floquet.as_ref() else {
                continue;
            };
            let doubled = fine
                .floquet
                .as_ref()
                .filter(|_| fine.converged)
                .map(|f| f.largest);
            out[k] = Some(judge(base.largest, coarse[k], doubled));
        }
    }
    Ok(out)
}

/// The step sensitivity of every point of every branch that has
/// multipliers, all in the batches of one [`step_sensitivity`].
pub fn branch_sensitivity(
    backend: &mut dyn Backend,
    branches: &mut [Branch],
    configs: &[Config],
    options: &ShootingOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(), OrbitError> {
    let mut items = Vec::new();
    let mut at = Vec::new();
    for (bi, b) in branches.iter().enumerate() {
        let Some(config) = configs.iter().find(|c| c.run.model.name() == b.model) else {
            continue;
        };
        for (pi, p) in b.points.iter().enumerate() {
            let mut c = config.clone();
            c.run.speed_rpm = p.speed_rpm;
            items.push(Item {
                config: c,
                period: b.period,
                state: p.state,
                floquet: p.floquet.clone(),
            });
            at.push((bi, pi));
        }
    }
    let checked = step_sensitivity(backend, &items, options, progress)?;
    for ((bi, pi), c) in at.into_iter().zip(checked) {
        branches[bi].points[pi].step_sensitivity = c;
    }
    Ok(())
}

/// The sensitivity from max |μ| at (h, N), (10 h, N) and (h, 2N).
fn judge(base: f64, coarse: Option<f64>, doubled: Option<f64>) -> StepSensitivity {
    let change = |v: Option<f64>| v.map_or(f64::NAN, |v| (v - base).abs());
    let largest_change = change(coarse);
    let steps_change = change(doubled);
    let monodromy_spread = if largest_change.is_nan() || steps_change.is_nan() {
        f64::NAN
    } else {
        largest_change.max(steps_change)
    };
    let verdicts = [Some(base), coarse, doubled];
    let same_verdict = verdicts
        .iter()
        .flatten()
        .all(|&v| (v < 1.0) == (base < 1.0));
    StepSensitivity {
        largest_change,
        steps_change,
        monodromy_spread,
        agrees: monodromy_spread <= MONODROMY_TOLERANCE,
        same_verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::judge;

    #[test]
    fn a_missing_monodromy_makes_the_spread_unknown_not_small() {
        let s = judge(0.9, Some(0.9), None);
        assert!(s.monodromy_spread.is_nan());
        assert!(!s.agrees);
        assert!(s.same_verdict);
    }

    #[test]
    fn the_spread_is_the_larger_change_and_the_verdicts_are_compared() {
        let s = judge(0.999, Some(0.9995), Some(1.002));
        assert!((s.monodromy_spread - 0.003).abs() < 1e-12);
        assert!(!s.agrees);
        assert!(!s.same_verdict);
    }
}
