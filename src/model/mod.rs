//! The gear-pair model of the paper, Eqs. (1)–(31): the only place the equations
//! live. Lengths are in µm, time in mesh periods (τ = t / T, Eq. 31), forces in N;
//! see `docs/MODEL.md` for the full table.
//!
//! The state (12 first-order variables) is
//! ```text
//! s = [x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m']
//! ```
//! with bearing displacements x_i, y_i in µm (gear 1 at the origin, gear 2 at
//! +a_s on the x axis), u_i = r_bi (θ_i − Ω_i t) the rotation deviation from the
//! nominal rotation as base-circle arc length in µm, r = u1 − u2, m the
//! inertia-weighted mean of u1 and u2 (see [`rhs`]), and ' = d/dτ.
//! α and β (Eqs. 8, 18) are algebraic functions of the state.

pub mod backlash;
pub mod derived;
pub mod error;
pub mod friction;
pub mod geometry;
pub mod params;
pub mod rhs;
pub mod stiffness;

pub use error::{shortened, InvalidParameter, ModelError, Requirement, MAX_ECHOED_CHARS};
pub use params::{Config, Params, Variant};
pub use rhs::{evaluate, excitation, rhs, Excitation, MeshSnapshot, MeshState, State, STATE_DIM};

use nalgebra::RealField;

/// Floating-point type the reference is generic over (f32 mirrors the GPU, f64 is
/// the reference).
pub trait Real: RealField + Copy + std::fmt::Debug + Send + Sync + 'static {
    /// Converts an f64 constant; rounding to nearest for f32.
    fn c(value: f64) -> Self;
    /// Widens to f64 for output.
    fn to_f64(self) -> f64;
    /// Machine epsilon of the type.
    fn epsilon() -> f64;
}

impl Real for f64 {
    fn c(value: f64) -> Self {
        value
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn epsilon() -> f64 {
        f64::EPSILON
    }
}

impl Real for f32 {
    fn c(value: f64) -> Self {
        value as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn epsilon() -> f64 {
        f32::EPSILON as f64
    }
}
