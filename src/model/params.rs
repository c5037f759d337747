//! Parameters: the user-facing configuration (SI and engineering units, f64, every
//! field optional over the defaults of `docs/MODEL.md`) and its validation. The
//! derived non-dimensional constants the right-hand side uses (µm, mesh periods,
//! N) are [`Params`], in `model::derived`.

use serde::{Deserialize, Serialize};

use super::backlash::{BearingDampingGate, WmArgument, WmScaling};
pub use super::derived::Params;
use super::error::{InvalidParameter, ModelError};
use super::friction::{FrictionGate, FrictionLaw, LoadSharing};
use super::geometry::{CentreFrame, DteRate, GearGeometry};
use super::stiffness::StiffnessWave;

/// Most samples of W_D for its Ra correction (`surface.wm_ra_samples`): 128 MB.
pub const MAX_WM_RA_SAMPLES: u32 = 1 << 24;
/// Most RK4 steps per mesh period (`run.steps_per_cycle`): 512 times the
/// default, about 6 MB of stage table per member.
pub const MAX_STEPS_PER_CYCLE: u32 = 1 << 16;

/// Micrometres per metre.
pub const UM_PER_M: f64 = 1.0e6;

/// The three model variants of the paper, switches over one code path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// Fractal backlash, constant α = α0, β = 0, fixed centre distance.
    Traditional,
    /// Traditional + dynamic centre distance, time-varying α and β (Eqs. 7, 8, 13, 18).
    Compared,
    /// Compared + tooth friction (Eqs. 24–26).
    Improved,
}

impl Variant {
    /// Dynamic centre distance, pressure and position angle (compared, improved).
    pub fn dynamic_geometry_enabled(self) -> bool {
        !matches!(self, Variant::Traditional)
    }
    /// Tooth friction (improved).
    pub fn friction_enabled(self) -> bool {
        matches!(self, Variant::Improved)
    }
    /// Lower-case name as typed on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Traditional => "traditional",
            Variant::Compared => "compared",
            Variant::Improved => "improved",
        }
    }
    /// The variant of a [`Variant::name`].
    pub fn from_name(name: &str) -> Option<Variant> {
        [Variant::Traditional, Variant::Compared, Variant::Improved]
            .into_iter()
            .find(|v| v.name() == name)
    }
}

/// Table 1 of the paper plus the geometry it leaves out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GearConfig {
    pub teeth_1: u32,
    pub teeth_2: u32,
    pub module_mm: f64,
    pub pressure_angle_deg: f64,
    /// Addendum = coefficient × module (standard: 1).
    pub addendum_coefficient: f64,
    pub mass_1_kg: f64,
    pub mass_2_kg: f64,
    pub inertia_1_kg_m2: f64,
    pub inertia_2_kg_m2: f64,
    /// Face width, used only by the EHL friction law (Hertz pressure).
    pub face_width_mm: f64,
    /// Eq. 7's frame (docs/MODEL.md, "Readings"): "single" or "printed".
    pub centre_distance_frame: CentreFrame,
}

impl Default for GearConfig {
    fn default() -> Self {
        GearConfig {
            teeth_1: 40,
            teeth_2: 40,
            module_mm: 3.0,
            pressure_angle_deg: 20.0,
            addendum_coefficient: 1.0,
            mass_1_kg: 1.0,
            mass_2_kg: 1.0,
            inertia_1_kg_m2: 0.1,
            inertia_2_kg_m2: 0.1,
            face_width_mm: 30.0,
            centre_distance_frame: CentreFrame::Single,
        }
    }
}

/// Mesh stiffness, damping, static transmission error and backlash (Eqs. 13–17, 20).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshConfig {
    /// k_m, mean mesh stiffness (Table 1).
    pub stiffness_mean_n_per_m: f64,
    /// Shape of k_c(τ) (Eq. 14).
    pub stiffness_wave: StiffnessWave,
    /// Half peak-to-peak of k_c (relative to k_m).
    pub stiffness_amplitude: f64,
    /// ξ2, mesh damping ratio (Eq. 17).
    pub damping_ratio: f64,
    /// Mesh damping only while the teeth touch (|q| > b1); the paper applies c1 q' always.
    pub damping_in_contact_only: bool,
    /// A_e, static transmission error amplitude (Eq. 15).
    pub ste_amplitude_um: f64,
    /// b0, half of the initial gear backlash (the paper's 50 µm backlash is 2 b0).
    pub backlash_half_um: f64,
    /// The DTE rate of Eq. 23's damping: "without_gamma_rate" or
    /// "with_gamma_rate" (docs/MODEL.md, "Readings").
    pub dte_rate: DteRate,
}

impl Default for MeshConfig {
    fn default() -> Self {
        MeshConfig {
            stiffness_mean_n_per_m: 3.0e8,
            stiffness_wave: StiffnessWave::Rectangular,
            stiffness_amplitude: 0.275,
            damping_ratio: 0.1,
            damping_in_contact_only: false,
            ste_amplitude_um: 20.0,
            backlash_half_um: 25.0,
            dte_rate: DteRate::WithoutGammaRate,
        }
    }
}

/// Bearing supports (Eqs. 21, 22, 27).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BearingConfig {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
    /// b, half of the bearing clearance (the paper's 20 µm clearance is 2 b).
    pub clearance_half_um: f64,
    /// Eq. 22's gate of the bearing damping: "displacement", "velocity" or
    /// "always" (docs/MODEL.md, "Readings").
    pub damping_gate: BearingDampingGate,
}

impl Default for BearingConfig {
    fn default() -> Self {
        BearingConfig {
            stiffness_n_per_m: 1.0e8,
            damping_n_s_per_m: 512.64,
            clearance_half_um: 10.0,
            damping_gate: BearingDampingGate::Displacement,
        }
    }
}

/// Torques (Eq. 29). The load torque is T_L = −T_M r_b2 / r_b1 (balances T_M).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadConfig {
    pub input_torque_n_m: f64,
}

impl Default for LoadConfig {
    fn default() -> Self {
        LoadConfig {
            input_torque_n_m: 30.0,
        }
    }
}

/// Weierstrass–Mandelbrot tooth surfaces (Eqs. 2–5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceConfig {
    pub ra_1_um: f64,
    pub ra_2_um: f64,
    /// Fractal dimensions D1, D2 in (1, 2).
    pub dim_1: f64,
    pub dim_2: f64,
    /// λ, the WM scale coefficient.
    pub wm_lambda: f64,
    /// What the WM series is a function of.
    pub wm_argument: WmArgument,
    /// How the series is scaled to heights (Eqs. 3–4).
    pub wm_scaling: WmScaling,
    /// Number of WM terms; 0 = every term below the Nyquist limit of the step.
    pub wm_terms: u32,
    /// Samples used to evaluate Ra(W_D) over one sampling length (Eq. 4).
    pub wm_ra_samples: u32,
}

impl Default for SurfaceConfig {
    fn default() -> Self {
        SurfaceConfig {
            ra_1_um: 0.8,
            ra_2_um: 0.8,
            dim_1: 1.1,
            dim_2: 1.1,
            wm_lambda: 1.5,
            wm_argument: WmArgument::Roll,
            wm_scaling: WmScaling::MeanDeviation,
            wm_terms: 0,
            wm_ra_samples: 65_536,
        }
    }
}

/// Tooth friction (Eqs. 24–26), improved model only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionConfig {
    pub law: FrictionLaw,
    /// μ for the constant (Coulomb) law.
    pub coefficient: f64,
    /// Lubricant dynamic viscosity at inlet temperature (Xu law), mPa s.
    pub viscosity_mpa_s: f64,
    pub youngs_modulus_gpa: f64,
    pub poisson_ratio: f64,
    pub load_sharing: LoadSharing,
    /// Width of the smoothed sign of the sliding velocity, as a fraction of the
    /// base-circle speed r_b1 ω1.
    pub sign_smoothing: f64,
    /// Ceiling on the Xu law's μ: its regression, extrapolated beyond the
    /// roughness of its data, returns unphysical values (μ ≈ 10⁴ at S = 3.2 µm).
    pub max_coefficient: f64,
    /// When Eq. 24 acts: "literal" (also while the teeth are apart) or
    /// "contact" (docs/MODEL.md, "Readings").
    pub gate: FrictionGate,
}

impl Default for FrictionConfig {
    fn default() -> Self {
        FrictionConfig {
            law: FrictionLaw::Xu2007,
            coefficient: 0.05,
            viscosity_mpa_s: 10.0,
            youngs_modulus_gpa: 206.0,
            poisson_ratio: 0.3,
            load_sharing: LoadSharing::Equal,
            sign_smoothing: 0.01,
            max_coefficient: 0.15,
            gate: FrictionGate::Literal,
        }
    }
}

/// Integration and recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    pub model: Variant,
    /// Input (gear 1) speed.
    pub speed_rpm: f64,
    pub steps_per_cycle: u32,
    pub transient_cycles: u32,
    pub recorded_cycles: u32,
    /// Two Poincaré points are the same when they differ by less than this
    /// fraction of the recorded range of q and of q'.
    pub poincare_tolerance: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            model: Variant::Improved,
            speed_rpm: 8000.0,
            steps_per_cycle: 128,
            transient_cycles: 2000,
            recorded_cycles: 300,
            poincare_tolerance: 1.0e-3,
        }
    }
}

/// Largest start offset of a bearing displacement in `[start]`, µm: ten
/// default bearing half-clearances, a tenth of the divergence bound.
pub const MAX_START_OFFSET_UM: f64 = 100.0;
/// Largest start offset of a bearing velocity in `[start]`, µm per mesh
/// period: an oscillation of MAX_START_OFFSET_UM at the mesh frequency.
pub const MAX_START_RATE: f64 = std::f64::consts::TAU * MAX_START_OFFSET_UM;

/// Where a run starts, relative to the static equilibrium (docs/MODEL.md,
/// "Off the symmetric subspace"): offsets of the bearing displacements (µm)
/// and of their rates (µm per mesh period) at t = 0. Not in the paper. The
/// two gears and bearings of Table 1 are identical, so x2 = −x1, y2 = −y1 is
/// an invariant subspace: a start with x1 + x2 = y1 + y2 = 0 never leaves it,
/// and any other start can.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartConfig {
    pub x1_um: f64,
    pub y1_um: f64,
    pub x2_um: f64,
    pub y2_um: f64,
    /// µm per mesh period.
    pub x1_rate: f64,
    pub y1_rate: f64,
    pub x2_rate: f64,
    pub y2_rate: f64,
}

/// The default start asymmetry: gear 1's centre moved by 1 nm in x and in y
/// (docs/MODEL.md, "Off the symmetric subspace": chosen on the evidence
/// there; `configs/symmetric.toml` restores the symmetric start).
pub const DEFAULT_START_ASYMMETRY_UM: f64 = 1.0e-3;

impl Default for StartConfig {
    fn default() -> Self {
        StartConfig {
            x1_um: DEFAULT_START_ASYMMETRY_UM,
            y1_um: DEFAULT_START_ASYMMETRY_UM,
            x2_um: 0.0,
            y2_um: 0.0,
            x1_rate: 0.0,
            y1_rate: 0.0,
            x2_rate: 0.0,
            y2_rate: 0.0,
        }
    }
}

impl StartConfig {
    /// The offsets in the state's order (`model::rhs`: [x1, y1, x2, y2, r, m,
    /// x1', y1', x2', y2', r', m']).
    pub fn offsets(&self) -> [f64; super::rhs::STATE_DIM] {
        let mut d = [0.0; super::rhs::STATE_DIM];
        d[..4].copy_from_slice(&[self.x1_um, self.y1_um, self.x2_um, self.y2_um]);
        d[6..10].copy_from_slice(&[self.x1_rate, self.y1_rate, self.x2_rate, self.y2_rate]);
        d
    }

    /// (name, value, whether a displacement) of every key.
    pub fn named(&self) -> [(&'static str, f64, bool); 8] {
        [
            ("start.x1_um", self.x1_um, true),
            ("start.y1_um", self.y1_um, true),
            ("start.x2_um", self.x2_um, true),
            ("start.y2_um", self.y2_um, true),
            ("start.x1_rate", self.x1_rate, false),
            ("start.y1_rate", self.y1_rate, false),
            ("start.x2_rate", self.x2_rate, false),
            ("start.y2_rate", self.y2_rate, false),
        ]
    }
}

/// The direction the Lyapunov shadow starts in (docs/MODEL.md, "Largest
/// Lyapunov exponent"). Not in the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadowDirection {
    /// r moved by d0: a shadow of a symmetric reference stays on the
    /// symmetric subspace, and the exponent is the subspace's.
    Symmetric,
    /// Half of d0² along r and half along the common mode (x1, y1, x2, y2
    /// each moved by d0 / (2√2)): the exponent of the gear pair, which an
    /// instability only an asymmetric perturbation excites raises.
    Full,
}

impl ShadowDirection {
    /// (Δr, Δx1 = Δy1 = Δx2 = Δy2) of a shadow start at scaled distance
    /// `d0`, µm.
    pub fn offsets(self, d0: f64) -> (f64, f64) {
        match self {
            ShadowDirection::Symmetric => (d0, 0.0),
            ShadowDirection::Full => (
                d0 * std::f64::consts::FRAC_1_SQRT_2,
                d0 * 0.5 * std::f64::consts::FRAC_1_SQRT_2,
            ),
        }
    }
}

/// The analyses of a run or a sweep member (docs/MODEL.md,
/// "Analyses"): none of these is in the paper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnalysisConfig {
    /// Largest n of a period-n response (distinct Poincaré points, within
    /// `run.poincare_tolerance`); more points are quasi-periodic or chaotic.
    pub period_limit: u32,
    /// Lyapunov shadow: separation from the reference in the scaled state, µm.
    pub lyapunov_separation_um: f64,
    /// Lyapunov shadow: the direction it starts in from the reference.
    pub lyapunov_shadow: ShadowDirection,
    /// Lyapunov shadow: cycles before the recording in which the separation
    /// aligns with the most expanding direction (renormalised, not averaged).
    pub lyapunov_align_cycles: u32,
    /// The LLE's error estimate: blocks of the recorded cycles whose means'
    /// spread gives the standard error (docs/MODEL.md).
    pub lyapunov_blocks: u32,
    /// A non-periodic member with an LLE above this (per mesh period) is chaotic.
    pub chaos_lle_per_cycle: f64,
    /// A member whose common mode (max |x1 + x2|, |y1 + y2| over the record)
    /// exceeds this, µm, left the symmetric subspace: its class is reported
    /// as asymmetric (docs/MODEL.md, "Off the symmetric subspace").
    pub symmetry_tolerance_um: f64,
    /// Decimated DTE series kept for a sweep's spectra: samples per mesh period
    /// (block means of steps_per_cycle / this steps; the largest divisor of
    /// steps_per_cycle not above this is used).
    pub spectrum_samples_per_cycle: u32,
    /// Sweeps keep the spectrum up to this multiple of the mesh frequency
    /// (at most half `spectrum_samples_per_cycle`).
    pub spectrum_max_order: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            period_limit: 32,
            lyapunov_separation_um: 0.1,
            lyapunov_shadow: ShadowDirection::Full,
            lyapunov_align_cycles: 50,
            lyapunov_blocks: 10,
            chaos_lle_per_cycle: 0.01,
            symmetry_tolerance_um: 0.01,
            spectrum_samples_per_cycle: 16,
            spectrum_max_order: 4.0,
        }
    }
}

/// The whole configuration, as read from TOML (every field optional).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub gear: GearConfig,
    pub mesh: MeshConfig,
    pub bearing: BearingConfig,
    pub load: LoadConfig,
    pub surface: SurfaceConfig,
    pub friction: FrictionConfig,
    pub run: RunConfig,
    pub start: StartConfig,
    pub analysis: AnalysisConfig,
}

/// Checks `value` with `ok`; names the parameter and the allowed range otherwise.
fn check(name: &str, value: f64, ok: bool, allowed: &str) -> Result<(), InvalidParameter> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(InvalidParameter::new(name, value, allowed))
    }
}

fn positive(name: &str, value: f64) -> Result<(), InvalidParameter> {
    check(name, value, value > 0.0, "> 0 (finite)")
}

fn non_negative(name: &str, value: f64) -> Result<(), InvalidParameter> {
    check(name, value, value >= 0.0, ">= 0 (finite)")
}

fn fractal_dimension(name: &str, value: f64) -> Result<(), InvalidParameter> {
    check(name, value, value > 1.0 && value < 2.0, "1 < D < 2")
}

impl Config {
    /// Parses TOML; unknown keys are an error.
    pub fn from_toml(text: &str) -> Result<Config, toml::de::Error> {
        toml::from_str(text)
    }

    /// The full configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("invariant: the configuration is serialisable")
    }

    /// Every range the model needs, before any work starts.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.validate_gear()?;
        self.validate_mesh_bearing_load()?;
        self.validate_surface()?;
        self.validate_friction()?;
        self.validate_run()?;
        self.validate_start()?;
        self.validate_analysis()?;
        self.validate_contact_ratio()
    }

    /// The `[gear]` values.
    fn validate_gear(&self) -> Result<(), ModelError> {
        let g = &self.gear;
        for (name, teeth) in [("gear.teeth_1", g.teeth_1), ("gear.teeth_2", g.teeth_2)] {
            if teeth < 8 {
                return Err(InvalidParameter::new(name, teeth, ">= 8").into());
            }
        }
        positive("gear.module_mm", g.module_mm)?;
        check(
            "gear.pressure_angle_deg",
            g.pressure_angle_deg,
            g.pressure_angle_deg > 5.0 && g.pressure_angle_deg < 40.0,
            "5 < angle < 40",
        )?;
        positive("gear.addendum_coefficient", g.addendum_coefficient)?;
        positive("gear.mass_1_kg", g.mass_1_kg)?;
        positive("gear.mass_2_kg", g.mass_2_kg)?;
        positive("gear.inertia_1_kg_m2", g.inertia_1_kg_m2)?;
        positive("gear.inertia_2_kg_m2", g.inertia_2_kg_m2)?;
        positive("gear.face_width_mm", g.face_width_mm)?;
        Ok(())
    }

    /// The `[mesh]`, `[bearing]` and `[load]` values.
    fn validate_mesh_bearing_load(&self) -> Result<(), ModelError> {
        let m = &self.mesh;
        positive("mesh.stiffness_mean_n_per_m", m.stiffness_mean_n_per_m)?;
        check(
            "mesh.stiffness_amplitude",
            m.stiffness_amplitude,
            (0.0..1.0).contains(&m.stiffness_amplitude),
            "0 <= amplitude < 1",
        )?;
        non_negative("mesh.damping_ratio", m.damping_ratio)?;
        non_negative("mesh.ste_amplitude_um", m.ste_amplitude_um)?;
        non_negative("mesh.backlash_half_um", m.backlash_half_um)?;

        let b = &self.bearing;
        positive("bearing.stiffness_n_per_m", b.stiffness_n_per_m)?;
        non_negative("bearing.damping_n_s_per_m", b.damping_n_s_per_m)?;
        non_negative("bearing.clearance_half_um", b.clearance_half_um)?;

        non_negative("load.input_torque_n_m", self.load.input_torque_n_m)?;
        Ok(())
    }

    /// The `[surface]` values.
    fn validate_surface(&self) -> Result<(), ModelError> {
        let s = &self.surface;
        non_negative("surface.ra_1_um (--ra)", s.ra_1_um)?;
        non_negative("surface.ra_2_um (--ra)", s.ra_2_um)?;
        fractal_dimension("surface.dim_1 (--dim)", s.dim_1)?;
        fractal_dimension("surface.dim_2 (--dim)", s.dim_2)?;
        check(
            "surface.wm_lambda",
            s.wm_lambda,
            s.wm_lambda > 1.0 && s.wm_lambda <= 10.0,
            "1 < lambda <= 10",
        )?;
        if s.wm_terms > 200 {
            return Err(
                InvalidParameter::new("surface.wm_terms", s.wm_terms, "0 (auto) to 200").into(),
            );
        }
        if s.wm_ra_samples < 1024 {
            return Err(
                InvalidParameter::new("surface.wm_ra_samples", s.wm_ra_samples, ">= 1024").into(),
            );
        }
        // The samples are held in memory (8 bytes each): 4294967295 asked
        // for 34 GB and aborted.
        if s.wm_ra_samples > MAX_WM_RA_SAMPLES {
            return Err(InvalidParameter::new(
                "surface.wm_ra_samples",
                s.wm_ra_samples,
                format!("at most {MAX_WM_RA_SAMPLES}"),
            )
            .into());
        }
        Ok(())
    }

    /// The `[friction]` values.
    fn validate_friction(&self) -> Result<(), ModelError> {
        let f = &self.friction;
        check(
            "friction.coefficient",
            f.coefficient,
            (0.0..=1.0).contains(&f.coefficient),
            "0 <= mu <= 1",
        )?;
        positive("friction.viscosity_mpa_s", f.viscosity_mpa_s)?;
        positive("friction.youngs_modulus_gpa", f.youngs_modulus_gpa)?;
        check(
            "friction.poisson_ratio",
            f.poisson_ratio,
            (0.0..0.5).contains(&f.poisson_ratio),
            "0 <= nu < 0.5",
        )?;
        positive("friction.sign_smoothing", f.sign_smoothing)?;
        check(
            "friction.max_coefficient",
            f.max_coefficient,
            f.max_coefficient > 0.0 && f.max_coefficient <= 1.0,
            "0 < mu_max <= 1",
        )?;
        Ok(())
    }

    /// The `[run]` values.
    fn validate_run(&self) -> Result<(), ModelError> {
        let r = &self.run;
        positive("run.speed_rpm (--speed)", r.speed_rpm)?;
        if r.steps_per_cycle < 4 {
            return Err(InvalidParameter::new(
                "run.steps_per_cycle (--steps-per-cycle)",
                r.steps_per_cycle,
                ">= 4",
            )
            .into());
        }
        // The per-step stage tables are held per member (about 96 bytes a
        // step): 1000000000 asked for 96 GB and aborted.
        if r.steps_per_cycle > MAX_STEPS_PER_CYCLE {
            return Err(InvalidParameter::new(
                "run.steps_per_cycle (--steps-per-cycle)",
                r.steps_per_cycle,
                format!("at most {MAX_STEPS_PER_CYCLE}"),
            )
            .into());
        }
        if r.recorded_cycles < 1 {
            return Err(InvalidParameter::new(
                "run.recorded_cycles (--cycles)",
                r.recorded_cycles,
                ">= 1",
            )
            .into());
        }
        check(
            "run.poincare_tolerance",
            r.poincare_tolerance,
            r.poincare_tolerance > 0.0 && r.poincare_tolerance < 1.0,
            "0 < tolerance < 1",
        )?;
        Ok(())
    }

    /// The `[start]` values.
    fn validate_start(&self) -> Result<(), ModelError> {
        for (name, value, displacement) in self.start.named() {
            let (bound, unit) = if displacement {
                (MAX_START_OFFSET_UM, "um")
            } else {
                (MAX_START_RATE, "um per mesh period")
            };
            check(
                name,
                value,
                value.abs() <= bound,
                &format!("-{bound:.1} to {bound:.1} {unit}"),
            )?;
        }
        Ok(())
    }

    /// The `[analysis]` values.
    fn validate_analysis(&self) -> Result<(), ModelError> {
        let a = &self.analysis;
        if a.period_limit < 1 || a.period_limit > 1000 {
            return Err(InvalidParameter::new(
                "analysis.period_limit",
                a.period_limit,
                "1 to 1000",
            )
            .into());
        }
        check(
            "analysis.lyapunov_separation_um",
            a.lyapunov_separation_um,
            a.lyapunov_separation_um > 0.0 && a.lyapunov_separation_um <= 1.0,
            "0 < d0 <= 1 um",
        )?;
        if a.lyapunov_blocks < 2 || a.lyapunov_blocks > 1000 {
            return Err(InvalidParameter::new(
                "analysis.lyapunov_blocks",
                a.lyapunov_blocks,
                "2 to 1000",
            )
            .into());
        }
        check(
            "analysis.chaos_lle_per_cycle",
            a.chaos_lle_per_cycle,
            a.chaos_lle_per_cycle >= 0.0,
            ">= 0 (finite)",
        )?;
        check(
            "analysis.symmetry_tolerance_um",
            a.symmetry_tolerance_um,
            a.symmetry_tolerance_um > 0.0,
            "> 0 um (finite)",
        )?;
        let samples = a.spectrum_samples_per_cycle;
        if samples < 2 {
            return Err(InvalidParameter::new(
                "analysis.spectrum_samples_per_cycle",
                samples,
                ">= 2",
            )
            .into());
        }
        check(
            "analysis.spectrum_max_order",
            a.spectrum_max_order,
            a.spectrum_max_order > 0.0 && a.spectrum_max_order <= samples as f64 / 2.0,
            &format!(
                "0 < order <= analysis.spectrum_samples_per_cycle / 2 = {}",
                samples / 2
            ),
        )?;
        Ok(())
    }

    /// The contact ratio the gear geometry implies.
    fn validate_contact_ratio(&self) -> Result<(), ModelError> {
        let g = &self.gear;
        let geometry = GearGeometry::new(g);
        let ratio = geometry.contact_ratio;
        check(
            "contact ratio (from gear geometry)",
            ratio,
            ratio > 1.0 && ratio < 2.0,
            "1 < eps < 2 (single/double tooth contact)",
        )?;
        Ok(())
    }
}

/// Mesh period T = 2π/(z1 Ω1) (Eq. 16), s.
pub fn mesh_period_s(config: &Config) -> f64 {
    60.0 / (config.run.speed_rpm * config.gear.teeth_1 as f64)
}
