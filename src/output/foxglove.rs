//! The Foxglove well-known schemas the record uses (foxglove.RawImage,
//! foxglove.Grid, foxglove.Log), declared here with their protobuf descriptors,
//! field for field as published in github.com/foxglove/schemas
//! (schemas/proto/foxglove/*.proto), so the Image, Grid (3D) and Log panels
//! decode them without a schema of ours.

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto,
    FileDescriptorProto, FileDescriptorSet,
};

use super::schema::Schema;

/// google.protobuf.Timestamp.
#[derive(Clone, Copy, PartialEq, Message)]
pub struct Timestamp {
    #[prost(int64, tag = "1")]
    pub seconds: i64,
    #[prost(int32, tag = "2")]
    pub nanos: i32,
}

impl Timestamp {
    pub fn from_ns(ns: u64) -> Timestamp {
        Timestamp {
            seconds: (ns / 1_000_000_000) as i64,
            nanos: (ns % 1_000_000_000) as i32,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Message)]
pub struct Vector2 {
    #[prost(double, tag = "1")]
    pub x: f64,
    #[prost(double, tag = "2")]
    pub y: f64,
}

#[derive(Clone, Copy, PartialEq, Message)]
pub struct Vector3 {
    #[prost(double, tag = "1")]
    pub x: f64,
    #[prost(double, tag = "2")]
    pub y: f64,
    #[prost(double, tag = "3")]
    pub z: f64,
}

#[derive(Clone, Copy, PartialEq, Message)]
pub struct Quaternion {
    #[prost(double, tag = "1")]
    pub x: f64,
    #[prost(double, tag = "2")]
    pub y: f64,
    #[prost(double, tag = "3")]
    pub z: f64,
    #[prost(double, tag = "4")]
    pub w: f64,
}

#[derive(Clone, Copy, PartialEq, Message)]
pub struct Pose {
    #[prost(message, optional, tag = "1")]
    pub position: Option<Vector3>,
    #[prost(message, optional, tag = "2")]
    pub orientation: Option<Quaternion>,
}

/// foxglove.PackedElementField.NumericType FLOAT64.
pub const NUMERIC_FLOAT64: i32 = 8;

#[derive(Clone, PartialEq, Message)]
pub struct PackedElementField {
    #[prost(string, tag = "1")]
    pub name: String,
    #[prost(fixed32, tag = "2")]
    pub offset: u32,
    /// NumericType.
    #[prost(int32, tag = "3")]
    pub r#type: i32,
}

/// foxglove.Grid: a 2D grid of values, row-major with rows along y.
#[derive(Clone, PartialEq, Message)]
pub struct Grid {
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    #[prost(string, tag = "2")]
    pub frame_id: String,
    #[prost(message, optional, tag = "3")]
    pub pose: Option<Pose>,
    #[prost(fixed32, tag = "4")]
    pub column_count: u32,
    #[prost(message, optional, tag = "5")]
    pub cell_size: Option<Vector2>,
    #[prost(fixed32, tag = "6")]
    pub row_stride: u32,
    #[prost(fixed32, tag = "7")]
    pub cell_stride: u32,
    #[prost(message, repeated, tag = "8")]
    pub fields: Vec<PackedElementField>,
    #[prost(bytes = "vec", tag = "9")]
    pub data: Vec<u8>,
}

/// foxglove.RawImage: an uncompressed image (here `rgb8`, row 0 at the top).
#[derive(Clone, PartialEq, Message)]
pub struct RawImage {
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    #[prost(fixed32, tag = "2")]
    pub width: u32,
    #[prost(fixed32, tag = "3")]
    pub height: u32,
    #[prost(string, tag = "4")]
    pub encoding: String,
    #[prost(fixed32, tag = "5")]
    pub step: u32,
    #[prost(bytes = "vec", tag = "6")]
    pub data: Vec<u8>,
    #[prost(string, tag = "7")]
    pub frame_id: String,
}

/// foxglove.LogLevel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogLevel {
    Info = 2,
    Warning = 3,
    Error = 4,
}

/// foxglove.Log: one line of the run's log.
#[derive(Clone, PartialEq, Message)]
pub struct Log {
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// LogLevel.
    #[prost(int32, tag = "2")]
    pub level: i32,
    #[prost(string, tag = "3")]
    pub message: String,
    #[prost(string, tag = "4")]
    pub name: String,
    #[prost(string, tag = "5")]
    pub file: String,
    #[prost(fixed32, tag = "6")]
    pub line: u32,
}

fn field(name: &str, number: i32, ty: Type, type_name: Option<&str>) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.to_string()),
        number: Some(number),
        label: Some(Label::Optional as i32),
        r#type: Some(ty as i32),
        type_name: type_name.map(str::to_string),
        json_name: Some(name.to_string()),
        ..Default::default()
    }
}

fn repeated(mut f: FieldDescriptorProto) -> FieldDescriptorProto {
    f.label = Some(Label::Repeated as i32);
    f
}

fn message(name: &str, field: Vec<FieldDescriptorProto>) -> DescriptorProto {
    DescriptorProto {
        name: Some(name.to_string()),
        field,
        ..Default::default()
    }
}

fn enumeration(name: &str, values: &[(&str, i32)]) -> EnumDescriptorProto {
    EnumDescriptorProto {
        name: Some(name.to_string()),
        value: values
            .iter()
            .map(|(n, v)| EnumValueDescriptorProto {
                name: Some(n.to_string()),
                number: Some(*v),
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    }
}

const TIMESTAMP: &str = ".google.protobuf.Timestamp";

fn timestamp_file() -> FileDescriptorProto {
    FileDescriptorProto {
        name: Some("google/protobuf/timestamp.proto".to_string()),
        package: Some("google.protobuf".to_string()),
        message_type: vec![message(
            "Timestamp",
            vec![
                field("seconds", 1, Type::Int64, None),
                field("nanos", 2, Type::Int32, None),
            ],
        )],
        syntax: Some("proto3".to_string()),
        ..Default::default()
    }
}

fn doubles(names: &[&str]) -> Vec<FieldDescriptorProto> {
    names
        .iter()
        .enumerate()
        .map(|(i, n)| field(n, i as i32 + 1, Type::Double, None))
        .collect()
}

/// A FileDescriptorSet: the Timestamp file, then one foxglove file holding
/// `messages` and `enums` (every type the schema needs).
fn foxglove_set(
    name: &str,
    messages: Vec<DescriptorProto>,
    enums: Vec<EnumDescriptorProto>,
) -> Vec<u8> {
    let file = FileDescriptorProto {
        name: Some(format!("foxglove/{name}.proto")),
        package: Some("foxglove".to_string()),
        dependency: vec!["google/protobuf/timestamp.proto".to_string()],
        message_type: messages,
        enum_type: enums,
        syntax: Some("proto3".to_string()),
        ..Default::default()
    };
    FileDescriptorSet {
        file: vec![timestamp_file(), file],
    }
    .encode_to_vec()
}

impl Schema for Grid {
    const NAME: &'static str = "Grid";
    fn full_name() -> String {
        "foxglove.Grid".to_string()
    }
    fn descriptor() -> DescriptorProto {
        message(
            "Grid",
            vec![
                field("timestamp", 1, Type::Message, Some(TIMESTAMP)),
                field("frame_id", 2, Type::String, None),
                field("pose", 3, Type::Message, Some(".foxglove.Pose")),
                field("column_count", 4, Type::Fixed32, None),
                field("cell_size", 5, Type::Message, Some(".foxglove.Vector2")),
                field("row_stride", 6, Type::Fixed32, None),
                field("cell_stride", 7, Type::Fixed32, None),
                repeated(field(
                    "fields",
                    8,
                    Type::Message,
                    Some(".foxglove.PackedElementField"),
                )),
                field("data", 9, Type::Bytes, None),
            ],
        )
    }
    fn file_descriptor_set() -> Vec<u8> {
        let mut packed = message(
            "PackedElementField",
            vec![
                field("name", 1, Type::String, None),
                field("offset", 2, Type::Fixed32, None),
                field(
                    "type",
                    3,
                    Type::Enum,
                    Some(".foxglove.PackedElementField.NumericType"),
                ),
            ],
        );
        packed.enum_type = vec![enumeration(
            "NumericType",
            &[
                ("UNKNOWN", 0),
                ("UINT8", 1),
                ("INT8", 2),
                ("UINT16", 3),
                ("INT16", 4),
                ("UINT32", 5),
                ("INT32", 6),
                ("FLOAT32", 7),
                ("FLOAT64", 8),
            ],
        )];
        let pose = message(
            "Pose",
            vec![
                field("position", 1, Type::Message, Some(".foxglove.Vector3")),
                field(
                    "orientation",
                    2,
                    Type::Message,
                    Some(".foxglove.Quaternion"),
                ),
            ],
        );
        foxglove_set(
            "Grid",
            vec![
                Self::descriptor(),
                packed,
                pose,
                message("Vector2", doubles(&["x", "y"])),
                message("Vector3", doubles(&["x", "y", "z"])),
                message("Quaternion", doubles(&["x", "y", "z", "w"])),
            ],
            Vec::new(),
        )
    }
}

impl Schema for RawImage {
    const NAME: &'static str = "RawImage";
    fn full_name() -> String {
        "foxglove.RawImage".to_string()
    }
    fn descriptor() -> DescriptorProto {
        message(
            "RawImage",
            vec![
                field("timestamp", 1, Type::Message, Some(TIMESTAMP)),
                field("width", 2, Type::Fixed32, None),
                field("height", 3, Type::Fixed32, None),
                field("encoding", 4, Type::String, None),
                field("step", 5, Type::Fixed32, None),
                field("data", 6, Type::Bytes, None),
                field("frame_id", 7, Type::String, None),
            ],
        )
    }
    fn file_descriptor_set() -> Vec<u8> {
        foxglove_set("RawImage", vec![Self::descriptor()], Vec::new())
    }
}

impl Schema for Log {
    const NAME: &'static str = "Log";
    fn full_name() -> String {
        "foxglove.Log".to_string()
    }
    fn descriptor() -> DescriptorProto {
        message(
            "Log",
            vec![
                field("timestamp", 1, Type::Message, Some(TIMESTAMP)),
                field("level", 2, Type::Enum, Some(".foxglove.LogLevel")),
                field("message", 3, Type::String, None),
                field("name", 4, Type::String, None),
                field("file", 5, Type::String, None),
                field("line", 6, Type::Fixed32, None),
            ],
        )
    }
    fn file_descriptor_set() -> Vec<u8> {
        foxglove_set(
            "Log",
            vec![Self::descriptor()],
            vec![enumeration(
                "LogLevel",
                &[
                    ("UNKNOWN", 0),
                    ("DEBUG", 1),
                    ("INFO", 2),
                    ("WARNING", 3),
                    ("ERROR", 4),
                    ("FATAL", 5),
                ],
            )],
        )
    }
}

/// A log line at `time_ns` from gearsweep.
pub fn log_line(level: LogLevel, time_ns: u64, message: String) -> Log {
    Log {
        timestamp: Some(Timestamp::from_ns(time_ns)),
        level: level as i32,
        message,
        name: "gearsweep".to_string(),
        file: String::new(),
        line: 0,
    }
}
