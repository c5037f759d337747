//! Pseudo-arclength continuation of periodic orbits along the speed
//! (`gearsweep orbits --continue`; docs/MODEL.md, "Periodic orbits and their
//! stability").
//!
//! The unknowns are y = (x, λ/S): the ten forced states on the section and
//! the speed λ scaled by S = [`SPEED_SCALE_RPM`] (100 rpm weigh as 1 µm).
//! Along a branch F(x, λ) = Pⁿ(x; λ) − x = 0, and each step is
//! ```text
//! predictor:  y_p = y_k + Δs t_k            (t_k the unit tangent)
//! corrector:  [J − I   F_λ S] Δy = −[F(y)            ]
//!             [   t_kᵀ      ]      [t_k · (y − y_p)  ]
//! tangent:    [J − I   F_λ S] t_{k+1} = [0]   (normalised)
//!             [   t_kᵀ      ]           [1]
//! ```
//! so the branch is followed through folds (λ turns back and the tangent's
//! speed component changes sign) and along its unstable parts. J = DPⁿ and
//! F_λ are central differences; every trajectory of one corrector iteration
//! of every branch — the base, the twenty perturbed states and the two
//! perturbed speeds — is one batch on the backend. The step grows by 1.3
//! after a corrector that took at most two iterations and halves after a
//! failed one, or after one that converged farther than half a step from
//! its predictor (it jumped along the branch or to another); a branch stops at the ends of the range, after its number of
//! points, where its largest multiplier passes the bound, where a
//! trajectory diverged, or where the step fell below its minimum.

use nalgebra::{SMatrix, SVector};
use serde::Serialize;

use super::contacts::Contacts;
use super::floquet::{floquet, Floquet, Loss};
use super::locate::locate;
use super::{
    full, integrate_all, iteration_jobs, map_and_jacobian, member_job, plan_for, reduced, residual,
    section, Matrix10, Orbit, OrbitError, Seed, ShootingOptions, StepSensitivity, Vector10,
};
use crate::integrate::Start;
use crate::model::{Config, InvalidParameter, STATE_DIM};
use crate::sweep::{Backend, MemberJob};

type Matrix11 = SMatrix<f64, 11, 11>;
type Vector11 = SVector<f64, 11>;

/// rpm per unit of the scaled speed in y.
pub const SPEED_SCALE_RPM: f64 = 100.0;
/// The central difference in speed, rpm.
const SPEED_STEP_RPM: f64 = 1.0e-3;

/// How far and how finely a branch is followed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContinuationOptions {
    /// The speeds a branch may reach, rpm.
    pub range_rpm: (f64, f64),
    /// The first arclength step, and its bounds (in rpm-equivalent: Δs × S).
    pub step_rpm: f64,
    pub min_step_rpm: f64,
    pub max_step_rpm: f64,
    /// Points per direction at most.
    pub max_points: u32,
    /// A branch stops where its largest multiplier's modulus passes this.
    pub multiplier_bound: f64,
    /// The corrector's tolerance on max |Pⁿ(x) − x|, µm, and its iterations.
    pub tolerance_um: f64,
    pub max_iterations: u32,
    /// The differences' step in the states, µm.
    pub perturbation_um: f64,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            range_rpm: (2000.0, 15000.0),
            step_rpm: 10.0,
            min_step_rpm: 0.005,
            max_step_rpm: 50.0,
            max_points: 400,
            multiplier_bound: 50.0,
            tolerance_um: 1.0e-8,
            max_iterations: 8,
            perturbation_um: 1.0e-5,
        }
    }
}

impl ContinuationOptions {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        let (low, high) = self.range_rpm;
        if !(low.is_finite() && high.is_finite() && low > 0.0 && low < high) {
            return Err(InvalidParameter::new(
                "--continue",
                format!("{low}:{high}"),
                "LOW:HIGH in rpm, 0 < LOW < HIGH",
            ));
        }
        let ordered = self.min_step_rpm > 0.0
            && self.min_step_rpm <= self.step_rpm
            && self.step_rpm <= self.max_step_rpm
            && self.max_step_rpm.is_finite();
        if !ordered {
            return Err(InvalidParameter::new(
                "--step",
                self.step_rpm,
                format!("{} ≤ step ≤ {} rpm", self.min_step_rpm, self.max_step_rpm),
            ));
        }
        if self.max_points == 0 || self.max_points > 100_000 {
            return Err(InvalidParameter::new(
                "--max-points",
                self.max_points,
                "1 to 100000",
            ));
        }
        Ok(())
    }
}

/// One point of a branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BranchPoint {
    pub speed_rpm: f64,
    /// The section state, m and m′ zero.
    pub state: [f64; STATE_DIM],
    pub residual_um: f64,
    pub iterations: u32,
    pub floquet: Option<Floquet>,
    /// False where the largest |μ| jumped above four times the last smooth
    /// point's (and above 2): a stage of the orbit lies within the
    /// differences' step of a contact switch, where the map is not smooth
    /// and the differences measure the jump, not the derivative. Such a
    /// point makes no event and stops no branch.
    pub smooth: bool,
    /// The contacts over the period (set after the continuation).
    pub contacts: Option<Contacts>,
    /// The monodromy against 10 h and 2N (set after the continuation).
    pub step_sensitivity: Option<StepSensitivity>,
}

impl BranchPoint {
    pub fn stable(&self) -> bool {
        self.floquet.as_ref().is_some_and(|f| f.stable)
    }
}

/// A fold or a change of stability between two neighbouring points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BranchEvent {
    /// "fold" (the speed turns back), or the loss of stability's kind.
    pub kind: String,
    /// The speed, rpm: the turning point's for a fold, for a change of
    /// stability the speed where the largest |μ| crosses 1 (linear between
    /// the two points).
    pub speed_rpm: f64,
    /// Indices of the two points it lies between.
    pub between: (usize, usize),
}

/// One direction of one branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Branch {
    pub model: &'static str,
    pub period: u32,
    /// +1 towards higher speeds at the start, −1 towards lower.
    pub direction: i32,
    pub points: Vec<BranchPoint>,
    pub events: Vec<BranchEvent>,
    /// Why it ended.
    pub stopped: String,
    /// For a branch switched to at a period doubling: where, and how far
    /// its first point lies from the period-n orbit there (µm, the
    /// section's largest component): near zero for the orbit the doubling
    /// gives birth to, larger for another period-2n orbit the transient
    /// found.
    pub origin: Option<String>,
}

/// A branch being followed: its config (the speed set per job), its last
/// point y and tangent t, the step, and the points so far.
struct Walker {
    config: Config,
    period: u32,
    y: Vector11,
    t: Vector11,
    step: f64,
    branch: Branch,
    /// The current predictor and corrector iterate.
    prediction: Vector11,
    iterate: Vector11,
    iterations: u32,
    /// The corrector failed down to the minimum step and the branch is
    /// being stepped across (a discontinuity of the map).
    jumping: bool,
    done: bool,
}

fn speed(y: &Vector11) -> f64 {
    y[10] * SPEED_SCALE_RPM
}

fn compose(x: &Vector10, rpm: f64) -> Vector11 {
    Vector11::from_fn(|i, _| if i < 10 { x[i] } else { rpm / SPEED_SCALE_RPM })
}

fn states(y: &Vector11) -> Vector10 {
    Vector10::from_fn(|i, _| y[i])
}

/// The jobs of one corrector iteration: [`iteration_jobs`] at the
/// iterate's speed, then the base state at speed ± the speed step.
fn corrector_jobs(w: &Walker, h: f64, index: u64) -> Vec<MemberJob> {
    let rpm = speed(&w.iterate);
    let x = states(&w.iterate);
    let mut at = w.config.clone();
    at.run.speed_rpm = rpm;
    let mut jobs = iteration_jobs(&at, &x, h, index);
    for sign in [1.0, -1.0] {
        let mut moved = at.clone();
        moved.run.speed_rpm = rpm + sign * SPEED_STEP_RPM;
        let start = jobs.len() as u32;
        jobs.push(member_job(&moved, Start::State(full(&x)), index, start));
    }
    jobs
}

/// Pⁿ − x, J and F_λ·S from one iteration's 23 final states.
fn linearisation(
    finals: &[Option<[f64; STATE_DIM]>],
    x: &Vector10,
    h: f64,
) -> Option<(Vector10, Matrix10, Vector10)> {
    let (base, j) = map_and_jacobian(&finals[..21], h)?;
    let at = |k: usize| finals[k].as_ref().map(reduced);
    let (fast, slow) = (at(21)?, at(22)?);
    let f_speed = (fast - slow) / (2.0 * SPEED_STEP_RPM) * SPEED_SCALE_RPM;
    Some((base - x, j, f_speed))
}

/// The augmented matrix [J − I, F_λ S; tᵀ].
fn augmented(j: &Matrix10, f_speed: &Vector10, t: &Vector11) -> Matrix11 {
    let mut a = Matrix11::zeros();
    for r in 0..10 {
        for c in 0..10 {
            a[(r, c)] = j[(r, c)] - if r == c { 1.0 } else { 0.0 };
        }
        a[(r, 10)] = f_speed[r];
    }
    for c in 0..11 {
        a[(10, c)] = t[c];
    }
    a
}

/// Follows each of `starts` (converged orbits with their configurations)
/// both ways along the speed, all branches' corrector iterations in one
/// batch per period.
pub fn continue_branches(
    backend: &mut dyn Backend,
    starts: &[(Config, Orbit)],
    options: &ContinuationOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Branch>, OrbitError> {
    options.validate()?;
    let mut walkers: Vec<Walker> = Vec::new();
    for (config, orbit) in starts.iter().filter(|(_, o)| o.converged) {
        for direction in [1, -1] {
            let y = compose(&reduced(&orbit.state), config.run.speed_rpm);
            let first = BranchPoint {
                speed_rpm: config.run.speed_rpm,
                state: orbit.state,
                residual_um: orbit.residual_um,
                iterations: orbit.iterations,
                floquet: orbit.floquet.clone(),
                smooth: true,
                contacts: orbit.contacts,
                step_sensitivity: orbit.step_sensitivity,
            };
            walkers.push(Walker {
                config: config.clone(),
                period: orbit.period,
                y,
                // Set from the first linearisation (below).
                t: Vector11::zeros(),
                step: options.step_rpm / SPEED_SCALE_RPM,
                branch: Branch {
                    model: config.run.model.name(),
                    period: orbit.period,
                    direction,
                    points: vec![first],
                    events: Vec::new(),
                    stopped: String::new(),
                    origin: None,
                },
                prediction: y,
                iterate: y,
                iterations: 0,
                jumping: false,
                done: false,
            });
        }
    }
    // The first tangent: the null vector of [J − I, F_λ S] at the start,
    // its speed component of the walker's sign.
    linearise_all(backend, &mut walkers, options, progress, |w, _, j, f| {
        let a = augmented(j, f, &Vector11::ith(10, 1.0));
        let tangent = a
            .lu()
            .solve(&Vector11::ith(10, 1.0))
            .map(|t| t.normalize() * w.branch.direction as f64);
        match tangent {
            Some(t) if t.iter().all(|v| v.is_finite()) => {
                w.t = t;
                w.prediction = w.y + w.t * w.step;
                w.iterate = w.prediction;
            }
            _ => stop(w, "no tangent at the start (J − I singular)"),
        }
    })?;
    while walkers.iter().any(|w| !w.done) {
        let stepped = linearise_all(backend, &mut walkers, options, progress, |w, r, j, f| {
            corrector_step(w, r, j, f, options)
        });
        if let Err(e) = stepped {
            if !e.is_stop() {
                return Err(e);
            }
            // A stop: every branch as far as it got, unrefined.
            for w in walkers.iter_mut().filter(|w| !w.done) {
                stop(w, "interrupted");
            }
            return Ok(walkers.into_iter().map(|w| w.branch).collect());
        }
    }
    let mut branches: Vec<Branch> = Vec::with_capacity(walkers.len());
    for w in walkers {
        branches.push(refined(backend, w, options, progress)?);
    }
    Ok(branches)
}

/// The branch of `w` with each change of stability located by bisection
/// (`locate`, to 0.01 rpm) between the two points that bracket it: the
/// largest |μ| is not linear between points (a complex pair that meets the
/// real axis and leaves through −1 bends it).
fn refined(
    backend: &mut dyn Backend,
    w: Walker,
    options: &ContinuationOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Branch, OrbitError> {
    let mut branch = w.branch;
    let shooting = ShootingOptions {
        periods: vec![branch.period],
        tolerance_um: options.tolerance_um,
        max_iterations: 30,
        perturbation_um: options.perturbation_um,
    };
    for event in branch.events.iter_mut() {
        if event.kind == "fold" || event.kind.starts_with("discontinuity") {
            continue;
        }
        let pair = [event.between.0, event.between.1].map(|i| {
            let p = &branch.points[i];
            let mut config = w.config.clone();
            config.run.speed_rpm = p.speed_rpm;
            let orbit = Orbit {
                period: branch.period,
                converged: true,
                iterations: p.iterations,
                residual_um: p.residual_um,
                state: p.state,
                floquet: p.floquet.clone(),
                step_sensitivity: None,
                contacts: None,
                failure: None,
            };
            (config, orbit)
        });
        if let Some(found) = locate(backend, &pair, &shooting, 0.01, progress)?.first() {
            if found.stopped.is_none() {
                event.speed_rpm = found.speed_rpm;
                event.kind = format!("{} (located to 0.01 rpm)", event.kind);
            }
        }
    }
    Ok(branch)
}

fn stop(w: &mut Walker, why: &str) {
    w.done = true;
    w.branch.stopped = why.to_string();
}

/// One batch: the linearisation at every running walker's iterate, handed
/// to `then` with the residual Pⁿ − x, J and F_λ S (a walker whose
/// trajectories diverged stops).
fn linearise_all(
    backend: &mut dyn Backend,
    walkers: &mut [Walker],
    options: &ContinuationOptions,
    progress: &(dyn Fn(u64) + Sync),
    mut then: impl FnMut(&mut Walker, &Vector10, &Matrix10, &Vector10),
) -> Result<(), OrbitError> {
    let h = options.perturbation_um;
    let periods: std::collections::BTreeSet<u32> = walkers
        .iter()
        .filter(|w| !w.done)
        .map(|w| w.period)
        .collect();
    for period in periods {
        let chosen: Vec<usize> = (0..walkers.len())
            .filter(|&i| !walkers[i].done && walkers[i].period == period)
            .collect();
        let jobs: Vec<MemberJob> = chosen
            .iter()
            .flat_map(|&i| corrector_jobs(&walkers[i], h, i as u64))
            .collect();
        let plan = plan_for(&walkers[chosen[0]].config, period);
        let records = integrate_all(backend, &jobs, &plan, progress)?;
        for (k, &i) in chosen.iter().enumerate() {
            let finals: Vec<_> = records[23 * k..23 * (k + 1)]
                .iter()
                .map(|r| r.final_state)
                .collect();
            let w = &mut walkers[i];
            match linearisation(&finals, &states(&w.iterate), h) {
                Some((r, j, f)) => then(w, &r, &j, &f),
                None => stop(w, "a trajectory diverged"),
            }
        }
    }
    Ok(())
}

/// One corrector iteration of `w`: a converged point is kept (with its
/// multipliers, events and the next predictor), a failed corrector halves
/// the step, otherwise the iterate moves.
fn corrector_step(
    w: &mut Walker,
    r: &Vector10,
    j: &Matrix10,
    f_speed: &Vector10,
    o: &ContinuationOptions,
) {
    w.iterations += 1;
    let x = states(&w.iterate);
    let rest = residual(&(x + r), &x);
    if rest <= o.tolerance_um {
        // A corrector that moved far from its predictor has jumped to
        // another part of the branch (or another branch): the step is
        // taken again at half the length.
        if !w.jumping && (w.iterate - w.prediction).norm() > 0.5 * w.step {
            retreat(w, o);
        } else {
            accept(w, rest, j, f_speed, o);
        }
        return;
    }
    let a = augmented(j, f_speed, &w.t);
    let mut g = Vector11::zeros();
    for i in 0..10 {
        g[i] = -r[i];
    }
    g[10] = -w.t.dot(&(w.iterate - w.prediction));
    match a.lu().solve(&g) {
        Some(delta) if delta.iter().all(|v| v.is_finite()) && w.iterations < o.max_iterations => {
            w.iterate += delta;
        }
        _ => retreat(w, o),
    }
}

/// A failed corrector: the step halves and the predictor is taken again
/// from the last point, or the branch stops below the minimum step.
fn retreat(w: &mut Walker, o: &ContinuationOptions) {
    w.step *= 0.5;
    w.iterations = 0;
    if w.step * SPEED_SCALE_RPM < o.min_step_rpm {
        let at = speed(&w.y);
        if w.jumping {
            stop(
                w,
                &format!(
                    "the corrector failed at every step down to {} rpm at {at:.3} rpm, also when stepping across",
                    o.min_step_rpm
                ),
            );
            return;
        }
        // Where a stage of the orbit crosses a contact switch the map jumps
        // (the bearing damping is discontinuous at |x| = b) and no step
        // small enough converges: step across it, from the longest step
        // down, the corrector free to land farther from its predictor.
        w.jumping = true;
        w.step = o.max_step_rpm / SPEED_SCALE_RPM;
    }
    w.prediction = w.y + w.t * w.step;
    w.iterate = w.prediction;
}

/// A converged point: kept with its multipliers; its events against the
/// last point; the new tangent, step and predictor; the stop rules.
fn accept(w: &mut Walker, rest: f64, j: &Matrix10, f_speed: &Vector10, o: &ContinuationOptions) {
    let x = states(&w.iterate);
    let floquet = floquet(j, &x);
    let reference = w
        .branch
        .points
        .iter()
        .rev()
        .find(|p| p.smooth)
        .and_then(|p| p.floquet.as_ref())
        .map_or(1.0, |f| f.largest);
    let largest = floquet.as_ref().map_or(f64::INFINITY, |f| f.largest);
    let point = BranchPoint {
        speed_rpm: speed(&w.iterate),
        state: full(&x),
        residual_um: rest,
        iterations: w.iterations,
        smooth: !(largest > 2.0 && largest > 4.0 * reference),
        floquet,
        contacts: None,
        step_sensitivity: None,
    };
    let tangent = augmented(j, f_speed, &w.t)
        .lu()
        .solve(&Vector11::ith(10, 1.0))
        .map(|t| t.normalize());
    let last = w.branch.points.len() - 1;
    if let Some(t) = tangent {
        if t[10].signum() != w.t[10].signum() && w.t[10] != 0.0 {
            let turn = if w.t[10] > 0.0 {
                point.speed_rpm.max(w.branch.points[last].speed_rpm)
            } else {
                point.speed_rpm.min(w.branch.points[last].speed_rpm)
            };
            w.branch.events.push(BranchEvent {
                kind: "fold".to_string(),
                speed_rpm: turn,
                between: (last, last + 1),
            });
        }
        w.t = t;
    }
    if w.jumping {
        w.jumping = false;
        w.branch.events.push(BranchEvent {
            kind: "discontinuity of the map (a stage crosses a contact switch): stepped across"
                .to_string(),
            speed_rpm: 0.5 * (point.speed_rpm + w.branch.points[last].speed_rpm),
            between: (last, last + 1),
        });
    }
    let smooth_before = w.branch.points.iter().rposition(|p| p.smooth);
    if let (true, Some(k)) = (point.smooth, smooth_before) {
        if let Some(event) = stability_event(&w.branch.points[k], &point, k, last + 1) {
            w.branch.events.push(event);
        }
    }
    let rough = w
        .branch
        .points
        .iter()
        .rev()
        .take_while(|p| !p.smooth)
        .count()
        + usize::from(!point.smooth);
    let smooth = point.smooth;
    w.y = w.iterate;
    w.branch.points.push(point);
    if w.iterations <= 2 {
        w.step = (w.step * 1.3).min(o.max_step_rpm / SPEED_SCALE_RPM);
    }
    w.iterations = 0;
    let rpm = speed(&w.y);
    if tangent.is_none() {
        stop(w, "no tangent (the augmented matrix is singular)");
    } else if rpm < o.range_rpm.0 || rpm > o.range_rpm.1 {
        stop(w, "left the speed range");
    } else if w.branch.points.len() as u32 > o.max_points {
        stop(w, "reached the number of points");
    } else if smooth && largest > o.multiplier_bound {
        stop(w, &format!("the largest |μ| passed {}", o.multiplier_bound));
    } else if rough >= 5 {
        stop(
            w,
            "five points in a row where the map is not smooth at the differences' step",
        );
    } else {
        w.prediction = w.y + w.t * w.step;
        w.iterate = w.prediction;
    }
}

/// A change of stability between two neighbouring points, with the kind of
/// loss at the unstable one and the speed where the largest |μ| crosses 1.
fn stability_event(
    a: &BranchPoint,
    b: &BranchPoint,
    index: usize,
    next: usize,
) -> Option<BranchEvent> {
    let (fa, fb) = (a.floquet.as_ref()?, b.floquet.as_ref()?);
    if fa.stable == fb.stable {
        return None;
    }
    let unstable = if fa.stable { fb } else { fa };
    let kind = Loss::describe(unstable.loss);
    let w = (1.0 - fa.largest) / (fb.largest - fa.largest);
    Some(BranchEvent {
        kind: kind.to_string(),
        speed_rpm: a.speed_rpm + w.clamp(0.0, 1.0) * (b.speed_rpm - a.speed_rpm),
        between: (index, next),
    })
}

/// The DTE q (µm) on the section of `config`'s model at `speed_rpm` in
/// `state` (τ_c = 0, the excitation of the roll argument): what the
/// bifurcation diagram draws.
pub fn section_dte_um(config: &Config, speed_rpm: f64, state: &[f64; STATE_DIM]) -> f64 {
    let mut c = config.clone();
    c.run.speed_rpm = speed_rpm;
    let p = crate::model::Params::<f64>::new(&c);
    let phases = vec![0.0; p.wm_wavenumber.len()];
    let ex = crate::model::excitation(0.0, &phases, &p);
    let s = crate::model::State::<f64>::from_column_slice(state);
    crate::model::evaluate(&s, &ex, &p).1.dte_um
}

/// Where a period doubling was located on `branch` (of `config`'s model):
/// the doubled orbit at the first unstable point past it, shot for period
/// 2n from where the transient settles after the period-n orbit is moved
/// along the eigenvector of its multiplier nearest −1 by 0.1 and by 1 µm;
/// None where every attempt settled back on the period-n orbit or on no
/// period-2n orbit (a subcritical doubling, whose doubled orbit is
/// unstable, is not found this way).
pub fn doubled_orbit(
    backend: &mut dyn Backend,
    config: &Config,
    branch: &Branch,
    event: &BranchEvent,
    options: &ContinuationOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Option<(Config, Orbit, String)>, OrbitError> {
    let (i, j) = event.between;
    let Some(point) = [i, j]
        .into_iter()
        .map(|k| &branch.points[k])
        .find(|p| p.smooth && !p.stable())
    else {
        return Ok(None);
    };
    let mut at = config.clone();
    at.run.speed_rpm = point.speed_rpm;
    let x = reduced(&point.state);
    let h = options.perturbation_um;
    let jobs = iteration_jobs(&at, &x, h, 0);
    let plan = plan_for(&at, branch.period);
    let records = integrate_all(backend, &jobs, &plan, progress)?;
    let finals: Vec<_> = records.iter().map(|r| r.final_state).collect();
    let Some((_, monodromy)) = map_and_jacobian(&finals, h) else {
        return Ok(None);
    };
    // The eigenvector of the multiplier −1: the null vector of J + I.
    let svd = (monodromy + Matrix10::identity()).svd(false, true);
    let v_t = svd.v_t.expect("invariant: asked for V");
    let smallest = (0..10)
        .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
        .unwrap_or(0);
    let v: Vector10 = v_t.row(smallest).transpose();
    // Past a supercritical doubling the doubled orbit attracts: the
    // transient from the period-n orbit moved along v settles on it (and
    // Newton on P²ⁿ straight from there would as soon find the period-n
    // orbit, which is a fixed point of P²ⁿ too, its multiplier near +1).
    let starts: Vec<MemberJob> = [0.1, 1.0]
        .into_iter()
        .enumerate()
        .map(|(k, e)| member_job(&at, Start::State(full(&(x + v * e))), 0, k as u32))
        .collect();
    let mut settle = at.clone();
    settle.run.recorded_cycles = 1;
    let plan = crate::sweep::RunPlan::new(&settle, 1, 100);
    let settled = integrate_all(backend, &starts, &plan, progress)?;
    let seeds: Vec<Seed> = settled
        .iter()
        .filter_map(|r| r.final_state)
        .map(|state| Seed {
            config: at.clone(),
            state: section(state),
        })
        .collect();
    let shooting = ShootingOptions {
        periods: vec![2 * branch.period],
        tolerance_um: options.tolerance_um,
        max_iterations: 30,
        perturbation_um: h,
    };
    let found = super::shoot(backend, &seeds, &shooting, progress)?;
    // A fixed point of P²ⁿ that is the period-n orbit is no new orbit.
    let doubled = found.into_iter().find(|o| {
        o.converged && residual(&reduced(&o.state), &x) > 1.0e3 * options.tolerance_um.max(1e-9)
    });
    Ok(doubled.map(|o| {
        let distance = residual(&reduced(&o.state), &x);
        let origin = format!(
            "switched from the period-{} branch at {:.3} rpm (doubling at {:.3} rpm); its first point lies {distance:.3} µm from the period-{} orbit there",
            branch.period, point.speed_rpm, event.speed_rpm, branch.period
        );
        (at, o, origin)
    }))
}
