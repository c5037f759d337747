//! The derived constants of one trajectory in the units of the right-hand
//! side (lengths µm, time in mesh periods, forces N), built once from a
//! validated [`Config`]: the geometry, the stiffness wave, the WM series
//! with its Ra correction, the friction law.

use super::backlash::{wm_correction, wm_term_count, BearingDampingGate, WmArgument};
use super::friction::{FrictionGate, FrictionLaw, LoadSharing, XuCoefficients};
use super::geometry::{CentreFrame, DteRate, GearGeometry};
use super::params::{mesh_period_s, Config, Variant, UM_PER_M};
use super::stiffness::StiffnessWave;
use super::{Real, Value};

/// Derived constants in the units of the right-hand side: lengths µm, time in mesh
/// periods, forces N. Built once per trajectory from a validated [`Config`].
#[derive(Clone, Debug)]
pub struct Params<T> {
    pub variant: Variant,
    pub steps_per_cycle: u32,
    /// Mesh period T (Eq. 16), s. Kept in f64: it scales outputs only.
    pub period_s: f64,
    /// Gear 1 angular speed ω1, rad/s (f64, for outputs).
    pub omega_1: f64,

    // Geometry, µm and rad (Eqs. 6–8, 10–12, 18).
    pub rb1_um: T,
    pub rb2_um: T,
    pub centre_distance_um: T,
    /// r_b1 + r_b2 = a cos α for every a.
    pub base_sum_um: T,
    /// a_s sin α0: line-of-action length between the base-circle tangency points.
    pub line_of_action_um: T,
    pub alpha0: T,
    pub sin_alpha0: T,
    pub cos_alpha0: T,
    pub tan_alpha0: T,
    /// √(r_a2² − r_b2²): roll from the tangency point of gear 2 to where contact starts.
    pub approach_2_um: T,
    pub base_pitch_um: T,
    pub contact_ratio: T,
    /// Pairs that can be in contact at once, ε' = ⌈ε⌉.
    pub max_pairs: u32,

    // Mesh (Eqs. 14, 15, 17, 23).
    pub stiffness_wave: StiffnessWave,
    pub stiffness_amplitude: T,
    /// k_m in N/µm.
    pub km_n_per_um: T,
    /// c1 in N per (µm per mesh period).
    pub c1_n_per_um_tau: T,
    pub damping_in_contact_only: bool,
    pub ste_amplitude_um: T,
    pub backlash_half_um: T,
    /// Eq. 23's DTE rate: with or without γ'.
    pub dte_rate: DteRate,
    /// Eq. 7's frame.
    pub centre_frame: CentreFrame,

    // Bearings (Eqs. 21, 22).
    pub kh_n_per_um: T,
    pub ch_n_per_um_tau: T,
    pub clearance_half_um: T,
    pub bearing_gate: BearingDampingGate,
    /// The velocity reading's threshold: b (m) read as m/s, in µm per mesh
    /// period (b_um × T_s).
    pub bearing_velocity_gate: T,

    // Loads (Eq. 29): static mesh force F_s = T_M / r_b1 in N.
    pub static_force_n: T,

    // Acceleration per newton, µm per mesh period² (Eqs. 27, 29).
    pub acc_x1: T,
    pub acc_x2: T,
    pub acc_u1: T,
    pub acc_u2: T,
    /// Acceleration of the mean rotation m per newton of moment imbalance.
    pub acc_mean: T,
    /// u1 = m + w1 r, u2 = m − w2 r: w1 = M2/(M1+M2), w2 = M1/(M1+M2) (f64, outputs).
    pub rotation_weights: [f64; 2],

    // Surfaces (Eqs. 2–5): per-term wavenumbers and corrected weights.
    pub wm_argument: WmArgument,
    /// Phase advance of term i per mesh period, rad (roll: λ^i 2π/ε, time: λ^i T).
    pub wm_wavenumber: Vec<T>,
    /// Same in f64, for the exact per-cycle phase reduction of the time argument.
    pub wm_wavenumber_f64: Vec<f64>,
    /// φ1 λ^{(D1−2) i}, µm.
    pub wm_weight_1: Vec<T>,
    /// φ2 λ^{(D2−2) i}, µm.
    pub wm_weight_2: Vec<T>,
    /// Correction factors φ1, φ2 of Eq. 4 (f64, for reporting).
    pub wm_phi: [f64; 2],

    // Friction (Eqs. 24–26).
    pub friction_law: FrictionLaw,
    pub friction_coefficient: T,
    pub friction_max_coefficient: T,
    pub load_sharing: LoadSharing,
    pub friction_gate: FrictionGate,
    pub sign_smoothing: T,
    pub xu: XuCoefficients<T>,
    /// ω1 r_b1 and ω2 r_b2 in m/s per µm of arm: ω_i in rad/s × 1e-6.
    pub omega_1_m_per_um: T,
    pub omega_2_m_per_um: T,

    /// `[start]`: offsets of the start from the static equilibrium in the
    /// state's order, µm and µm per mesh period (f64: added once, at t = 0).
    pub start_offset: [f64; super::rhs::STATE_DIM],
}

/// The WM series of Eqs. 2–5 for `config`: the phase advance of each term
/// per mesh period (rad; roll: λ^i 2π/ε, time: λ^i T) and the Ra
/// correction factors φ1, φ2 of Eq. 4.
fn wm_series(config: &Config, geometry: &GearGeometry, period_s: f64) -> (Vec<f64>, [f64; 2]) {
    let surface = &config.surface;
    let n_terms = wm_term_count(surface, geometry, config.run.steps_per_cycle, period_s);
    let wavenumbers = (0..n_terms)
        .map(|i| {
            let scale = surface.wm_lambda.powi(i as i32);
            match surface.wm_argument {
                WmArgument::Roll => scale * std::f64::consts::TAU / geometry.contact_ratio,
                WmArgument::Time => scale * period_s,
            }
        })
        .collect();
    let phi = [
        (surface.ra_1_um, surface.dim_1),
        (surface.ra_2_um, surface.dim_2),
    ]
    .map(|(ra_um, dim)| {
        wm_correction(
            ra_um,
            dim,
            surface.wm_lambda,
            n_terms,
            surface.wm_ra_samples,
            surface.wm_scaling,
        )
    });
    (wavenumbers, phi)
}

impl<T: Real> Params<T> {
    /// Derives every constant; `config` must have passed [`Config::validate`].
    pub fn new(config: &Config) -> Params<T> {
        let geometry = GearGeometry::new(&config.gear);
        let run = &config.run;
        let omega_1 = run.speed_rpm * std::f64::consts::TAU / 60.0;
        let omega_2 = omega_1 * config.gear.teeth_1 as f64 / config.gear.teeth_2 as f64;
        let period_s = mesh_period_s(config);
        let um = 1.0 / UM_PER_M;
        let c1 = super::stiffness::mesh_damping(
            config.mesh.damping_ratio,
            config.mesh.stiffness_mean_n_per_m,
            config.gear.inertia_1_kg_m2,
            config.gear.inertia_2_kg_m2,
            geometry.rb1_m,
            geometry.rb2_m,
        );
        let per_tau = um / period_s;
        let t2_per_um = period_s * period_s * UM_PER_M;

        // M_i = J_i / r_bi², kg: the torsional inertia seen along the line of action.
        let reduced_1 = config.gear.inertia_1_kg_m2 / (geometry.rb1_m * geometry.rb1_m);
        let reduced_2 = config.gear.inertia_2_kg_m2 / (geometry.rb2_m * geometry.rb2_m);

        let surface = &config.surface;
        let (wavenumbers, phi) = wm_series(config, &geometry, period_s);
        let n_terms = wavenumbers.len();
        let weights = |phi: f64, dim: f64| -> Vec<T> {
            (0..n_terms)
                .map(|i| T::c(phi * surface.wm_lambda.powf((dim - 2.0) * i as f64)))
                .collect()
        };

        let friction = &config.friction;
        let composite_roughness_um = 0.5 * (surface.ra_1_um + surface.ra_2_um);
        let xu = XuCoefficients::new(friction, composite_roughness_um, config.gear.face_width_mm);

        Params {
            variant: run.model,
            steps_per_cycle: run.steps_per_cycle,
            period_s,
            omega_1,
            rb1_um: T::c(geometry.rb1_m * UM_PER_M),
            rb2_um: T::c(geometry.rb2_m * UM_PER_M),
            centre_distance_um: T::c(geometry.centre_distance_m * UM_PER_M),
            base_sum_um: T::c((geometry.rb1_m + geometry.rb2_m) * UM_PER_M),
            line_of_action_um: T::c(geometry.centre_distance_m * geometry.alpha0.sin() * UM_PER_M),
            alpha0: T::c(geometry.alpha0),
            sin_alpha0: T::c(geometry.alpha0.sin()),
            cos_alpha0: T::c(geometry.alpha0.cos()),
            tan_alpha0: T::c(geometry.alpha0.tan()),
            approach_2_um: T::c(geometry.addendum_roll_2_m * UM_PER_M),
            base_pitch_um: T::c(geometry.base_pitch_m * UM_PER_M),
            contact_ratio: T::c(geometry.contact_ratio),
            max_pairs: geometry.contact_ratio.ceil() as u32,
            stiffness_wave: config.mesh.stiffness_wave,
            stiffness_amplitude: T::c(config.mesh.stiffness_amplitude),
            km_n_per_um: T::c(config.mesh.stiffness_mean_n_per_m * um),
            c1_n_per_um_tau: T::c(c1 * per_tau),
            damping_in_contact_only: config.mesh.damping_in_contact_only,
            ste_amplitude_um: T::c(config.mesh.ste_amplitude_um),
            backlash_half_um: T::c(config.mesh.backlash_half_um),
            dte_rate: config.mesh.dte_rate,
            centre_frame: config.gear.centre_distance_frame,
            kh_n_per_um: T::c(config.bearing.stiffness_n_per_m * um),
            ch_n_per_um_tau: T::c(config.bearing.damping_n_s_per_m * per_tau),
            clearance_half_um: T::c(config.bearing.clearance_half_um),
            bearing_gate: config.bearing.damping_gate,
            bearing_velocity_gate: T::c(config.bearing.clearance_half_um * period_s),
            static_force_n: T::c(config.load.input_torque_n_m / geometry.rb1_m),
            acc_x1: T::c(t2_per_um / config.gear.mass_1_kg),
            acc_x2: T::c(t2_per_um / config.gear.mass_2_kg),
            acc_u1: T::c(t2_per_um * geometry.rb1_m * geometry.rb1_m / config.gear.inertia_1_kg_m2),
            acc_u2: T::c(t2_per_um * geometry.rb2_m * geometry.rb2_m / config.gear.inertia_2_kg_m2),
            acc_mean: T::c(t2_per_um / (reduced_1 + reduced_2)),
            rotation_weights: [
                reduced_2 / (reduced_1 + reduced_2),
                reduced_1 / (reduced_1 + reduced_2),
            ],
            wm_argument: surface.wm_argument,
            wm_wavenumber: wavenumbers.iter().map(|&k| T::c(k)).collect(),
            wm_wavenumber_f64: wavenumbers,
            wm_weight_1: weights(phi[0], surface.dim_1),
            wm_weight_2: weights(phi[1], surface.dim_2),
            wm_phi: phi,
            friction_law: friction.law,
            friction_coefficient: T::c(friction.coefficient),
            friction_max_coefficient: T::c(friction.max_coefficient),
            load_sharing: friction.load_sharing,
            friction_gate: friction.gate,
            sign_smoothing: T::c(friction.sign_smoothing),
            xu,
            omega_1_m_per_um: T::c(omega_1 * um),
            omega_2_m_per_um: T::c(omega_2 * um),
            start_offset: config.start.offsets(),
        }
    }

    /// Length unit to velocity: µm per mesh period → m/s.
    pub fn velocity_to_m_per_s(&self) -> f64 {
        1.0 / (UM_PER_M * self.period_s)
    }
}

impl<T: Value> Params<T> {
    /// Integration step in mesh periods.
    #[inline(always)]
    pub fn step(&self) -> T {
        T::c(1.0 / self.steps_per_cycle as f64)
    }
}

impl<T: Copy> Params<T> {
    /// The same constants with every number of the right-hand side passed
    /// through `f`, in one fixed order (the WM series last, term by term); the
    /// discrete settings and the f64 fields kept. How the CPU's lanes pack
    /// the members of a group (`backend::lanes`): the one list of the fields
    /// beside [`Params::new`], which fails to compile when a field is added
    /// and not mapped.
    pub fn map<U>(&self, f: &mut impl FnMut(T) -> U) -> Params<U> {
        fn series<T: Copy, U>(values: &[T], f: &mut impl FnMut(T) -> U) -> Vec<U> {
            values.iter().map(|&v| f(v)).collect()
        }
        Params {
            variant: self.variant,
            steps_per_cycle: self.steps_per_cycle,
            period_s: self.period_s,
            omega_1: self.omega_1,
            rb1_um: f(self.rb1_um),
            rb2_um: f(self.rb2_um),
            centre_distance_um: f(self.centre_distance_um),
            base_sum_um: f(self.base_sum_um),
            line_of_action_um: f(self.line_of_action_um),
            alpha0: f(self.alpha0),
            sin_alpha0: f(self.sin_alpha0),
            cos_alpha0: f(self.cos_alpha0),
            tan_alpha0: f(self.tan_alpha0),
            approach_2_um: f(self.approach_2_um),
            base_pitch_um: f(self.base_pitch_um),
            contact_ratio: f(self.contact_ratio),
            max_pairs: self.max_pairs,
            stiffness_wave: self.stiffness_wave,
            stiffness_amplitude: f(self.stiffness_amplitude),
            km_n_per_um: f(self.km_n_per_um),
            c1_n_per_um_tau: f(self.c1_n_per_um_tau),
            damping_in_contact_only: self.damping_in_contact_only,
            ste_amplitude_um: f(self.ste_amplitude_um),
            backlash_half_um: f(self.backlash_half_um),
            dte_rate: self.dte_rate,
            centre_frame: self.centre_frame,
            kh_n_per_um: f(self.kh_n_per_um),
            ch_n_per_um_tau: f(self.ch_n_per_um_tau),
            clearance_half_um: f(self.clearance_half_um),
            bearing_gate: self.bearing_gate,
            bearing_velocity_gate: f(self.bearing_velocity_gate),
            static_force_n: f(self.static_force_n),
            acc_x1: f(self.acc_x1),
            acc_x2: f(self.acc_x2),
            acc_u1: f(self.acc_u1),
            acc_u2: f(self.acc_u2),
            acc_mean: f(self.acc_mean),
            rotation_weights: self.rotation_weights,
            wm_argument: self.wm_argument,
            friction_law: self.friction_law,
            friction_coefficient: f(self.friction_coefficient),
            friction_max_coefficient: f(self.friction_max_coefficient),
            load_sharing: self.load_sharing,
            friction_gate: self.friction_gate,
            sign_smoothing: f(self.sign_smoothing),
            xu: self.xu.map(f),
            omega_1_m_per_um: f(self.omega_1_m_per_um),
            omega_2_m_per_um: f(self.omega_2_m_per_um),
            start_offset: self.start_offset,
            wm_wavenumber: series(&self.wm_wavenumber, f),
            wm_wavenumber_f64: self.wm_wavenumber_f64.clone(),
            wm_weight_1: series(&self.wm_weight_1, f),
            wm_weight_2: series(&self.wm_weight_2, f),
            wm_phi: self.wm_phi,
        }
    }
}
