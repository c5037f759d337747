//! Fixed-step classical RK4 with a whole number of steps per mesh period, and the
//! run loop shared by every backend: a transient of whole mesh cycles, then the
//! recorded cycles, with the WM phases reduced exactly at each cycle start, and
//! optionally a Lyapunov shadow trajectory beside it.

use crate::model::backlash::{surface_heights, wm_cycle_phase, WmArgument};
use crate::model::rhs::STATE_DIM;
use crate::model::{
    evaluate, excitation, rhs, Excitation, MeshSnapshot, Params, Real, State, Value,
};

/// Phase τ_c = (k + offset) / N inside the mesh cycle, computed from the step index.
/// Mirror: `phase` in shaders/integrate.wgsl.
fn phase<T: Real>(step: u32, offset: f64, p: &Params<T>) -> T {
    T::c((step as f64 + offset) / p.steps_per_cycle as f64)
}

/// The excitation at the three stage phases of one step: τ_c = k/N, (k + ½)/N
/// and (k + 1)/N. Consecutive steps share an end and a start, so a run
/// evaluates the WM series and the other time-only terms twice per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepExcitation<T> {
    pub start: Excitation<T>,
    pub mid: Excitation<T>,
    pub end: Excitation<T>,
}

/// All three excitations of step `step` from scratch.
pub fn step_excitation<T: Real>(step: u32, cycle_phase: &[T], p: &Params<T>) -> StepExcitation<T> {
    StepExcitation {
        start: excitation(phase(step, 0.0, p), cycle_phase, p),
        mid: excitation(phase(step, 0.5, p), cycle_phase, p),
        end: excitation(phase(step, 1.0, p), cycle_phase, p),
    }
}

/// The excitation at the 2N + 1 stage phases τ_c = j/(2N), j = 0..=2N, of a
/// mesh cycle (step k's three stages are j = 2k, 2k + 1, 2k + 2): evaluated
/// once per member instead of twice per step. The GPU kernel reads the same
/// table in f32 (`backend::gpu::layout::stage_table`). For the time WM argument
/// the heights change from cycle to cycle: the table holds them as zero and
/// [`StageTable::at`] sums them at each stage.
#[derive(Clone, Debug, PartialEq)]
pub struct StageTable<T> {
    pub entries: Vec<Excitation<T>>,
    /// The WM heights are summed per stage (time argument), not tabled.
    pub heights_per_cycle: bool,
}

impl<T: Real> StageTable<T> {
    pub fn new(p: &Params<T>) -> StageTable<T> {
        let phases = vec![T::zero(); p.wm_wavenumber.len()];
        let heights_per_cycle = p.wm_argument == WmArgument::Time;
        let n = 2 * p.steps_per_cycle;
        let entries = (0..=n)
            .map(|j| {
                let mut ex = excitation(T::c(j as f64 / n as f64), &phases, p);
                if heights_per_cycle {
                    ex.heights = (T::zero(), T::zero());
                }
                ex
            })
            .collect();
        StageTable {
            entries,
            heights_per_cycle,
        }
    }

    /// The excitation at stage phase j/(2N) of the cycle whose WM start
    /// phases are `cycle_phase`: bit for bit what [`excitation`] gives there.
    pub fn at(&self, j: u32, cycle_phase: &[T], p: &Params<T>) -> Excitation<T> {
        let mut ex = self.entries[j as usize];
        if self.heights_per_cycle {
            ex.heights = surface_heights(ex.tau_c, cycle_phase, p);
        }
        ex
    }
}

/// Where a run takes the excitation at stage phase j/(2N) from.
#[derive(Clone, Copy, Debug)]
pub enum Stages<'a, T> {
    /// Evaluated from the model at each stage (the reference).
    Evaluated,
    /// Read from a table (the CPU backend's fast path, as the kernel does).
    Table(&'a StageTable<T>),
}

impl<T: Real> Stages<'_, T> {
    fn at(&self, j: u32, cycle_phase: &[T], p: &Params<T>) -> Excitation<T> {
        match self {
            // (2k + o)/(2N) is (k + o/2)/N exactly: the same phase as `phase`.
            Stages::Evaluated => excitation(
                T::c(j as f64 / (2 * p.steps_per_cycle) as f64),
                cycle_phase,
                p,
            ),
            Stages::Table(table) => table.at(j, cycle_phase, p),
        }
    }
}

impl<T> StepExcitation<T> {
    /// The three stage excitations, as [`rk4_step`] takes them.
    pub fn stages(&self) -> [&Excitation<T>; 3] {
        [&self.start, &self.mid, &self.end]
    }
}

/// One classical RK4 step of length h = 1/N mesh periods from phase k/N under
/// the step's excitation at τ_c = k/N, (k + ½)/N and (k + 1)/N. Returns the
/// new state and the snapshot at the start of the step (the first stage's
/// evaluation), which is what the recorders use. Over [`Value`]: the CPU's
/// lanes take the same step. Mirror: `rk4_step` in shaders/integrate.wgsl.
#[inline(always)]
pub fn rk4_step<T: Value>(
    state: &State<T>,
    [start, mid, end]: [&Excitation<T>; 3],
    p: &Params<T>,
) -> (State<T>, MeshSnapshot<T>) {
    let h = p.step();
    let half = T::c(0.5) * h;
    let (k1, snapshot) = evaluate(state, start, p);
    let k2 = rhs(&(state + k1 * half), mid, p);
    let k3 = rhs(&(state + k2 * half), mid, p);
    let k4 = rhs(&(state + k3 * h), end, p);
    let next = state + (k1 + (k2 + k3) * T::c(2.0) + k4) * (h / T::c(6.0));
    (next, snapshot)
}

/// r = u1 − u2 in the state (`model::rhs` order: [x1, y1, x2, y2, r, m,
/// x1', y1', x2', y2', r', m']), µm.
pub const R: usize = 4;
/// r′, µm per mesh period.
pub const R_RATE: usize = 10;

/// The initial state of one run (of a sweep's member: `sweep::starts`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// The static equilibrium ([`initial_state`]).
    Equilibrium,
    /// The equilibrium moved by an offset of each component (µm and µm per
    /// mesh period; an ensemble moves r and r′, or the coordinates of
    /// `--initial-over`).
    Offset([f64; STATE_DIM]),
    /// A whole state (the final state of a continuation neighbour), in the
    /// member's units.
    State([f64; STATE_DIM]),
}

impl Start {
    /// The state to integrate from, given the equilibrium `equilibrium`.
    pub fn state(&self, equilibrium: [f64; STATE_DIM]) -> [f64; STATE_DIM] {
        match *self {
            Start::Equilibrium => equilibrium,
            Start::Offset(offset) => {
                let mut s = equilibrium;
                moved_by(&mut s, &offset);
                s
            }
            Start::State(s) => s,
        }
    }

    /// (Δr µm, Δr′ µm per mesh period) from the equilibrium; None for a whole
    /// state.
    pub fn offset(&self) -> Option<(f64, f64)> {
        self.offsets().map(|o| (o[R], o[R_RATE]))
    }

    /// Every component's offset from the equilibrium; None for a whole state.
    pub fn offsets(&self) -> Option<[f64; STATE_DIM]> {
        match *self {
            Start::Equilibrium => Some([0.0; STATE_DIM]),
            Start::Offset(offset) => Some(offset),
            Start::State(_) => None,
        }
    }

    /// Whether it moves any component but r and r′ from the equilibrium.
    pub fn moves_more_than_r(&self) -> bool {
        self.offsets().is_some_and(|o| {
            o.iter()
                .enumerate()
                .any(|(i, d)| i != R && i != R_RATE && *d != 0.0)
        })
    }
}

/// Adds each non-zero component of `offset` to `state` (a zero offset leaves
/// the component's bits as they are, a −0.0 included): how every start is
/// moved from the equilibrium, by `[start]` and by an ensemble's offsets.
pub fn moved_by(state: &mut [f64; STATE_DIM], offset: &[f64; STATE_DIM]) {
    for (v, &d) in state.iter_mut().zip(offset) {
        if d != 0.0 {
            *v += d;
        }
    }
}

/// A second trajectory advanced beside a run's state under the same
/// excitation (the Lyapunov shadow: `analysis::lyapunov::Shadow`), without
/// changing it. The run loop calls it once per mesh cycle.
pub trait Companion<T: Real> {
    /// At the start of `cycle`, with the run's state `reference`: the state to
    /// advance beside it through the cycle, or None (not started, or failed).
    fn cycle_start(&mut self, cycle: u64, reference: &State<T>) -> Option<&mut State<T>>;
    /// At the end of `cycle`; `recording` inside the recorded cycles.
    fn cycle_end(&mut self, cycle: u64, reference: &State<T>, recording: bool);
}

/// Initial condition: the static equilibrium — gears centred, drive-side
/// teeth in contact under the static load (r = u1 − u2 = b0 + F_s / k_m), at
/// rest relative to the nominal rotation — moved by `[start]`'s offsets of
/// the bearing displacements and rates (`p.start_offset`; zero by default,
/// docs/MODEL.md "Off the symmetric subspace").
pub fn initial_state<T: Real>(p: &Params<T>) -> State<T> {
    let mut state = State::<T>::zeros();
    state[4] = p.backlash_half_um + p.static_force_n / p.km_n_per_um;
    for (s, d) in state.iter_mut().zip(p.start_offset) {
        if d != 0.0 {
            *s += T::c(d);
        }
    }
    state
}

/// The common mode of a state: (x1 + x2, y1 + y2), µm. Zero, to the last
/// bit, on the symmetric subspace x2 = −x1, y2 = −y1 that identical gears and
/// bearings leave invariant (docs/MODEL.md, "Off the symmetric subspace").
/// Mirror: the common mode in `accumulate` of shaders/sweep.wgsl.
pub fn common_mode<T: Real>(s: &State<T>) -> (T, T) {
    (s[0] + s[2], s[1] + s[3])
}

/// The state member `start` integrates from: the static equilibrium
/// ([`initial_state`]), moved or replaced as `start` says (`sweep::starts`).
pub fn member_start<T: Real>(p: &Params<T>, start: &Start) -> State<T> {
    let equilibrium = initial_state(p);
    let mut base = [0.0; STATE_DIM];
    for (b, v) in base.iter_mut().zip(equilibrium.iter()) {
        *b = v.to_f64();
    }
    let mut state = State::<T>::zeros();
    for (s, v) in state.iter_mut().zip(start.state(base)) {
        *s = T::c(v);
    }
    state
}

/// One recorded instant, handed to the observer before the step from it is taken.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a, T: Real> {
    /// Mesh cycle since t = 0 (the transient included).
    pub cycle: u64,
    /// Step inside the cycle, 0..N; step 0 is the Poincaré section.
    pub step: u32,
    pub state: &'a State<T>,
    pub snapshot: &'a MeshSnapshot<T>,
}

/// The trajectory left the finite numbers (or the physical bound) at this cycle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the trajectory diverged in mesh cycle {cycle} (state not finite, or a displacement beyond {bound_um} µm)")]
pub struct Diverged {
    pub cycle: u64,
    pub bound_um: f64,
}

/// Physical bound on the displacements x_i, y_i and r, µm: 100 bearing
/// half-clearances. Beyond it the run is called diverged (and the mesh angles
/// would leave the range of the small-angle series).
pub const POSITION_BOUND_UM: f64 = 1.0e3;
/// Bound on their rates, µm per mesh period.
pub const RATE_BOUND_UM: f64 = 1.0e5;

/// Every state finite, x_i, y_i, r within POSITION_BOUND_UM and their rates
/// within RATE_BOUND_UM; the mean rotation m and its rate (indices 5, 11) drift
/// freely. Mirror: `bounded` in shaders/integrate.wgsl.
pub fn bounded<T: Real>(state: &State<T>) -> bool {
    state.iter().enumerate().all(|(i, v)| {
        let bound = match i {
            0..=4 => POSITION_BOUND_UM,
            6..=10 => RATE_BOUND_UM,
            _ => f64::INFINITY,
        };
        v.is_finite() && v.abs().to_f64() < bound
    })
}

/// Integrates `transient` cycles, then `recorded` cycles, calling `observe` at every
/// step of the recorded cycles. With a `shadow`, advances it beside the state
/// from its start cycle on, under the same excitation, and renormalises it at
/// each cycle end (the largest Lyapunov exponent, `analysis::lyapunov`);
/// the state does not depend on it. Returns the final state.
pub fn run<T: Real>(
    p: &Params<T>,
    start: State<T>,
    transient: u64,
    recorded: u64,
    shadow: Option<&mut dyn Companion<T>>,
    observe: impl FnMut(Sample<'_, T>),
) -> Result<State<T>, Diverged> {
    run_with(
        p,
        Stages::Evaluated,
        start,
        transient,
        recorded,
        shadow,
        observe,
    )
}

/// As [`run`], with the excitation from `stages`.
pub fn run_with<T: Real>(
    p: &Params<T>,
    stages: Stages<'_, T>,
    start: State<T>,
    transient: u64,
    recorded: u64,
    shadow: Option<&mut dyn Companion<T>>,
    observe: impl FnMut(Sample<'_, T>),
) -> Result<State<T>, Diverged> {
    let never = || true;
    let ran = run_until(
        p,
        stages,
        start,
        (transient, recorded),
        shadow,
        observe,
        &never,
    );
    ran.map(|end| end.expect("invariant: a run that is never stopped ends"))
}

/// As [`run_with`], asking `keep_going` before each mesh cycle: None when it
/// said no (a stop requested; the run is dropped).
pub fn run_until<T: Real>(
    p: &Params<T>,
    stages: Stages<'_, T>,
    start: State<T>,
    (transient, recorded): (u64, u64),
    mut shadow: Option<&mut dyn Companion<T>>,
    mut observe: impl FnMut(Sample<'_, T>),
    keep_going: &dyn Fn() -> bool,
) -> Result<Option<State<T>>, Diverged> {
    let mut state = start;
    let mut cycle_phase = Vec::with_capacity(p.wm_wavenumber.len());
    for cycle in 0..transient + recorded {
        if !keep_going() {
            return Ok(None);
        }
        wm_cycle_phase(cycle, p, &mut cycle_phase);
        let recording = cycle >= transient;
        let mut observer = |step, state: &State<T>, snapshot: &MeshSnapshot<T>| {
            if recording {
                observe(Sample {
                    cycle,
                    step,
                    state,
                    snapshot,
                });
            }
        };
        match shadow
            .as_deref_mut()
            .and_then(|shadow| shadow.cycle_start(cycle, &state))
        {
            Some(shadow_state) => advance_cycle_with(
                &mut [&mut state, shadow_state],
                stages,
                &cycle_phase,
                p,
                &mut observer,
            ),
            None => advance_cycle_with(&mut [&mut state], stages, &cycle_phase, p, &mut observer),
        }
        if !bounded(&state) {
            return Err(Diverged {
                cycle,
                bound_um: POSITION_BOUND_UM,
            });
        }
        if let Some(shadow) = shadow.as_deref_mut() {
            shadow.cycle_end(cycle, &state, recording);
        }
    }
    Ok(Some(state))
}

/// Advances every state of `states` through one mesh cycle whose WM start
/// phases are `cycle_phase`, under one shared excitation per step; `observe`
/// sees the first state before each step with its snapshot.
pub fn advance_cycle<T: Real>(
    states: &mut [&mut State<T>],
    cycle_phase: &[T],
    p: &Params<T>,
    observe: impl FnMut(u32, &State<T>, &MeshSnapshot<T>),
) {
    advance_cycle_with(states, Stages::Evaluated, cycle_phase, p, observe)
}

/// As [`advance_cycle`], with the excitation from `stages`.
pub fn advance_cycle_with<T: Real>(
    states: &mut [&mut State<T>],
    stages: Stages<'_, T>,
    cycle_phase: &[T],
    p: &Params<T>,
    mut observe: impl FnMut(u32, &State<T>, &MeshSnapshot<T>),
) {
    let mut start = stages.at(0, cycle_phase, p);
    for step in 0..p.steps_per_cycle {
        let ex = StepExcitation {
            start,
            mid: stages.at(2 * step + 1, cycle_phase, p),
            end: stages.at(2 * step + 2, cycle_phase, p),
        };
        for (i, state) in states.iter_mut().enumerate() {
            let (next, snapshot) = rk4_step(state, ex.stages(), p);
            if i == 0 {
                observe(step, state, &snapshot);
            }
            **state = next;
        }
        start = ex.end;
    }
}
