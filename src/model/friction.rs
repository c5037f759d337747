//! Tooth friction (Eqs. 24–26): friction arms, the smoothed direction coefficient,
//! the friction coefficient (constant, or the EHL regression of Xu, Kahraman et
//! al., J. Mech. Des. 129 (2007) 58–69, standing in for the paper's unidentified
//! "Ref. [22]"), and the friction force and moments summed over the pairs in contact.

use serde::{Deserialize, Serialize};

use super::params::FrictionConfig;
use super::{Excitation, Params, Value};

/// The friction coefficient μ_i of Eq. 24.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrictionLaw {
    /// Coulomb: μ constant (`friction.coefficient`).
    Constant,
    /// Xu et al. (2007) EHL regression in Hertz pressure, slide-to-roll ratio,
    /// entraining speed, viscosity, effective radius and roughness, capped at
    /// `friction.max_coefficient`.
    Xu2007,
}

impl FrictionLaw {
    /// The GPU kernel's code for the law (`LAW_*` in the generated WGSL header,
    /// `MemberParams.friction_law`).
    pub fn code(self) -> u32 {
        match self {
            FrictionLaw::Constant => 0,
            FrictionLaw::Xu2007 => 1,
        }
    }
}

/// How F_p is shared between the ε' pairs of Eq. 24.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadSharing {
    /// Each pair in contact carries F_p / n (the total normal load is F_p).
    Equal,
    /// Each pair carries the full F_p, as Eq. 24 is printed.
    Full,
}

impl LoadSharing {
    /// The GPU kernel's code for the sharing (`SHARING_*` in the generated WGSL
    /// header, `MemberParams.load_sharing`).
    pub fn code(self) -> u32 {
        match self {
            LoadSharing::Equal => 0,
            LoadSharing::Full => 1,
        }
    }
}

/// When the tooth friction of Eq. 24 acts (`friction.gate`; docs/MODEL.md,
/// "Readings").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrictionGate {
    /// Eq. 24 as printed: λ μ F_p on every pair the geometry puts in contact,
    /// also while the teeth are apart (|q| ≤ b1), where F_p = c1 q' (the
    /// default).
    Literal,
    /// Only while the teeth touch (|q| > b1, either flank).
    Contact,
}

impl FrictionGate {
    pub fn code(self) -> u32 {
        match self {
            FrictionGate::Literal => 0,
            FrictionGate::Contact => 1,
        }
    }
}

/// Xu et al. (2007) coefficients b1..b9 (their Table 3).
pub const XU_B: [f64; 9] = [
    -8.916465, 1.03303, 1.036077, -0.354068, 2.812084, -0.100601, 0.752755, -0.390958, 0.620305,
];

/// Constants of the Xu law folded for the right-hand side.
#[derive(Clone, Copy, Debug)]
pub struct XuCoefficients<T> {
    /// e^(b1 + b9 e^S) ν0^b7.
    pub prefactor: T,
    /// log10 ν0 (ν0 in mPa s).
    pub log10_viscosity: T,
    pub b2: T,
    pub b3: T,
    pub b4: T,
    pub b5: T,
    pub b6: T,
    pub b8: T,
    /// E* / (π b) in Pa per m of face width: P_h² = (F / b) E* / (π R).
    pub hertz_factor: T,
}

impl<T: Value> XuCoefficients<T> {
    pub fn new(friction: &FrictionConfig, composite_roughness_um: f64, face_width_mm: f64) -> Self {
        let e_gpa = friction.youngs_modulus_gpa;
        let nu = friction.poisson_ratio;
        // Two equal steel bodies: 1/E* = 2 (1 − ν²)/E.
        let e_star_pa = e_gpa * 1.0e9 / (2.0 * (1.0 - nu * nu));
        let face_width_m = face_width_mm * 1.0e-3;
        let b = XU_B;
        XuCoefficients {
            prefactor: T::c(
                (b[0] + b[8] * composite_roughness_um.exp()).exp()
                    * friction.viscosity_mpa_s.powf(b[6]),
            ),
            log10_viscosity: T::c(friction.viscosity_mpa_s.log10()),
            b2: T::c(b[1]),
            b3: T::c(b[2]),
            b4: T::c(b[3]),
            b5: T::c(b[4]),
            b6: T::c(b[5]),
            b8: T::c(b[7]),
            hertz_factor: T::c(e_star_pa / (std::f64::consts::PI * face_width_m)),
        }
    }
}

impl<T: Copy> XuCoefficients<T> {
    /// Every coefficient through `f`, in the order of the fields
    /// (`Params::map`).
    pub fn map<U>(&self, f: &mut impl FnMut(T) -> U) -> XuCoefficients<U> {
        XuCoefficients {
            prefactor: f(self.prefactor),
            log10_viscosity: f(self.log10_viscosity),
            b2: f(self.b2),
            b3: f(self.b3),
            b4: f(self.b4),
            b5: f(self.b5),
            b6: f(self.b6),
            b8: f(self.b8),
            hertz_factor: f(self.hertz_factor),
        }
    }
}

/// Eqs. 25–26 for pair j (j = 0 entered contact at τ_c = 0, j = 1 one base pitch
/// earlier): friction arms S1, S2 in µm, with r_b1 ω1 t = p_b (τ_c + j).
/// `line_of_action_um` is √(a² − (r_b1 + r_b2)²) at the current centre distance.
/// Mirror: `friction_arms` in shaders/model.wgsl.
#[inline(always)]
pub fn friction_arms<T: Value>(tau_c: T, pair: u32, line_of_action_um: T, p: &Params<T>) -> (T, T) {
    let roll = p.base_pitch_um * (tau_c + T::c(pair as f64));
    (
        line_of_action_um - p.approach_2_um + roll,
        p.approach_2_um - roll,
    )
}

/// Direction coefficient λ_i: the sign of the nominal sliding velocity
/// ω1 S1 − ω2 S2, smoothed as tanh(v / (σ r_b1 ω1)) so RK4 does not chatter at
/// the pitch point (v / (r_b1 ω1) = S1/r_b1 − S2/r_b2 since ω2/ω1 = r_b1/r_b2).
/// Mirror: `direction_coefficient` in shaders/model.wgsl.
#[inline(always)]
pub fn direction_coefficient<T: Value>(s1_um: T, s2_um: T, p: &Params<T>) -> T {
    ((s1_um / p.rb1_um - s2_um / p.rb2_um) / p.sign_smoothing).tanh()
}

/// μ_i for a pair with arms S1, S2 (µm) carrying `load_n` (N); zero where
/// the law is undefined (no entraining speed, an arm or the Hertz pressure
/// not positive, no sliding).
/// Mirror: `friction_coefficient` in shaders/model.wgsl.
#[inline(always)]
pub fn friction_coefficient<T: Value>(s1_um: T, s2_um: T, load_n: T, p: &Params<T>) -> T {
    match p.friction_law {
        FrictionLaw::Constant => p.friction_coefficient,
        FrictionLaw::Xu2007 => {
            let xu = &p.xu;
            let zero = T::ZERO;
            let rolling_1 = p.omega_1_m_per_um * s1_um;
            let rolling_2 = p.omega_2_m_per_um * s2_um;
            let entraining = T::c(0.5) * (rolling_1 + rolling_2);
            let slide_roll = ((rolling_1 - rolling_2) / entraining).abs();
            let radius_m = s1_um * s2_um / (s1_um + s2_um) * T::c(1.0e-6);
            // P_h² = (F/b) E*/(π R) in Pa²; the law is a power law times e^f, so its
            // five powers are summed as logarithms under one exponential.
            let hertz_squared = load_n.abs() / radius_m * xu.hertz_factor;
            let outside = entraining.le(zero)
                | s1_um.le(zero)
                | s2_um.le(zero)
                | hertz_squared.le(zero)
                | slide_roll.le(zero);
            if T::all(outside) {
                return zero;
            }
            let hertz_gpa = hertz_squared.sqrt() * T::c(1.0e-9);
            let x = slide_roll * hertz_gpa * xu.log10_viscosity;
            let exponent = xu.b4 * x
                + xu.b5 * (-x).exp()
                + xu.b2 * hertz_gpa.ln()
                + xu.b3 * slide_roll.ln()
                + xu.b6 * entraining.ln()
                + xu.b8 * radius_m.ln();
            let mu = (xu.prefactor * exponent.exp()).min(p.friction_max_coefficient);
            T::select(outside, zero, mu)
        }
    }
}

/// Friction force and moments of Eqs. 24 and 29.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionForces<T> {
    /// F_f = Σ λ_i μ_i F_i, N (Eq. 24).
    pub force_n: T,
    /// Σ λ_i μ_i F_i S1_i / r_b1, N: the friction torque on gear 1 over r_b1.
    pub moment_1_n: T,
    /// Σ λ_i μ_i F_i S2_i / r_b2, N.
    pub moment_2_n: T,
}

impl<T: Value> FrictionForces<T> {
    #[inline(always)]
    pub fn zero() -> Self {
        FrictionForces {
            force_n: T::ZERO,
            moment_1_n: T::ZERO,
            moment_2_n: T::ZERO,
        }
    }
}

/// Eq. 24 summed over the pairs in contact at the excitation's phase τ_c
/// (`ex.pairs` of them), with arms from Eqs. 25–26. A pair that no lane has
/// in contact is skipped; pair 0 is always in contact.
/// Mirror: `tooth_friction` in shaders/model.wgsl.
#[inline(always)]
pub fn tooth_friction<T: Value>(
    ex: &Excitation<T>,
    mesh_force_n: T,
    line_of_action_um: T,
    p: &Params<T>,
) -> FrictionForces<T> {
    let load = match p.load_sharing {
        LoadSharing::Equal => mesh_force_n / ex.pairs,
        LoadSharing::Full => mesh_force_n,
    };
    let mut forces = FrictionForces::zero();
    for pair in 0..p.max_pairs.max(1) {
        let in_contact = T::c(pair as f64).lt(ex.pairs);
        if pair > 0 && !T::any(in_contact) {
            continue;
        }
        forces = pair_friction(
            forces,
            in_contact,
            ex.tau_c,
            pair,
            load,
            line_of_action_um,
            p,
        );
    }
    forces
}

/// Adds pair `pair`'s friction force λ μ F and its moments to `forces`
/// where it is `in_contact`.
/// Mirror: `pair_friction` in shaders/model.wgsl.
#[inline(always)]
pub fn pair_friction<T: Value>(
    forces: FrictionForces<T>,
    in_contact: T::Mask,
    tau_c: T,
    pair: u32,
    load: T,
    line_of_action_um: T,
    p: &Params<T>,
) -> FrictionForces<T> {
    let (s1, s2) = friction_arms(tau_c, pair, line_of_action_um, p);
    let force = direction_coefficient(s1, s2, p) * friction_coefficient(s1, s2, load, p) * load;
    let counted = |v: T| T::select(in_contact, v, T::ZERO);
    FrictionForces {
        force_n: forces.force_n + counted(force),
        moment_1_n: forces.moment_1_n + counted(force * s1 / p.rb1_um),
        moment_2_n: forces.moment_2_n + counted(force * s2 / p.rb2_um),
    }
}
