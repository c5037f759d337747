//! Host mirrors of the WGSL buffer structs: one `#[repr(C)]` Pod struct per GPU
//! buffer element, each with a compile-time size assertion and a table of its
//! field offsets that the tests compare with naga's layout of the WGSL struct.

use bytemuck::{Pod, Zeroable};

use crate::model::friction::{FrictionLaw, LoadSharing};
use crate::model::stiffness::StiffnessWave;
use crate::model::{Params, STATE_DIM};

/// WM terms the shader holds per member, four to a vec4 group.
pub const MAX_WM_TERMS: usize = 48;
pub const WM_GROUPS: usize = MAX_WM_TERMS / 4;

macro_rules! gpu_struct {
    ($(#[$meta:meta])* $name:ident { $($field:ident : $ty:ty),* $(,)? }) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
        pub struct $name {
            $(pub $field: $ty,)*
        }
        impl $name {
            /// (field name, byte offset), in declaration order.
            pub const FIELDS: &'static [(&'static str, usize)] =
                &[$((stringify!($field), std::mem::offset_of!($name, $field))),*];
        }
    };
}

gpu_struct! {
    /// `MemberParams` in shaders/model.wgsl: the derived constants of one member.
    MemberParamsGpu {
        dynamic_geometry: u32,
        friction_enabled: u32,
        steps_per_cycle: u32,
        max_pairs: u32,
        stiffness_wave: u32,
        damping_in_contact_only: u32,
        friction_law: u32,
        load_sharing: u32,
        wm_groups: u32,
        rb1_um: f32,
        rb2_um: f32,
        centre_distance_um: f32,
        base_sum_um: f32,
        line_of_action_um: f32,
        alpha0: f32,
        sin_alpha0: f32,
        cos_alpha0: f32,
        tan_alpha0: f32,
        approach_2_um: f32,
        base_pitch_um: f32,
        contact_ratio: f32,
        stiffness_amplitude: f32,
        km_n_per_um: f32,
        c1_n_per_um_tau: f32,
        ste_amplitude_um: f32,
        backlash_half_um: f32,
        kh_n_per_um: f32,
        ch_n_per_um_tau: f32,
        clearance_half_um: f32,
        static_force_n: f32,
        acc_x1: f32,
        acc_x2: f32,
        acc_u1: f32,
        acc_u2: f32,
        acc_mean: f32,
        friction_coefficient: f32,
        friction_max_coefficient: f32,
        sign_smoothing: f32,
        xu_prefactor: f32,
        xu_log10_viscosity: f32,
        xu_b2: f32,
        xu_b3: f32,
        xu_b4: f32,
        xu_b5: f32,
        xu_b6: f32,
        xu_b8: f32,
        xu_hertz_factor: f32,
        omega_1_m_per_um: f32,
        omega_2_m_per_um: f32,
        stage_table: u32,
        wm_in_kernel: u32,
        pad_0: u32,
        wm_cycle_advance: [u32; MAX_WM_TERMS],
        wm_wavenumber: [f32; MAX_WM_TERMS],
        wm_weight_1: [f32; MAX_WM_TERMS],
        wm_weight_2: [f32; MAX_WM_TERMS],
    }
}

gpu_struct! {
    /// `MemberState` in shaders/sweep.wgsl: state and accumulators of one member.
    MemberStateGpu {
        s: [f32; STATE_DIM],
        counts: [u32; 3],
        max_force_n: f32,
        dte_min_um: f32,
        dte_max_um: f32,
        rate_min: f32,
        rate_max: f32,
        alpha_min_rad: f32,
        alpha_max_rad: f32,
        poincare_seen: u32,
        diverged: u32,
        diverged_cycle: u32,
        cycles_done: u32,
        lyapunov_sum: f32,
        lyapunov_cycles: u32,
        lyapunov_failed: u32,
        block_sum: f32,
        pad_0: u32,
        pad_1: u32,
        shadow: [f32; STATE_DIM],
    }
}

gpu_struct! {
    /// `DispatchInfo` in shaders/sweep.wgsl (a uniform: 16-byte multiple).
    /// lyapunov_from: first cycle of the shadow (u32::MAX: none);
    /// lyapunov_separation: d0 (µm, scaled state); series_decimation: steps
    /// per series sample (0: no series); series_len: samples per member.
    DispatchInfoGpu {
        first_cycle: u32,
        cycles: u32,
        transient: u32,
        member_count: u32,
        poincare_k: u32,
        lyapunov_from: u32,
        lyapunov_separation: f32,
        series_decimation: u32,
        series_len: u32,
        pad_0: u32,
        pad_1: u32,
        pad_2: u32,
    }
}

const _: () = assert!(std::mem::size_of::<MemberParamsGpu>() == (52 + 4 * MAX_WM_TERMS) * 4);
const _: () = assert!(std::mem::size_of::<MemberStateGpu>() == 44 * 4);
const _: () = assert!(std::mem::size_of::<DispatchInfoGpu>() == 48);

/// Codes shared with the shader header.
pub fn wave_code(wave: StiffnessWave) -> u32 {
    match wave {
        StiffnessWave::Rectangular => 0,
        StiffnessWave::Harmonic => 1,
    }
}

pub fn law_code(law: FrictionLaw) -> u32 {
    match law {
        FrictionLaw::Constant => 0,
        FrictionLaw::Xu2007 => 1,
    }
}

pub fn sharing_code(sharing: LoadSharing) -> u32 {
    match sharing {
        LoadSharing::Equal => 0,
        LoadSharing::Full => 1,
    }
}

/// Too many WM terms for the shader's fixed arrays.
#[derive(Debug, thiserror::Error)]
#[error("the GPU kernel holds at most {MAX_WM_TERMS} WM terms; this member needs {0} (lower surface.wm_terms or use --backend cpu)")]
pub struct TooManyWmTerms(pub usize);

/// Phase advance per mesh cycle of each WM term as a 32-bit fraction of a turn:
/// round(2³² frac(k / 2π)) for the time argument, 0 for the roll argument.
pub fn cycle_advance_fraction(wavenumber_per_cycle: f64) -> u32 {
    let turns = (wavenumber_per_cycle / std::f64::consts::TAU).rem_euclid(1.0);
    ((turns * 4_294_967_296.0).round() as u64 % 4_294_967_296) as u32
}

impl MemberParamsGpu {
    pub fn new(p: &Params<f32>) -> Result<MemberParamsGpu, TooManyWmTerms> {
        let terms = p.wm_wavenumber.len();
        if terms > MAX_WM_TERMS {
            return Err(TooManyWmTerms(terms));
        }
        let mut out = MemberParamsGpu::zeroed();
        out.dynamic_geometry = p.variant.dynamic_geometry_enabled() as u32;
        out.friction_enabled = p.variant.friction_enabled() as u32;
        out.steps_per_cycle = p.steps_per_cycle;
        out.max_pairs = p.max_pairs;
        out.stiffness_wave = wave_code(p.stiffness_wave);
        out.damping_in_contact_only = p.damping_in_contact_only as u32;
        out.friction_law = law_code(p.friction_law);
        out.load_sharing = sharing_code(p.load_sharing);
        // The roll argument's heights come from the stage table: no WM sums here.
        let time_argument = p.wm_argument == crate::model::backlash::WmArgument::Time;
        out.wm_groups = if time_argument {
            terms.div_ceil(4) as u32
        } else {
            0
        };
        out.rb1_um = p.rb1_um;
        out.rb2_um = p.rb2_um;
        out.centre_distance_um = p.centre_distance_um;
        out.base_sum_um = p.base_sum_um;
        out.line_of_action_um = p.line_of_action_um;
        out.alpha0 = p.alpha0;
        out.sin_alpha0 = p.sin_alpha0;
        out.cos_alpha0 = p.cos_alpha0;
        out.tan_alpha0 = p.tan_alpha0;
        out.approach_2_um = p.approach_2_um;
        out.base_pitch_um = p.base_pitch_um;
        out.contact_ratio = p.contact_ratio;
        out.stiffness_amplitude = p.stiffness_amplitude;
        out.km_n_per_um = p.km_n_per_um;
        out.c1_n_per_um_tau = p.c1_n_per_um_tau;
        out.ste_amplitude_um = p.ste_amplitude_um;
        out.backlash_half_um = p.backlash_half_um;
        out.kh_n_per_um = p.kh_n_per_um;
        out.ch_n_per_um_tau = p.ch_n_per_um_tau;
        out.clearance_half_um = p.clearance_half_um;
        out.static_force_n = p.static_force_n;
        out.acc_x1 = p.acc_x1;
        out.acc_x2 = p.acc_x2;
        out.acc_u1 = p.acc_u1;
        out.acc_u2 = p.acc_u2;
        out.acc_mean = p.acc_mean;
        out.friction_coefficient = p.friction_coefficient;
        out.friction_max_coefficient = p.friction_max_coefficient;
        out.sign_smoothing = p.sign_smoothing;
        out.xu_prefactor = p.xu.prefactor;
        out.xu_log10_viscosity = p.xu.log10_viscosity;
        out.xu_b2 = p.xu.b2;
        out.xu_b3 = p.xu.b3;
        out.xu_b4 = p.xu.b4;
        out.xu_b5 = p.xu.b5;
        out.xu_b6 = p.xu.b6;
        out.xu_b8 = p.xu.b8;
        out.xu_hertz_factor = p.xu.hertz_factor;
        out.omega_1_m_per_um = p.omega_1_m_per_um;
        out.omega_2_m_per_um = p.omega_2_m_per_um;
        out.wm_in_kernel = time_argument as u32;
        for i in 0..terms {
            out.wm_cycle_advance[i] = if time_argument {
                cycle_advance_fraction(p.wm_wavenumber_f64[i])
            } else {
                0
            };
            out.wm_wavenumber[i] = p.wm_wavenumber[i];
            out.wm_weight_1[i] = p.wm_weight_1[i];
            out.wm_weight_2[i] = p.wm_weight_2[i];
        }
        Ok(out)
    }
}

/// `StageEntry` in shaders/model.wgsl, one per stage phase.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct StageEntryGpu {
    /// z1, z2 (µm), e (µm), de/dτ (µm per mesh period).
    pub heights_ste: [f32; 4],
    /// k1 (N/µm), then padding.
    pub stiffness: [f32; 4],
}

/// A member's stage table: `model::excitation` in f64 at τ = j/(2N), j = 0..=2N
/// (the stage phases of every step; the last is the cycle's end). For the roll
/// argument the WM heights repeat every cycle; for the time argument they are
/// zero here and the kernel sums them itself.
pub fn stage_table(config: &crate::model::Config) -> Vec<StageEntryGpu> {
    let p = Params::<f64>::new(config);
    let phases = vec![0.0; p.wm_wavenumber.len()];
    let time_argument = p.wm_argument == crate::model::backlash::WmArgument::Time;
    let n = 2 * p.steps_per_cycle;
    (0..=n)
        .map(|j| {
            let ex = crate::model::excitation(j as f64 / n as f64, &phases, &p);
            let (z1, z2) = if time_argument {
                (0.0, 0.0)
            } else {
                ex.heights
            };
            StageEntryGpu {
                heights_ste: [z1 as f32, z2 as f32, ex.ste.0 as f32, ex.ste.1 as f32],
                stiffness: [ex.stiffness as f32, 0.0, 0.0, 0.0],
            }
        })
        .collect()
}

/// What a member's stage table depends on (bit patterns): members equal here
/// share one table.
pub fn stage_table_key(member: &MemberParamsGpu) -> Vec<u32> {
    let mut key = vec![
        member.steps_per_cycle,
        member.wm_in_kernel,
        member.stiffness_wave,
        member.stiffness_amplitude.to_bits(),
        member.km_n_per_um.to_bits(),
        member.contact_ratio.to_bits(),
        member.ste_amplitude_um.to_bits(),
    ];
    if member.wm_in_kernel == 0 {
        key.extend(
            member
                .wm_wavenumber
                .iter()
                .chain(&member.wm_weight_1)
                .chain(&member.wm_weight_2)
                .map(|v| v.to_bits()),
        );
    }
    key
}
