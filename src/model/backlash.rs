//! Fractal dynamic backlash and the clearance nonlinearities: the
//! Weierstrass–Mandelbrot surface corrected to a target Ra (Eqs. 2–5), the dynamic
//! backlash (Eqs. 9–13), the backlash dead zone (Eq. 20) and the bearing clearance
//! functions (Eqs. 21–22). Heights in µm.

use serde::{Deserialize, Serialize};

use super::geometry::GearGeometry;
use super::params::SurfaceConfig;
use super::{Params, Real, Value};

/// What the WM series of Eq. 2 is a function of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WmArgument {
    /// Roll distance of the contact point along the path of contact: the lowest
    /// term's wavelength is the path of contact ε p_b, so every tooth pair repeats
    /// the profile once per mesh period.
    Roll,
    /// Physical time in seconds, as printed: sin(λ^i t).
    Time,
}

/// How the WM series of Eq. 2 is scaled to heights (Eqs. 3–4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WmScaling {
    /// Chen's correction as Eq. 4 defines it: φ = Ra / Ra(W_D), Ra(W_D) the
    /// arithmetic mean deviation of the uncorrected series over one sampling
    /// length, so the heights have the target Ra.
    MeanDeviation,
    /// Eq. 3 without Eq. 4's normalisation: φ = Ra (µm per unit of W_D), the
    /// series read as dimensionless with R_ac(D) = 1. With λ = 1.5 and D = 1.1
    /// the heights' own Ra is then Ra × Ra(W_D), 0.81 Ra at the defaults (`wm_series_ra`).
    Unnormalised,
}

/// Number of WM terms: `surface.wm_terms`, or every term whose phase advances by
/// less than π per integration step (the Nyquist limit of the step).
pub fn wm_term_count(
    surface: &SurfaceConfig,
    geometry: &GearGeometry,
    steps_per_cycle: u32,
    period_s: f64,
) -> usize {
    if surface.wm_terms > 0 {
        return surface.wm_terms as usize;
    }
    let steps = steps_per_cycle as f64;
    // Highest admissible λ^i: roll advances λ^i 2π/(ε N) per step, time λ^i T/N.
    let limit = match surface.wm_argument {
        WmArgument::Roll => 0.5 * geometry.contact_ratio * steps,
        WmArgument::Time => std::f64::consts::PI * steps / period_s,
    };
    let mut count = 0;
    while surface.wm_lambda.powi(count as i32) < limit && count < 200 {
        count += 1;
    }
    count.max(1)
}

/// Eq. 2 over its own argument x (rad): W_D(x) = Σ_{i<n} λ^{(D−2)i} sin(λ^i x).
pub fn wm_series(x: f64, dim: f64, lambda: f64, n_terms: usize) -> f64 {
    (0..n_terms)
        .map(|i| {
            let scale = lambda.powi(i as i32);
            lambda.powf((dim - 2.0) * i as f64) * (scale * x).sin()
        })
        .sum()
}

/// Arithmetic mean deviation Ra of a sampled profile: mean |z − mean z|.
pub fn arithmetic_mean_deviation(samples: &[f64]) -> f64 {
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    samples.iter().map(|z| (z - mean).abs()).sum::<f64>() / samples.len() as f64
}

/// Ra of the uncorrected series W_D over one sampling length, the longest
/// wavelength x ∈ [0, 2π), from `samples` midpoint samples.
pub fn wm_series_ra(dim: f64, lambda: f64, n_terms: usize, samples: u32) -> f64 {
    let profile: Vec<f64> = (0..samples)
        .map(|j| {
            let x = std::f64::consts::TAU * (j as f64 + 0.5) / samples as f64;
            wm_series(x, dim, lambda, n_terms)
        })
        .collect();
    arithmetic_mean_deviation(&profile)
}

/// Eq. 4: φ = Ra / Ra(W_D), so that φ W_D has the target Ra (µm); under
/// [`WmScaling::Unnormalised`] φ = Ra. Ra(W_D) is memoised per (D, λ, n,
/// samples): a sweep asks for the same few many times.
pub fn wm_correction(
    ra_um: f64,
    dim: f64,
    lambda: f64,
    n_terms: usize,
    samples: u32,
    scaling: WmScaling,
) -> f64 {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    type Key = (u64, u64, usize, u32);
    static CACHE: OnceLock<Mutex<HashMap<Key, f64>>> = OnceLock::new();
    if ra_um == 0.0 {
        return 0.0;
    }
    if scaling == WmScaling::Unnormalised {
        return ra_um;
    }
    let key = (dim.to_bits(), lambda.to_bits(), n_terms, samples);
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    let known = cache.lock().ok().and_then(|map| map.get(&key).copied());
    let series_ra = known.unwrap_or_else(|| {
        let value = wm_series_ra(dim, lambda, n_terms, samples);
        if let Ok(mut map) = cache.lock() {
            map.insert(key, value);
        }
        value
    });
    ra_um / series_ra
}

/// Phase of each WM term at the start of mesh cycle `cycle`, reduced exactly in
/// f64: roll argument restarts every cycle (0); time argument λ^i T n mod 2π.
/// Mirror: `wm_cycle_phase` in shaders/integrate.wgsl; the f64 kernel's
/// reduction: Mirror: `cycle_phase4` in shaders/real_f64.wgsl.
pub fn wm_cycle_phase<T: Real>(cycle: u64, p: &Params<T>, phases: &mut Vec<T>) {
    phases.clear();
    match p.wm_argument {
        WmArgument::Roll => phases.resize(p.wm_wavenumber.len(), T::zero()),
        WmArgument::Time => phases.extend(
            p.wm_wavenumber_f64
                .iter()
                .map(|&k| T::c((k * cycle as f64).rem_euclid(std::f64::consts::TAU))),
        ),
    }
}

/// Eqs. 3 and 5: corrected surface heights z1 = φ1 W_D1, z2 = φ2 W_D2 (µm) at
/// phase τ_c of the cycle whose start phases are `cycle_phase`.
/// Mirror: `surface_heights` in shaders/model.wgsl.
pub fn surface_heights<T: Real>(tau_c: T, cycle_phase: &[T], p: &Params<T>) -> (T, T) {
    let mut z1 = T::zero();
    let mut z2 = T::zero();
    let terms = cycle_phase
        .iter()
        .zip(&p.wm_wavenumber)
        .zip(p.wm_weight_1.iter().zip(&p.wm_weight_2));
    for ((&start, &wavenumber), (&weight_1, &weight_2)) in terms {
        let wave = (start + wavenumber * tau_c).sin();
        z1 += weight_1 * wave;
        z2 += weight_2 * wave;
    }
    (z1, z2)
}

/// Eq. 13 halved: b1 = a cos α (inv α − inv α0) + b0 − (z1 + z2)/2, µm, kept ≥ 0.
/// (Eq. 13 is the full backlash 2 b1; the dead zone of Eq. 20 uses b1.)
/// Mirror: `dynamic_backlash` in shaders/model.wgsl.
#[inline(always)]
pub fn dynamic_backlash<T: Value>(
    backlash_geometric_um: T,
    z1_um: T,
    z2_um: T,
    p: &Params<T>,
) -> T {
    let half = backlash_geometric_um + p.backlash_half_um - T::c(0.5) * (z1_um + z2_um);
    half.max(T::ZERO)
}

/// Eq. 20: backlash dead zone g(q) for half backlash b1 (odd, continuous, zero inside).
/// Mirror: `dead_zone` in shaders/model.wgsl.
#[inline(always)]
pub fn dead_zone<T: Value>(q: T, b1: T) -> T {
    T::select(q.gt(b1), q - b1, T::select(q.lt(-b1), q + b1, T::ZERO))
}

/// Eq. 21: bearing clearance f(δ) for half clearance b (same shape as Eq. 20).
/// Mirror: `bearing_clearance` in shaders/model.wgsl.
#[inline(always)]
pub fn bearing_clearance<T: Value>(delta: T, b: T) -> T {
    dead_zone(delta, b)
}

/// How Eq. 22's f1 gates the bearing damping c_h f1 of Eq. 27
/// (`bearing.damping_gate`; docs/MODEL.md, "Readings").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BearingDampingGate {
    /// c_h δ' only while |δ| > b: the journal touches its race (the default).
    Displacement,
    /// Eq. 27 as printed, c_h f1(δ') with Eq. 22 applied to the velocity in SI
    /// units: c_h δ' while |δ' (m/s)| > b (m), i.e. almost always.
    Velocity,
    /// c_h δ' always (squeeze-film-like damping in the clearance).
    Always,
}

impl BearingDampingGate {
    /// The kernel's code (`GATE_*` in the generated WGSL header).
    pub fn code(self) -> u32 {
        match self {
            BearingDampingGate::Displacement => 0,
            BearingDampingGate::Velocity => 1,
            BearingDampingGate::Always => 2,
        }
    }
}

/// Eq. 22: f1 of the bearing damping c_h f1 (µm per mesh period). `b` is the
/// half clearance (µm); `velocity_gate` the rate that the velocity reading
/// compares |δ'| with: b (m) taken as a speed (m/s), in µm per mesh period,
/// b T with T the mesh period in s.
/// Mirror: `bearing_damping_gate` in shaders/model.wgsl.
#[inline(always)]
pub fn bearing_damping_gate<T: Value>(
    delta: T,
    delta_rate: T,
    b: T,
    gate: BearingDampingGate,
    velocity_gate: T,
) -> T {
    let on = match gate {
        BearingDampingGate::Displacement => delta.abs().gt(b),
        BearingDampingGate::Velocity => delta_rate.abs().gt(velocity_gate),
        BearingDampingGate::Always => return delta_rate,
    };
    T::select(on, delta_rate, T::ZERO)
}
