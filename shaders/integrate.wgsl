// Fixed-step RK4 and the per-cycle WM phase reduction: the WGSL mirror of
// src/integrate (and of model::backlash::wm_cycle_phase).

// Mirror: integrate::phase: τ_c = (k + offset) / N.
fn phase(step: u32, offset: Real) -> Real {
    return (Real(step) + offset) / Real(p.steps_per_cycle);
}

// Mirror: integrate::StepExcitation: the excitation at τ_c = k/N, (k + ½)/N, (k + 1)/N.
struct StepExcitation {
    start: Excitation,
    mid: Excitation,
    end: Excitation,
}

struct StepResult {
    next: State,
    snapshot: MeshSnapshot,
}

// Mirror: integrate::rk4_step: one classical RK4 step from phase k/N; returns
// the new state and the snapshot at the start of the step.
fn rk4_step(s: State, ex: StepExcitation) -> StepResult {
    let h = 1.0 / Real(p.steps_per_cycle);
    let half = 0.5 * h;
    let first = evaluate(s, ex.start);
    let k1 = first.derivative;
    let k2 = rhs(State(s[0] + k1[0] * half, s[1] + k1[1] * half, s[2] + k1[2] * half), ex.mid);
    let k3 = rhs(State(s[0] + k2[0] * half, s[1] + k2[1] * half, s[2] + k2[2] * half), ex.mid);
    let k4 = rhs(State(s[0] + k3[0] * h, s[1] + k3[1] * h, s[2] + k3[2] * h), ex.end);
    let w = h / 6.0;
    let next = State(
        s[0] + (k1[0] + (k2[0] + k3[0]) * 2.0 + k4[0]) * w,
        s[1] + (k1[1] + (k2[1] + k3[1]) * 2.0 + k4[1]) * w,
        s[2] + (k1[2] + (k2[2] + k3[2]) * 2.0 + k4[2]) * w,
    );
    return StepResult(next, first.snapshot);
}

// Mirror: model::backlash::wm_cycle_phase: the phase of each WM term at the
// start of `cycle` (cycle_phase4: in f32 reduced exactly as (cycle × advance)
// mod 2^32 turns, in f64 as the host reduces it; with WM_FROM_BUFFER, where
// surface_heights uses it).
fn wm_cycle_phase(cycle: u32) {
    wm_cycle = cycle;
    if (WM_IN_KERNEL && !WM_FROM_BUFFER) {
        for (var g = 0u; g < p.wm_groups; g++) {
            cycle_phase[g] = cycle_phase4(cycle, p.wm_cycle_advance[g], p.wm_wavenumber[g]);
        }
    }
}

// Mirror: integrate::bounded: finite; x_i, y_i and r within POSITION_BOUND_UM,
// their rates within RATE_BOUND_UM; m and m' free. NaN fails every comparison.
fn bounded(s: State) -> bool {
    let positions = all(abs(s[0]) < vec4<Real>(POSITION_BOUND_UM)) && abs(s[1].x) < POSITION_BOUND_UM;
    let rates = all(abs(s[1].zw) < vec2<Real>(RATE_BOUND_UM)) && all(abs(s[2].xyz) < vec3<Real>(RATE_BOUND_UM));
    let free = abs(s[1].y) <= REAL_MAX && abs(s[2].w) <= REAL_MAX;
    return positions && rates && free;
}
