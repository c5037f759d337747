//! Time-varying mesh stiffness (Eq. 14), static transmission error (Eq. 15) and
//! mesh damping (Eq. 17). Periodic excitations take the phase inside the current
//! mesh cycle, τ_c ∈ [0, 1], never a growing time.

use serde::{Deserialize, Serialize};

use super::{Params, Real};

/// Shape of the variable stiffness part k_c(τ) of Eq. 14 (the paper only says it
/// "can be expanded in a Fourier series").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StiffnessWave {
    /// Exact piecewise single/double-contact wave from the contact ratio:
    /// k_c = 2 A (n(τ) − ε), n(τ) the number of pairs in contact; zero mean.
    Rectangular,
    /// Single harmonic k_c = A cos(2π τ) (Kahraman–Singh style).
    Harmonic,
}

impl StiffnessWave {
    /// The GPU kernel's code for the wave (`WAVE_*` in the generated WGSL
    /// header, `MemberParams.stiffness_wave`).
    pub fn code(self) -> u32 {
        match self {
            StiffnessWave::Rectangular => 0,
            StiffnessWave::Harmonic => 1,
        }
    }
}

/// Number of tooth pairs in contact at phase τ_c of the mesh cycle: pair j (j = 0
/// entered at τ_c = 0, j = 1 one base pitch earlier, …) is in contact while
/// τ_c + j < ε.
/// Mirror: `pairs_in_contact` in shaders/model.wgsl.
pub fn pairs_in_contact<T: Real>(tau_c: T, p: &Params<T>) -> u32 {
    let mut count = 0;
    for j in 0..p.max_pairs {
        if tau_c + T::c(j as f64) < p.contact_ratio {
            count += 1;
        }
    }
    count.max(1)
}

/// Eq. 14: k1(τ) = k_m (1 + k_c(τ)), N/µm, with `pairs` the pairs in
/// contact at τ_c ([`pairs_in_contact`], which the excitation has already
/// counted).
pub fn mesh_stiffness<T: Real>(tau_c: T, pairs: u32, p: &Params<T>) -> T {
    let variable = match p.stiffness_wave {
        StiffnessWave::Rectangular => {
            T::c(2.0) * p.stiffness_amplitude * (T::c(pairs as f64) - p.contact_ratio)
        }
        StiffnessWave::Harmonic => p.stiffness_amplitude * (T::two_pi() * tau_c).cos(),
    };
    p.km_n_per_um * (T::one() + variable)
}

/// Eq. 15: e(τ) = A_e sin(ω_m t) = A_e sin(2π τ_c), µm, and its rate de/dτ.
pub fn static_transmission_error<T: Real>(tau_c: T, p: &Params<T>) -> (T, T) {
    let phase = T::two_pi() * tau_c;
    let (sin, cos) = nalgebra::ComplexField::sin_cos(phase);
    (
        p.ste_amplitude_um * sin,
        p.ste_amplitude_um * T::two_pi() * cos,
    )
}

/// Eq. 17: c1 = 2 ξ2 √(k_m J1 J2 / (r_b1² J2 + r_b2² J1)), N s/m (SI in, SI out).
pub fn mesh_damping(
    damping_ratio: f64,
    stiffness_mean_n_per_m: f64,
    inertia_1_kg_m2: f64,
    inertia_2_kg_m2: f64,
    rb1_m: f64,
    rb2_m: f64,
) -> f64 {
    let equivalent = stiffness_mean_n_per_m * inertia_1_kg_m2 * inertia_2_kg_m2
        / (rb1_m * rb1_m * inertia_2_kg_m2 + rb2_m * rb2_m * inertia_1_kg_m2);
    2.0 * damping_ratio * equivalent.sqrt()
}
