//! Host mirrors of the WGSL buffer structs: one `#[repr(C)]` Pod struct per GPU
//! buffer element, each with a compile-time size assertion, a table of its field
//! offsets, and the WGSL declaration generated from the same field list. The
//! shader header (`shader::header`) holds every generated declaration, so no
//! struct is written twice; the tests compare naga's layout of the generated
//! text with the Rust offsets.

use bytemuck::Pod;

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

/// WGSL `vec4<T>` of a 4-byte scalar (16 bytes, 16-byte aligned): the view a
/// field declares with `as`, over four host scalars.
#[repr(C, align(16))]
pub struct Vec4<T>(pub [T; 4]);

impl<T: WgslType> WgslType for Vec4<T> {
    fn wgsl() -> String {
        format!("vec4<{}>", T::wgsl())
    }
}

/// WGSL `vec4<f64>` (32 bytes, 32-byte aligned).
#[repr(C, align(32))]
pub struct Vec4Wide(pub [f64; 4]);

impl WgslType for Vec4Wide {
    fn wgsl() -> String {
        "vec4<f64>".to_string()
    }
}

impl WgslType for f64 {
    fn wgsl() -> String {
        "f64".to_string()
    }
}

/// A zero-sized field (a padding that one precision does not need): not
/// declared in WGSL at all.
impl WgslType for () {
    fn wgsl() -> String {
        String::new()
    }
}

/// The kernel's scalar: f32, or f64 on an adapter with `SHADER_F64`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Precision {
    #[default]
    F32,
    F64,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// A scalar the kernel can be compiled for: its WGSL name, its vec4 view and
/// the explicit tail paddings that keep each buffer struct free of implicit
/// padding (a `Pod` requirement) at that scalar's alignment.
pub trait GpuReal: WgslType + Pod + PartialEq + std::fmt::Debug + crate::model::Real {
    const PRECISION: Precision;
    /// The WGSL `vec4` of this scalar.
    type Vec4: WgslType;
    type ParamsTail: WgslType + Pod + PartialEq + std::fmt::Debug;
    type StateTail: WgslType + Pod + PartialEq + std::fmt::Debug;
    type DispatchTail: WgslType + Pod + PartialEq + std::fmt::Debug;
    /// The largest finite value.
    const LARGEST: Self;
    fn of(x: f64) -> Self;
    fn wide(self) -> f64;
}

impl GpuReal for f32 {
    const PRECISION: Precision = Precision::F32;
    type Vec4 = Vec4<f32>;
    type ParamsTail = ();
    type StateTail = u32;
    type DispatchTail = ();
    const LARGEST: f32 = f32::MAX;
    fn of(x: f64) -> f32 {
        x as f32
    }
    fn wide(self) -> f64 {
        self as f64
    }
}

impl GpuReal for f64 {
    const PRECISION: Precision = Precision::F64;
    type Vec4 = Vec4Wide;
    type ParamsTail = [u32; 7];
    type StateTail = [u32; 3];
    type DispatchTail = u32;
    const LARGEST: f64 = f64::MAX;
    fn of(x: f64) -> f64 {
        x
    }
    fn wide(self) -> f64 {
        self
    }
}

/// WGSL `State`, the header's alias `array<vec4<Real>, STATE_DIM / 4>` (three
/// vec4 rows in the Rust State's order): the view of a host `[F; STATE_DIM]`.
#[repr(C)]
pub struct StateGpu<V>(pub [V; STATE_DIM / 4]);

const _: () = assert!(STATE_DIM.is_multiple_of(4));

impl<V> WgslType for StateGpu<V> {
    fn wgsl() -> String {
        "State".to_string()
    }
}

/// The `State` alias declaration of the header, for the kernel's scalar.
pub fn state_alias<F: GpuReal>() -> String {
    format!(
        "// Generated from layout::StateGpu: [x1, y1, x2, y2], [r, m, x1', y1'], [x2', y2', r', m'].\n\
         alias State = {};\n",
        <[F::Vec4; STATE_DIM / 4]>::wgsl()
    )
}

/// A generated struct as the tests see it: WGSL name, host size (bytes), host
/// field offsets (bytes) and the WGSL declaration.
#[derive(Clone, Debug)]
pub struct GeneratedStruct {
    pub wgsl_name: &'static str,
    pub size_bytes: usize,
    pub fields: Vec<(&'static str, usize)>,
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
            /// (field name, byte offset, bytes), in declaration order.
            pub const FIELDS: &'static [(&'static str, usize, usize)] = &[$((
                stringify!($field),
                std::mem::offset_of!($name, $field),
                std::mem::size_of::<$ty>(),
            )),*];

            /// The struct's name in WGSL.
            pub const WGSL_NAME: &'static str = stringify!($wgsl_name);

            /// The WGSL declaration, fields in the host order.
            pub fn wgsl_struct() -> String {
                let mut text = format!(
                    "// Generated from layout::{} (src/backend/gpu/layout.rs).\nstruct {} {{\n",
                    stringify!($name),
                    stringify!($wgsl_name),
                );
                // A zero-sized field (a padding this precision does not
                // need) is not declared.
                $(if std::mem::size_of::<$ty>() > 0 {
                    $(text.push_str(&format!("    //{}\n", $doc));)*
                    text.push_str(&format!(
                        "    {}: {},\n",
                        stringify!($field),
                        gpu_struct!(@wgsl $ty $(, $view)?)
                    ));
                })*
                text.push_str("}\n");
                text
            }

            /// The struct as the tests see it.
            pub fn generated() -> GeneratedStruct {
                GeneratedStruct {
                    wgsl_name: Self::WGSL_NAME,
                    size_bytes: std::mem::size_of::<$name>(),
                    fields: Self::FIELDS
                        .iter()
                        .filter(|f| f.2 > 0)
                        .map(|f| (f.0, f.1))
                        .collect(),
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

/// The values of a [`DispatchInfoGpu`] (either precision), reals in f64.
#[derive(Clone, Copy, Debug, Default)]
pub struct DispatchValues {
    pub first_cycle: u32,
    pub cycles: u32,
    pub transient: u32,
    pub member_count: u32,
    pub poincare_k: u32,
    pub lyapunov_from: u32,
    pub lyapunov_separation: f64,
    pub series_decimation: u32,
    pub series_len: u32,
    pub lyapunov_block_cycles: u32,
    pub lyapunov_r_offset: f64,
    pub lyapunov_common_offset: f64,
}

/// The buffer structs of one precision and what the host does with them:
/// implemented for f32 ([`single`]) and f64 ([`double`]), so the dispatch code
/// in `gpu/mod.rs` is written once.
pub trait Layout: GpuReal {
    type Params: Pod;
    type State: Pod;
    type Dispatch: Pod;
    type Stage: Pod;
    fn member_params(p: &Params<Self>) -> Result<Self::Params, TooManyWmTerms>;
    /// The member's stage-table row.
    fn set_stage_row(params: &mut Self::Params, row: u32);
    fn wm_groups(params: &Self::Params) -> u32;
    fn table_key(params: &Self::Params) -> Vec<u64>;
    fn stage_entries(config: &crate::model::Config) -> Vec<Self::Stage>;
    /// A member's state before its first cycle: the start, empty accumulators.
    fn initial_state(start: &[Self]) -> Self::State;
    fn dispatch(values: &DispatchValues) -> Self::Dispatch;
    /// Whether the member diverged, and the cycles it integrated.
    fn progress(state: &Self::State) -> (bool, u32);
    /// The accumulators of a member as the sweep's raw record.
    fn raw(
        state: &Self::State,
        ring: &[[Self; 2]],
        series: &[Self],
        plan: &crate::sweep::RunPlan,
    ) -> crate::sweep::RawAccumulator;
}

/// The buffer structs of one precision, expanded once per [`Precision`] in
/// [`single`] and [`double`], where `F` is the kernel's scalar: the vec4
/// arrays first, then the `F` scalars, then the u32 ones and an explicit tail
/// padding, so neither precision leaves implicit padding.
macro_rules! layouts {
    (params = $params:expr, state = $state:expr, dispatch = $dispatch:expr, stage = $stage:expr) => {
        gpu_struct! {
            /// `MemberParams` (read by shaders/model.wgsl): the derived constants of one member.
            MemberParamsGpu as MemberParams {
                /// Per WM term, four terms to a vec4 (wm_groups of them; unused terms
                /// have zero weight): wavenumber per mesh period (rad).
                wm_wavenumber: [F; MAX_WM_TERMS] as [<F as GpuReal>::Vec4; WM_GROUPS],
                /// Corrected weights φ λ^{(D−2)i} (µm) of gear 1.
                wm_weight_1: [F; MAX_WM_TERMS] as [<F as GpuReal>::Vec4; WM_GROUPS],
                /// Corrected weights φ λ^{(D−2)i} (µm) of gear 2.
                wm_weight_2: [F; MAX_WM_TERMS] as [<F as GpuReal>::Vec4; WM_GROUPS],
                /// Phase advance per mesh cycle as a 32-bit fraction of a turn (exact
                /// reduction in integer arithmetic).
                wm_cycle_advance: [u32; MAX_WM_TERMS] as [Vec4<u32>; WM_GROUPS],
                rb1_um: F,
                rb2_um: F,
                centre_distance_um: F,
                base_sum_um: F,
                line_of_action_um: F,
                alpha0: F,
                sin_alpha0: F,
                cos_alpha0: F,
                tan_alpha0: F,
                approach_2_um: F,
                base_pitch_um: F,
                contact_ratio: F,
                stiffness_amplitude: F,
                km_n_per_um: F,
                c1_n_per_um_tau: F,
                ste_amplitude_um: F,
                backlash_half_um: F,
                kh_n_per_um: F,
                ch_n_per_um_tau: F,
                clearance_half_um: F,
                static_force_n: F,
                acc_x1: F,
                acc_x2: F,
                acc_u1: F,
                acc_u2: F,
                acc_mean: F,
                friction_coefficient: F,
                friction_max_coefficient: F,
                sign_smoothing: F,
                xu_prefactor: F,
                xu_log10_viscosity: F,
                xu_b2: F,
                xu_b3: F,
                xu_b4: F,
                xu_b5: F,
                xu_b6: F,
                xu_b8: F,
                xu_hertz_factor: F,
                omega_1_m_per_um: F,
                omega_2_m_per_um: F,
                /// The velocity reading's threshold, µm per mesh period.
                bearing_velocity_gate: F,
                dynamic_geometry: u32,
                friction_enabled: u32,
                steps_per_cycle: u32,
                max_pairs: u32,
                stiffness_wave: u32,
                damping_in_contact_only: u32,
                friction_law: u32,
                load_sharing: u32,
                wm_groups: u32,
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
                tail: <F as GpuReal>::ParamsTail,
            }
        }

        gpu_struct! {
            /// `MemberState` (read by shaders/sweep.wgsl): state and accumulators of one member.
            MemberStateGpu as MemberState {
                s: [F; STATE_DIM] as StateGpu<<F as GpuReal>::Vec4>,
                shadow: [F; STATE_DIM] as StateGpu<<F as GpuReal>::Vec4>,
                max_force_n: F,
                dte_min_um: F,
                dte_max_um: F,
                rate_min: F,
                rate_max: F,
                alpha_min_rad: F,
                alpha_max_rad: F,
                /// Lyapunov shadow: Σ ln(d/d0).
                lyapunov_sum: F,
                /// Running sum of the current block of the decimated series (µm).
                block_sum: F,
                /// The LLE's block spread (analysis::lyapunov::BlockSpread): Σ
                /// ln(d/d0) of the block in progress, Welford's mean and m2 of the
                /// block means.
                lyapunov_block_sum: F,
                lyapunov_block_mean: F,
                lyapunov_block_m2: F,
                /// Largest |x1 + x2| and |y1 + y2| over the recorded steps (µm).
                common_x_max_um: F,
                common_y_max_um: F,
                counts: [u32; 3],
                poincare_seen: u32,
                diverged: u32,
                diverged_cycle: u32,
                /// Mesh cycles integrated so far: the host checks it, so a dispatch cut
                /// short (llvmpipe's loop cap) is an error, not a silently wrong record.
                cycles_done: u32,
                /// The shadow's averaged cycles and failed flag.
                lyapunov_cycles: u32,
                lyapunov_failed: u32,
                tail: <F as GpuReal>::StateTail,
            }
        }

        gpu_struct! {
            /// `DispatchInfo` (read by shaders/sweep.wgsl; a uniform: 16-byte multiple).
            DispatchInfoGpu as DispatchInfo {
                /// d0 (µm, scaled state).
                lyapunov_separation: F,
                /// The shadow's start from the reference: Δr and the Δ of each of
                /// x1, y1, x2, y2 (µm; analysis::lyapunov::ShadowPlan::start_offsets).
                lyapunov_r_offset: F,
                lyapunov_common_offset: F,
                first_cycle: u32,
                cycles: u32,
                transient: u32,
                member_count: u32,
                poincare_k: u32,
                /// First cycle of the Lyapunov shadow (u32::MAX: none).
                lyapunov_from: u32,
                /// Steps per series sample (0: no series).
                series_decimation: u32,
                /// Series samples per member.
                series_len: u32,
                /// Averaged cycles per block of the LLE's error estimate.
                lyapunov_block_cycles: u32,
                tail: <F as GpuReal>::DispatchTail,
            }
        }

        gpu_struct! {
            /// `StageEntry` (read by shaders/model.wgsl), one per stage phase:
            /// model::rhs::excitation evaluated by the host in f64 at τ = j/(2N).
            StageEntryGpu as StageEntry {
                /// z1, z2 (µm), e (µm), de/dτ (µm per mesh period).
                heights_ste: [F; 4] as <F as GpuReal>::Vec4,
                /// k1 (N/µm), then padding.
                stiffness: [F; 4] as <F as GpuReal>::Vec4,
            }
        }

        const _: () = assert!(std::mem::size_of::<MemberParamsGpu>() == $params);
        const _: () = assert!(std::mem::size_of::<MemberStateGpu>() == $state);
        const _: () = assert!(std::mem::size_of::<DispatchInfoGpu>() == $dispatch);
        const _: () = assert!(std::mem::size_of::<StageEntryGpu>() == $stage);

        impl MemberParamsGpu {
            pub fn new(p: &Params<F>) -> Result<MemberParamsGpu, TooManyWmTerms> {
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
            let mut text = state_alias::<F>();
            for generated in generated_structs() {
                text.push_str(&generated.declaration);
            }
            text
        }

        /// A member's stage table: `integrate::StageTable` in f64, τ = j/(2N),
        /// j = 0..=2N (the stage phases of every step; the last is the cycle's end),
        /// rounded to the kernel's scalar. For the time argument the WM heights are
        /// zero here and the kernel sums them itself.
        pub fn stage_table(config: &crate::model::Config) -> Vec<StageEntryGpu> {
            let p = Params::<f64>::new(config);
            crate::integrate::StageTable::new(&p)
                .entries
                .iter()
                .map(|ex| StageEntryGpu {
                    heights_ste: [
                        F::of(ex.heights.0),
                        F::of(ex.heights.1),
                        F::of(ex.ste.0),
                        F::of(ex.ste.1),
                    ],
                    stiffness: [F::of(ex.stiffness), F::of(0.0), F::of(0.0), F::of(0.0)],
                })
                .collect()
        }

        /// What a member's stage table depends on (bit patterns): members equal here
        /// share one table.
        pub fn stage_table_key(member: &MemberParamsGpu) -> Vec<u64> {
            let bits = |v: &F| v.wide().to_bits();
            let mut key = vec![
                member.steps_per_cycle as u64,
                member.wm_in_kernel as u64,
                member.stiffness_wave as u64,
                bits(&member.stiffness_amplitude),
                bits(&member.km_n_per_um),
                bits(&member.contact_ratio),
                bits(&member.ste_amplitude_um),
            ];
            if member.wm_in_kernel == 0 {
                key.extend(
                    member
                        .wm_wavenumber
                        .iter()
                        .chain(&member.wm_weight_1)
                        .chain(&member.wm_weight_2)
                        .map(bits),
                );
            }
            key
        }

        impl Layout for F {
            type Params = MemberParamsGpu;
            type State = MemberStateGpu;
            type Dispatch = DispatchInfoGpu;
            type Stage = StageEntryGpu;

            fn member_params(p: &Params<F>) -> Result<MemberParamsGpu, TooManyWmTerms> {
                MemberParamsGpu::new(p)
            }

            fn set_stage_row(params: &mut MemberParamsGpu, row: u32) {
                params.stage_table = row;
            }

            fn wm_groups(params: &MemberParamsGpu) -> u32 {
                params.wm_groups
            }

            fn table_key(params: &MemberParamsGpu) -> Vec<u64> {
                stage_table_key(params)
            }

            fn stage_entries(config: &crate::model::Config) -> Vec<StageEntryGpu> {
                stage_table(config)
            }

            fn initial_state(start: &[F]) -> MemberStateGpu {
                let mut state = MemberStateGpu::zeroed();
                state.s.copy_from_slice(start);
                state.dte_min_um = F::LARGEST;
                state.dte_max_um = -F::LARGEST;
                state.rate_min = F::LARGEST;
                state.rate_max = -F::LARGEST;
                state.alpha_min_rad = F::LARGEST;
                state.alpha_max_rad = -F::LARGEST;
                state.max_force_n = -F::LARGEST;
                state
            }

            fn dispatch(v: &DispatchValues) -> DispatchInfoGpu {
                DispatchInfoGpu {
                    lyapunov_separation: F::of(v.lyapunov_separation),
                    lyapunov_r_offset: F::of(v.lyapunov_r_offset),
                    lyapunov_common_offset: F::of(v.lyapunov_common_offset),
                    first_cycle: v.first_cycle,
                    cycles: v.cycles,
                    transient: v.transient,
                    member_count: v.member_count,
                    poincare_k: v.poincare_k,
                    lyapunov_from: v.lyapunov_from,
                    series_decimation: v.series_decimation,
                    series_len: v.series_len,
                    lyapunov_block_cycles: v.lyapunov_block_cycles,
                    tail: Zeroable::zeroed(),
                }
            }

            fn progress(state: &MemberStateGpu) -> (bool, u32) {
                (state.diverged != 0, state.cycles_done)
            }

            fn raw(
                state: &MemberStateGpu,
                ring: &[[F; 2]],
                series: &[F],
                plan: &crate::sweep::RunPlan,
            ) -> crate::sweep::RawAccumulator {
                use crate::analysis::lyapunov::{BlockSpread, LyapunovSums};
                crate::sweep::RawAccumulator {
                    counts: state.counts.map(u64::from),
                    max_force_n: state.max_force_n.wide(),
                    dte_min_um: state.dte_min_um.wide(),
                    dte_max_um: state.dte_max_um.wide(),
                    rate_min: state.rate_min.wide(),
                    rate_max: state.rate_max.wide(),
                    alpha_min_rad: state.alpha_min_rad.wide(),
                    alpha_max_rad: state.alpha_max_rad.wide(),
                    common_max_um: [state.common_x_max_um.wide(), state.common_y_max_um.wide()],
                    poincare_ring: ring.iter().map(|p| (p[0].wide(), p[1].wide())).collect(),
                    poincare_seen: state.poincare_seen as u64,
                    diverged_cycle: (state.diverged != 0).then_some(state.diverged_cycle as u64),
                    series_decimation: plan.series_decimation(),
                    block_sum: state.block_sum.wide(),
                    series: series.iter().map(|q| q.wide()).collect(),
                    lyapunov_sum: plan.lyapunov.filter(|_| state.lyapunov_failed == 0).map(
                        |shadow| LyapunovSums {
                            log_sum: state.lyapunov_sum.wide(),
                            cycles: state.lyapunov_cycles as u64,
                            blocks: BlockSpread {
                                block_cycles: shadow.block_cycles(plan.recorded_cycles as u64),
                                block_sum: state.lyapunov_block_sum.wide(),
                                mean: state.lyapunov_block_mean.wide(),
                                m2: state.lyapunov_block_m2.wide(),
                            },
                        },
                    ),
                    final_state: (state.diverged == 0).then(|| state.s.map(|v| v.wide())),
                }
            }
        }
    };
}

/// The kernel's buffer structs in f32 (the default kernel).
pub mod single {
    use super::*;
    use bytemuck::Zeroable;
    pub type F = f32;
    layouts!(params = 992, state = 192, dispatch = 48, stage = 32);
}

/// The kernel's buffer structs in f64 (`--precision f64`, adapters with SHADER_F64).
pub mod double {
    use super::*;
    use bytemuck::Zeroable;
    pub type F = f64;
    layouts!(params = 1760, state = 352, dispatch = 64, stage = 64);
}

pub use single::{
    generated_structs, stage_table, stage_table_key, wgsl_declarations, DispatchInfoGpu,
    MemberParamsGpu, MemberStateGpu, StageEntryGpu,
};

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
