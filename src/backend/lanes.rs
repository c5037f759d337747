//! The CPU backend's fast path: [`LANES`] members integrated together, one per
//! SIMD lane (`wide::f64x4`, structure of arrays: every state component and
//! every parameter is a vector over the members), in f64, the excitation read
//! from each member's stage table (`integrate::StageTable`, the table the GPU
//! kernel reads in f32) instead of evaluated twice per step.
//!
//! A third view of `model::rhs::evaluate` and `integrate::rk4_step` (after the
//! scalar reference and shaders/): the same operations in the same order, so a
//! lane rounds as the scalar f64 reference does except in exp, ln and tanh
//! (wide's vector polynomials against libm: a few ulp). The members of one
//! group share every discrete setting of the model ([`LaneKey`]): the branches
//! on the readings are taken once per group, and only the continuous values
//! differ between lanes. The scalar reference (`backend::cpu::sweep_member`)
//! stays separate: it is what the check compares with.

use wide::{f64x4, CmpEq, CmpGt, CmpLe, CmpLt};

use crate::integrate::{bounded, member_start, StageTable};
use crate::model::backlash::{BearingDampingGate, WmArgument};
use crate::model::friction::{FrictionForces, FrictionGate, FrictionLaw, LoadSharing};
use crate::model::geometry::{
    small_atan, small_sin_cos, CentreFrame, DteRate, MeshGeometry, SERIES_LIMIT,
};
use crate::model::stiffness::pairs_in_contact;
use crate::model::{MeshSnapshot, MeshState, Params, State, Variant, STATE_DIM};
use crate::sweep::{MemberJob, MemberRecord, RawAccumulator, RunPlan, StopToken};

/// Members per group: the lanes of one `f64x4`.
pub const LANES: usize = 4;

type V = f64x4;
type LaneState = [V; STATE_DIM];

/// What the members of one group share: every discrete setting the model
/// branches on. Members that differ here run in different groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LaneKey {
    variant: Variant,
    steps_per_cycle: u32,
    max_pairs: u32,
    friction_law: FrictionLaw,
    load_sharing: LoadSharing,
    friction_gate: FrictionGate,
    bearing_gate: BearingDampingGate,
    dte_rate: DteRate,
    centre_frame: CentreFrame,
    damping_in_contact_only: bool,
}

impl LaneKey {
    pub fn of(p: &Params<f64>) -> LaneKey {
        LaneKey {
            variant: p.variant,
            steps_per_cycle: p.steps_per_cycle,
            max_pairs: p.max_pairs,
            friction_law: p.friction_law,
            load_sharing: p.load_sharing,
            friction_gate: p.friction_gate,
            bearing_gate: p.bearing_gate,
            dte_rate: p.dte_rate,
            centre_frame: p.centre_frame,
            damping_in_contact_only: p.damping_in_contact_only,
        }
    }
}

/// Whether a member of `plan` can run in lanes: the roll WM argument (whose
/// heights repeat every cycle and so are tabled) and no Lyapunov shadow. The
/// others take the scalar tabled path.
pub fn lanes_apply(p: &Params<f64>, plan: &RunPlan) -> bool {
    p.wm_argument == WmArgument::Roll && plan.lyapunov.is_none()
}

/// The continuous parameters of a group, one lane per member.
struct LaneParams {
    key: LaneKey,
    step: f64,
    centre_distance_um: V,
    base_sum_um: V,
    line_of_action_um: V,
    tan_alpha0: V,
    alpha0: V,
    sin_alpha0: V,
    cos_alpha0: V,
    backlash_half_um: V,
    c1_n_per_um_tau: V,
    base_pitch_um: V,
    approach_2_um: V,
    rb1_um: V,
    rb2_um: V,
    sign_smoothing: V,
    friction_coefficient: V,
    friction_max_coefficient: V,
    omega_1_m_per_um: V,
    omega_2_m_per_um: V,
    xu: [V; 9],
    kh_n_per_um: V,
    ch_n_per_um_tau: V,
    clearance_half_um: V,
    bearing_velocity_gate: V,
    acc: [V; 5],
    static_force_n: V,
}

impl LaneParams {
    /// `members` holds 1..=LANES parameter sets of one key; empty lanes
    /// repeat the last member (their results are dropped).
    fn new(members: &[&Params<f64>]) -> LaneParams {
        let lane = |i: usize| members[i.min(members.len() - 1)];
        let v = |f: fn(&Params<f64>) -> f64| {
            V::from(std::array::from_fn::<f64, LANES, _>(|i| f(lane(i))))
        };
        let p0 = members[0];
        LaneParams {
            key: LaneKey::of(p0),
            step: p0.step(),
            centre_distance_um: v(|p| p.centre_distance_um),
            base_sum_um: v(|p| p.base_sum_um),
            line_of_action_um: v(|p| p.line_of_action_um),
            tan_alpha0: v(|p| p.tan_alpha0),
            alpha0: v(|p| p.alpha0),
            sin_alpha0: v(|p| p.sin_alpha0),
            cos_alpha0: v(|p| p.cos_alpha0),
            backlash_half_um: v(|p| p.backlash_half_um),
            c1_n_per_um_tau: v(|p| p.c1_n_per_um_tau),
            base_pitch_um: v(|p| p.base_pitch_um),
            approach_2_um: v(|p| p.approach_2_um),
            rb1_um: v(|p| p.rb1_um),
            rb2_um: v(|p| p.rb2_um),
            sign_smoothing: v(|p| p.sign_smoothing),
            friction_coefficient: v(|p| p.friction_coefficient),
            friction_max_coefficient: v(|p| p.friction_max_coefficient),
            omega_1_m_per_um: v(|p| p.omega_1_m_per_um),
            omega_2_m_per_um: v(|p| p.omega_2_m_per_um),
            xu: [
                v(|p| p.xu.prefactor),
                v(|p| p.xu.log10_viscosity),
                v(|p| p.xu.b2),
                v(|p| p.xu.b3),
                v(|p| p.xu.b4),
                v(|p| p.xu.b5),
                v(|p| p.xu.b6),
                v(|p| p.xu.b8),
                v(|p| p.xu.hertz_factor),
            ],
            kh_n_per_um: v(|p| p.kh_n_per_um),
            ch_n_per_um_tau: v(|p| p.ch_n_per_um_tau),
            clearance_half_um: v(|p| p.clearance_half_um),
            bearing_velocity_gate: v(|p| p.bearing_velocity_gate),
            acc: [
                v(|p| p.acc_x1),
                v(|p| p.acc_x2),
                v(|p| p.acc_u1),
                v(|p| p.acc_u2),
                v(|p| p.acc_mean),
            ],
            static_force_n: v(|p| p.static_force_n),
        }
    }
}

/// One stage phase of the group's tables: τ_c is common, the rest per lane.
#[derive(Clone, Copy)]
struct LaneStage {
    tau_c: f64,
    z1: V,
    z2: V,
    ste: V,
    ste_rate: V,
    stiffness: V,
    /// Tooth pairs in contact (`stiffness::pairs_in_contact`), as a number.
    pairs: V,
}

fn lane_stages(members: &[&Params<f64>]) -> Vec<LaneStage> {
    let lane = |i: usize| members[i.min(members.len() - 1)];
    let tables: Vec<StageTable<f64>> = (0..LANES).map(|i| StageTable::new(lane(i))).collect();
    (0..tables[0].entries.len())
        .map(|j| {
            let v = |f: &dyn Fn(usize) -> f64| V::from(std::array::from_fn::<f64, LANES, _>(f));
            let ex = |i: usize| &tables[i].entries[j];
            LaneStage {
                tau_c: ex(0).tau_c,
                z1: v(&|i| ex(i).heights.0),
                z2: v(&|i| ex(i).heights.1),
                ste: v(&|i| ex(i).ste.0),
                ste_rate: v(&|i| ex(i).ste.1),
                stiffness: v(&|i| ex(i).stiffness),
                pairs: v(&|i| pairs_in_contact(ex(i).tau_c, lane(i)) as f64),
            }
        })
        .collect()
}

/// Each lane of `x` through a scalar function (the rare large-angle branch).
#[inline(always)]
fn per_lane(x: V, f: impl Fn(f64) -> f64) -> V {
    V::from(x.to_array().map(f))
}

/// Mirror: model::backlash::dead_zone.
#[inline(always)]
fn dead_zone(q: V, b1: V) -> V {
    q.cmp_gt(b1)
        .blend(q - b1, q.cmp_lt(-b1).blend(q + b1, V::ZERO))
}

/// Mirror: model::geometry::small_atan; a lane beyond the series' range takes
/// the scalar function (atan), as the reference does.
#[inline(always)]
fn small_atan_lanes(x: V) -> V {
    if x.abs().cmp_lt(V::splat(SERIES_LIMIT)).all() {
        let x2 = x * x;
        let inner = V::splat(1.0 / 9.0) - x2 * V::splat(1.0 / 11.0);
        let inner = V::splat(1.0 / 7.0) - x2 * inner;
        let inner = V::splat(0.2) - x2 * inner;
        let inner = V::splat(1.0 / 3.0) - x2 * inner;
        x * (V::ONE - x2 * inner)
    } else {
        per_lane(x, small_atan)
    }
}

/// Mirror: model::geometry::small_sin_cos.
#[inline(always)]
fn small_sin_cos_lanes(x: V) -> (V, V) {
    if x.abs().cmp_lt(V::splat(SERIES_LIMIT)).all() {
        let x2 = x * x;
        let one = V::ONE;
        let c = |v: f64| V::splat(v);
        let sin = x
            * (one
                - x2 / c(6.0)
                    * (one
                        - x2 / c(20.0)
                            * (one - x2 / c(42.0) * (one - x2 / c(72.0) * (one - x2 / c(110.0))))));
        let cos = one
            - x2 / c(2.0)
                * (one
                    - x2 / c(12.0)
                        * (one - x2 / c(30.0) * (one - x2 / c(56.0) * (one - x2 / c(90.0)))));
        (sin, cos)
    } else {
        (
            per_lane(x, |v| small_sin_cos(v).0),
            per_lane(x, |v| small_sin_cos(v).1),
        )
    }
}

/// Mirror: model::geometry::centre_offsets.
#[inline(always)]
fn centre_offsets(dx: V, dy: V, frame: CentreFrame) -> (V, V) {
    match frame {
        CentreFrame::Single => (dx, dy),
        CentreFrame::Printed => (-dx, -dy),
    }
}

/// The parts of model::geometry::MeshGeometry the right-hand side uses.
struct LaneGeometry {
    alpha: V,
    sin_gamma: V,
    cos_gamma: V,
    line_of_action_um: V,
    backlash_geometric_um: V,
}

/// Mirror: model::geometry::mesh_geometry.
#[inline(always)]
fn mesh_geometry(dx: V, dy: V, p: &LaneParams) -> LaneGeometry {
    let a_s = p.centre_distance_um;
    let c = p.base_sum_um;
    let s0 = p.line_of_action_um;
    let (ax, ay) = centre_offsets(dx, dy, p.key.centre_frame);
    let excess = V::splat(2.0) * a_s * ax + ax * ax + ay * ay;
    let s = (s0 * s0 + excess).sqrt();
    let delta_s = excess / (s + s0);
    let delta_alpha = small_atan_lanes(delta_s / (c + s * p.tan_alpha0));
    let beta = small_atan_lanes(dy / (a_s + dx));
    let (sin_e, cos_e) = small_sin_cos_lanes(delta_alpha - beta);
    LaneGeometry {
        alpha: p.alpha0 + delta_alpha,
        sin_gamma: p.sin_alpha0 * cos_e + p.cos_alpha0 * sin_e,
        cos_gamma: p.cos_alpha0 * cos_e - p.sin_alpha0 * sin_e,
        line_of_action_um: s,
        backlash_geometric_um: delta_s - c * delta_alpha,
    }
}

/// Mirror: model::geometry::gamma_rate.
#[inline(always)]
fn gamma_rate((dx, dy): (V, V), (dx_rate, dy_rate): (V, V), p: &LaneParams) -> V {
    let a_s = p.centre_distance_um;
    let c = p.base_sum_um;
    let (ax, ay) = centre_offsets(dx, dy, p.key.centre_frame);
    let (ax_rate, ay_rate) = centre_offsets(dx_rate, dy_rate, p.key.centre_frame);
    let excess = V::splat(2.0) * a_s * ax + ax * ax + ay * ay;
    let s = (p.line_of_action_um * p.line_of_action_um + excess).sqrt();
    let s_rate = ((a_s + ax) * ax_rate + ay * ay_rate) / s;
    let alpha_rate = c * s_rate / (c * c + s * s);
    let bx = a_s + dx;
    let beta_rate = (bx * dy_rate - dy * dx_rate) / (bx * bx + dy * dy);
    alpha_rate - beta_rate
}

/// tanh from one exp, odd by construction: sign(x) (1 − e^{−2|x|}) / (1 + e^{−2|x|}).
#[inline(always)]
fn tanh(x: V) -> V {
    let e = (V::splat(-2.0) * x.abs()).exp();
    ((V::ONE - e) / (V::ONE + e)).copysign(x)
}

/// Mirror: model::friction::friction_coefficient (the early returns as masks).
#[inline(always)]
fn friction_coefficient(s1: V, s2: V, load: V, p: &LaneParams) -> V {
    if p.key.friction_law == FrictionLaw::Constant {
        return p.friction_coefficient;
    }
    let [prefactor, log10_viscosity, b2, b3, b4, b5, b6, b8, hertz_factor] = p.xu;
    let zero = V::ZERO;
    let rolling_1 = p.omega_1_m_per_um * s1;
    let rolling_2 = p.omega_2_m_per_um * s2;
    let entraining = V::splat(0.5) * (rolling_1 + rolling_2);
    let slide_roll = ((rolling_1 - rolling_2) / entraining).abs();
    let radius_m = s1 * s2 / (s1 + s2) * V::splat(1.0e-6);
    let hertz_squared = load.abs() / radius_m * hertz_factor;
    let outside = entraining.cmp_le(zero)
        | s1.cmp_le(zero)
        | s2.cmp_le(zero)
        | hertz_squared.cmp_le(zero)
        | slide_roll.cmp_le(zero);
    let hertz_gpa = hertz_squared.sqrt() * V::splat(1.0e-9);
    let x = slide_roll * hertz_gpa * log10_viscosity;
    let exponent = b4 * x
        + b5 * (-x).exp()
        + b2 * hertz_gpa.ln()
        + b3 * slide_roll.ln()
        + b6 * entraining.ln()
        + b8 * radius_m.ln();
    let mu = (prefactor * exponent.exp()).min(p.friction_max_coefficient);
    outside.blend(zero, mu)
}

/// Mirror: model::friction::tooth_friction and pair_friction: (F_f, M1, M2);
/// the pairs beyond a lane's count add zero.
#[inline(always)]
fn tooth_friction(ex: &LaneStage, mesh_force: V, line_of_action_um: V, p: &LaneParams) -> [V; 3] {
    let load = match p.key.load_sharing {
        LoadSharing::Equal => mesh_force / ex.pairs,
        LoadSharing::Full => mesh_force,
    };
    let mut forces = [V::ZERO; 3];
    for pair in 0..p.key.max_pairs.max(1) {
        // The reference adds only the pairs in contact; skip a pair no lane has.
        let active = V::splat(pair as f64).cmp_lt(ex.pairs);
        if pair > 0 && active.none() {
            continue;
        }
        let roll = p.base_pitch_um * V::splat(ex.tau_c + pair as f64);
        let s1 = line_of_action_um - p.approach_2_um + roll;
        let s2 = p.approach_2_um - roll;
        let direction = tanh((s1 / p.rb1_um - s2 / p.rb2_um) / p.sign_smoothing);
        let force = direction * friction_coefficient(s1, s2, load, p) * load;
        forces[0] += active.blend(force, V::ZERO);
        forces[1] += active.blend(force * s1 / p.rb1_um, V::ZERO);
        forces[2] += active.blend(force * s2 / p.rb2_um, V::ZERO);
    }
    forces
}

/// Mirror: model::backlash::bearing_damping_gate.
#[inline(always)]
fn bearing_damping_gate(delta: V, rate: V, p: &LaneParams) -> V {
    let on = match p.key.bearing_gate {
        BearingDampingGate::Displacement => delta.abs().cmp_gt(p.clearance_half_um),
        BearingDampingGate::Velocity => rate.abs().cmp_gt(p.bearing_velocity_gate),
        BearingDampingGate::Always => return rate,
    };
    on.blend(rate, V::ZERO)
}

/// What the recorder needs of one evaluation.
#[derive(Clone, Copy)]
struct LaneSnapshot {
    alpha: V,
    dte_um: V,
    dte_rate: V,
    backlash_half_um: V,
    mesh_force_n: V,
}

/// Mirror: model::rhs::evaluate.
#[inline(always)]
fn evaluate(s: &LaneState, ex: &LaneStage, p: &LaneParams) -> (LaneState, LaneSnapshot) {
    let [x1, y1, x2, y2, r, _, vx1, vy1, vx2, vy2, vr, vm] = *s;
    let dynamic = p.key.variant.dynamic_geometry_enabled();
    let geometry = if dynamic {
        mesh_geometry(x2 - x1, y2 - y1, p)
    } else {
        LaneGeometry {
            alpha: p.alpha0,
            sin_gamma: p.sin_alpha0,
            cos_gamma: p.cos_alpha0,
            line_of_action_um: p.line_of_action_um,
            backlash_geometric_um: V::ZERO,
        }
    };
    let (sin_g, cos_g) = (geometry.sin_gamma, geometry.cos_gamma);
    let half =
        geometry.backlash_geometric_um + p.backlash_half_um - V::splat(0.5) * (ex.z1 + ex.z2);
    let b1 = half.max(V::ZERO);

    let q = r + (x1 - x2) * sin_g + (y1 - y2) * cos_g - ex.ste;
    let mut q_rate = vr + (vx1 - vx2) * sin_g + (vy1 - vy2) * cos_g - ex.ste_rate;
    if p.key.dte_rate == DteRate::WithGammaRate && dynamic {
        let turn = gamma_rate((x2 - x1, y2 - y1), (vx2 - vx1, vy2 - vy1), p);
        q_rate += ((x1 - x2) * cos_g - (y1 - y2) * sin_g) * turn;
    }

    let contact = dead_zone(q, b1);
    let damping = if p.key.damping_in_contact_only {
        contact
            .cmp_eq(V::ZERO)
            .blend(V::ZERO, p.c1_n_per_um_tau * q_rate)
    } else {
        p.c1_n_per_um_tau * q_rate
    };
    let mesh_force = ex.stiffness * contact + damping;

    let [ff, moment_1, moment_2] = if p.key.variant.friction_enabled() {
        let forces = tooth_friction(ex, mesh_force, geometry.line_of_action_um, p);
        match p.key.friction_gate {
            FrictionGate::Literal => forces,
            FrictionGate::Contact => {
                let apart = contact.cmp_eq(V::ZERO);
                forces.map(|f| apart.blend(V::ZERO, f))
            }
        }
    } else {
        [V::ZERO; 3]
    };

    let bearing = |delta: V, rate: V| -> V {
        -p.kh_n_per_um * dead_zone(delta, p.clearance_half_um)
            - p.ch_n_per_um_tau * bearing_damping_gate(delta, rate, p)
    };
    let [acc_x1, acc_x2, acc_u1, acc_u2, acc_mean] = p.acc;
    let ax1 = acc_x1 * (-mesh_force * sin_g + ff * cos_g + bearing(x1, vx1));
    let ay1 = acc_x1 * (-mesh_force * cos_g - ff * sin_g + bearing(y1, vy1));
    let ax2 = acc_x2 * (mesh_force * sin_g - ff * cos_g + bearing(x2, vx2));
    let ay2 = acc_x2 * (mesh_force * cos_g + ff * sin_g + bearing(y2, vy2));
    let au1 = acc_u1 * (p.static_force_n - mesh_force - moment_1);
    let au2 = acc_u2 * (-p.static_force_n + mesh_force + moment_2);
    let am = acc_mean * (moment_2 - moment_1);
    let derivative = [
        vx1,
        vy1,
        vx2,
        vy2,
        vr,
        vm,
        ax1,
        ay1,
        ax2,
        ay2,
        au1 - au2,
        am,
    ];
    let snapshot = LaneSnapshot {
        alpha: geometry.alpha,
        dte_um: q,
        dte_rate: q_rate,
        backlash_half_um: b1,
        mesh_force_n: mesh_force,
    };
    (derivative, snapshot)
}

/// s + k h, component by component.
#[inline(always)]
fn advanced(s: &LaneState, k: &LaneState, h: V) -> LaneState {
    std::array::from_fn(|i| s[i] + k[i] * h)
}

/// Mirror: integrate::rk4_step.
#[inline(always)]
fn rk4_step(s: &LaneState, stages: &[LaneStage], p: &LaneParams) -> (LaneState, LaneSnapshot) {
    let h = V::splat(p.step);
    let half = V::splat(0.5 * p.step);
    let (k1, snapshot) = evaluate(s, &stages[0], p);
    let k2 = evaluate(&advanced(s, &k1, half), &stages[1], p).0;
    let k3 = evaluate(&advanced(s, &k2, half), &stages[1], p).0;
    let k4 = evaluate(&advanced(s, &k3, h), &stages[2], p).0;
    let w = V::splat(p.step / 6.0);
    let next =
        std::array::from_fn(|i| s[i] + (k1[i] + (k2[i] + k3[i]) * V::splat(2.0) + k4[i]) * w);
    (next, snapshot)
}

/// Lane `lane` of a lane state, as the reference's state.
fn lane_state(s: &LaneState, lane: usize) -> State<f64> {
    State::<f64>::from_fn(|i, _| s[i].as_array_ref()[lane])
}

/// Lane `lane` of a snapshot, as the reference's snapshot (the fields the
/// recorder reads; the rest of the geometry and the friction left at zero).
fn lane_snapshot(s: &LaneSnapshot, lane: usize) -> MeshSnapshot<f64> {
    let at = |v: V| v.as_array_ref()[lane];
    let (q, b1) = (at(s.dte_um), at(s.backlash_half_um));
    MeshSnapshot {
        geometry: MeshGeometry {
            centre_distance_um: 0.0,
            alpha: at(s.alpha),
            beta: 0.0,
            gamma: 0.0,
            sin_gamma: 0.0,
            cos_gamma: 0.0,
            line_of_action_um: 0.0,
            backlash_geometric_um: 0.0,
        },
        dte_um: q,
        dte_rate: at(s.dte_rate),
        backlash_half_um: b1,
        mesh_force_n: at(s.mesh_force_n),
        friction: FrictionForces::zero(),
        state: MeshState::classify(q, b1),
    }
}

/// Integrates 1..=LANES members of one [`LaneKey`] (each passing
/// [`lanes_apply`]) through `plan`, as `backend::cpu::sweep_member` does one.
pub fn sweep_lanes(jobs: &[&MemberJob], plan: &RunPlan) -> Vec<MemberRecord> {
    sweep_lanes_until(jobs, plan, &StopToken::new())
        .expect("invariant: a fresh token is never requested")
}

/// [`sweep_lanes`], looking at `stop` before each mesh cycle: None once it is
/// requested (the members are dropped).
pub fn sweep_lanes_until(
    jobs: &[&MemberJob],
    plan: &RunPlan,
    stop: &StopToken,
) -> Option<Vec<MemberRecord>> {
    let params: Vec<Params<f64>> = jobs.iter().map(|j| Params::new(&j.config)).collect();
    let members: Vec<&Params<f64>> = params.iter().collect();
    let p = LaneParams::new(&members);
    let stages = lane_stages(&members);
    let starts: Vec<State<f64>> = (0..LANES)
        .map(|i| {
            member_start(
                members[i.min(jobs.len() - 1)],
                &jobs[i.min(jobs.len() - 1)].start,
            )
        })
        .collect();
    let mut s: LaneState =
        std::array::from_fn(|c| V::from(std::array::from_fn::<f64, LANES, _>(|i| starts[i][c])));
    let mut accs: Vec<RawAccumulator> = jobs
        .iter()
        .map(|_| RawAccumulator::for_plan(plan))
        .collect();
    if !integrate_lanes(&mut s, &mut accs, &stages, &p, (plan, stop)) {
        return None;
    }
    let records = jobs
        .iter()
        .zip(accs.iter_mut())
        .zip(&members)
        .enumerate()
        .map(|(lane, ((job, acc), member))| {
            if acc.diverged_cycle.is_none() {
                acc.final_state = Some(std::array::from_fn(|i| lane_state(&s, lane)[i]));
            }
            MemberRecord::new(
                job,
                acc,
                plan,
                member.static_force_n,
                member.velocity_to_m_per_s(),
                member.period_s,
            )
        })
        .collect();
    Some(records)
}

/// The cycle loop of [`sweep_lanes`]: the AVX2 build of [`cycles`] where the
/// CPU has AVX2 and FMA, else the baseline (SSE2) one. Both round alike: the
/// compiler contracts no multiply and add into an FMA, and wide chose its
/// own code paths when it was compiled.
fn integrate_lanes(
    s: &mut LaneState,
    accs: &mut [RawAccumulator],
    stages: &[LaneStage],
    p: &LaneParams,
    (plan, stop): (&RunPlan, &StopToken),
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features `cycles_avx2` is compiled for.
        return unsafe { cycles_avx2(s, accs, stages, p, (plan, stop)) };
    }
    cycles(s, accs, stages, p, (plan, stop))
}

/// [`cycles`] compiled for AVX2 and FMA: wide's f64x4 halves are fused into
/// 256-bit registers where the compiler can.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn cycles_avx2(
    s: &mut LaneState,
    accs: &mut [RawAccumulator],
    stages: &[LaneStage],
    p: &LaneParams,
    run: (&RunPlan, &StopToken),
) -> bool {
    cycles(s, accs, stages, p, run)
}

/// Every cycle of the plan for the lanes of `s`, recording into `accs` (one
/// per member; lanes beyond them are padding) until every member diverged;
/// false when `stop` was requested before a cycle.
#[inline(always)]
fn cycles(
    s: &mut LaneState,
    accs: &mut [RawAccumulator],
    stages: &[LaneStage],
    p: &LaneParams,
    (plan, stop): (&RunPlan, &StopToken),
) -> bool {
    let (transient, total) = (plan.transient_cycles as u64, plan.total_cycles());
    for cycle in 0..total {
        if stop.is_requested() {
            return false;
        }
        let recording = cycle >= transient;
        for step in 0..p.key.steps_per_cycle {
            let j = 2 * step as usize;
            let (next, snapshot) = rk4_step(s, &stages[j..j + 3], p);
            if recording {
                // Mirror: integrate::common_mode.
                let (cx, cy) = (s[0] + s[2], s[1] + s[3]);
                for (lane, acc) in accs.iter_mut().enumerate() {
                    if acc.diverged_cycle.is_none() {
                        let common = (cx.as_array_ref()[lane], cy.as_array_ref()[lane]);
                        acc.record(step, common, &lane_snapshot(&snapshot, lane));
                    }
                }
            }
            *s = next;
        }
        for (lane, acc) in accs.iter_mut().enumerate() {
            if acc.diverged_cycle.is_none() && !bounded(&lane_state(s, lane)) {
                acc.diverged_cycle = Some(cycle);
            }
        }
        if accs.iter().all(|acc| acc.diverged_cycle.is_some()) {
            break;
        }
    }
    true
}
