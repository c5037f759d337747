//! The WGSL side without a GPU: every module parses and validates with naga,
//! every mirrored function exists in both the shader and the Rust sources, the
//! buffer structs are generated from the host structs only (never also written
//! by hand), and naga's layout of the generated WGSL matches the Rust offsets.

use gearsweep::backend::gpu::layout::{generated_structs, GeneratedStruct, StateGpu};
use gearsweep::backend::gpu::shader::{
    code_constants, header, kernel_source, mesh_state_constants, modules, INTEGRATE_WGSL,
    MODEL_WGSL, SWEEP_WGSL,
};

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
    let shaders: Vec<(&str, String)> = ["model", "integrate", "sweep"]
        .iter()
        .map(|m| {
            let path = root.join(format!("shaders/{m}.wgsl"));
            (*m, std::fs::read_to_string(path).expect("shader source"))
        })
        .collect();
    let mut missing = Vec::new();
    for (wgsl_name, rust_file, rust_name) in MIRRORS {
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
    let header = header();
    let (module, _) = parse_and_validate("header", &header);
    let expected = ["MemberParams", "StageEntry", "MemberState", "DispatchInfo"];
    let generated = generated_structs();
    let names: Vec<&str> = generated.iter().map(|g| g.wgsl_name).collect();
    assert_eq!(names, expected, "the structs the shaders use");
    for generated in &generated {
        let (declaration, _) = parse_and_validate(
            generated.wgsl_name,
            &format!("{}{}", StateGpu::wgsl_alias(), generated.declaration),
        );
        assert_layout_matches(&declaration, generated, "declaration");
        assert_layout_matches(&module, generated, "header");
    }
}

#[test]
fn host_structs_match_naga_layout_in_the_kernel() {
    let (module, _) = parse_and_validate("kernel", &kernel_source());
    for generated in generated_structs() {
        assert_layout_matches(&module, &generated, "kernel");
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
    ];
    for (file, text) in sources {
        // Comments may name the generated struct; only code counts.
        let code: String = text
            .lines()
            .map(|line| line.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        for generated in generated_structs() {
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
    let header = header();
    for (name, code) in codes {
        assert!(
            header.contains(&format!("const {name}: u32 = {code}u;")),
            "{name} missing from the header"
        );
    }
}
