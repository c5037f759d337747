//! The checked-in `proto/` files are what `examples/proto.rs` renders from
//! the descriptors the MCAP files carry, and every message declared with
//! `proto_message!` has one. After a schema change: `cargo run --example proto`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

#[path = "../examples/proto.rs"]
mod generator;

fn proto_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("proto")
}

fn files_under(dir: &Path, base: &Path, out: &mut BTreeSet<String>) {
    for entry in std::fs::read_dir(dir).expect("proto/ is readable") {
        let path = entry.expect("proto/ entries are readable").path();
        if path.is_dir() {
            files_under(&path, base, out);
        } else if path.extension().is_some_and(|e| e == "proto") {
            let relative = path.strip_prefix(base).expect("under proto/");
            out.insert(relative.to_string_lossy().replace('\\', "/"));
        }
    }
}

#[test]
fn checked_in_proto_files_are_what_the_generator_writes() {
    let rendered = generator::render_all(generator::SCHEMA_SOURCE);
    let mut checked_in = BTreeSet::new();
    files_under(&proto_dir(), &proto_dir(), &mut checked_in);
    let generated: BTreeSet<String> = rendered.keys().cloned().collect();
    assert_eq!(
        checked_in, generated,
        "proto/ holds other files than the generator writes: run `cargo run --example proto`"
    );
    for (name, text) in &rendered {
        let on_disk = std::fs::read_to_string(proto_dir().join(name)).expect("the file reads");
        assert_eq!(
            &on_disk, text,
            "proto/{name} differs from the descriptors: run `cargo run --example proto`"
        );
    }
}

#[test]
fn every_declared_gearsweep_message_has_a_proto_file_with_its_docs() {
    let source = generator::SCHEMA_SOURCE;
    let declared: Vec<&str> = source
        .split("proto_message! {")
        .skip(1)
        .filter_map(|block| {
            block
                .lines()
                .map(str::trim)
                .find(|l| !l.starts_with("///") && l.ends_with('{'))
                .map(|l| l.trim_end_matches('{').trim())
        })
        .collect();
    assert!(declared.len() >= 10, "found {declared:?}");
    let rendered = generator::render_all(source);
    for name in &declared {
        let text = rendered
            .get(&format!("gearsweep/{name}.proto"))
            .unwrap_or_else(|| panic!("no proto file for {name}: add it to generator::schemas()"));
        assert!(text.contains(&format!("message {name} {{")), "{name}");
    }
    // Field docs travel: the class field says which words it holds.
    let member = &rendered["gearsweep/MemberSummary.proto"];
    assert!(
        member.contains("  // \"period-n\", \"quasi-periodic\""),
        "{member}"
    );
    assert!(
        member.contains("  repeated double axis_values = 34;"),
        "{member}"
    );
}
