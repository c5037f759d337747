// The gear-pair model of Yu, Wang and Ren: the WGSL mirror of src/model,
// function for function and in the same order (stiffness, geometry, backlash,
// friction, rhs). `Real` is the kernel's scalar (the header's alias: f32, or
// f64 with SHADER_F64), and exp_real, log_real, tanh_real and sin_real4 its
// functions (shaders/real_f32.wgsl or shaders/real_f64.wgsl). Units: µm, mesh periods, N. The constants (STATE_DIM,
// MAX_WM_TERMS, codes, TWO_PI), the State alias and the buffer structs come from
// the header the Rust side generates (src/backend/gpu/shader.rs, layout.rs); `p` is the invocation's private copy of its
// member's parameters (`params[p_index]`), `wm_cycle` the current mesh cycle and
// `cycle_phase` (unless WM_FROM_BUFFER) the WM phases at its start.
//
// Loops are kept to the cycle, step and WM-group loops: Mesa's llvmpipe caps the
// loop iterations of one invocation (65,535), and the host sizes each dispatch
// to stay below that cap (shader.rs, loop_iterations_per_cycle).

// struct MemberParams: generated from layout::MemberParamsGpu (src/backend/gpu/layout.rs) into the header.

// Specialisation per model (src/backend/gpu/mod.rs, ModelKernel): the host
// dispatches the members of each model apart, on a pipeline whose friction and
// dynamic geometry are compiled in only where the model uses them (traditional:
// neither, compared: the geometry, improved: both). llvmpipe runs an untaken
// branch's body under a mask, so a runtime flag alone would not save it.
override FRICTION: bool = true;
override DYNAMIC_GEOMETRY: bool = true;
// The in-kernel WM sum of the time argument (`surface_heights`), compiled in
// only for the members that use it (ModelKernel::wm_in_kernel). Under the roll
// argument the loop runs no iteration, but its mere presence in the step loop
// cost llvmpipe 1.7× the improved kernel's time and 2.5× the Fig. 4 sweep's
// (docs/PERFORMANCE.md, "The third round").
override WM_IN_KERNEL: bool = true;
// Where the WM terms are read (src/backend/gpu/mod.rs, WmTerms): false, from the
// private copies `p.wm_*` and the phases of `cycle_phase`; true, from the
// parameter buffer with each start phase reduced where it is used. The same
// Real expressions either way (equal records on lavapipe, tests/gpu.rs). A GPU
// compiler keeps the small private arrays in registers with every index a
// select chain: AMD's (RADV/ACO) then spills 950 values in the improved kernel
// and none with the buffer (docs/PERFORMANCE.md, "Register pressure");
// llvmpipe runs the private form about 2× faster. Only the time argument's
// kernels (WM_IN_KERNEL) read the terms at all.
override WM_FROM_BUFFER: bool = false;

@group(0) @binding(0) var<storage, read> params: array<MemberParams>;

var<private> p: MemberParams;
var<private> p_index: u32;
var<private> wm_cycle: u32;
var<private> cycle_phase: array<vec4<Real>, WM_GROUPS>;

// ---- stiffness (src/model/stiffness.rs) ----

// Mirror: model::stiffness::pairs_in_contact (unrolled: 1 < ε < 2 is validated).
fn pairs_in_contact(tau_c: Real) -> u32 {
    return select(1u, 2u, tau_c + 1.0 < p.contact_ratio);
}

// model::stiffness::mesh_stiffness (Eq. 14) and static_transmission_error
// (Eq. 15) depend on τ only: the host evaluates them (with the WM heights of the
// roll argument) into the member's stage table; see `excitation` below.

// ---- geometry (src/model/geometry.rs) ----

struct MeshGeometry {
    centre_distance_um: Real,
    alpha: Real,
    beta: Real,
    gamma: Real,
    sin_gamma: Real,
    cos_gamma: Real,
    line_of_action_um: Real,
    backlash_geometric_um: Real,
}

// Mirror: model::geometry::nominal_geometry (traditional model).
fn nominal_geometry() -> MeshGeometry {
    return MeshGeometry(p.centre_distance_um, p.alpha0, 0.0, p.alpha0, p.sin_alpha0, p.cos_alpha0, p.line_of_action_um, 0.0);
}

// Mirror: model::geometry::small_atan: the series to x¹¹ only. Inside the
// divergence bound on the displacements the mesh angles stay below 0.05, where
// it is exact to rounding; llvmpipe would run a fallback branch on every lane.
fn small_atan(x: Real) -> Real {
    let x2 = x * x;
    return x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0 - x2 * (1.0 / 9.0 - x2 * (1.0 / 11.0))))));
}

// Mirror: model::geometry::small_sin_cos: (sin x, cos x), the series only.
fn small_sin_cos(x: Real) -> vec2<Real> {
    let x2 = x * x;
    let s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * (1.0 - x2 / 110.0)))));
    let c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0))));
    return vec2<Real>(s, c);
}

// Mirror: model::geometry::centre_offsets (Eq. 7's frame).
fn centre_offsets(d: vec2<Real>) -> vec2<Real> {
    return select(d, -d, p.centre_frame_printed != 0u);
}

// Mirror: model::geometry::mesh_geometry (Eqs. 7, 8, 13 geometric part, 18, 28).
fn mesh_geometry(dx_um: Real, dy_um: Real) -> MeshGeometry {
    let a_s = p.centre_distance_um;
    let c = p.base_sum_um;
    let s0 = p.line_of_action_um;
    let o = centre_offsets(vec2<Real>(dx_um, dy_um));
    let excess = 2.0 * a_s * o.x + o.x * o.x + o.y * o.y;
    let a = sqrt(a_s * a_s + excess);
    let s = sqrt(s0 * s0 + excess);
    let delta_s = excess / (s + s0);
    let delta_alpha = small_atan(delta_s / (c + s * p.tan_alpha0));
    let beta = small_atan(dy_um / (a_s + dx_um));
    let e = small_sin_cos(delta_alpha - beta);
    let alpha = p.alpha0 + delta_alpha;
    return MeshGeometry(
        a,
        alpha,
        beta,
        alpha - beta,
        p.sin_alpha0 * e.y + p.cos_alpha0 * e.x,
        p.cos_alpha0 * e.y - p.sin_alpha0 * e.x,
        s,
        delta_s - c * delta_alpha,
    );
}

// Mirror: model::geometry::gamma_rate: dγ/dτ, rad per mesh period.
fn gamma_rate(d: vec2<Real>, d_rate: vec2<Real>) -> Real {
    let a_s = p.centre_distance_um;
    let c = p.base_sum_um;
    let o = centre_offsets(d);
    let o_rate = centre_offsets(d_rate);
    let excess = 2.0 * a_s * o.x + o.x * o.x + o.y * o.y;
    let s = sqrt(p.line_of_action_um * p.line_of_action_um + excess);
    let s_rate = ((a_s + o.x) * o_rate.x + o.y * o_rate.y) / s;
    let alpha_rate = c * s_rate / (c * c + s * s);
    let bx = a_s + d.x;
    let beta_rate = (bx * d_rate.y - d.y * d_rate.x) / (bx * bx + d.y * d.y);
    return alpha_rate - beta_rate;
}

// ---- backlash (src/model/backlash.rs) ----

// Mirror: model::backlash::surface_heights (Eqs. 3, 5): (z1, z2) in µm.
fn surface_heights(tau_c: Real) -> vec2<Real> {
    var z1: Real = 0.0;
    var z2: Real = 0.0;
    if (WM_FROM_BUFFER) {
        let terms = &params[p_index];
        for (var g = 0u; g < p.wm_groups; g++) {
            let start = cycle_phase4(wm_cycle, (*terms).wm_cycle_advance[g], (*terms).wm_wavenumber[g]);
            let wave = sin_real4(start + (*terms).wm_wavenumber[g] * tau_c);
            z1 += dot((*terms).wm_weight_1[g], wave);
            z2 += dot((*terms).wm_weight_2[g], wave);
        }
    } else {
        for (var g = 0u; g < p.wm_groups; g++) {
            let wave = sin_real4(cycle_phase[g] + p.wm_wavenumber[g] * tau_c);
            z1 += dot(p.wm_weight_1[g], wave);
            z2 += dot(p.wm_weight_2[g], wave);
        }
    }
    return vec2<Real>(z1, z2);
}

// Mirror: model::backlash::dynamic_backlash (Eq. 13 halved), µm, ≥ 0.
fn dynamic_backlash(backlash_geometric_um: Real, z1_um: Real, z2_um: Real) -> Real {
    let half = backlash_geometric_um + p.backlash_half_um - 0.5 * (z1_um + z2_um);
    return max(half, 0.0);
}

// Mirror: model::backlash::dead_zone (Eq. 20). Branch-free (select) so SIMD
// lanes on different sides of the clearance do not diverge.
fn dead_zone(q: Real, b1: Real) -> Real {
    return select(select(0.0, q + b1, q < -b1), q - b1, q > b1);
}

// Mirror: model::backlash::bearing_clearance (Eq. 21).
fn bearing_clearance(delta: Real, b: Real) -> Real {
    return dead_zone(delta, b);
}

// Mirror: model::backlash::bearing_damping_gate (Eq. 22 under `p.bearing_gate`).
fn bearing_damping_gate(delta: Real, delta_rate: Real, b: Real) -> Real {
    let on = (p.bearing_gate == GATE_DISPLACEMENT && abs(delta) > b)
        || (p.bearing_gate == GATE_VELOCITY && abs(delta_rate) > p.bearing_velocity_gate)
        || p.bearing_gate == GATE_ALWAYS;
    return select(0.0, delta_rate, on);
}

// ---- friction (src/model/friction.rs) ----

// Mirror: model::friction::friction_arms (Eqs. 25–26): (S1, S2) in µm.
fn friction_arms(tau_c: Real, pair: u32, line_of_action_um: Real) -> vec2<Real> {
    let roll = p.base_pitch_um * (tau_c + Real(pair));
    return vec2<Real>(line_of_action_um - p.approach_2_um + roll, p.approach_2_um - roll);
}

// Mirror: model::friction::direction_coefficient.
fn direction_coefficient(s1_um: Real, s2_um: Real) -> Real {
    return tanh_real((s1_um / p.rb1_um - s2_um / p.rb2_um) / p.sign_smoothing);
}

// Mirror: model::friction::friction_coefficient.
fn friction_coefficient(s1_um: Real, s2_um: Real, load_n: Real) -> Real {
    if (p.friction_law == LAW_CONSTANT) {
        return p.friction_coefficient;
    }
    let rolling_1 = p.omega_1_m_per_um * s1_um;
    let rolling_2 = p.omega_2_m_per_um * s2_um;
    let entraining = 0.5 * (rolling_1 + rolling_2);
    if (entraining <= 0.0 || s1_um <= 0.0 || s2_um <= 0.0) {
        return 0.0;
    }
    let slide_roll = abs((rolling_1 - rolling_2) / entraining);
    let radius_m = s1_um * s2_um / (s1_um + s2_um) * 1.0e-6;
    let hertz_squared = abs(load_n) / radius_m * p.xu_hertz_factor;
    if (hertz_squared <= 0.0 || slide_roll <= 0.0) {
        return 0.0;
    }
    let hertz_gpa = sqrt(hertz_squared) * 1.0e-9;
    let x = slide_roll * hertz_gpa * p.xu_log10_viscosity;
    let exponent = p.xu_b4 * x
        + p.xu_b5 * exp_real(-x)
        + p.xu_b2 * log_real(hertz_gpa)
        + p.xu_b3 * log_real(slide_roll)
        + p.xu_b6 * log_real(entraining)
        + p.xu_b8 * log_real(radius_m);
    let mu = p.xu_prefactor * exp_real(exponent);
    return min(mu, p.friction_max_coefficient);
}

struct FrictionForces {
    force_n: Real,
    moment_1_n: Real,
    moment_2_n: Real,
}

// Mirror: model::friction::pair_friction: adds pair `pair`'s friction force
// and moments to `forces`.
fn pair_friction(forces: FrictionForces, tau_c: Real, pair: u32, load: Real, line_of_action_um: Real) -> FrictionForces {
    let arms = friction_arms(tau_c, pair, line_of_action_um);
    let force = direction_coefficient(arms.x, arms.y) * friction_coefficient(arms.x, arms.y, load) * load;
    return FrictionForces(
        forces.force_n + force,
        forces.moment_1_n + force * arms.x / p.rb1_um,
        forces.moment_2_n + force * arms.y / p.rb2_um,
    );
}

// Mirror: model::friction::tooth_friction (Eq. 24), the pair loop unrolled.
fn tooth_friction(tau_c: Real, mesh_force_n: Real, line_of_action_um: Real) -> FrictionForces {
    let pairs = pairs_in_contact(tau_c);
    var load = mesh_force_n;
    if (p.load_sharing == SHARING_EQUAL) {
        load = mesh_force_n / Real(pairs);
    }
    var forces = pair_friction(FrictionForces(0.0, 0.0, 0.0), tau_c, 0u, load, line_of_action_um);
    if (pairs > 1u) {
        forces = pair_friction(forces, tau_c, 1u, load, line_of_action_um);
    }
    if (pairs > 2u) {
        forces = pair_friction(forces, tau_c, 2u, load, line_of_action_um);
    }
    return forces;
}

// ---- right-hand side (src/model/rhs.rs) ----

// alias State ([x1, y1, x2, y2], [r, m, x1', y1'], [x2', y2', r', m']): generated from layout::StateGpu into the header.

struct MeshSnapshot {
    alpha: Real,
    dte_um: Real,
    dte_rate: Real,
    backlash_half_um: Real,
    mesh_force_n: Real,
    state: i32,
}

struct Evaluation {
    derivative: State,
    snapshot: MeshSnapshot,
}

// Mirror: model::rhs::Excitation: the time-only terms at one phase τ_c.
struct Excitation {
    tau_c: Real,
    heights: vec2<Real>,
    ste: vec2<Real>,
    stiffness: Real,
}

// struct StageEntry (z1, z2, e, de/dτ; k1): generated from layout::StageEntryGpu into the header.

// Mirror: model::rhs::excitation, read from the stage table. The WM heights of
// the time argument change every cycle and are summed here instead.
fn excitation(tau_c: Real, stage: StageEntry) -> Excitation {
    var heights = stage.heights_ste.xy;
    if (WM_IN_KERNEL && p.wm_in_kernel != 0u) {
        heights = surface_heights(tau_c);
    }
    return Excitation(tau_c, heights, stage.heights_ste.zw, stage.stiffness.x);
}

// Mirror: model::rhs::MeshState::classify.
fn classify(q: Real, b1: Real) -> i32 {
    return select(select(MESH_SEPARATION, MESH_BACK_SIDE, q < -b1), MESH_TOOTH_SURFACE, q > b1);
}

// Mirror: model::rhs::evaluate (Eqs. 19, 23, 24, 27, 29) under excitation `ex`.
fn evaluate(s: State, ex: Excitation) -> Evaluation {
    let tau_c = ex.tau_c;
    let x1 = s[0].x;
    let y1 = s[0].y;
    let x2 = s[0].z;
    let y2 = s[0].w;
    let r = s[1].x;
    let vx1 = s[1].z;
    let vy1 = s[1].w;
    let vx2 = s[2].x;
    let vy2 = s[2].y;
    let vr = s[2].z;
    let vm = s[2].w;

    var geometry: MeshGeometry;
    if (DYNAMIC_GEOMETRY && p.dynamic_geometry != 0u) {
        geometry = mesh_geometry(x2 - x1, y2 - y1);
    } else {
        geometry = nominal_geometry();
    }
    let sin_g = geometry.sin_gamma;
    let cos_g = geometry.cos_gamma;

    let b1 = dynamic_backlash(geometry.backlash_geometric_um, ex.heights.x, ex.heights.y);

    let ste = ex.ste;
    let q = r + (x1 - x2) * sin_g + (y1 - y2) * cos_g - ste.x;
    var q_rate = vr + (vx1 - vx2) * sin_g + (vy1 - vy2) * cos_g - ste.y;
    if (DYNAMIC_GEOMETRY && p.dte_rate_with_gamma != 0u && p.dynamic_geometry != 0u) {
        let turn = gamma_rate(vec2<Real>(x2 - x1, y2 - y1), vec2<Real>(vx2 - vx1, vy2 - vy1));
        q_rate += ((x1 - x2) * cos_g - (y1 - y2) * sin_g) * turn;
    }

    let contact = dead_zone(q, b1);
    let damping = select(p.c1_n_per_um_tau * q_rate, 0.0, p.damping_in_contact_only != 0u && contact == 0.0);
    let mesh_force = ex.stiffness * contact + damping;

    var friction = FrictionForces(0.0, 0.0, 0.0);
    let touching = contact != 0.0 || p.friction_gate == FRICTION_LITERAL;
    if (FRICTION && p.friction_enabled != 0u && touching) {
        friction = tooth_friction(tau_c, mesh_force, geometry.line_of_action_um);
    }
    let ff = friction.force_n;

    let bx1 = -p.kh_n_per_um * bearing_clearance(x1, p.clearance_half_um) - p.ch_n_per_um_tau * bearing_damping_gate(x1, vx1, p.clearance_half_um);
    let by1 = -p.kh_n_per_um * bearing_clearance(y1, p.clearance_half_um) - p.ch_n_per_um_tau * bearing_damping_gate(y1, vy1, p.clearance_half_um);
    let bx2 = -p.kh_n_per_um * bearing_clearance(x2, p.clearance_half_um) - p.ch_n_per_um_tau * bearing_damping_gate(x2, vx2, p.clearance_half_um);
    let by2 = -p.kh_n_per_um * bearing_clearance(y2, p.clearance_half_um) - p.ch_n_per_um_tau * bearing_damping_gate(y2, vy2, p.clearance_half_um);

    let ax1 = p.acc_x1 * (-mesh_force * sin_g + ff * cos_g + bx1);
    let ay1 = p.acc_x1 * (-mesh_force * cos_g - ff * sin_g + by1);
    let ax2 = p.acc_x2 * (mesh_force * sin_g - ff * cos_g + bx2);
    let ay2 = p.acc_x2 * (mesh_force * cos_g + ff * sin_g + by2);
    let au1 = p.acc_u1 * (p.static_force_n - mesh_force - friction.moment_1_n);
    let au2 = p.acc_u2 * (-p.static_force_n + mesh_force + friction.moment_2_n);
    let ar = au1 - au2;
    let am = p.acc_mean * (friction.moment_2_n - friction.moment_1_n);

    let derivative = State(vec4<Real>(vx1, vy1, vx2, vy2), vec4<Real>(vr, vm, ax1, ay1), vec4<Real>(ax2, ay2, ar, am));
    let snapshot = MeshSnapshot(geometry.alpha, q, q_rate, b1, mesh_force, classify(q, b1));
    return Evaluation(derivative, snapshot);
}

// Mirror: model::rhs::rhs.
fn rhs(s: State, ex: Excitation) -> State {
    return evaluate(s, ex).derivative;
}
