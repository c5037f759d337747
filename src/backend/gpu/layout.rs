//! Host mirrors of the WGSL buffer structs: one `#[repr(C)]` Pod struct per GPU
//! buffer element, each with a compile-time size assertion, a table of its field
//! offsets, and the WGSL declaration generated from the same field list. The
//! shader header (`shader::header`) holds every generated declaration, so no
//! struct is written twice; the tests compare naga's layout of the generated
//! text with the Rust offsets.

use bytemuck::{Pod, Zeroable};

use crate::model::{Params, STATE_DIM};

/// WM terms the shader holds per member, four to a vec4 group.
pub const MAX_WM_TERMS: usize = 48;
pub const WM_GROUPS: usize = MAX_WM_TERMS / 4;

/// A host type's WGSL spelling: the type a generated struct declares a field as.
pub trait WgslType {
    /// The WGSL type, e.g. `array<vec4<f32>, 12>`.
    fn wgsl() -> String;
}

impl WgslType for f32 {
    fn wgsl() -> String {
        "f32".to_string()
    }
}

impl WgslType for u32 {
    fn wgsl() -> String {
        "u32".to_string()
    }
}

impl WgslType for i32 {
    fn wgsl() -> String {
        "i32".to_string()
    }
}

impl<T: WgslType, const N: usize> WgslType for [T; N] {
    fn wgsl() -> String {
        format!("array<{}, {N}>", T::wgsl())
    }
}

/// WGSL `vec4<T>` (16 bytes, 16-byte aligned): the view a field declares with
/// `as`, over four host scalars.
#[repr(C, align(16))]
pub struct Vec4<T>(pub [T; 4]);

impl<T: WgslType> WgslType for Vec4<T> {
    fn wgsl() -> String {
        format!("vec4<{}>", T::wgsl())
    }
}

/// WGSL `State`, the header's alias `array<vec4<f32>, STATE_DIM / 4>` (three
/// vec4 rows in the Rust State's order): the view of a host `[f32; STATE_DIM]`.
#[repr(C)]
pub struct StateGpu(pub [Vec4<f32>; STATE_DIM / 4]);

const _: () = assert!(STATE_DIM.is_multiple_of(4));

impl WgslType for StateGpu {
    fn wgsl() -> String {
        "State".to_string()
    }
}

impl StateGpu {
    /// The alias declaration in the header.
    pub fn wgsl_alias() -> String {
        format!(
            "// Generated from layout::StateGpu: [x1, y1, x2, y2], [r, m, x1', y1'], [x2', y2', r', m'].\n\
             alias State = {};\n",
            <[Vec4<f32>; STATE_DIM / 4]>::wgsl()
        )
    }
}

/// A generated struct as the tests see it: WGSL name, host size (bytes), host
/// field offsets (bytes) and the WGSL declaration.
#[derive(Clone, Debug)]
pub struct GeneratedStruct {
    pub wgsl_name: &'static str,
    pub size_bytes: usize,
    pub fields: &'static [(&'static str, usize)],
    pub declaration: String,
}

/// `gpu_struct! { RustName as WgslName { field: HostType [as WgslView], … } }`:
/// the repr(C) Pod struct, its offset table and its WGSL declaration. A field's
/// WGSL type is its host type's [`WgslType`], or that of the view after `as`
/// (same size, its alignment holding at the field's offset; e.g. `[f32; 48] as
/// [Vec4<f32>; 12]`: vec4 groups in WGSL, a flat array on the host). Field doc
/// comments are copied into the WGSL text.
macro_rules! gpu_struct {
    (@wgsl $ty:ty) => {
        <$ty as WgslType>::wgsl()
    };
    (@wgsl $ty:ty, $view:ty) => {
        <$view as WgslType>::wgsl()
    };
    (@view_fits $name:ident $field:ident $ty:ty) => {};
    (@view_fits $name:ident $field:ident $ty:ty, $view:ty) => {
        assert!(
            std::mem::size_of::<$ty>() == std::mem::size_of::<$view>(),
            "a WGSL view must have its host field's size"
        );
        assert!(
            std::mem::offset_of!($name, $field) % std::mem::align_of::<$view>() == 0,
            "a WGSL view's alignment must hold at its host field's offset"
        );
    };
    (
        $(#[$meta:meta])*
        $name:ident as $wgsl_name:ident {
            $($(#[doc = $doc:literal])* $field:ident : $ty:ty $(as $view:ty)?),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
        pub struct $name {
            $($(#[doc = $doc])* pub $field: $ty,)*
        }

        impl $name {
            /// (field name, byte offset), in declaration order.
            pub const FIELDS: &'static [(&'static str, usize)] =
                &[$((stringify!($field), std::mem::offset_of!($name, $field))),*];

            /// The struct's name in WGSL.
            pub const WGSL_NAME: &'static str = stringify!($wgsl_name);

            /// The WGSL declaration, fields in the host order.
            pub fn wgsl_struct() -> String {
                let mut text = format!(
                    "// Generated from layout::{} (src/backend/gpu/layout.rs).\nstruct {} {{\n",
                    stringify!($name),
                    stringify!($wgsl_name),
                );
                $(
                    $(text.push_str(&format!("    //{}\n", $doc));)*
                    text.push_str(&format!(
                        "    {}: {},\n",
                        stringify!($field),
                        gpu_struct!(@wgsl $ty $(, $view)?)
                    ));
                )*
                text.push_str("}\n");
                text
            }

            /// The struct as the tests see it.
            pub fn generated() -> GeneratedStruct {
                GeneratedStruct {
                    wgsl_name: Self::WGSL_NAME,
                    size_bytes: std::mem::size_of::<$name>(),
                    fields: Self::FIELDS,
                    declaration: Self::wgsl_struct(),
                }
            }
        }

        impl WgslType for $name {
            fn wgsl() -> String {
                stringify!($wgsl_name).to_string()
            }
        }

        const _: () = {
            $(gpu_struct!(@view_fits $name $field $ty $(, $view)?);)*
        };
    };
}

gpu_struct! {
    /// `MemberParams` (read by shaders/model.wgsl): the derived constants of one member.
    MemberParamsGpu as MemberParams {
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
        /// Row of the member's stage table (host f64 values at the 2N + 1 stage
        /// phases).
        stage_table: u32,
        /// Whether the WM heights and e(τ) are instead computed in the kernel
        /// (the time argument, whose phases change every cycle).
        wm_in_kernel: u32,
        /// Eq. 22's gate (`GATE_*`), Eq. 24's (`FRICTION_*`), Eq. 23's DTE
        /// rate (1: with γ'), Eq. 7's frame (1: as printed).
        bearing_gate: u32,
        friction_gate: u32,
        dte_rate_with_gamma: u32,
        centre_frame_printed: u32,
        /// The velocity reading's threshold, µm per mesh period.
        bearing_velocity_gate: f32,
        /// Per WM term, four terms to a vec4 (wm_groups of them; unused terms
        /// have zero weight): phase advance per mesh cycle as a 32-bit fraction
        /// of a turn (exact reduction in integer arithmetic).
        wm_cycle_advance: [u32; MAX_WM_TERMS] as [Vec4<u32>; WM_GROUPS],
        /// Wavenumber per mesh period (rad).
        wm_wavenumber: [f32; MAX_WM_TERMS] as [Vec4<f32>; WM_GROUPS],
        /// Corrected weights φ λ^{(D−2)i} (µm) of gear 1.
        wm_weight_1: [f32; MAX_WM_TERMS] as [Vec4<f32>; WM_GROUPS],
        /// Corrected weights φ λ^{(D−2)i} (µm) of gear 2.
        wm_weight_2: [f32; MAX_WM_TERMS] as [Vec4<f32>; WM_GROUPS],
    }
}

gpu_struct! {
    /// `MemberState` (read by shaders/sweep.wgsl): state and accumulators of one member.
    MemberStateGpu as MemberState {
        s: [f32; STATE_DIM] as StateGpu,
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
        /// Mesh cycles integrated so far: the host checks it, so a dispatch cut
        /// short (llvmpipe's loop cap) is an error, not a silently wrong record.
        cycles_done: u32,
        /// Lyapunov shadow: Σ ln(d/d0), averaged cycles, failed flag.
        lyapunov_sum: f32,
        lyapunov_cycles: u32,
        lyapunov_failed: u32,
        /// Running sum of the current block of the decimated series (µm).
        block_sum: f32,
        /// The LLE's block spread (analysis::lyapunov::BlockSpread): Σ
        /// ln(d/d0) of the block in progress, Welford's mean and m2 of the
        /// block means.
        lyapunov_block_sum: f32,
        lyapunov_block_mean: f32,
        lyapunov_block_m2: f32,
        /// Largest |x1 + x2| and |y1 + y2| over the recorded steps (µm).
        common_x_max_um: f32,
        common_y_max_um: f32,
        pad_0: u32,
        shadow: [f32; STATE_DIM] as StateGpu,
    }
}

gpu_struct! {
    /// `DispatchInfo` (read by shaders/sweep.wgsl; a uniform: 16-byte multiple).
    DispatchInfoGpu as DispatchInfo {
        first_cycle: u32,
        cycles: u32,
        transient: u32,
        member_count: u32,
        poincare_k: u32,
        /// First cycle of the Lyapunov shadow (u32::MAX: none).
        lyapunov_from: u32,
        /// d0 (µm, scaled state).
        lyapunov_separation: f32,
        /// Steps per series sample (0: no series).
        series_decimation: u32,
        /// Series samples per member.
        series_len: u32,
        /// Averaged cycles per block of the LLE's error estimate.
        lyapunov_block_cycles: u32,
        /// The shadow's start from the reference: Δr and the Δ of each of
        /// x1, y1, x2, y2 (µm; analysis::lyapunov::ShadowPlan::start_offsets).
        lyapunov_r_offset: f32,
        lyapunov_common_offset: f32,
    }
}

const _: () = assert!(std::mem::size_of::<MemberParamsGpu>() == (56 + 4 * MAX_WM_TERMS) * 4);
const _: () = assert!(std::mem::size_of::<MemberStateGpu>() == 48 * 4);
const _: () = assert!(std::mem::size_of::<DispatchInfoGpu>() == 48);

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
        out.stiffness_wave = p.stiffness_wave.code();
        out.damping_in_contact_only = p.damping_in_contact_only as u32;
        out.friction_law = p.friction_law.code();
        out.load_sharing = p.load_sharing.code();
        out.bearing_gate = p.bearing_gate.code();
        out.friction_gate = p.friction_gate.code();
        out.dte_rate_with_gamma = p.dte_rate.code();
        out.centre_frame_printed = p.centre_frame.code();
        out.bearing_velocity_gate = p.bearing_velocity_gate;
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

gpu_struct! {
    /// `StageEntry` (read by shaders/model.wgsl), one per stage phase:
    /// model::rhs::excitation evaluated by the host in f64 at τ = j/(2N).
    StageEntryGpu as StageEntry {
        /// z1, z2 (µm), e (µm), de/dτ (µm per mesh period).
        heights_ste: [f32; 4] as Vec4<f32>,
        /// k1 (N/µm), then padding.
        stiffness: [f32; 4] as Vec4<f32>,
    }
}

const _: () = assert!(std::mem::size_of::<StageEntryGpu>() == 32);

/// Every generated struct, in the order of the header.
pub fn generated_structs() -> Vec<GeneratedStruct> {
    vec![
        MemberParamsGpu::generated(),
        StageEntryGpu::generated(),
        MemberStateGpu::generated(),
        DispatchInfoGpu::generated(),
    ]
}

/// The WGSL declarations the header carries: the `State` alias, then every
/// generated struct.
pub fn wgsl_declarations() -> String {
    let mut text = StateGpu::wgsl_alias();
    for generated in generated_structs() {
        text.push_str(&generated.declaration);
    }
    text
}

/// A member's stage table: `integrate::StageTable` in f64, τ = j/(2N),
/// j = 0..=2N (the stage phases of every step; the last is the cycle's end),
/// rounded to f32. For the time argument the WM heights are zero here and the
/// kernel sums them itself.
pub fn stage_table(config: &crate::model::Config) -> Vec<StageEntryGpu> {
    let p = Params::<f64>::new(config);
    crate::integrate::StageTable::new(&p)
        .entries
        .iter()
        .map(|ex| StageEntryGpu {
            heights_ste: [
                ex.heights.0 as f32,
                ex.heights.1 as f32,
                ex.ste.0 as f32,
                ex.ste.1 as f32,
            ],
            stiffness: [ex.stiffness as f32, 0.0, 0.0, 0.0],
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
