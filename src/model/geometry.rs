//! Gear geometry: radii, centre distance (Eq. 6), contact ratio, and the dynamic
//! centre distance, pressure angle and position angle (Eqs. 7, 8, 18, 28) with the
//! geometric part of the dynamic backlash (Eq. 13).
//!
//! Frame: gear 1 centre at the origin, gear 2 centre at (+a_s, 0); the line of
//! action points along (sin γ, cos γ), γ = α − β (Eq. 28), the angle it makes
//! with the y axis. With this one frame Eq. 7 reads
//! ```text
//! a = √((a_s + x2 − x1)² + (y2 − y1)²)         (Eq. 7, sign fixed to match Eq. 18)
//! β = atan2(y2 − y1, a_s + x2 − x1)             (Eq. 18)
//! ```

use serde::{Deserialize, Serialize};

use super::params::GearConfig;
use super::Value;

/// Static geometry in SI units (f64), derived from Table 1.
#[derive(Clone, Debug, PartialEq)]
pub struct GearGeometry {
    pub rb1_m: f64,
    pub rb2_m: f64,
    pub ra1_m: f64,
    pub ra2_m: f64,
    /// a_s, m (Eq. 6).
    pub centre_distance_m: f64,
    /// Standard pressure angle α0, rad.
    pub alpha0: f64,
    /// Base pitch p_b = π m cos α0, m.
    pub base_pitch_m: f64,
    /// √(r_a1² − r_b1²), m.
    pub addendum_roll_1_m: f64,
    /// √(r_a2² − r_b2²), m.
    pub addendum_roll_2_m: f64,
    /// ε = (√(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a_s sin α0) / p_b.
    pub contact_ratio: f64,
}

impl GearGeometry {
    pub fn new(gear: &GearConfig) -> GearGeometry {
        let module_m = gear.module_mm * 1.0e-3;
        let alpha0 = gear.pressure_angle_deg.to_radians();
        let r1 = 0.5 * module_m * gear.teeth_1 as f64;
        let r2 = 0.5 * module_m * gear.teeth_2 as f64;
        let rb1 = r1 * alpha0.cos();
        let rb2 = r2 * alpha0.cos();
        let ra1 = r1 + gear.addendum_coefficient * module_m;
        let ra2 = r2 + gear.addendum_coefficient * module_m;
        // Eq. 6: a_s = (M1 Z1 + M2 Z2) / 2.
        let centre_distance_m = r1 + r2;
        let base_pitch_m = std::f64::consts::PI * module_m * alpha0.cos();
        let addendum_roll_1_m = (ra1 * ra1 - rb1 * rb1).sqrt();
        let addendum_roll_2_m = (ra2 * ra2 - rb2 * rb2).sqrt();
        let contact_ratio = (addendum_roll_1_m + addendum_roll_2_m
            - centre_distance_m * alpha0.sin())
            / base_pitch_m;
        GearGeometry {
            rb1_m: rb1,
            rb2_m: rb2,
            ra1_m: ra1,
            ra2_m: ra2,
            centre_distance_m,
            alpha0,
            base_pitch_m,
            addendum_roll_1_m,
            addendum_roll_2_m,
            contact_ratio,
        }
    }
}

/// Dynamic geometry of the mesh at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshGeometry<T> {
    /// Actual centre distance a, µm (Eq. 7).
    pub centre_distance_um: T,
    /// Dynamic pressure angle α, rad (Eq. 8).
    pub alpha: T,
    /// Position angle β, rad (Eq. 18).
    pub beta: T,
    /// γ = α − β, rad (Eq. 28), with its sine and cosine.
    pub gamma: T,
    pub sin_gamma: T,
    pub cos_gamma: T,
    /// Line-of-action length between the tangency points, √(a² − (r_b1 + r_b2)²), µm.
    pub line_of_action_um: T,
    /// Half of the geometric backlash term of Eq. 13, a cos α (inv α − inv α0), µm.
    pub backlash_geometric_um: T,
}

/// Traditional model: a = a_s, α = α0, β = 0, no geometric backlash change.
/// Mirror: `nominal_geometry` in shaders/model.wgsl.
#[inline(always)]
pub fn nominal_geometry<T: Value>(p: &super::Params<T>) -> MeshGeometry<T> {
    MeshGeometry {
        centre_distance_um: p.centre_distance_um,
        alpha: p.alpha0,
        beta: T::ZERO,
        gamma: p.alpha0,
        sin_gamma: p.sin_alpha0,
        cos_gamma: p.cos_alpha0,
        line_of_action_um: p.line_of_action_um,
        backlash_geometric_um: T::ZERO,
    }
}

/// Below this |x| the small-angle series are exact to f64 rounding (the first
/// omitted term, x¹³/13, is below 1e-17 relative). Inside the divergence bound
/// on the displacements (integrate::POSITION_BOUND_UM) the mesh angles stay
/// below 0.05, so the GPU kernel uses the series alone; the reference keeps
/// the library call beyond it.
pub const SERIES_LIMIT: f64 = 0.07;

/// atan x as its series to x¹¹ for |x| < SERIES_LIMIT, else atan x. The mesh
/// angles are ~1e-4 rad: this keeps atan2 out of the inner loop on both
/// backends. Where lanes differ, both are computed and selected.
/// Mirror: `small_atan` in shaders/model.wgsl (the series only).
#[inline(always)]
pub fn small_atan<T: Value>(x: T) -> T {
    let inside = x.abs().lt(T::c(SERIES_LIMIT));
    let x2 = x * x;
    let inner = T::c(1.0 / 9.0) - x2 * T::c(1.0 / 11.0);
    let inner = T::c(1.0 / 7.0) - x2 * inner;
    let inner = T::c(0.2) - x2 * inner;
    let inner = T::c(1.0 / 3.0) - x2 * inner;
    let series = x * (T::ONE - x2 * inner);
    if T::all(inside) {
        series
    } else {
        T::select(inside, series, x.atan())
    }
}

/// (sin x, cos x) as their series to x¹¹ and x¹⁰ for |x| < SERIES_LIMIT, else
/// the library calls. Mirror: `small_sin_cos` in shaders/model.wgsl.
#[inline(always)]
pub fn small_sin_cos<T: Value>(x: T) -> (T, T) {
    let inside = x.abs().lt(T::c(SERIES_LIMIT));
    let x2 = x * x;
    let one = T::ONE;
    let sin = x
        * (one
            - x2 / T::c(6.0)
                * (one
                    - x2 / T::c(20.0)
                        * (one
                            - x2 / T::c(42.0)
                                * (one - x2 / T::c(72.0) * (one - x2 / T::c(110.0))))));
    let cos = one
        - x2 / T::c(2.0)
            * (one
                - x2 / T::c(12.0)
                    * (one - x2 / T::c(30.0) * (one - x2 / T::c(56.0) * (one - x2 / T::c(90.0)))));
    if T::all(inside) {
        (sin, cos)
    } else {
        let (lib_sin, lib_cos) = x.sin_cos();
        (
            T::select(inside, sin, lib_sin),
            T::select(inside, cos, lib_cos),
        )
    }
}

/// Eqs. 7, 8, 13 (geometric part), 18, 28 from the centre offsets
/// dx = x2 − x1, dy = y2 − y1 (µm), Eq. 7 in the frame `p.centre_frame`
/// (below, dx and dy of Eq. 7 are the frame's offsets [`centre_offsets`]).
/// Written without cancellation for f32:
/// ```text
/// a² − a_s²   = 2 a_s dx + dx² + dy²
/// S           = √(a² − C²),  C = r_b1 + r_b2,  S0 = a_s sin α0
/// ΔS          = (a² − a_s²) / (S + S0)                 = S − S0
/// α − α0      = atan(ΔS / (C + S tan α0))               (Eq. 8, tan α = S / C)
/// β           = atan(dy / (a_s + dx))                   (Eq. 18)
/// a cos α (inv α − inv α0) = C (tan α − tan α0 − (α − α0)) = ΔS − C (α − α0)
/// sin γ, cos γ from sin α0, cos α0 and the small angle α − α0 − β
/// ```
/// Mirror: `mesh_geometry` in shaders/model.wgsl.
#[inline(always)]
pub fn mesh_geometry<T: Value>(dx_um: T, dy_um: T, p: &super::Params<T>) -> MeshGeometry<T> {
    let two = T::c(2.0);
    let a_s = p.centre_distance_um;
    let c = p.base_sum_um;
    let s0 = p.line_of_action_um;
    // Eq. 7 in the chosen frame; β (Eq. 18) always from dx, dy.
    let (ax, ay) = centre_offsets(dx_um, dy_um, p.centre_frame);
    let excess = two * a_s * ax + ax * ax + ay * ay;
    let a = (a_s * a_s + excess).sqrt();
    let s = (s0 * s0 + excess).sqrt();
    let delta_s = excess / (s + s0);
    let delta_alpha = small_atan(delta_s / (c + s * p.tan_alpha0));
    let beta = small_atan(dy_um / (a_s + dx_um));
    let (sin_e, cos_e) = small_sin_cos(delta_alpha - beta);
    let alpha = p.alpha0 + delta_alpha;
    MeshGeometry {
        centre_distance_um: a,
        alpha,
        beta,
        gamma: alpha - beta,
        sin_gamma: p.sin_alpha0 * cos_e + p.cos_alpha0 * sin_e,
        cos_gamma: p.cos_alpha0 * cos_e - p.sin_alpha0 * sin_e,
        line_of_action_um: s,
        backlash_geometric_um: delta_s - c * delta_alpha,
    }
}

/// The frame of Eq. 7's centre distance (`gear.centre_distance_frame`;
/// docs/MODEL.md, "Readings").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CentreFrame {
    /// One frame for a, α, β and the forces: a from a_s + x2 − x1, y2 − y1,
    /// as Eq. 18 writes β (the default).
    Single,
    /// Eq. 7 as printed, a = √((a_s + x1 − x2)² + (y1 − y2)²), with Eq. 18's
    /// β: the two equations' opposite signs kept.
    Printed,
}

impl CentreFrame {
    pub fn code(self) -> u32 {
        match self {
            CentreFrame::Single => 0,
            CentreFrame::Printed => 1,
        }
    }
}

/// Which rate of the DTE enters the mesh damping of Eq. 23
/// (`mesh.dte_rate`; docs/MODEL.md, "Readings").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DteRate {
    /// dq/dτ with the line of action held still: γ' left out (the default).
    WithoutGammaRate,
    /// The whole dq/dτ of Eq. 19, with ((x1 − x2) cos γ − (y1 − y2) sin γ) γ'.
    WithGammaRate,
}

impl DteRate {
    pub fn code(self) -> u32 {
        match self {
            DteRate::WithoutGammaRate => 0,
            DteRate::WithGammaRate => 1,
        }
    }
}

/// The offsets from which Eq. 7 (a, α, the geometric backlash) is formed
/// under `frame`, given dx = x2 − x1, dy = y2 − y1.
/// Mirror: `centre_offsets` in shaders/model.wgsl.
#[inline(always)]
pub fn centre_offsets<T: Value>(dx_um: T, dy_um: T, frame: CentreFrame) -> (T, T) {
    match frame {
        CentreFrame::Single => (dx_um, dy_um),
        CentreFrame::Printed => (-dx_um, -dy_um),
    }
}

/// dγ/dτ (rad per mesh period) of the dynamic geometry at the offsets
/// dx = x2 − x1, dy = y2 − y1 moving at (dx', dy') µm per mesh period:
/// ```text
/// S² = S0² + 2 a_s ax + ax² + ay²,  (ax, ay) the Eq. 7 offsets of the frame
/// α' = C S' / (C² + S²),  S' = ((a_s + ax) ax' + ay ay') / S     (tan α = S / C)
/// β' = ((a_s + dx) dy' − dy dx') / ((a_s + dx)² + dy²)            (Eq. 18)
/// γ' = α' − β'                                                    (Eq. 28)
/// ```
/// Mirror: `gamma_rate` in shaders/model.wgsl.
#[inline(always)]
pub fn gamma_rate<T: Value>(
    (dx_um, dy_um): (T, T),
    (dx_rate, dy_rate): (T, T),
    p: &super::Params<T>,
) -> T {
    let a_s = p.centre_distance_um;
    let c = p.base_sum_um;
    let (ax, ay) = centre_offsets(dx_um, dy_um, p.centre_frame);
    let (ax_rate, ay_rate) = centre_offsets(dx_rate, dy_rate, p.centre_frame);
    let excess = T::c(2.0) * a_s * ax + ax * ax + ay * ay;
    let s = (p.line_of_action_um * p.line_of_action_um + excess).sqrt();
    let s_rate = ((a_s + ax) * ax_rate + ay * ay_rate) / s;
    let alpha_rate = c * s_rate / (c * c + s * s);
    let bx = a_s + dx_um;
    let beta_rate = (bx * dy_rate - dy_um * dx_rate) / (bx * bx + dy_um * dy_um);
    alpha_rate - beta_rate
}

/// Involute function inv(α) = tan α − α (Eq. 12); used by tests and docs.
pub fn involute(alpha: f64) -> f64 {
    alpha.tan() - alpha
}
