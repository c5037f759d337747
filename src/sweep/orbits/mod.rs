//! Periodic orbits by shooting and their Floquet multipliers (docs/MODEL.md,
//! "Periodic orbits and their stability").
//!
//! The stroboscopic map P takes the state at the start of a mesh cycle
//! (τ_c = 0, the Poincaré section) to the state one cycle later under the
//! fixed-step RK4 of a run; a period-n orbit is a fixed point of Pⁿ. Newton's
//! method solves Pⁿ(x) − x = 0 over the ten states that carry force (the mean
//! rotation m and its rate are free: nothing depends on them, and they are
//! left out as the Lyapunov exponent leaves them out):
//! ```text
//! J = DPⁿ(x)            (central differences: x ± h e_j, j = 1 … 10)
//! (J − I) δ = −(Pⁿ(x) − x),  x ← x + δ
//! ```
//! Every trajectory of an iteration — the base and the twenty perturbed ones
//! of every member — is one batch on a sweep backend (`sweep::Backend`), the
//! pipeline a sweep uses. At the converged orbit J is the monodromy matrix of
//! the map; its eigenvalues are the Floquet multipliers. The orbit is stable
//! when every multiplier lies inside the unit circle; it loses stability by a
//! fold (a multiplier through +1), a period doubling (through −1) or a
//! Neimark–Sacker bifurcation (a complex pair through the circle). Only the
//! roll argument of the WM surface gives a periodic excitation; under the
//! time argument the map changes from cycle to cycle and has no fixed point.

use nalgebra::{SMatrix, SVector};
use serde::Serialize;

use super::grid::MAX_AXES;
use super::{Backend, BackendError, MemberJob, MemberSpec, RunPlan};
use crate::analysis::modes::FORCED;
use crate::integrate::Start;
use crate::model::backlash::WmArgument;
use crate::model::{Config, InvalidParameter, STATE_DIM};

mod cloud;
mod contacts;
mod continuation;
mod evidence;
mod floquet;
mod locate;

pub use cloud::{cloud, CloudColumn, CLOUD_POINTS};
pub use contacts::{orbit_contacts, Contacts, BEARINGS};
pub use continuation::{
    continue_branches, doubled_orbit, section_dte_um, Branch, BranchEvent, BranchPoint,
    ContinuationOptions,
};
pub use evidence::MONODROMY_TOLERANCE;
pub use floquet::{floquet, Floquet, Loss, Multiplier};
pub use locate::{locate, run, Afterwards, Crossing, OrbitReport, OrbitRow, Work};

type Matrix10 = SMatrix<f64, 10, 10>;
type Vector10 = SVector<f64, 10>;

/// How the fixed points are sought.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShootingOptions {
    /// Periods n to try, in mesh cycles, in order; a member stops at the
    /// first that converges.
    pub periods: Vec<u32>,
    /// Newton has converged when every component of Pⁿ(x) − x is below
    /// this, µm (rates divided by 2π, µm per radian of the mesh phase).
    pub tolerance_um: f64,
    pub max_iterations: u32,
    /// The central differences' step h, µm (rates: 2π h).
    pub perturbation_um: f64,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        ShootingOptions {
            periods: vec![1],
            tolerance_um: 1.0e-8,
            max_iterations: 30,
            perturbation_um: 1.0e-5,
        }
    }
}

impl ShootingOptions {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        if self.periods.is_empty() || self.periods.iter().any(|&n| n == 0 || n > 64) {
            let text: Vec<String> = self.periods.iter().map(|n| n.to_string()).collect();
            return Err(InvalidParameter::new(
                "--period",
                text.join(","),
                "periods of 1 to 64 mesh cycles",
            ));
        }
        let positive = |name: &str, v: f64, high: f64| {
            if v.is_finite() && v > 0.0 && v <= high {
                Ok(())
            } else {
                Err(InvalidParameter::new(
                    name,
                    v,
                    format!("0 < value ≤ {high}"),
                ))
            }
        };
        positive("--tolerance", self.tolerance_um, 1.0)?;
        positive("--perturbation", self.perturbation_um, 1.0)?;
        if self.max_iterations == 0 || self.max_iterations > 1000 {
            return Err(InvalidParameter::new(
                "--iterations",
                self.max_iterations,
                "1 to 1000",
            ));
        }
        Ok(())
    }
}

/// Where a periodic orbit is sought: a configuration and a state on (or
/// near) the section.
#[derive(Clone, Debug, PartialEq)]
pub struct Seed {
    pub config: Config,
    pub state: [f64; STATE_DIM],
}

/// What shooting found for one seed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Orbit {
    /// The period tried last (the one found, where it converged).
    pub period: u32,
    pub converged: bool,
    pub iterations: u32,
    /// max |Pⁿ(x) − x| at the last iterate, µm (rates over 2π).
    pub residual_um: f64,
    /// The section state of the orbit (the last iterate), m and m′ zero.
    pub state: [f64; STATE_DIM],
    /// The multipliers at the last iterate (of the orbit, where it
    /// converged).
    pub floquet: Option<Floquet>,
    /// The evidence for the differences' step: the monodromy taken again
    /// with a step ten times larger at the converged orbit. Near a contact
    /// switch the map is not smooth and the two disagree.
    pub step_sensitivity: Option<StepSensitivity>,
    /// The contacts the converged orbit makes over its period.
    pub contacts: Option<Contacts>,
    /// Why it stopped, where it did not converge.
    pub failure: Option<String>,
}

/// How the largest multiplier moves when the monodromy is taken with ten
/// times the differences' step h, and at the orbit shot again with twice
/// the RK4 steps per cycle N (docs/MODEL.md, "Periodic orbits and their
/// stability").
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepSensitivity {
    /// |max |μ|(10 h, N) − max |μ|(h, N)|.
    pub largest_change: f64,
    /// |max |μ|(h, 2N) − max |μ|(h, N)|; NaN where no orbit was found at
    /// 2N from this one.
    pub steps_change: f64,
    /// The monodromy's spread: the larger of the two (NaN as above).
    pub monodromy_spread: f64,
    /// Whether the spread is within [`MONODROMY_TOLERANCE`].
    pub agrees: bool,
    /// Whether every available monodromy calls the orbit stable, or every
    /// one unstable.
    pub same_verdict: bool,
}

/// A run could not be shot.
#[derive(Debug, thiserror::Error)]
pub enum OrbitError {
    #[error(transparent)]
    Invalid(#[from] InvalidParameter),
    #[error(transparent)]
    Backend(#[from] BackendError),
}

impl OrbitError {
    /// Whether the run's stop was requested (not a failure).
    pub fn is_stop(&self) -> bool {
        matches!(
            self,
            OrbitError::Backend(BackendError::Stopped | BackendError::StoppedAfter(_))
        )
    }
}

/// A backend that asks `stop` before (and, where the backend can, during)
/// every chunk: an orbit computation's batches end once it is requested.
pub struct Stopping<'a> {
    pub inner: &'a mut dyn Backend,
    pub stop: crate::sweep::StopToken,
}

impl Backend for Stopping<'_> {
    fn info(&self) -> crate::sweep::BackendInfo {
        self.inner.info()
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        self.inner.max_chunk_members(plan)
    }

    fn stage_table_bytes(&self, plan: &RunPlan, members: u64, tables: u64) -> u64 {
        self.inner.stage_table_bytes(plan, members, tables)
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<crate::sweep::MemberRecord>, BackendError> {
        self.inner.integrate_until(jobs, plan, progress, &self.stop)
    }

    fn take_notices(&mut self) -> Vec<String> {
        self.inner.take_notices()
    }
}

/// Refuses a configuration whose excitation is not periodic in the mesh
/// cycle (the time argument of the WM surface).
pub fn check_periodic(config: &Config) -> Result<(), InvalidParameter> {
    if config.surface.wm_argument == WmArgument::Time {
        return Err(InvalidParameter::new(
            "surface.wm_argument",
            "time",
            "\"roll\" for periodic orbits: under the time argument the surface heights change from cycle to cycle and the stroboscopic map has no fixed point",
        ));
    }
    Ok(())
}

/// The scale of component j of the reduced state: 1 for a displacement, 2π
/// for a rate (µm per mesh period; as the Lyapunov exponent scales it).
fn scale(j: usize) -> f64 {
    if j < 5 {
        1.0
    } else {
        std::f64::consts::TAU
    }
}

fn reduced(state: &[f64; STATE_DIM]) -> Vector10 {
    Vector10::from_fn(|i, _| state[FORCED[i]])
}

fn full(x: &Vector10) -> [f64; STATE_DIM] {
    let mut s = [0.0; STATE_DIM];
    for (i, &k) in FORCED.iter().enumerate() {
        s[k] = x[i];
    }
    s
}

/// The job of one trajectory of an orbit computation: `config` from
/// `start`, as member `index` and start `start_index` of its batch.
fn member_job(config: &Config, start: Start, index: u64, start_index: u32) -> MemberJob {
    MemberJob {
        spec: MemberSpec {
            index,
            model: config.run.model,
            speed_rpm: config.run.speed_rpm,
            ra_um: config.surface.ra_1_um,
            dim: config.surface.dim_1,
            coords: [0.0; MAX_AXES],
            start: start_index,
            branch: 0,
        },
        config: config.clone(),
        start,
    }
}

/// The jobs of one Newton iteration of one member: its base state, then
/// x ± h e_j for j = 1 … 10.
fn iteration_jobs(config: &Config, x: &Vector10, h: f64, index: u64) -> Vec<MemberJob> {
    let job = |k: u32, state: Vector10| member_job(config, Start::State(full(&state)), index, k);
    let mut jobs = vec![job(0, *x)];
    for j in 0..10 {
        for sign in [1.0, -1.0] {
            let mut moved = *x;
            moved[j] += sign * h * scale(j);
            jobs.push(job(jobs.len() as u32, moved));
        }
    }
    jobs
}

/// Every job of one batch on `backend`, in chunks it takes; the records in
/// the order of `jobs`.
fn integrate_all(
    backend: &mut dyn Backend,
    jobs: &[MemberJob],
    plan: &RunPlan,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<crate::sweep::MemberRecord>, OrbitError> {
    let mut records = Vec::with_capacity(jobs.len());
    for chunk in jobs.chunks(backend.max_chunk_members(plan).max(1)) {
        records.extend(backend.integrate(chunk, plan, progress)?);
    }
    Ok(records)
}

/// A final state as a section state: the free rotation m, m′ set to zero.
fn section(mut state: [f64; STATE_DIM]) -> [f64; STATE_DIM] {
    state[5] = 0.0;
    state[11] = 0.0;
    state
}

/// Pⁿ at the base state and the central-difference Jacobian, from the 21
/// final states of one member's jobs; None where a trajectory diverged.
fn map_and_jacobian(finals: &[Option<[f64; STATE_DIM]>], h: f64) -> Option<(Vector10, Matrix10)> {
    let at = |k: usize| finals[k].as_ref().map(reduced);
    let base = at(0)?;
    let mut jacobian = Matrix10::zeros();
    for j in 0..10 {
        let (up, down) = (at(1 + 2 * j)?, at(2 + 2 * j)?);
        let column = (up - down) / (2.0 * h * scale(j));
        jacobian.set_column(j, &column);
    }
    Some((base, jacobian))
}

/// The scaled residual max |(Pⁿ(x) − x)_j| / scale_j.
fn residual(map: &Vector10, x: &Vector10) -> f64 {
    (0..10)
        .map(|j| ((map[j] - x[j]) / scale(j)).abs())
        .fold(0.0, f64::max)
}

/// The plan of one batch: n recorded cycles from each start, no transient.
fn plan_for(config: &Config, period: u32) -> RunPlan {
    let mut c = config.clone();
    c.run.transient_cycles = 0;
    c.run.recorded_cycles = period;
    RunPlan::new(&c, 1, period.max(1))
}

/// One member's Newton state.
struct Newton {
    seed: Vector10,
    x: Vector10,
    period_index: usize,
    iterations: u32,
    done: Option<Orbit>,
}

/// Shoots every seed for the periods of `options`, all members of an
/// iteration in one batch per period on `backend` (members with different
/// periods run in different batches, since a batch shares its cycle count),
/// and checks each converged orbit's monodromy against a ten times larger
/// differences' step and twice the steps per cycle
/// ([`StepSensitivity`]).
pub fn shoot(
    backend: &mut dyn Backend,
    seeds: &[Seed],
    options: &ShootingOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Orbit>, OrbitError> {
    let mut orbits = shoot_newton(backend, seeds, options, progress)?;
    let items: Vec<evidence::Item> = orbits
        .iter()
        .zip(seeds)
        .map(|(o, s)| evidence::Item {
            config: s.config.clone(),
            period: o.period,
            state: o.state,
            floquet: o.floquet.clone().filter(|_| o.converged),
        })
        .collect();
    let checked = evidence::step_sensitivity(backend, &items, options, progress)?;
    for ((o, c), s) in orbits.iter_mut().zip(checked).zip(seeds) {
        o.step_sensitivity = c;
        if o.converged {
            o.contacts = orbit_contacts(&s.config, o.period, &o.state);
        }
    }
    Ok(orbits)
}

/// As [`shoot`], without the check of the monodromy.
pub(crate) fn shoot_newton(
    backend: &mut dyn Backend,
    seeds: &[Seed],
    options: &ShootingOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Orbit>, OrbitError> {
    options.validate()?;
    for seed in seeds {
        check_periodic(&seed.config)?;
    }
    let h = options.perturbation_um;
    let mut members: Vec<Newton> = seeds
        .iter()
        .map(|s| Newton {
            seed: reduced(&s.state),
            x: reduced(&s.state),
            period_index: 0,
            iterations: 0,
            done: None,
        })
        .collect();
    while members.iter().any(|m| m.done.is_none()) {
        // The members still running, grouped by their current period.
        for (pi, &period) in options.periods.iter().enumerate() {
            let active: Vec<usize> = (0..members.len())
                .filter(|&i| members[i].done.is_none() && members[i].period_index == pi)
                .collect();
            if active.is_empty() {
                continue;
            }
            let jobs: Vec<MemberJob> = active
                .iter()
                .flat_map(|&i| iteration_jobs(&seeds[i].config, &members[i].x, h, i as u64))
                .collect();
            let plan = plan_for(&seeds[active[0]].config, period);
            let records = integrate_all(backend, &jobs, &plan, progress)?;
            for (k, &i) in active.iter().enumerate() {
                let finals: Vec<_> = records[21 * k..21 * (k + 1)]
                    .iter()
                    .map(|r| r.final_state)
                    .collect();
                step(&mut members[i], &finals, period, options);
            }
        }
    }
    let orbits: Vec<Orbit> = members
        .into_iter()
        .map(|m| {
            m.done
                .expect("invariant: the loop ends when every member is done")
        })
        .collect();
    Ok(orbits)
}

/// One Newton iteration of member `m` from its batch's final states: done
/// (converged, or out of iterations, or diverged) or moved to its next
/// iterate; a member that failed at one period goes on at the next.
fn step(m: &mut Newton, finals: &[Option<[f64; STATE_DIM]>], period: u32, o: &ShootingOptions) {
    m.iterations += 1;
    let outcome = match map_and_jacobian(finals, o.perturbation_um) {
        None => Err("a trajectory of the iteration diverged".to_string()),
        Some((map, jacobian)) => {
            let r = residual(&map, &m.x);
            if r <= o.tolerance_um {
                Ok(Some(orbit(
                    m,
                    period,
                    r,
                    true,
                    floquet(&jacobian, &m.x),
                    None,
                )))
            } else if m.iterations >= o.max_iterations {
                let why = format!(
                    "no convergence in {} iterations (residual {r:.3e} µm)",
                    m.iterations
                );
                Ok(Some(orbit(
                    m,
                    period,
                    r,
                    false,
                    floquet(&jacobian, &m.x),
                    Some(why),
                )))
            } else {
                let a = jacobian - Matrix10::identity();
                match a.lu().solve(&(m.x - map)) {
                    Some(delta) if delta.iter().all(|v| v.is_finite()) => {
                        // At most 10 µm per iteration: far from an orbit
                        // a full step can jump out of the bounded region.
                        let size = (0..10)
                            .map(|j| (delta[j] / scale(j)).abs())
                            .fold(0.0, f64::max);
                        m.x += delta * (10.0 / size).min(1.0);
                        Ok(None)
                    }
                    _ => Err("J − I is singular (a multiplier at +1)".to_string()),
                }
            }
        }
    };
    let finished = match outcome {
        Ok(done) => done,
        Err(why) => Some(orbit(m, period, f64::NAN, false, None, Some(why))),
    };
    if let Some(found) = finished {
        if !found.converged && m.period_index + 1 < o.periods.len() {
            // The next period starts again from the seed.
            m.period_index += 1;
            m.iterations = 0;
            m.x = m.seed;
        } else {
            m.done = Some(found);
        }
    }
}

fn orbit(
    m: &Newton,
    period: u32,
    residual_um: f64,
    converged: bool,
    floquet: Option<Floquet>,
    failure: Option<String>,
) -> Orbit {
    Orbit {
        period,
        converged,
        iterations: m.iterations,
        residual_um,
        state: full(&m.x),
        floquet,
        step_sensitivity: None,
        contacts: None,
        failure,
    }
}

/// Seeds on the brute-force attractors: each configuration run from its
/// start (the static equilibrium moved by `[start]`) through its transient
/// cycles and one more, all in one batch; None where it diverged.
pub fn attractor_seeds(
    backend: &mut dyn Backend,
    configs: &[Config],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Option<Seed>>, OrbitError> {
    // One batch per distinct transient (a batch shares its plan).
    let mut order: Vec<usize> = (0..configs.len()).collect();
    order.sort_by_key(|&i| configs[i].run.transient_cycles);
    let mut found: Vec<Option<Seed>> = vec![None; configs.len()];
    for group in
        order.chunk_by(|&a, &b| configs[a].run.transient_cycles == configs[b].run.transient_cycles)
    {
        let mut c = configs[group[0]].clone();
        c.run.recorded_cycles = 1;
        let plan = RunPlan::new(&c, 1, 100);
        let jobs: Vec<MemberJob> = group
            .iter()
            .map(|&i| member_job(&configs[i], Start::Equilibrium, i as u64, 0))
            .collect();
        let records = integrate_all(backend, &jobs, &plan, progress)?;
        for (&i, record) in group.iter().zip(records) {
            found[i] = record.final_state.map(|state| Seed {
                config: configs[i].clone(),
                state: section(state),
            });
        }
    }
    Ok(found)
}
