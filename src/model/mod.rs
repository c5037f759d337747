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

use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Sub};

use nalgebra::RealField;

/// A number the model's right-hand side computes with: one f32 (the GPU's
/// mirror), one f64 (the reference) or several f64 lanes at once
/// (`backend::lanes`). The model is written once over it: a branch on a
/// value is a [`Value::select`] between both sides (a branch on a discrete
/// reading stays an `if`), so the scalar types and the lanes run one
/// source. For a scalar the mask is a `bool` and `select` an `if`.
pub trait Value:
    Copy
    + std::fmt::Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + MulAssign
{
    /// The outcome of a comparison, one truth value per lane.
    type Mask: Copy + BitOr<Output = Self::Mask> + BitAnd<Output = Self::Mask>;
    const ZERO: Self;
    const ONE: Self;
    /// An f64 constant in every lane; rounding to nearest for f32.
    fn c(value: f64) -> Self;
    /// `yes` where `mask` holds, else `no`, lane by lane.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// Whether `mask` holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// Whether `mask` holds in any lane.
    fn any(mask: Self::Mask) -> bool;
    fn gt(self, other: Self) -> Self::Mask;
    fn lt(self, other: Self) -> Self::Mask;
    fn le(self, other: Self) -> Self::Mask;
    fn eq(self, other: Self) -> Self::Mask;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn tanh(self) -> Self;
    fn atan(self) -> Self;
    fn sin_cos(self) -> (Self, Self);
    fn min(self, other: Self) -> Self;
    fn max(self, other: Self) -> Self;
}

/// Floating-point type the reference is generic over (f32 mirrors the GPU, f64 is
/// the reference).
pub trait Real: Value<Mask = bool> + RealField {
    /// Widens to f64 for output.
    fn to_f64(self) -> f64;
    /// Machine epsilon of the type.
    fn epsilon() -> f64;
}

/// [`Value`] for a scalar float: the comparisons as `bool`, the functions
/// those of the standard library.
macro_rules! scalar_value {
    ($t:ty) => {
        impl Value for $t {
            type Mask = bool;
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline(always)]
            fn c(value: f64) -> Self {
                value as $t
            }
            #[inline(always)]
            fn select(mask: bool, yes: Self, no: Self) -> Self {
                if mask {
                    yes
                } else {
                    no
                }
            }
            #[inline(always)]
            fn all(mask: bool) -> bool {
                mask
            }
            #[inline(always)]
            fn any(mask: bool) -> bool {
                mask
            }
            #[inline(always)]
            fn gt(self, other: Self) -> bool {
                self > other
            }
            #[inline(always)]
            fn lt(self, other: Self) -> bool {
                self < other
            }
            #[inline(always)]
            fn le(self, other: Self) -> bool {
                self <= other
            }
            #[inline(always)]
            fn eq(self, other: Self) -> bool {
                self == other
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                <$t>::tanh(self)
            }
            #[inline(always)]
            fn atan(self) -> Self {
                <$t>::atan(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                <$t>::sin_cos(self)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                <$t>::min(self, other)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                <$t>::max(self, other)
            }
        }
    };
}

scalar_value!(f64);
scalar_value!(f32);

impl Real for f64 {
    fn to_f64(self) -> f64 {
        self
    }
    fn epsilon() -> f64 {
        f64::EPSILON
    }
}

impl Real for f32 {
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn epsilon() -> f64 {
        f32::EPSILON as f64
    }
}
