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

use nalgebra::{Complex, DMatrix, SMatrix, SVector};
use serde::Serialize;

use super::grid::MAX_AXES;
use super::{Backend, BackendError, MemberJob, MemberSpec, RunPlan};
use crate::analysis::modes::{eigenvalues, FORCED};
use crate::integrate::Start;
use crate::model::backlash::WmArgument;
use crate::model::{Config, InvalidParameter, STATE_DIM};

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

/// How an orbit loses (or has lost) its stability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Loss {
    /// A real multiplier beyond +1.
    Fold,
    /// A real multiplier beyond −1.
    PeriodDoubling,
    /// A complex pair outside the unit circle.
    NeimarkSacker,
    /// A real multiplier beyond +1 in the common mode of an orbit on the
    /// symmetric subspace: the subspace is invariant, so the +1 crossing is
    /// a pitchfork that breaks the symmetry, not a fold.
    SymmetryBreaking,
}

/// A Floquet multiplier.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Multiplier {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
}

impl Multiplier {
    /// Whether it is one of a complex pair: an imaginary part above 1e-5 of
    /// the modulus. The monodromy's central differences round at about
    /// 1e-9, and a real multiplier of a near-degenerate cluster (the
    /// bearing modes come in threes) splits into a pair by more than that:
    /// −1.0000763 ± 1.7e-9 i at the traditional model's period doubling
    /// near 2924 rpm.
    pub fn is_complex(&self) -> bool {
        self.im.abs() > 1e-5 * self.modulus
    }
}

impl From<Complex<f64>> for Multiplier {
    fn from(z: Complex<f64>) -> Multiplier {
        Multiplier {
            re: z.re,
            im: z.im,
            modulus: z.norm(),
        }
    }
}

/// The multipliers of an orbit, largest modulus first, and what they say.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Floquet {
    pub multipliers: Vec<Multiplier>,
    /// With identical gears and bearings and an orbit on the symmetric
    /// subspace the monodromy splits: the multipliers of the relative motion
    /// (x1 − x2, y1 − y2, r and rates) and of the common mode (x1 + x2,
    /// y1 + y2 and rates). None where it does not split.
    pub relative: Option<Vec<Multiplier>>,
    pub common: Option<Vec<Multiplier>>,
    pub stable: bool,
    /// The largest modulus.
    pub largest: f64,
    /// How the largest multiplier leaves the circle, where it does.
    pub loss: Option<Loss>,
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
    /// Why it stopped, where it did not converge.
    pub failure: Option<String>,
}

/// How the largest multiplier moves when the monodromy is taken with ten
/// times the step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepSensitivity {
    /// |max |μ|(10 h) − max |μ|(h)|.
    pub largest_change: f64,
    /// Whether both steps call the orbit stable, or both unstable.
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

/// The jobs of one Newton iteration of one member: its base state, then
/// x ± h e_j for j = 1 … 10.
fn iteration_jobs(config: &Config, x: &Vector10, h: f64, index: u64) -> Vec<MemberJob> {
    let spec = |start: u32| MemberSpec {
        index,
        model: config.run.model,
        speed_rpm: config.run.speed_rpm,
        ra_um: config.surface.ra_1_um,
        dim: config.surface.dim_1,
        coords: [0.0; MAX_AXES],
        start,
        branch: 0,
    };
    let job = |start: u32, state: Vector10| MemberJob {
        spec: spec(start),
        config: config.clone(),
        start: Start::State(full(&state)),
    };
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
/// periods run in different batches, since a batch shares its cycle count).
pub fn shoot(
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
            let mut records = Vec::with_capacity(jobs.len());
            for chunk in jobs.chunks(backend.max_chunk_members(&plan).max(21)) {
                records.extend(backend.integrate(chunk, &plan, progress)?);
            }
            for (k, &i) in active.iter().enumerate() {
                let finals: Vec<_> = records[21 * k..21 * (k + 1)]
                    .iter()
                    .map(|r| r.final_state)
                    .collect();
                step(&mut members[i], &finals, period, options);
            }
        }
    }
    let mut orbits: Vec<Orbit> = members
        .into_iter()
        .map(|m| {
            m.done
                .expect("invariant: the loop ends when every member is done")
        })
        .collect();
    step_sensitivity(backend, seeds, &mut orbits, options, progress)?;
    Ok(orbits)
}

/// Takes the monodromy of every converged orbit again with ten times the
/// step, one batch per period, and records how far the multipliers moved.
fn step_sensitivity(
    backend: &mut dyn Backend,
    seeds: &[Seed],
    orbits: &mut [Orbit],
    options: &ShootingOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(), OrbitError> {
    let h = 10.0 * options.perturbation_um;
    let periods: std::collections::BTreeSet<u32> = orbits
        .iter()
        .filter(|o| o.converged)
        .map(|o| o.period)
        .collect();
    for period in periods {
        let chosen: Vec<usize> = (0..orbits.len())
            .filter(|&i| orbits[i].converged && orbits[i].period == period)
            .collect();
        let jobs: Vec<MemberJob> = chosen
            .iter()
            .flat_map(|&i| {
                iteration_jobs(&seeds[i].config, &reduced(&orbits[i].state), h, i as u64)
            })
            .collect();
        let plan = plan_for(&seeds[chosen[0]].config, period);
        let mut records = Vec::with_capacity(jobs.len());
        for chunk in jobs.chunks(backend.max_chunk_members(&plan).max(21)) {
            records.extend(backend.integrate(chunk, &plan, progress)?);
        }
        for (k, &i) in chosen.iter().enumerate() {
            let finals: Vec<_> = records[21 * k..21 * (k + 1)]
                .iter()
                .map(|r| r.final_state)
                .collect();
            let coarse = map_and_jacobian(&finals, h)
                .and_then(|(_, j)| floquet(&j, &reduced(&orbits[i].state)));
            let fine = orbits[i].floquet.as_ref();
            orbits[i].step_sensitivity = match (coarse, fine) {
                (Some(c), Some(f)) => Some(StepSensitivity {
                    largest_change: (c.largest - f.largest).abs(),
                    same_verdict: c.stable == f.stable,
                }),
                _ => None,
            };
        }
    }
    Ok(())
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
        failure,
    }
}

/// The symmetric-subspace / common-mode basis of the reduced state
/// (positions and rates alike), relative coordinates first.
fn exchange_basis() -> DMatrix<f64> {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let position: [[f64; 5]; 5] = [
        [h, 0.0, -h, 0.0, 0.0],
        [0.0, h, 0.0, -h, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
        [h, 0.0, h, 0.0, 0.0],
        [0.0, h, 0.0, h, 0.0],
    ];
    // Columns: relative positions (3), relative rates (3), common positions
    // (2), common rates (2).
    let order: [(usize, usize); 10] = [
        (0, 0),
        (1, 0),
        (2, 0),
        (0, 5),
        (1, 5),
        (2, 5),
        (3, 0),
        (4, 0),
        (3, 5),
        (4, 5),
    ];
    DMatrix::from_fn(10, 10, |i, j| {
        let (vector, offset) = order[j];
        if i >= offset && i < offset + 5 {
            position[vector][i - offset]
        } else {
            0.0
        }
    })
}

fn sorted(values: impl IntoIterator<Item = Complex<f64>>) -> Vec<Multiplier> {
    let mut out: Vec<Multiplier> = values.into_iter().map(Multiplier::from).collect();
    out.sort_by(|a, b| b.modulus.total_cmp(&a.modulus).then(b.im.total_cmp(&a.im)));
    out
}

/// The Floquet multipliers of monodromy `jacobian` at section state `x`.
pub fn floquet(jacobian: &Matrix10, x: &Vector10) -> Option<Floquet> {
    let j = DMatrix::from_fn(10, 10, |r, c| jacobian[(r, c)]);
    let multipliers = sorted(eigenvalues(&j)?);
    let b = exchange_basis();
    let t = b.transpose() * &j * &b;
    let coupling = t
        .view((0, 6), (6, 4))
        .amax()
        .max(t.view((6, 0), (4, 6)).amax());
    let on_subspace = (x[0] + x[2]).abs().max((x[1] + x[3]).abs()) <= 1e-9;
    let (relative, common) = if on_subspace && coupling <= 1e-7 * t.amax() {
        (
            eigenvalues(&t.view((0, 0), (6, 6)).into_owned()).map(sorted),
            eigenvalues(&t.view((6, 6), (4, 4)).into_owned()).map(sorted),
        )
    } else {
        (None, None)
    };
    let largest = multipliers.first().map_or(0.0, |m| m.modulus);
    let common_leads = common
        .as_ref()
        .and_then(|c| c.first())
        .is_some_and(|c| c.modulus >= largest * (1.0 - 1e-12));
    let loss = multipliers.first().filter(|m| m.modulus > 1.0).map(|m| {
        if m.is_complex() {
            Loss::NeimarkSacker
        } else if m.re > 0.0 && common_leads {
            Loss::SymmetryBreaking
        } else if m.re > 0.0 {
            Loss::Fold
        } else {
            Loss::PeriodDoubling
        }
    });
    Some(Floquet {
        multipliers,
        relative,
        common,
        stable: largest < 1.0,
        largest,
        loss,
    })
}

/// Seeds on the brute-force attractors: each configuration run from its
/// start (the static equilibrium moved by `[start]`) through its transient
/// cycles and one more, all in one batch; None where it diverged.
pub fn attractor_seeds(
    backend: &mut dyn Backend,
    configs: &[Config],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Option<Seed>>, OrbitError> {
    let mut seeds = Vec::with_capacity(configs.len());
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
            .map(|&i| {
                let config = &configs[i];
                MemberJob {
                    spec: MemberSpec {
                        index: i as u64,
                        model: config.run.model,
                        speed_rpm: config.run.speed_rpm,
                        ra_um: config.surface.ra_1_um,
                        dim: config.surface.dim_1,
                        coords: [0.0; MAX_AXES],
                        start: 0,
                        branch: 0,
                    },
                    config: config.clone(),
                    start: Start::Equilibrium,
                }
            })
            .collect();
        let mut records = Vec::with_capacity(jobs.len());
        for chunk in jobs.chunks(backend.max_chunk_members(&plan).max(1)) {
            records.extend(backend.integrate(chunk, &plan, progress)?);
        }
        for (&i, record) in group.iter().zip(records) {
            found[i] = record.final_state.map(|state| {
                let mut state = state;
                // The free rotation is left out of the section state.
                state[5] = 0.0;
                state[11] = 0.0;
                Seed {
                    config: configs[i].clone(),
                    state,
                }
            });
        }
    }
    seeds.extend(found);
    Ok(seeds)
}

/// A change of stability of one period's orbit between two speeds, located
/// by bisection.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    pub model: String,
    pub period: u32,
    /// The middle of the final bracket, rpm.
    pub speed_rpm: f64,
    /// The final bracket, rpm: its ends' orbits differ in stability.
    pub bracket_rpm: (f64, f64),
    /// Whether the orbit is stable at the bracket's lower end.
    pub stable_below: bool,
    /// How the largest multiplier leaves the circle at the unstable end.
    pub loss: Option<Loss>,
    /// That multiplier.
    pub leading: Option<Multiplier>,
    pub bisections: u32,
    /// Why the bisection stopped before the width, where it did (the orbit
    /// not found at a middle speed: it may end there, in a fold).
    pub stopped: Option<String>,
}

impl Crossing {
    pub fn describe(&self) -> String {
        let kind = match self.loss {
            Some(Loss::Fold) => "fold (+1)",
            Some(Loss::PeriodDoubling) => "period doubling (−1)",
            Some(Loss::NeimarkSacker) => "Neimark–Sacker (complex pair)",
            Some(Loss::SymmetryBreaking) => "symmetry breaking (+1 in the common mode)",
            None => "stability change",
        };
        let side = if self.stable_below {
            "stable below, unstable above"
        } else {
            "unstable below, stable above"
        };
        match &self.stopped {
            Some(why) => format!("{kind}, {side}; {why}"),
            None => format!("{kind}, {side}"),
        }
    }
}

/// One bracket under bisection: its ends (speed, orbit) and its model's
/// configuration.
struct Bracket {
    config: Config,
    low: (f64, Orbit),
    high: (f64, Orbit),
    bisections: u32,
    stopped: Option<String>,
}

fn stable(o: &Orbit) -> bool {
    o.floquet.as_ref().is_some_and(|f| f.stable)
}

/// Locates, to `width` rpm, every change of stability between neighbours of
/// `orbits` (in their order: one model's speeds after another's) that
/// converged with one period: each round shoots the middle speed of every
/// open bracket, seeded with the orbit at the bracket's lower end, in one
/// batch, and keeps the half whose ends still differ.
pub fn locate(
    backend: &mut dyn Backend,
    orbits: &[(Config, Orbit)],
    options: &ShootingOptions,
    width: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Crossing>, OrbitError> {
    let mut brackets: Vec<Bracket> = orbits
        .windows(2)
        .filter(|w| {
            let ((a, oa), (b, ob)) = (&w[0], &w[1]);
            a.run.model == b.run.model
                && oa.converged
                && ob.converged
                && oa.period == ob.period
                && stable(oa) != stable(ob)
        })
        .map(|w| {
            let (low, high) = if w[0].0.run.speed_rpm <= w[1].0.run.speed_rpm {
                (&w[0], &w[1])
            } else {
                (&w[1], &w[0])
            };
            Bracket {
                config: low.0.clone(),
                low: (low.0.run.speed_rpm, low.1.clone()),
                high: (high.0.run.speed_rpm, high.1.clone()),
                bisections: 0,
                stopped: None,
            }
        })
        .collect();
    loop {
        let open: Vec<usize> = (0..brackets.len())
            .filter(|&i| {
                brackets[i].stopped.is_none() && brackets[i].high.0 - brackets[i].low.0 > width
            })
            .collect();
        if open.is_empty() {
            break;
        }
        // Each middle speed is shot from both ends' orbits; the lower end's
        // result is kept where it converged, the upper end's otherwise.
        let seeds: Vec<Seed> = open
            .iter()
            .flat_map(|&i| {
                let b = &brackets[i];
                let mut config = b.config.clone();
                config.run.speed_rpm = 0.5 * (b.low.0 + b.high.0);
                [b.low.1.state, b.high.1.state].map(|state| Seed {
                    config: config.clone(),
                    state,
                })
            })
            .collect();
        let periods: std::collections::BTreeSet<u32> =
            open.iter().map(|&i| brackets[i].low.1.period).collect();
        for period in periods {
            let members: Vec<usize> = (0..open.len())
                .filter(|&k| brackets[open[k]].low.1.period == period)
                .collect();
            let batch: Vec<Seed> = members
                .iter()
                .flat_map(|&k| [seeds[2 * k].clone(), seeds[2 * k + 1].clone()])
                .collect();
            let options = ShootingOptions {
                periods: vec![period],
                ..options.clone()
            };
            let found = shoot(backend, &batch, &options, progress)?;
            for (n, &k) in members.iter().enumerate() {
                let b = &mut brackets[open[k]];
                let middle = seeds[2 * k].config.run.speed_rpm;
                b.bisections += 1;
                let (from_low, from_high) = (&found[2 * n], &found[2 * n + 1]);
                let orbit = if from_low.converged {
                    from_low
                } else {
                    from_high
                };
                if !orbit.converged {
                    b.stopped = Some(format!(
                        "no period-{period} orbit found at {middle:.3} rpm from either end's"
                    ));
                } else if stable(orbit) == stable(&b.low.1) {
                    b.low = (middle, orbit.clone());
                } else {
                    b.high = (middle, orbit.clone());
                }
            }
        }
    }
    Ok(brackets
        .into_iter()
        .map(|b| {
            let stable_below = stable(&b.low.1);
            let unstable = if stable_below { &b.high.1 } else { &b.low.1 };
            let leading = unstable
                .floquet
                .as_ref()
                .and_then(|f| f.multipliers.first().copied());
            Crossing {
                model: b.config.run.model.name().to_string(),
                period: b.low.1.period,
                speed_rpm: 0.5 * (b.low.0 + b.high.0),
                bracket_rpm: (b.low.0, b.high.0),
                stable_below,
                loss: unstable.floquet.as_ref().and_then(|f| f.loss),
                leading,
                bisections: b.bisections,
                stopped: b.stopped,
            }
        })
        .collect())
}

/// One configuration's row of an orbits run: the orbit shot from its
/// attractor, or None where the transient diverged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrbitRow {
    pub model: &'static str,
    pub speed_rpm: f64,
    pub orbit: Option<Orbit>,
}

/// What `gearsweep orbits` prints and the Python package returns.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrbitReport {
    pub options: ShootingOptions,
    pub rows: Vec<OrbitRow>,
    /// With a width to locate to: the changes of stability.
    pub crossings: Vec<Crossing>,
}

/// Seeds every configuration on its attractor, shoots them all, and with
/// `locate` (a width, rpm) locates the changes of stability between
/// neighbours (`configs` in their order: one model's speeds after
/// another's).
pub fn run(
    backend: &mut dyn Backend,
    configs: &[Config],
    options: &ShootingOptions,
    locate_to: Option<f64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<OrbitReport, OrbitError> {
    options.validate()?;
    if let Some(width) = locate_to {
        if !(width.is_finite() && width > 0.0) {
            return Err(InvalidParameter::new("--locate", width, "a width in rpm > 0").into());
        }
    }
    for c in configs {
        check_periodic(c)?;
    }
    let seeds = attractor_seeds(backend, configs, progress)?;
    let shootable: Vec<Seed> = seeds.iter().flatten().cloned().collect();
    let mut found = shoot(backend, &shootable, options, progress)?.into_iter();
    let rows: Vec<OrbitRow> = configs
        .iter()
        .zip(&seeds)
        .map(|(c, s)| OrbitRow {
            model: c.run.model.name(),
            speed_rpm: c.run.speed_rpm,
            orbit: s.as_ref().and_then(|_| found.next()),
        })
        .collect();
    let crossings = match locate_to {
        Some(width) => {
            let pairs: Vec<(Config, Orbit)> = configs
                .iter()
                .zip(&rows)
                .filter_map(|(c, r)| r.orbit.clone().map(|o| (c.clone(), o)))
                .collect();
            locate(backend, &pairs, options, width, progress)?
        }
        None => Vec::new(),
    };
    Ok(OrbitReport {
        options: options.clone(),
        rows,
        crossings,
    })
}
