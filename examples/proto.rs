//! Writes `proto/`: one `.proto` file per message the MCAP records carry,
//! rendered from the FileDescriptorSet each schema puts into a file
//! (`Schema::file_descriptor_set`, src/output/schema.rs and
//! src/output/foxglove.rs), with the doc comments of the `proto_message!`
//! declarations. `tests/proto.rs` checks that the checked-in files are what
//! this writes.
//!
//! ```text
//! cargo run --example proto            # writes proto/
//! cargo run --example proto -- DIR     # writes DIR/
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use gearsweep::output::foxglove;
use gearsweep::output::schema::{self, Schema};
use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, EnumDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// Every message type a record holds, by its full name.
pub fn schemas() -> Vec<(String, Vec<u8>)> {
    fn of<M: Schema>() -> (String, Vec<u8>) {
        (M::full_name(), M::file_descriptor_set())
    }
    vec![
        of::<schema::GearState>(),
        of::<schema::PoincarePoint>(),
        of::<schema::RunSummary>(),
        of::<schema::DteSpectrum>(),
        of::<schema::MemberSummary>(),
        of::<schema::MemberSpectrum>(),
        of::<schema::BifurcationPoint>(),
        of::<schema::MemberPoincare>(),
        of::<schema::CheckResult>(),
        of::<schema::PointAttractorSet>(),
        of::<schema::PeriodicOrbit>(),
        of::<schema::OrbitBranchPoint>(),
        of::<schema::OrbitEvent>(),
        of::<foxglove::Grid>(),
        of::<foxglove::RawImage>(),
        of::<foxglove::Log>(),
    ]
}

/// Doc comments of the `proto_message!` declarations in `source`: per
/// message, its own lines and each field's.
#[derive(Default)]
pub struct Docs {
    messages: BTreeMap<String, Vec<String>>,
    fields: BTreeMap<(String, String), Vec<String>>,
}

impl Docs {
    pub fn parse(source: &str) -> Docs {
        let mut docs = Docs::default();
        let mut pending: Vec<String> = Vec::new();
        let mut message: Option<String> = None;
        for line in source.lines().map(str::trim) {
            if let Some(text) = line.strip_prefix("///") {
                pending.push(text.trim().to_string());
            } else if line.starts_with("proto_message!") {
                pending.clear();
                message = None;
            } else if let Some(name) = line.strip_suffix('{').map(str::trim) {
                if !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric()) {
                    docs.messages
                        .insert(name.to_string(), std::mem::take(&mut pending));
                    message = Some(name.to_string());
                }
            } else if let (Some(m), Some((field, _))) = (&message, line.split_once(':')) {
                if line.contains(" as ") {
                    let key = (m.clone(), field.trim().to_string());
                    docs.fields.insert(key, std::mem::take(&mut pending));
                }
            } else {
                pending.clear();
            }
        }
        docs
    }
}

fn scalar(ty: Type) -> &'static str {
    match ty {
        Type::Double => "double",
        Type::Float => "float",
        Type::Int64 => "int64",
        Type::Uint64 => "uint64",
        Type::Int32 => "int32",
        Type::Fixed64 => "fixed64",
        Type::Fixed32 => "fixed32",
        Type::Bool => "bool",
        Type::String => "string",
        Type::Bytes => "bytes",
        Type::Uint32 => "uint32",
        Type::Sfixed32 => "sfixed32",
        Type::Sfixed64 => "sfixed64",
        Type::Sint32 => "sint32",
        Type::Sint64 => "sint64",
        Type::Group | Type::Message | Type::Enum => "",
    }
}

fn comment(out: &mut String, indent: &str, lines: &[String]) {
    for line in lines {
        out.push_str(&format!("{indent}// {line}\n").replace(" \n", "\n"));
    }
}

fn render_enum(out: &mut String, indent: &str, e: &EnumDescriptorProto) {
    out.push_str(&format!("{indent}enum {} {{\n", e.name()));
    for v in &e.value {
        out.push_str(&format!("{indent}  {} = {};\n", v.name(), v.number()));
    }
    out.push_str(&format!("{indent}}}\n"));
}

fn render_message(out: &mut String, package: &str, m: &DescriptorProto, docs: &Docs) {
    let own = package == schema::PACKAGE;
    if own {
        comment(
            out,
            "",
            docs.messages.get(m.name()).map_or(&[][..], Vec::as_slice),
        );
    }
    out.push_str(&format!("message {} {{\n", m.name()));
    for e in &m.enum_type {
        render_enum(out, "  ", e);
    }
    for f in &m.field {
        if own {
            let key = (m.name().to_string(), f.name().to_string());
            comment(
                out,
                "  ",
                docs.fields.get(&key).map_or(&[][..], Vec::as_slice),
            );
        }
        let ty = match f.r#type() {
            Type::Message | Type::Enum => {
                let name = f.type_name().trim_start_matches('.');
                name.strip_prefix(&format!("{package}."))
                    .unwrap_or(name)
                    .to_string()
            }
            other => scalar(other).to_string(),
        };
        let label = if f.label() == Label::Repeated {
            "repeated "
        } else {
            ""
        };
        out.push_str(&format!("  {label}{ty} {} = {};\n", f.name(), f.number()));
    }
    out.push_str("}\n");
}

/// One file of a descriptor set as `.proto` text.
pub fn render_file(file: &FileDescriptorProto, docs: &Docs) -> String {
    let mut out = String::from(
        "// Generated by `cargo run --example proto` from the descriptors gearsweep\n\
         // writes into every MCAP file (src/output/schema.rs, src/output/foxglove.rs).\n\
         // Do not edit: tests/proto.rs checks this file against the generator.\n",
    );
    out.push_str(&format!("syntax = \"{}\";\n\n", file.syntax()));
    out.push_str(&format!("package {};\n", file.package()));
    for dependency in &file.dependency {
        out.push_str(&format!("\nimport \"{dependency}\";\n"));
    }
    for e in &file.enum_type {
        out.push('\n');
        render_enum(&mut out, "", e);
    }
    for m in &file.message_type {
        out.push('\n');
        render_message(&mut out, file.package(), m, docs);
    }
    out
}

/// Every `.proto` file by its path under `proto/` (google's well-known
/// `timestamp.proto` is protoc's own and left out).
pub fn render_all(schema_source: &str) -> BTreeMap<String, String> {
    let docs = Docs::parse(schema_source);
    let mut files = BTreeMap::new();
    for (name, set) in schemas() {
        let set = FileDescriptorSet::decode(&set[..])
            .unwrap_or_else(|e| panic!("invariant: {name}'s descriptor set decodes: {e}"));
        for file in set.file {
            if file.name().starts_with("google/") {
                continue;
            }
            files.insert(file.name().to_string(), render_file(&file, &docs));
        }
    }
    files
}

/// The schema source the doc comments come from.
pub const SCHEMA_SOURCE: &str = include_str!("../src/output/schema.rs");

#[allow(dead_code)]
fn main() -> std::io::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "proto".to_string());
    for (name, text) in render_all(SCHEMA_SOURCE) {
        let path = Path::new(&dir).join(&name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(&path, text)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
