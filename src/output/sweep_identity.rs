//! What makes sweep files parts of one sweep ([`SweepIdentity`]: the
//! configuration, the grid's axes, what the plan keeps per member), the part
//! of the grid a file holds and how it ended, read from its `sweep` metadata
//! ([`read_sweep_parts`]).

use std::collections::BTreeMap;
use std::path::Path;

use super::schema::MemberSummary;
use super::sweep_file::{damaged, not_mcap};
use super::OutputError;
use crate::model::shortened;
use crate::model::Config;
use crate::sweep::RunPlan;

/// What makes sweep files parts of one sweep: the resolved configuration, the
/// grid's axes and what the plan keeps per member. Written as the metadata
/// record `sweep`, with the file's part of the grid and its status.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepIdentity {
    pub config_toml: String,
    pub models: Vec<String>,
    /// The grid's axes, continuation and starts ([`crate::sweep::Grid::describe`]).
    pub grid: String,
    pub poincare_k: u32,
    pub lyapunov: bool,
    pub series_per_cycle: u32,
}

/// The grid description of a file written before any key could be an axis
/// (speeds, Ra and D as three lists).
fn grid_of_three_lists(get: impl Fn(&str) -> Option<String>) -> Option<String> {
    let speeds = get("speeds_rpm")?;
    let ras = get("ras_um")?;
    let dims = get("dims")?;
    Some(format!(
        "run.speed_rpm={speeds}\nsurface.ra_um={ras}\nsurface.dim={dims}"
    ))
}

impl SweepIdentity {
    /// The grid this identity describes.
    pub fn grid(&self) -> Result<(crate::sweep::Grid, Config), OutputError> {
        let config = Config::from_toml(&self.config_toml)
            .map_err(|error| OutputError::UnreadableConfiguration { error })?;
        let models = self
            .models
            .iter()
            .map(|m| {
                crate::model::Variant::from_name(m)
                    .ok_or_else(|| OutputError::UnknownModel { model: m.clone() })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let grid = crate::sweep::Grid::from_description(models, &self.grid, &config)
            .map_err(OutputError::Grid)?;
        Ok((grid, config))
    }

    pub fn new(grid: &crate::sweep::Grid, base: &Config, plan: &RunPlan) -> SweepIdentity {
        SweepIdentity {
            config_toml: base.to_toml(),
            models: grid.models.iter().map(|m| m.name().to_string()).collect(),
            grid: grid.describe(),
            poincare_k: plan.poincare_k,
            lyapunov: plan.lyapunov.is_some(),
            series_per_cycle: plan.series_per_cycle,
        }
    }

    pub(super) fn entries(&self) -> BTreeMap<String, String> {
        [
            ("models", self.models.join(",")),
            // One line (the start attachment holds a `key=value` per line):
            // no axis, continuation or start text holds a '|'.
            ("grid", self.grid.replace('\n', "|")),
            ("axes", self.axis_names().join(",")),
            ("poincare_k", self.poincare_k.to_string()),
            ("lyapunov", self.lyapunov.to_string()),
            ("series_per_cycle", self.series_per_cycle.to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }

    pub(super) fn from_entries(
        entries: &BTreeMap<String, String>,
        config_toml: String,
    ) -> Option<SweepIdentity> {
        let get = |k: &str| entries.get(k).map(String::as_str);
        Some(SweepIdentity {
            config_toml,
            models: get("models")?.split(',').map(str::to_string).collect(),
            grid: match get("grid") {
                Some(grid) => grid.replace('|', "\n"),
                None => grid_of_three_lists(|k| get(k).map(str::to_string))?,
            },
            poincare_k: get("poincare_k")?.parse().ok()?,
            lyapunov: get("lyapunov")?.parse().ok()?,
            series_per_cycle: get("series_per_cycle")?.parse().ok()?,
        })
    }

    /// The swept keys in grid order (the `axes` metadata entry: what each
    /// member's `axis_values` hold).
    pub fn axis_names(&self) -> Vec<&str> {
        self.grid
            .lines()
            .filter_map(|l| l.split_once('='))
            .map(|(k, _)| k)
            .filter(|k| *k != "continuation" && *k != "starts")
            .collect()
    }

    /// What differs from `other`, one phrase per difference (empty: the same
    /// sweep), each naming the option (or key) and both values: `this` and
    /// `that` say whose each is ("in the file", "given": "--cycles
    /// (run.recorded_cycles): 5 in the file, 6 given").
    pub fn differences(&self, other: &SweepIdentity, [this, that]: [&str; 2]) -> Vec<String> {
        let phrase = |option: &str, a: &str, b: &str| {
            format!("{option}: {} {this}, {} {that}", shortened(a), shortened(b))
        };
        let mut out = config_differences(&self.config_toml, &other.config_toml)
            .into_iter()
            .map(|(key, a, b)| phrase(&key, &a, &b))
            .collect::<Vec<_>>();
        if self.models != other.models {
            out.push(phrase(
                "--model",
                &self.models.join(", "),
                &other.models.join(", "),
            ));
        }
        out.extend(
            grid_differences(&self.grid, &other.grid)
                .into_iter()
                .map(|(option, a, b)| phrase(&option, &a, &b)),
        );
        let on_off = |on: bool| if on { "on" } else { "off" }.to_string();
        let series = |n: u32| match n {
            0 => "none".to_string(),
            n => format!("{n} samples a cycle"),
        };
        for (option, a, b) in [
            (
                "--poincare",
                self.poincare_k.to_string(),
                other.poincare_k.to_string(),
            ),
            ("--lyapunov", on_off(self.lyapunov), on_off(other.lyapunov)),
            (
                "the DTE series (--spectrum)",
                series(self.series_per_cycle),
                series(other.series_per_cycle),
            ),
        ] {
            if a != b {
                out.push(phrase(option, &a, &b));
            }
        }
        out
    }
}

/// The option that sets configuration key `key` on the command line, if one does.
fn option_of_key(key: &str) -> Option<&'static str> {
    Some(match key {
        "run.recorded_cycles" => "--cycles",
        "run.transient_cycles" => "--transient",
        "run.steps_per_cycle" => "--steps-per-cycle",
        "run.speed_rpm" => "--speed",
        "run.model" => "--model",
        "surface.ra_1_um" | "surface.ra_2_um" => "--ra",
        "surface.dim_1" | "surface.dim_2" => "--dim",
        _ => return None,
    })
}

/// The configuration keys whose values differ between two resolved
/// configurations (TOML), as ("key (--flag)", this value, that value).
fn config_differences(this: &str, that: &str) -> Vec<(String, String, String)> {
    if this == that {
        return Vec::new();
    }
    let flat = |text: &str| -> BTreeMap<String, String> {
        let table: toml::Table = toml::from_str(text).unwrap_or_default();
        let mut out = BTreeMap::new();
        for (section, value) in table {
            match value {
                toml::Value::Table(fields) => {
                    for (field, value) in fields {
                        out.insert(format!("{section}.{field}"), value.to_string());
                    }
                }
                other => {
                    out.insert(section, other.to_string());
                }
            }
        }
        out
    };
    let (a, b) = (flat(this), flat(that));
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let absent = || "(absent)".to_string();
    let differing: Vec<(String, String, String)> = keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            let name = match option_of_key(k) {
                Some(option) => format!("{option} ({k})"),
                None => k.clone(),
            };
            (
                name,
                a.get(k).cloned().unwrap_or_else(absent),
                b.get(k).cloned().unwrap_or_else(absent),
            )
        })
        .collect();
    if differing.is_empty() {
        // Equal values written otherwise (a file of another version).
        return vec![(
            "the configuration".to_string(),
            "one text".to_string(),
            "another".to_string(),
        )];
    }
    differing
}

/// The grid lines (axes, continuation, starts) that differ, as (the option
/// and key, this value, that value).
fn grid_differences(this: &str, that: &str) -> Vec<(String, String, String)> {
    if this == that {
        return Vec::new();
    }
    let lines = |text: &str| -> Vec<(String, String)> {
        text.lines()
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    let (a, b) = (lines(this), lines(that));
    let get = |lines: &[(String, String)], key: &str| {
        lines.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    };
    let option = |key: &str| match key {
        "continuation" => "--continuation".to_string(),
        "starts" => "the starts (--initial, --initial-grid)".to_string(),
        "run.speed_rpm" => "--speed (run.speed_rpm)".to_string(),
        "surface.ra_um" => "--ra (surface.ra_um)".to_string(),
        "surface.dim" => "--dim (surface.dim)".to_string(),
        key => format!("--axis {key}"),
    };
    let mut keys: Vec<&str> = a.iter().map(|(k, _)| k.as_str()).collect();
    keys.extend(
        b.iter()
            .map(|(k, _)| k.as_str())
            .filter(|k| get(&a, k).is_none()),
    );
    let not_swept = || "not swept".to_string();
    let mut out: Vec<(String, String, String)> = keys
        .into_iter()
        .filter(|k| get(&a, k) != get(&b, k))
        .map(|k| {
            (
                option(k),
                get(&a, k).unwrap_or_else(not_swept),
                get(&b, k).unwrap_or_else(not_swept),
            )
        })
        .collect();
    if out.is_empty() {
        let order = |lines: &[(String, String)]| {
            lines
                .iter()
                .map(|(k, _)| k.as_str())
                .filter(|k| *k != "continuation" && *k != "starts")
                .collect::<Vec<_>>()
                .join(", ")
        };
        out.push(("the order of the axes".to_string(), order(&a), order(&b)));
    }
    out
}

/// Which part of the grid a file was asked to hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    All,
    /// Shard k of n (0-based).
    Shard(u64, u64),
}

impl Part {
    /// "all" or "shard K/N", as the `sweep` metadata writes it.
    pub fn text(self) -> String {
        match self {
            Part::All => "all".to_string(),
            Part::Shard(k, n) => format!("shard {k}/{n}"),
        }
    }

    fn parse(text: &str) -> Option<Part> {
        if text == "all" {
            return Some(Part::All);
        }
        let (k, n) = text.strip_prefix("shard ")?.split_once('/')?;
        Some(Part::Shard(k.parse().ok()?, n.parse().ok()?))
    }
}

/// How a sweep file ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Complete,
    /// Stopped (Ctrl-C, SIGTERM) with the completed members kept.
    Interrupted,
}

impl Status {
    pub(super) fn name(self) -> &'static str {
        match self {
            Status::Complete => "complete",
            Status::Interrupted => "interrupted",
        }
    }
}

/// A sweep file's identity, part, status and the members it holds.
#[derive(Clone, Debug)]
pub struct SweepParts {
    pub identity: SweepIdentity,
    /// The `provenance` metadata.
    pub provenance: BTreeMap<String, String>,
    pub part: Part,
    pub status: Status,
    pub members: std::collections::BTreeSet<u64>,
}

/// Reads the `sweep` metadata, the configuration and the member indices of a
/// sweep file; an error names what is missing or damaged.
pub fn read_sweep_parts(path: &Path) -> Result<SweepParts, OutputError> {
    let bytes = super::reader::read_verified(path)?;
    sweep_parts_of(&bytes, path)
}

/// [`read_sweep_parts`] of `bytes` already read (and verified) from `path`.
pub fn sweep_parts_of(bytes: &[u8], path: &Path) -> Result<SweepParts, OutputError> {
    use prost::Message;
    let mut config_toml = None;
    let mut entries = None;
    let mut provenance = BTreeMap::new();
    for record in mcap::read::LinearReader::new(bytes).map_err(not_mcap(path))? {
        match record.map_err(damaged(path))? {
            mcap::records::Record::Attachment { header, data, .. }
                if header.name == "config.toml" =>
            {
                config_toml = Some(String::from_utf8_lossy(&data).to_string());
            }
            mcap::records::Record::Metadata(m) if m.name == "sweep" => entries = Some(m.metadata),
            mcap::records::Record::Metadata(m) if m.name == "provenance" => provenance = m.metadata,
            _ => {}
        }
    }
    let path_buf = || path.to_path_buf();
    let (Some(config_toml), Some(entries)) = (config_toml, entries) else {
        return Err(OutputError::UnfinishedSweep { path: path_buf() });
    };
    let identity = SweepIdentity::from_entries(&entries, config_toml)
        .ok_or_else(|| OutputError::UnreadableSweepMetadata { path: path_buf() })?;
    let part = part_of(&entries, path)?;
    let status = match entries.get("status").map(String::as_str) {
        Some("complete") => Status::Complete,
        Some("interrupted") => Status::Interrupted,
        other => {
            return Err(OutputError::UnknownStatus {
                path: path_buf(),
                status: other.map(str::to_string),
            })
        }
    };
    let mut members = std::collections::BTreeSet::new();
    for message in mcap::MessageStream::new(bytes).map_err(not_mcap(path))? {
        let message = message.map_err(damaged(path))?;
        if message.channel.topic == "/sweep/member" {
            members.insert(MemberSummary::decode(&message.data[..])?.index);
        }
    }
    Ok(SweepParts {
        identity,
        provenance,
        part,
        status,
        members,
    })
}

/// The part of the grid named in a `sweep` metadata record or start attachment.
pub(super) fn part_of(
    entries: &BTreeMap<String, String>,
    path: &Path,
) -> Result<Part, OutputError> {
    let text = entries.get("part").ok_or_else(|| OutputError::NoPart {
        path: path.to_path_buf(),
    })?;
    Part::parse(text).ok_or_else(|| OutputError::UnreadablePart {
        path: path.to_path_buf(),
        part: text.clone(),
    })
}
