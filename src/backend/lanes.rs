//! The CPU backend's fast path: [`LANES`] members integrated together, one per
//! SIMD lane (`wide::f64x4`, structure of arrays: every state component and
//! every parameter is a vector over the members), in f64, the excitation read
//! from each member's stage table (`integrate::StageTable`, the table the GPU
//! kernel reads in f32) instead of evaluated twice per step.
//!
//! The lanes run the model's one source: `model::rhs::evaluate` and
//! `integrate::rk4_step` are written over `model::Value`, which `f64x4`
//! implements here (a comparison gives a mask, `select` blends). A lane
//! rounds as the scalar f64 reference does except in exp, ln and tanh
//! (wide's vector polynomials against libm: a few ulp) — and in atan, sin and
//! cos only beyond the small-angle series, where each lane calls libm. The
//! members of one group share every discrete setting of the model
//! ([`LaneKey`]): the branches on the readings are taken once per group, and
//! only the continuous values differ between lanes. The scalar reference
//! (`backend::cpu::sweep_member`) stays a separate path: it is what the check
//! compares with.

use wide::{f64x4, CmpEq, CmpGt, CmpLe, CmpLt};

use crate::integrate::{bounded, member_start, rk4_step, StageTable};
use crate::model::backlash::{BearingDampingGate, WmArgument};
use crate::model::friction::{FrictionForces, FrictionGate, FrictionLaw, LoadSharing};
use crate::model::geometry::{CentreFrame, DteRate, MeshGeometry};
use crate::model::{Excitation, MeshSnapshot, Params, State, Value, Variant};
use crate::sweep::{MemberJob, MemberRecord, RawAccumulator, RunPlan, StopToken};

/// Members per group: the lanes of one `f64x4`.
pub const LANES: usize = 4;

type V = f64x4;
type LaneState = State<V>;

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

/// Each lane of `x` through a scalar function (atan, sin and cos beyond the
/// small-angle series).
#[inline(always)]
fn per_lane(x: V, f: impl Fn(f64) -> f64) -> V {
    V::from(x.to_array().map(f))
}

impl Value for f64x4 {
    type Mask = f64x4;
    const ZERO: Self = f64x4::ZERO;
    const ONE: Self = f64x4::ONE;
    #[inline(always)]
    fn c(value: f64) -> Self {
        f64x4::splat(value)
    }
    #[inline(always)]
    fn select(mask: Self, yes: Self, no: Self) -> Self {
        mask.blend(yes, no)
    }
    #[inline(always)]
    fn all(mask: Self) -> bool {
        mask.all()
    }
    #[inline(always)]
    fn any(mask: Self) -> bool {
        mask.any()
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Self {
        self.cmp_gt(other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Self {
        self.cmp_lt(other)
    }
    #[inline(always)]
    fn le(self, other: Self) -> Self {
        self.cmp_le(other)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> Self {
        self.cmp_eq(other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64x4::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64x4::ln(self)
    }
    /// From one exp, odd by construction: sign(x) (1 − e^{−2|x|}) / (1 + e^{−2|x|}).
    #[inline(always)]
    fn tanh(self) -> Self {
        let e = (f64x4::splat(-2.0) * f64x4::abs(self)).exp();
        ((f64x4::ONE - e) / (f64x4::ONE + e)).copysign(self)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        per_lane(self, f64::atan)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        (per_lane(self, f64::sin), per_lane(self, f64::cos))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64x4::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64x4::max(self, other)
    }
}

/// Lane `i` of every member: the last member repeated in the lanes beyond
/// them (their results are dropped).
fn lane<'a>(members: &[&'a Params<f64>], i: usize) -> &'a Params<f64> {
    members[i.min(members.len() - 1)]
}

/// The constants of a group, one lane per member, packed by `Params::map`:
/// each member's numbers in the map's order, then one vector per number.
/// The WM series are left out (the heights come from the stage tables; the
/// members may have different term counts).
fn lane_params(members: &[&Params<f64>]) -> Params<V> {
    let without_series = |p: &Params<f64>| {
        let mut p = p.clone();
        p.wm_wavenumber.clear();
        p.wm_weight_1.clear();
        p.wm_weight_2.clear();
        p
    };
    let columns: Vec<Vec<f64>> = (0..LANES)
        .map(|i| {
            let mut column = Vec::new();
            without_series(lane(members, i)).map(&mut |v| column.push(v));
            column
        })
        .collect();
    let mut k = 0;
    without_series(members[0]).map(&mut |_| {
        let v = V::from(std::array::from_fn::<f64, LANES, _>(|i| columns[i][k]));
        k += 1;
        v
    })
}

/// The group's stage tables, one lane per member (τ_c is common: the
/// members share the steps per cycle).
fn lane_stages(members: &[&Params<f64>]) -> Vec<Excitation<V>> {
    let tables: Vec<StageTable<f64>> = (0..LANES)
        .map(|i| StageTable::new(lane(members, i)))
        .collect();
    (0..tables[0].entries.len())
        .map(|j| {
            let v = |f: &dyn Fn(&Excitation<f64>) -> f64| {
                V::from(std::array::from_fn::<f64, LANES, _>(|i| {
                    f(&tables[i].entries[j])
                }))
            };
            Excitation {
                tau_c: v(&|ex| ex.tau_c),
                heights: (v(&|ex| ex.heights.0), v(&|ex| ex.heights.1)),
                ste: (v(&|ex| ex.ste.0), v(&|ex| ex.ste.1)),
                stiffness: v(&|ex| ex.stiffness),
                pairs: v(&|ex| ex.pairs),
            }
        })
        .collect()
}

/// Lane `lane` of a lane state, as the reference's state.
fn lane_state(s: &LaneState, lane: usize) -> State<f64> {
    State::<f64>::from_fn(|i, _| s[i].as_array_ref()[lane])
}

/// Lane `lane` of a snapshot, as the reference's snapshot.
fn lane_snapshot(s: &MeshSnapshot<V>, lane: usize) -> MeshSnapshot<f64> {
    let at = |v: V| v.as_array_ref()[lane];
    let g = &s.geometry;
    MeshSnapshot {
        geometry: MeshGeometry {
            centre_distance_um: at(g.centre_distance_um),
            alpha: at(g.alpha),
            beta: at(g.beta),
            gamma: at(g.gamma),
            sin_gamma: at(g.sin_gamma),
            cos_gamma: at(g.cos_gamma),
            line_of_action_um: at(g.line_of_action_um),
            backlash_geometric_um: at(g.backlash_geometric_um),
        },
        dte_um: at(s.dte_um),
        dte_rate: at(s.dte_rate),
        backlash_half_um: at(s.backlash_half_um),
        mesh_force_n: at(s.mesh_force_n),
        friction: FrictionForces {
            force_n: at(s.friction.force_n),
            moment_1_n: at(s.friction.moment_1_n),
            moment_2_n: at(s.friction.moment_2_n),
        },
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
    let p = lane_params(&members);
    let stages = lane_stages(&members);
    let starts: Vec<State<f64>> = (0..LANES)
        .map(|i| member_start(lane(&members, i), &jobs[i.min(jobs.len() - 1)].start))
        .collect();
    let mut s =
        LaneState::from_fn(|c, _| V::from(std::array::from_fn::<f64, LANES, _>(|i| starts[i][c])));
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
    stages: &[Excitation<V>],
    p: &Params<V>,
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
    stages: &[Excitation<V>],
    p: &Params<V>,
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
    stages: &[Excitation<V>],
    p: &Params<V>,
    (plan, stop): (&RunPlan, &StopToken),
) -> bool {
    let (transient, total) = (plan.transient_cycles as u64, plan.total_cycles());
    for cycle in 0..total {
        if stop.is_requested() {
            return false;
        }
        let recording = cycle >= transient;
        for step in 0..p.steps_per_cycle {
            let j = 2 * step as usize;
            let (next, snapshot) = rk4_step(s, [&stages[j], &stages[j + 1], &stages[j + 2]], p);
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
