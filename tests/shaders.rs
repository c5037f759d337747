//! The WGSL side without a GPU: every module parses and validates with naga,
//! every mirrored function exists in both the shader and the Rust sources, and
//! the host buffer structs match naga's layout of the WGSL structs.

use gearsweep::backend::gpu::layout::{DispatchInfoGpu, MemberParamsGpu, MemberStateGpu};
use gearsweep::backend::gpu::shader::{kernel_source, modules};

fn parse_and_validate(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    (module, info)
}

#[test]
fn every_wgsl_module_parses_and_validates() {
    for (name, source) in modules() {
        parse_and_validate(name, &source);
    }
}

/// WGSL function → the Rust file that holds its mirror (and the Rust name when it differs).
/// `mesh_stiffness` and `static_transmission_error` have no WGSL twin: they depend
/// on τ only, and the host evaluates them into the stage table (`excitation`).
const MIRRORS: &[(&str, &str, &str)] = &[
    (
        "pairs_in_contact",
        "src/model/stiffness.rs",
        "pairs_in_contact",
    ),
    (
        "nominal_geometry",
        "src/model/geometry.rs",
        "nominal_geometry",
    ),
    ("mesh_geometry", "src/model/geometry.rs", "mesh_geometry"),
    (
        "surface_heights",
        "src/model/backlash.rs",
        "surface_heights",
    ),
    (
        "dynamic_backlash",
        "src/model/backlash.rs",
        "dynamic_backlash",
    ),
    ("small_atan", "src/model/geometry.rs", "small_atan"),
    ("small_sin_cos", "src/model/geometry.rs", "small_sin_cos"),
    ("excitation", "src/model/rhs.rs", "excitation"),
    ("dead_zone", "src/model/backlash.rs", "dead_zone"),
    (
        "bearing_clearance",
        "src/model/backlash.rs",
        "bearing_clearance",
    ),
    (
        "bearing_damping_gate",
        "src/model/backlash.rs",
        "bearing_damping_gate",
    ),
    ("friction_arms", "src/model/friction.rs", "friction_arms"),
    (
        "direction_coefficient",
        "src/model/friction.rs",
        "direction_coefficient",
    ),
    (
        "friction_coefficient",
        "src/model/friction.rs",
        "friction_coefficient",
    ),
    ("pair_friction", "src/model/friction.rs", "pair_friction"),
    ("tooth_friction", "src/model/friction.rs", "tooth_friction"),
    ("classify", "src/model/rhs.rs", "classify"),
    ("evaluate", "src/model/rhs.rs", "evaluate"),
    ("rhs", "src/model/rhs.rs", "rhs"),
    ("phase", "src/integrate/mod.rs", "phase"),
    ("rk4_step", "src/integrate/mod.rs", "rk4_step"),
    ("wm_cycle_phase", "src/model/backlash.rs", "wm_cycle_phase"),
    ("bounded", "src/integrate/mod.rs", "bounded"),
    ("accumulate", "src/sweep/records.rs", "record"),
    (
        "scaled_difference",
        "src/analysis/lyapunov.rs",
        "scaled_difference",
    ),
    ("renormalise", "src/analysis/lyapunov.rs", "renormalise"),
];

#[test]
fn every_mirrored_function_exists_in_both() {
    let (module, _) = parse_and_validate("kernel", &kernel_source());
    let wgsl: Vec<String> = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.clone())
        .collect();
    for (wgsl_name, rust_file, rust_name) in MIRRORS {
        assert!(
            wgsl.iter().any(|n| n == wgsl_name),
            "{wgsl_name} missing from the shader"
        );
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rust_file);
        let text = std::fs::read_to_string(&path).expect("rust source");
        assert!(
            text.contains(&format!("fn {rust_name}")),
            "{rust_file} has no fn {rust_name}"
        );
    }
    // And every shader function (but the entry point) is listed as a mirror.
    for name in &wgsl {
        assert!(
            MIRRORS.iter().any(|(w, _, _)| w == name),
            "shader function {name} has no listed Rust mirror"
        );
    }
    assert!(module.entry_points.iter().any(|e| e.name == "main"));
}

fn naga_struct_layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the shader"));
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect(),
        ),
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

#[test]
fn host_structs_match_naga_layout() {
    let (module, _) = parse_and_validate("kernel", &kernel_source());
    type Fields = &'static [(&'static str, usize)];
    let cases: &[(&str, usize, Fields)] = &[
        (
            "MemberParams",
            std::mem::size_of::<MemberParamsGpu>(),
            MemberParamsGpu::FIELDS,
        ),
        (
            "MemberState",
            std::mem::size_of::<MemberStateGpu>(),
            MemberStateGpu::FIELDS,
        ),
        (
            "DispatchInfo",
            std::mem::size_of::<DispatchInfoGpu>(),
            DispatchInfoGpu::FIELDS,
        ),
    ];
    for (name, size, fields) in cases {
        let (span, members) = naga_struct_layout(&module, name);
        assert_eq!(
            span as usize, *size,
            "{name}: WGSL size {span}, Rust size {size}"
        );
        assert_eq!(members.len(), fields.len(), "{name}: field count");
        for ((wgsl_name, wgsl_offset), (rust_name, rust_offset)) in
            members.iter().zip(fields.iter())
        {
            assert_eq!(wgsl_name, rust_name, "{name}: field order");
            assert_eq!(
                *wgsl_offset as usize, *rust_offset,
                "{name}.{wgsl_name}: offset"
            );
        }
    }
}
