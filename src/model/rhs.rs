//! The right-hand side: DTE (Eq. 19), mesh force (Eq. 23), friction (Eq. 24), the
//! force balance of the bearings (Eq. 27, restoring on both gears, m2 on gear 2,
//! friction along the perpendicular of the line of action) and the torque balance
//! (Eq. 29, T_L = −T_M r_b2/r_b1). Units: µm, mesh periods, N.
//!
//! ```text
//! q  = u1 − u2 + (x1 − x2) sin γ + (y1 − y2) cos γ − e(τ)                (19)
//! F_p = k1(τ) g(q) + c1 q'                                               (23)
//! m1 x1'' = −F_p sin γ + F_f cos γ − k_h f(x1) − c_h f1(x1)               (27)
//! m1 y1'' = −F_p cos γ − F_f sin γ − k_h f(y1) − c_h f1(y1)
//! m2 x2'' = +F_p sin γ − F_f cos γ − k_h f(x2) − c_h f1(x2)
//! m2 y2'' = +F_p cos γ + F_f sin γ − k_h f(y2) − c_h f1(y2)
//! J1 θ1'' = T_M − F_p r_b1 − Σ F_f,i S1,i                                 (29)
//! J2 θ2'' = T_L + F_p r_b2 + Σ F_f,i S2,i
//! ```
//! The torsional pair is integrated as r = u1 − u2 and the inertia-weighted mean
//! m = (M1 u1 + M2 u2)/(M1 + M2), M_i = J_i / r_bi² (u_i = r_bi (θ_i − Ω_i t)):
//! the same two degrees of freedom in another basis. Only r enters the forces; m
//! is the free rigid-body rotation, which friction losses make drift quadratically
//! in time, and keeping it out of r keeps the DTE accurate in f32.

use nalgebra::SVector;

use super::backlash::{
    bearing_clearance, bearing_damping_gate, dead_zone, dynamic_backlash, surface_heights,
};
use super::friction::{tooth_friction, FrictionForces, FrictionGate};
use super::geometry::{gamma_rate, mesh_geometry, nominal_geometry, DteRate, MeshGeometry};
use super::stiffness::{mesh_stiffness, pairs_in_contact, static_transmission_error};
use super::{Params, Real, Value};

/// Number of first-order states.
pub const STATE_DIM: usize = 12;

/// [x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m'] in µm and µm per mesh period,
/// r = u1 − u2 and m the inertia-weighted mean rotation (module docs).
pub type State<T> = SVector<T, STATE_DIM>;

/// Meshing state from q against the dynamic half backlash b1 (docs/MODEL.md,
/// "Recorded quantities").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshState {
    /// q > b1: drive-side tooth-surface contact.
    ToothSurface,
    /// |q| ≤ b1: teeth apart.
    Separation,
    /// q < −b1: back-side contact.
    BackSide,
}

impl MeshState {
    /// The state of q against b1.
    /// Mirror: `classify` in shaders/model.wgsl.
    pub fn classify<T: Real>(q: T, b1: T) -> MeshState {
        if q > b1 {
            MeshState::ToothSurface
        } else if q < -b1 {
            MeshState::BackSide
        } else {
            MeshState::Separation
        }
    }
    /// +1 surface, 0 separation, −1 back side (the MCAP field).
    pub fn code(self) -> i32 {
        match self {
            MeshState::ToothSurface => 1,
            MeshState::Separation => 0,
            MeshState::BackSide => -1,
        }
    }
}

/// Everything derived at one instant: what the recorder and the analyses need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshSnapshot<T> {
    pub geometry: MeshGeometry<T>,
    /// DTE q, µm (Eq. 19).
    pub dte_um: T,
    /// dq/dτ, µm per mesh period.
    pub dte_rate: T,
    /// b1, µm (Eq. 13 halved).
    pub backlash_half_um: T,
    /// F_p, N (Eq. 23).
    pub mesh_force_n: T,
    pub friction: FrictionForces<T>,
}

impl<T: Real> MeshSnapshot<T> {
    /// The meshing state: q against b1.
    pub fn state(&self) -> MeshState {
        MeshState::classify(self.dte_um, self.backlash_half_um)
    }
}

/// What the model needs that depends on time only, at one phase τ_c ∈ [0, 1] of
/// the mesh cycle. A run evaluates it once per distinct stage phase (three per
/// RK4 step, one of them shared with the next step), not once per stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excitation<T> {
    pub tau_c: T,
    /// Corrected surface heights (z1, z2) of Eq. 3, µm.
    pub heights: (T, T),
    /// e and de/dτ of Eq. 15, µm and µm per mesh period.
    pub ste: (T, T),
    /// k1(τ) of Eq. 14, N/µm.
    pub stiffness: T,
    /// Tooth pairs in contact (`stiffness::pairs_in_contact`), as a number.
    pub pairs: T,
}

/// The excitation at τ_c of the cycle whose WM start phases are `cycle_phase`.
/// Mirror: `excitation` in shaders/model.wgsl.
pub fn excitation<T: Real>(tau_c: T, cycle_phase: &[T], p: &Params<T>) -> Excitation<T> {
    let pairs = pairs_in_contact(tau_c, p);
    Excitation {
        tau_c,
        heights: surface_heights(tau_c, cycle_phase, p),
        ste: static_transmission_error(tau_c, p),
        stiffness: mesh_stiffness(tau_c, pairs, p),
        pairs: T::c(pairs as f64),
    }
}

/// Evaluates the model at `state` under the excitation `ex` (its phase τ_c):
/// returns ds/dτ and the snapshot. Written over [`Value`]: the scalar
/// reference, the f32 mirror and the CPU's SIMD lanes run this one source.
/// Mirror: `evaluate` in shaders/model.wgsl.
#[inline(always)]
pub fn evaluate<T: Value>(
    state: &State<T>,
    ex: &Excitation<T>,
    p: &Params<T>,
) -> (State<T>, MeshSnapshot<T>) {
    let (x1, y1, x2, y2, r) = (state[0], state[1], state[2], state[3], state[4]);
    let (vx1, vy1, vx2, vy2, vr, vm) =
        (state[6], state[7], state[8], state[9], state[10], state[11]);

    let dynamic = p.variant.dynamic_geometry_enabled();
    let geometry = if dynamic {
        mesh_geometry(x2 - x1, y2 - y1, p)
    } else {
        nominal_geometry(p)
    };
    let (sin_g, cos_g) = (geometry.sin_gamma, geometry.cos_gamma);

    let (z1, z2) = ex.heights;
    let b1 = dynamic_backlash(geometry.backlash_geometric_um, z1, z2, p);

    // Eq. 19 and its rate; the turning of the line of action (γ') only with
    // `mesh.dte_rate = "with_gamma_rate"` and the dynamic geometry.
    let (ste, ste_rate) = ex.ste;
    let q = r + (x1 - x2) * sin_g + (y1 - y2) * cos_g - ste;
    let mut q_rate = vr + (vx1 - vx2) * sin_g + (vy1 - vy2) * cos_g - ste_rate;
    if p.dte_rate == DteRate::WithGammaRate && dynamic {
        let turn = gamma_rate((x2 - x1, y2 - y1), (vx2 - vx1, vy2 - vy1), p);
        q_rate += ((x1 - x2) * cos_g - (y1 - y2) * sin_g) * turn;
    }

    // Eq. 23.
    let contact = dead_zone(q, b1);
    let apart = contact.eq(T::ZERO);
    let damping = if p.damping_in_contact_only {
        T::select(apart, T::ZERO, p.c1_n_per_um_tau * q_rate)
    } else {
        p.c1_n_per_um_tau * q_rate
    };
    let mesh_force = ex.stiffness * contact + damping;

    // Eq. 24: with `friction.gate = "contact"` only while the teeth touch.
    let friction = match (p.variant.friction_enabled(), p.friction_gate) {
        (false, _) => FrictionForces::zero(),
        (true, FrictionGate::Literal) => {
            tooth_friction(ex, mesh_force, geometry.line_of_action_um, p)
        }
        (true, FrictionGate::Contact) if T::all(apart) => FrictionForces::zero(),
        (true, FrictionGate::Contact) => {
            let f = tooth_friction(ex, mesh_force, geometry.line_of_action_um, p);
            FrictionForces {
                force_n: T::select(apart, T::ZERO, f.force_n),
                moment_1_n: T::select(apart, T::ZERO, f.moment_1_n),
                moment_2_n: T::select(apart, T::ZERO, f.moment_2_n),
            }
        }
    };
    let ff = friction.force_n;

    let bearing = |delta: T, rate: T| -> T {
        -p.kh_n_per_um * bearing_clearance(delta, p.clearance_half_um)
            - p.ch_n_per_um_tau
                * bearing_damping_gate(
                    delta,
                    rate,
                    p.clearance_half_um,
                    p.bearing_gate,
                    p.bearing_velocity_gate,
                )
    };

    // Eq. 27 (corrected) and Eq. 29, as accelerations in µm per mesh period².
    let ax1 = p.acc_x1 * (-mesh_force * sin_g + ff * cos_g + bearing(x1, vx1));
    let ay1 = p.acc_x1 * (-mesh_force * cos_g - ff * sin_g + bearing(y1, vy1));
    let ax2 = p.acc_x2 * (mesh_force * sin_g - ff * cos_g + bearing(x2, vx2));
    let ay2 = p.acc_x2 * (mesh_force * cos_g + ff * sin_g + bearing(y2, vy2));
    let au1 = p.acc_u1 * (p.static_force_n - mesh_force - friction.moment_1_n);
    let au2 = p.acc_u2 * (-p.static_force_n + mesh_force + friction.moment_2_n);
    let ar = au1 - au2;
    let am = p.acc_mean * (friction.moment_2_n - friction.moment_1_n);

    let derivative =
        State::<T>::from_column_slice(&[vx1, vy1, vx2, vy2, vr, vm, ax1, ay1, ax2, ay2, ar, am]);
    let snapshot = MeshSnapshot {
        geometry,
        dte_um: q,
        dte_rate: q_rate,
        backlash_half_um: b1,
        mesh_force_n: mesh_force,
        friction,
    };
    (derivative, snapshot)
}

/// ds/dτ only (the RK4 stages).
/// Mirror: `rhs` in shaders/model.wgsl.
#[inline(always)]
pub fn rhs<T: Value>(state: &State<T>, ex: &Excitation<T>, p: &Params<T>) -> State<T> {
    evaluate(state, ex, p).0
}
