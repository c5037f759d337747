//! The WGSL side without a GPU: every module parses and validates with naga,
//! every mirrored function exists in both the shader and the Rust sources, the
//! buffer structs are generated from the host structs only (never also written
//! by hand), and naga's layout of the generated WGSL matches the Rust offsets.

use gearsweep::backend::gpu::layout::{double, single, state_alias, GeneratedStruct, Precision};
use gearsweep::backend::gpu::shader::{
    code_constants, header_for, kernel_source_for, mesh_state_constants, modules_for,
    INTEGRATE_WGSL, MODEL_WGSL, REAL_F32_WGSL, REAL_F64_WGSL, SWEEP_WGSL,
};

const PRECISIONS: [Precision; 2] = [Precision::F32, Precision::F64];

/// The buffer structs of `precision`, as the tests see them.
fn generated_structs(precision: Precision) -> Vec<GeneratedStruct> {
    match precision {
        Precision::F32 => single::generated_structs(),
        Precision::F64 => double::generated_structs(),
    }
}

fn state_alias_of(precision: Precision) -> String {
    match precision {
        Precision::F32 => state_alias::<f32>(),
        Precision::F64 => state_alias::<f64>(),
    }
}

/// Parses and validates with naga; f64 needs the FLOAT64 capability (what
/// wgpu grants a device opened with SHADER_F64), f32 needs none.
fn parse_and_validate(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    let capabilities = if source.contains("alias Real = f64;") {
        naga::valid::Capabilities::FLOAT64
    } else {
        naga::valid::Capabilities::empty()
    };
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    (module, info)
}

#[test]
fn every_wgsl_module_parses_and_validates() {
    for precision in PRECISIONS {
        for (name, source) in modules_for(precision) {
            parse_and_validate(&format!("{name} ({})", precision.name()), &source);
        }
    }
}

#[test]
fn the_f32_kernel_needs_no_float64_capability() {
    // The default kernel must run on any adapter: it may not use f64 at all.
    let source = kernel_source_for(Precision::F32);
    let module = naga::front::wgsl::parse_str(&source).expect("parses");
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .expect("the f32 kernel validates without FLOAT64");
    let code: String = source
        .lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        !code
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .any(|t| t == "f64"),
        "the f32 kernel names f64"
    );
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
    ("centre_offsets", "src/model/geometry.rs", "centre_offsets"),
    ("gamma_rate", "src/model/geometry.rs", "gamma_rate"),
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

/// The f64 kernel's own scalar functions (shaders/real_f64.wgsl) and their
/// Rust twins.
const REAL_MIRRORS: &[(&str, &str, &str)] = &[
    ("exp_real", "src/backend/gpu/real64.rs", "exp_real"),
    ("log_real", "src/backend/gpu/real64.rs", "log_real"),
    ("tanh_real", "src/backend/gpu/real64.rs", "tanh_real"),
    ("sin_real", "src/backend/gpu/real64.rs", "sin_real"),
    ("sin_real4", "src/backend/gpu/real64.rs", "sin_real4"),
    ("log_scale", "src/backend/gpu/real64.rs", "log_scale"),
    ("cycle_phase4", "src/model/backlash.rs", "wm_cycle_phase"),
];

#[test]
fn every_mirrored_function_exists_in_both() {
    let (module, _) = parse_and_validate("kernel", &kernel_source_for(Precision::F64));
    let wgsl: Vec<String> = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.clone())
        .collect();
    for (wgsl_name, rust_file, rust_name) in MIRRORS.iter().chain(REAL_MIRRORS) {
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
            MIRRORS
                .iter()
                .chain(REAL_MIRRORS)
                .any(|(w, _, _)| w == name),
            "shader function {name} has no listed Rust mirror"
        );
    }
    assert!(module.entry_points.iter().any(|e| e.name == "main"));
}

/// The comment lines directly above `fn NAME` in `text` (Rust `///` doc and
/// attribute lines, or WGSL `//` lines), joined.
fn comment_above(text: &str, name: &str) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().position(|l| {
        let l = l.trim_start();
        let l = l.strip_prefix("pub ").unwrap_or(l);
        l.starts_with(&format!("fn {name}(")) || l.starts_with(&format!("fn {name}<"))
    })?;
    let above = lines[..at]
        .iter()
        .rev()
        .map(|l| l.trim())
        .take_while(|l| l.starts_with("//") || l.starts_with("#["))
        .collect::<Vec<_>>();
    Some(above.into_iter().rev().collect::<Vec<_>>().join(" "))
}

#[test]
fn every_mirrored_function_names_its_twin_on_both_sides() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shaders: Vec<(&str, String)> = ["model", "integrate", "sweep", "real_f64"]
        .iter()
        .map(|m| {
            let path = root.join(format!("shaders/{m}.wgsl"));
            (*m, std::fs::read_to_string(path).expect("shader source"))
        })
        .collect();
    let mut missing = Vec::new();
    for (wgsl_name, rust_file, rust_name) in MIRRORS.iter().chain(REAL_MIRRORS) {
        let (module, wgsl_comment) = shaders
            .iter()
            .find_map(|(m, text)| comment_above(text, wgsl_name).map(|c| (*m, c)))
            .unwrap_or_else(|| panic!("fn {wgsl_name} in no shader"));
        // The shader names the Rust function (`model::rhs::evaluate`,
        // `sweep::records::RawAccumulator::record`, …).
        if !(wgsl_comment.contains("Mirror:") && wgsl_comment.contains(&format!("::{rust_name}"))) {
            missing.push(format!(
                "shaders/{module}.wgsl: fn {wgsl_name} does not name {rust_name}"
            ));
        }
        let text = std::fs::read_to_string(root.join(rust_file)).expect("rust source");
        let rust_comment = comment_above(&text, rust_name).unwrap_or_default();
        let twin = format!("Mirror: `{wgsl_name}` in shaders/{module}.wgsl");
        if !rust_comment.contains(&twin) {
            missing.push(format!(
                "{rust_file}: fn {rust_name} does not say \"{twin}\""
            ));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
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

/// naga's layout of `generated.wgsl_name` in `module` equals the host's size,
/// field names, field order and offsets.
fn assert_layout_matches(module: &naga::Module, generated: &GeneratedStruct, source: &str) {
    let name = generated.wgsl_name;
    let (span, members) = naga_struct_layout(module, name);
    assert_eq!(
        span as usize, generated.size_bytes,
        "{source} {name}: WGSL size {span}, Rust size {}",
        generated.size_bytes
    );
    assert_eq!(
        members.len(),
        generated.fields.len(),
        "{source} {name}: field count"
    );
    for ((wgsl_name, wgsl_offset), (rust_name, rust_offset)) in
        members.iter().zip(generated.fields.iter())
    {
        assert_eq!(wgsl_name, rust_name, "{source} {name}: field order");
        assert_eq!(
            *wgsl_offset as usize, *rust_offset,
            "{source} {name}.{wgsl_name}: offset"
        );
    }
}

#[test]
fn generated_structs_have_the_host_layout() {
    // The header alone is a module: the generated text's layout, struct by struct.
    for precision in PRECISIONS {
        let header = header_for(precision);
        let (module, _) = parse_and_validate("header", &header);
        let expected = ["MemberParams", "StageEntry", "MemberState", "DispatchInfo"];
        let generated = generated_structs(precision);
        let names: Vec<&str> = generated.iter().map(|g| g.wgsl_name).collect();
        assert_eq!(names, expected, "the structs the shaders use");
        for generated in &generated {
            let (declaration, _) = parse_and_validate(
                generated.wgsl_name,
                &format!(
                    "alias Real = {};\n{}{}",
                    precision.name(),
                    state_alias_of(precision),
                    generated.declaration
                ),
            );
            assert_layout_matches(&declaration, generated, "declaration");
            assert_layout_matches(&module, generated, "header");
        }
    }
}

#[test]
fn host_structs_match_naga_layout_in_the_kernel() {
    for precision in PRECISIONS {
        let (module, _) = parse_and_validate("kernel", &kernel_source_for(precision));
        for generated in generated_structs(precision) {
            assert_layout_matches(&module, &generated, precision.name());
        }
    }
}

#[test]
fn f64_structs_hold_every_real_in_f64() {
    // The f64 kernel's buffers: no f32 left in any generated declaration.
    for generated in generated_structs(Precision::F64) {
        assert!(
            !generated.declaration.contains("f32"),
            "{} keeps an f32 field:\n{}",
            generated.wgsl_name,
            generated.declaration
        );
    }
}

/// Whether `source` declares `struct name` or `alias name` (whitespace-separated
/// tokens, so `MemberParamsX` does not count).
fn declares(source: &str, keyword: &str, name: &str) -> bool {
    let tokens: Vec<&str> = source
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|t| !t.is_empty())
        .collect();
    tokens.windows(2).any(|w| w[0] == keyword && w[1] == name)
}

#[test]
fn no_generated_struct_is_also_written_by_hand() {
    let sources = [
        ("model.wgsl", MODEL_WGSL),
        ("integrate.wgsl", INTEGRATE_WGSL),
        ("sweep.wgsl", SWEEP_WGSL),
        ("real_f32.wgsl", REAL_F32_WGSL),
        ("real_f64.wgsl", REAL_F64_WGSL),
    ];
    for (file, text) in sources {
        // Comments may name the generated struct; only code counts.
        let code: String = text
            .lines()
            .map(|line| line.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        for generated in generated_structs(Precision::F32) {
            assert!(
                !declares(&code, "struct", generated.wgsl_name),
                "shaders/{file} declares struct {} by hand: it is generated from the Rust struct",
                generated.wgsl_name
            );
        }
        assert!(
            !declares(&code, "alias", "State"),
            "shaders/{file} declares alias State by hand: it is generated from layout::StateGpu"
        );
        for (name, _) in code_constants() {
            assert!(
                !declares(&code, "const", name),
                "shaders/{file} declares const {name} by hand"
            );
        }
        for (name, _) in mesh_state_constants() {
            assert!(
                !declares(&code, "const", name),
                "shaders/{file} declares const {name} by hand"
            );
        }
    }
}

#[test]
fn the_model_source_names_no_scalar_type() {
    // One source for both precisions: the model, the integrator and the kernel
    // write `Real`, never f32 or f64 (comments aside).
    for (file, text) in [
        ("model.wgsl", MODEL_WGSL),
        ("integrate.wgsl", INTEGRATE_WGSL),
        ("sweep.wgsl", SWEEP_WGSL),
    ] {
        let code: String = text
            .lines()
            .map(|line| line.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        for scalar in ["f32", "f64"] {
            assert!(
                !code
                    .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .any(|t| t == scalar),
                "shaders/{file} names {scalar}: write Real"
            );
        }
    }
}

#[test]
fn code_constants_are_distinct_within_each_family() {
    let codes = code_constants();
    for (name, code) in &codes {
        let family = name.split('_').next().unwrap_or(name);
        let clashes = codes
            .iter()
            .filter(|(other, other_code)| {
                other.split('_').next() == Some(family) && other_code == code
            })
            .count();
        assert_eq!(clashes, 1, "{name}: code {code} reused in {family}_*");
    }
    let header = header_for(Precision::F32);
    for (name, code) in codes {
        assert!(
            header.contains(&format!("const {name}: u32 = {code}u;")),
            "{name} missing from the header"
        );
    }
}
