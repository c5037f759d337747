//! Protobuf messages of the MCAP record. Each message is declared once, by
//! `proto_message!`, which derives both the prost encoder and the descriptor that
//! goes into the file's schema record, so the two cannot disagree.

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// Protobuf package of every gearsweep message.
pub const PACKAGE: &str = "gearsweep";

/// A message with a schema: its full name and a self-contained FileDescriptorSet.
pub trait Schema: Message + Sized {
    const NAME: &'static str;
    fn descriptor() -> DescriptorProto;
    /// Full name, `gearsweep.<NAME>`.
    fn full_name() -> String {
        format!("{PACKAGE}.{}", Self::NAME)
    }
    /// Serialised FileDescriptorSet, as MCAP's protobuf schema encoding expects.
    fn file_descriptor_set() -> Vec<u8> {
        let file = FileDescriptorProto {
            name: Some(format!("gearsweep/{}.proto", Self::NAME)),
            package: Some(PACKAGE.to_string()),
            message_type: vec![Self::descriptor()],
            syntax: Some("proto3".to_string()),
            ..Default::default()
        };
        FileDescriptorSet { file: vec![file] }.encode_to_vec()
    }
}

/// Descriptor type of a prost scalar keyword.
pub fn field_type(keyword: &str) -> Type {
    match keyword {
        "double" => Type::Double,
        "float" => Type::Float,
        "uint64" => Type::Uint64,
        "uint32" => Type::Uint32,
        "int32" => Type::Int32,
        "string" => Type::String,
        "bool" => Type::Bool,
        other => panic!("invariant: proto_message! uses only known scalars, got {other}"),
    }
}

/// A field's descriptor from the prost keywords of its declaration
/// (`double`, or `repeated double`).
fn field(name: &str, number: &str, keywords: &[&str]) -> FieldDescriptorProto {
    let repeated = keywords.contains(&"repeated");
    let keyword = keywords
        .iter()
        .find(|k| **k != "repeated")
        .expect("invariant: every field names its scalar type");
    let label = if repeated {
        Label::Repeated
    } else {
        Label::Optional
    };
    FieldDescriptorProto {
        name: Some(name.to_string()),
        number: Some(
            number
                .parse()
                .expect("invariant: tags are integer literals"),
        ),
        label: Some(label as i32),
        r#type: Some(field_type(keyword) as i32),
        json_name: Some(name.to_string()),
        ..Default::default()
    }
}

macro_rules! proto_message {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident : $rust:ty = $tag:literal as $($keyword:ident)+),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, PartialEq, prost::Message)]
        pub struct $name {
            $($(#[$fmeta])* #[prost($($keyword),+, tag = $tag)] pub $field: $rust,)*
        }
        impl Schema for $name {
            const NAME: &'static str = stringify!($name);
            fn descriptor() -> DescriptorProto {
                DescriptorProto {
                    name: Some(stringify!($name).to_string()),
                    field: vec![$(field(stringify!($field), $tag, &[$(stringify!($keyword)),+])),*],
                    ..Default::default()
                }
            }
        }
    };
}

proto_message! {
    /// `/gear/state`: the state and derived quantities at one recorded step.
    GearState {
        cycle: u64 = "1" as uint64,
        step: u32 = "2" as uint32,
        /// Time since t = 0, s.
        time_s: f64 = "3" as double,
        x1_um: f64 = "4" as double,
        y1_um: f64 = "5" as double,
        x2_um: f64 = "6" as double,
        y2_um: f64 = "7" as double,
        /// r_b1 (θ1 − Ω1 t), µm.
        u1_um: f64 = "8" as double,
        u2_um: f64 = "9" as double,
        x1_rate_m_per_s: f64 = "10" as double,
        y1_rate_m_per_s: f64 = "11" as double,
        x2_rate_m_per_s: f64 = "12" as double,
        y2_rate_m_per_s: f64 = "13" as double,
        u1_rate_m_per_s: f64 = "14" as double,
        u2_rate_m_per_s: f64 = "15" as double,
        dte_um: f64 = "16" as double,
        dte_rate_m_per_s: f64 = "17" as double,
        alpha_deg: f64 = "18" as double,
        beta_deg: f64 = "19" as double,
        centre_distance_um: f64 = "20" as double,
        backlash_half_um: f64 = "21" as double,
        mesh_force_n: f64 = "22" as double,
        friction_force_n: f64 = "23" as double,
        /// +1 tooth-surface contact, 0 separation, −1 back contact.
        mesh_state: i32 = "24" as int32,
    }
}

proto_message! {
    /// `/gear/poincare`: the DTE and its rate once per mesh period.
    PoincarePoint {
        cycle: u64 = "1" as uint64,
        time_s: f64 = "2" as double,
        dte_um: f64 = "3" as double,
        dte_rate_m_per_s: f64 = "4" as double,
    }
}

proto_message! {
    /// `/run/summary`: one message with the run's parameters and summary.
    RunSummary {
        model: String = "1" as string,
        speed_rpm: f64 = "2" as double,
        ra_1_um: f64 = "3" as double,
        ra_2_um: f64 = "4" as double,
        dim_1: f64 = "5" as double,
        dim_2: f64 = "6" as double,
        samples: u64 = "7" as uint64,
        dte_pp_um: f64 = "8" as double,
        alpha_pp_deg: f64 = "9" as double,
        surface_share: f64 = "10" as double,
        separation_share: f64 = "11" as double,
        back_share: f64 = "12" as double,
        ldmf: f64 = "13" as double,
        poincare_distinct: u32 = "14" as uint32,
        precision: String = "15" as string,
        /// Whether the largest Lyapunov exponent was estimated (`--lyapunov`).
        lyapunov_computed: bool = "16" as bool,
        /// Largest Lyapunov exponent per mesh period and per second (NaN if
        /// not computed; 0 in files written before that).
        lyapunov_per_cycle: f64 = "17" as double,
        lyapunov_per_second: f64 = "18" as double,
        /// The LLE's standard error from the spread of its block means, per
        /// mesh period and per second (NaN with fewer than two blocks or if
        /// not computed), and the blocks.
        lyapunov_error_per_cycle: f64 = "19" as double,
        lyapunov_error_per_second: f64 = "20" as double,
        lyapunov_blocks: u64 = "21" as uint64,
        /// The common mode: largest |x1 + x2| and |y1 + y2| over the
        /// recorded steps (µm; 0 on the symmetric subspace, and in files
        /// written before it was recorded).
        common_x_max_um: f64 = "22" as double,
        common_y_max_um: f64 = "23" as double,
    }
}

proto_message! {
    /// `/run/spectrum`: the DTE amplitude spectrum of a run, once.
    DteSpectrum {
        /// f / f_m.
        frequency_order: Vec<f64> = "1" as repeated double,
        amplitude_um: Vec<f64> = "2" as repeated double,
    }
}

proto_message! {
    /// `/sweep/member`: one member's parameters and summary statistics.
    MemberSummary {
        index: u64 = "1" as uint64,
        model: String = "2" as string,
        speed_rpm: f64 = "3" as double,
        ra_um: f64 = "4" as double,
        dim: f64 = "5" as double,
        samples: u64 = "6" as uint64,
        surface_share: f64 = "7" as double,
        separation_share: f64 = "8" as double,
        back_share: f64 = "9" as double,
        ldmf: f64 = "10" as double,
        dte_min_um: f64 = "11" as double,
        dte_max_um: f64 = "12" as double,
        dte_pp_um: f64 = "13" as double,
        alpha_pp_deg: f64 = "14" as double,
        poincare_distinct: u32 = "15" as uint32,
        diverged: bool = "16" as bool,
        /// Mesh cycle of divergence (0 when not diverged).
        diverged_cycle: u64 = "17" as uint64,
        dte_rate_min_m_per_s: f64 = "18" as double,
        dte_rate_max_m_per_s: f64 = "19" as double,
        alpha_min_deg: f64 = "20" as double,
        alpha_max_deg: f64 = "21" as double,
        steps_per_cycle: u32 = "22" as uint32,
        recorded_cycles: u32 = "23" as uint32,
        /// "period-n", "quasi-periodic", "chaotic", "aperiodic" (no LLE),
        /// "unresolved" (n ≤ period_limit distinct points among fewer than 2n
        /// kept), "diverged", "unknown".
        class: String = "24" as string,
        /// n of a period-n member, 0 otherwise.
        period: u32 = "25" as uint32,
        /// The class as a number (the class map's value): ResponseClass::code.
        class_code: u32 = "26" as uint32,
        lyapunov_computed: bool = "27" as bool,
        /// Largest Lyapunov exponent per mesh period and per second (NaN if
        /// not computed; 0 in files written before that).
        lyapunov_per_cycle: f64 = "28" as double,
        lyapunov_per_second: f64 = "29" as double,
        lyapunov_cycles: u64 = "30" as uint64,
        /// Strongest line of the DTE spectrum (f/f_m, µm; the Hann-windowed
        /// `/sweep/spectrum` since issue 26); 0 without a series.
        spectrum_peak_order: f64 = "31" as double,
        spectrum_peak_um: f64 = "32" as double,
        /// The swept value this member sits at along a 1D sweep's axis (its log time in s).
        x: f64 = "33" as double,
        /// Its value on each axis of the grid, in the order of the `sweep`
        /// metadata's `axes` (a word axis: the word's position).
        axis_values: Vec<f64> = "34" as repeated double,
        /// Which start of its parameter point (0 with one start).
        start: u32 = "35" as uint32,
        /// Continuation branch: 0 up (or none), 1 down.
        branch: u32 = "36" as uint32,
        /// Its start's offset of r (µm) and r′ (µm per mesh period) from the
        /// static equilibrium; NaN for a continuation start (a whole state).
        start_r_offset_um: f64 = "37" as double,
        start_r_rate_offset: f64 = "38" as double,
        /// The backend and precision that computed this member ("gpu", "f32";
        /// empty in files written before they were recorded).
        backend: String = "40" as string,
        precision: String = "41" as string,
        /// The LLE's standard error from the spread of its block means, per
        /// mesh period and per second (NaN with fewer than two blocks or if
        /// not computed), and the blocks.
        lyapunov_error_per_cycle: f64 = "42" as double,
        lyapunov_error_per_second: f64 = "43" as double,
        lyapunov_blocks: u64 = "44" as uint64,
        /// The common mode: largest |x1 + x2| and |y1 + y2| over the
        /// recorded steps (µm; NaN when diverged; 0 in files written before
        /// it was recorded, whose members all started on the subspace).
        common_x_max_um: f64 = "45" as double,
        common_y_max_um: f64 = "46" as double,
        /// The member left the symmetric subspace: its common mode exceeds
        /// `analysis.symmetry_tolerance_um` (its class is reported as
        /// "… (asymmetric)").
        asymmetric: bool = "47" as bool,
        /// Its start's offset of every state component from the static
        /// equilibrium ([x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m'],
        /// µm and µm per mesh period), when it moves more than r and r′
        /// (`--initial-over`); empty otherwise.
        start_offsets: Vec<f64> = "48" as repeated double,
    }
}

proto_message! {
    /// `/sweep/spectrum`: one member's DTE amplitude spectrum (1D sweeps, or `--spectrum`).
    MemberSpectrum {
        index: u64 = "1" as uint64,
        model: String = "2" as string,
        speed_rpm: f64 = "3" as double,
        ra_um: f64 = "4" as double,
        dim: f64 = "5" as double,
        /// Bin k is at f / f_m = k × order_step.
        order_step: f64 = "6" as double,
        amplitude_um: Vec<f32> = "7" as repeated float,
        /// The window the series went through: "hann" (amplitude-corrected:
        /// a line on a bin keeps its amplitude); empty in files written
        /// before the record's spectrum was windowed (no window).
        window: String = "8" as string,
    }
}

proto_message! {
    /// `/sweep/bifurcation`: one Poincaré point of one member of a 1D sweep, at
    /// log time = the swept value in seconds, so a Plot panel draws the diagram.
    BifurcationPoint {
        index: u64 = "1" as uint64,
        model: String = "2" as string,
        /// The swept value.
        x: f64 = "3" as double,
        dte_um: f64 = "4" as double,
        dte_rate_m_per_s: f64 = "5" as double,
    }
}

proto_message! {
    /// `/orbits/orbit`: the periodic orbit shot from the attractor at one
    /// speed of one model (`gearsweep orbits --out`), at log time = the speed
    /// in seconds.
    PeriodicOrbit {
        model: String = "1" as string,
        speed_rpm: f64 = "2" as double,
        /// Mesh cycles; the last tried where it did not converge.
        period: u32 = "3" as uint32,
        converged: bool = "4" as bool,
        iterations: u32 = "5" as uint32,
        /// max |Pⁿ(x) − x|, µm (rates over 2π).
        residual_um: f64 = "6" as double,
        stable: bool = "7" as bool,
        /// The largest Floquet multiplier's modulus, and that of the relative
        /// and the common-mode block (−1 where the monodromy does not split).
        largest_multiplier: f64 = "8" as double,
        relative_largest: f64 = "9" as double,
        common_largest: f64 = "10" as double,
        /// "fold", "period_doubling", "neimark_sacker", "symmetry_breaking" or "".
        loss: String = "11" as string,
        /// Every multiplier, largest modulus first: real and imaginary parts.
        multiplier_re: Vec<f64> = "12" as repeated double,
        multiplier_im: Vec<f64> = "13" as repeated double,
        /// The section state [x1, y1, x2, y2, r, m, and their rates], µm and
        /// µm per mesh period, m and m′ zero.
        state: Vec<f64> = "14" as repeated double,
        /// How far the largest |μ| moves with ten times the differences'
        /// step (−1 where not measured).
        step_change: f64 = "15" as double,
        /// The orbit's smallest tooth-surface gap min(q − b1), back gap
        /// min(q + b1) and bearing gap min(b − |δ|) over the steps of its
        /// period, µm: negative where that contact is made at some step
        /// (NaN where not found).
        surface_gap_um: f64 = "16" as double,
        back_gap_um: f64 = "17" as double,
        bearing_gap_um: f64 = "18" as double,
        /// The spread of the largest |μ| over the monodromies at (h, N),
        /// (10 h, N) and (h, 2N); NaN where one was not obtained.
        monodromy_spread: f64 = "19" as double,
    }
}

proto_message! {
    /// `/orbits/branch`: one point of a continued branch of periodic orbits,
    /// at log time = its speed in seconds.
    OrbitBranchPoint {
        /// Which branch of the file (in the order they were continued).
        branch: u32 = "1" as uint32,
        model: String = "2" as string,
        period: u32 = "3" as uint32,
        /// +1 continued towards higher speeds from its start, −1 lower.
        direction: i32 = "4" as int32,
        speed_rpm: f64 = "5" as double,
        /// The DTE q on the section, µm.
        dte_um: f64 = "6" as double,
        stable: bool = "7" as bool,
        largest_multiplier: f64 = "8" as double,
        /// False where the multipliers measured a contact switch's jump.
        smooth: bool = "9" as bool,
        state: Vec<f64> = "10" as repeated double,
        /// The smallest tooth-surface, back and bearing gaps over the
        /// period, µm, as in `PeriodicOrbit`.
        surface_gap_um: f64 = "11" as double,
        back_gap_um: f64 = "12" as double,
        bearing_gap_um: f64 = "13" as double,
        /// As in `PeriodicOrbit`.
        monodromy_spread: f64 = "14" as double,
    }
}

proto_message! {
    /// `/orbits/event`: a fold, a change of stability, a discontinuity of
    /// the map or a grazing (a contact type appears or vanishes: `kind`
    /// "grazing: …"), on a branch or between neighbouring speeds, at log
    /// time = its speed in seconds.
    OrbitEvent {
        /// The branch it lies on; 0 with `source` "bisection".
        branch: u32 = "1" as uint32,
        model: String = "2" as string,
        period: u32 = "3" as uint32,
        kind: String = "4" as string,
        speed_rpm: f64 = "5" as double,
        /// "branch" (continuation) or "bisection" (`--locate`).
        source: String = "6" as string,
    }
}

proto_message! {
    /// `/sweep/poincare`: one member's last K Poincaré points.
    MemberPoincare {
        index: u64 = "1" as uint64,
        model: String = "2" as string,
        speed_rpm: f64 = "3" as double,
        ra_um: f64 = "4" as double,
        dim: f64 = "5" as double,
        dte_um: Vec<f64> = "6" as repeated double,
        dte_rate_m_per_s: Vec<f64> = "7" as repeated double,
    }
}

proto_message! {
    /// `/sweep/check`: one member re-run on the CPU f64 reference and compared.
    CheckResult {
        index: u64 = "1" as uint64,
        model: String = "2" as string,
        speed_rpm: f64 = "3" as double,
        ra_um: f64 = "4" as double,
        dim: f64 = "5" as double,
        periodic: bool = "6" as bool,
        reference_distinct: u32 = "7" as uint32,
        /// Periodic members: Hausdorff distance of the Poincaré sets / range (−1 if not compared).
        poincare_error: f64 = "8" as double,
        share_error: f64 = "9" as double,
        ldmf_error: f64 = "10" as double,
        /// Chaotic members: relative error of the Poincaré spread (−1 if not compared).
        spread_error: f64 = "11" as double,
        passed: bool = "12" as bool,
        /// The tolerances applied, as text.
        tolerances: String = "13" as string,
        /// The reference's perturbed twin left its orbit: only statistics can agree.
        sensitive: bool = "14" as bool,
    }
}

proto_message! {
    /// `/sweep/attractors`: the attractors of one parameter point of an
    /// initial-state ensemble or a continuation branch, at the end of the run.
    PointAttractorSet {
        model: String = "1" as string,
        /// The point's number: its first member's index divided by the starts per point.
        point: u64 = "2" as uint64,
        /// Its value on each axis, in the order of the `sweep` metadata's `axes`.
        axis_values: Vec<f64> = "3" as repeated double,
        /// Continuation branch: 0 up (or none), 1 down.
        branch: u32 = "4" as uint32,
        /// Starts of the point that arrived.
        starts: u32 = "5" as uint32,
        /// Per attractor: its class, how many starts reached it, and the first member that did.
        classes: Vec<String> = "6" as repeated string,
        start_counts: Vec<u32> = "7" as repeated uint32,
        first_members: Vec<u64> = "8" as repeated uint64,
        /// Per start in start order, the attractor it reached (its position above).
        basin: Vec<u32> = "9" as repeated uint32,
    }
}
