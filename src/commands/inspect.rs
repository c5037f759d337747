//! `gearsweep inspect FILE`: what a gearsweep MCAP file holds (channels and
//! counts, time range, attachments, the run's configuration and provenance), or
//! that it is truncated or corrupt, and what of it can still be read.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Result};

use gearsweep::model::InvalidParameter;
use gearsweep::output::reader;
use gearsweep::output::sweep_file::recovered_parts_of;

use crate::cli::UsageError;
use serde_json::json;

use crate::commands::out::{json, outln};

/// Messages per topic in the chunks whose CRC verified, in file order, and
/// the check that failed first, if any (the scan stops there): the one
/// verified reading every command uses ([`reader::for_each_verified_record`]).
fn scan(bytes: &[u8]) -> (BTreeMap<String, u64>, Option<mcap::McapError>) {
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut counts = BTreeMap::new();
    let outcome = reader::for_each_verified_record(bytes, |record| match record {
        mcap::records::Record::Channel(channel) => {
            topics.insert(channel.id, channel.topic);
        }
        mcap::records::Record::Message { header, .. } => {
            let topic = topics
                .get(&header.channel_id)
                .cloned()
                .unwrap_or_else(|| format!("(unknown channel {})", header.channel_id));
            *counts.entry(topic).or_insert(0) += 1;
        }
        _ => {}
    });
    (counts, outcome.err())
}

pub fn run(path: &Path) -> Result<()> {
    let mut doc = serde_json::Map::new();
    let result = inspect(path, &mut doc);
    doc.insert("command".into(), json!("inspect"));
    doc.insert("file".into(), json!(path.display().to_string()));
    doc.insert("verified".into(), json!(result.is_ok()));
    if doc.contains_key("bytes") {
        json(&serde_json::Value::Object(doc));
    }
    result
}

/// Prints what `path` holds and fills `doc` with the same (the `--json`
/// document, docs/OUTPUT.md).
fn inspect(path: &Path, doc: &mut serde_json::Map<String, serde_json::Value>) -> Result<()> {
    // A device, a FIFO or an oversized file is refused before it is read.
    let bytes = reader::read_bounded(path).map_err(|e| {
        UsageError::from(InvalidParameter::refused(
            "FILE",
            path.display(),
            format_args!("cannot read it ({e})"),
        ))
    })?;
    outln!("{}: {} bytes", path.display(), bytes.len());
    doc.insert("bytes".into(), json!(bytes.len()));
    let (counts, scan_error) = scan(&bytes);
    // Not damaged: compressed in a way this build does not read (lz4).
    if let Some(mcap::McapError::UnsupportedCompression(compression)) = &scan_error {
        return Err(gearsweep::output::OutputError::UnsupportedCompression {
            path: path.to_path_buf(),
            compression: compression.clone(),
        }
        .into());
    }
    let scan_error = scan_error.map(|error| error.to_string());
    // The summary is read only from a file that verified whole.
    let summary = match &scan_error {
        None => mcap::Summary::read(&bytes),
        Some(_) => Ok(None),
    };
    let summary = match summary {
        Ok(Some(summary)) if scan_error.is_none() => summary,
        outcome => {
            let why = match (&scan_error, &outcome) {
                (Some(error), _) => format!("a record is damaged ({error})"),
                (None, Err(error)) => format!("no readable summary ({error})"),
                (None, _) => "no summary section: the writer never finished it".to_string(),
            };
            outln!("TRUNCATED OR CORRUPT: {why}");
            doc.insert("problem".into(), json!(why));
            doc.insert("verified_messages".into(), json!(counts));
            doc.insert("scan_error".into(), json!(scan_error));
            outln!("  verified from the start (whole chunks whose CRC matched):");
            for (topic, n) in &counts {
                outln!("    {topic}: {n} messages");
            }
            if let Some(error) = scan_error {
                outln!("  the scan stopped at: {error}");
            }
            if let Ok(parts) = recovered_parts_of(&bytes, path) {
                doc.insert("resumable_members".into(), json!(parts.members.len()));
                let name = path.display().to_string();
                match name.strip_suffix(".partial") {
                    Some(target) if !target.is_empty() => outln!(
                        "  a sweep cut short (the .partial of a killed run): `gearsweep sweep … --resume {target}` keeps the {} members of its complete chunks",
                        parts.members.len()
                    ),
                    _ => outln!(
                        "  a sweep cut short: moved aside as the .partial of a killed run (`mv {name} {name}.partial`), `gearsweep sweep … --resume {name}` keeps the {} members of its complete chunks (`--resume` does not rewrite a finished file that fails its checks)",
                        parts.members.len()
                    ),
                }
            }
            bail!("{} is truncated or corrupt", path.display());
        }
    };

    if let Some(stats) = &summary.stats {
        let span_s = (stats
            .message_end_time
            .saturating_sub(stats.message_start_time)) as f64
            * 1e-9;
        outln!(
            "  {} messages on {} channels, {} attachment(s), {} metadata record(s), log times spanning {span_s:.6} s",
            stats.message_count, stats.channel_count, stats.attachment_count, stats.metadata_count
        );
        doc.insert("messages".into(), json!(stats.message_count));
        doc.insert("log_time_span_s".into(), json!(span_s));
    }
    print_channels(&summary, doc);
    print_metadata(&bytes, &summary, doc);
    super::inspect_classes::print(&bytes, path, doc);
    Ok(())
}

/// The channels in a table whose columns fit the longest topic and schema.
fn print_channels(summary: &mcap::Summary, doc: &mut serde_json::Map<String, serde_json::Value>) {
    let mut channels: Vec<_> = summary.channels.values().collect();
    channels.sort_by_key(|c| c.id);
    let rows: Vec<(&str, u64, String, &str)> = channels
        .iter()
        .map(|channel| {
            let count = summary
                .stats
                .as_ref()
                .and_then(|s| s.channel_message_counts.get(&channel.id))
                .copied()
                .unwrap_or(0);
            let schema = channel
                .schema
                .as_ref()
                .map(|s| format!("{} ({})", s.name, s.encoding))
                .unwrap_or_else(|| "no schema".into());
            (
                channel.topic.as_str(),
                count,
                schema,
                channel.message_encoding.as_str(),
            )
        })
        .collect();
    let topic_width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let count_width = rows
        .iter()
        .map(|r| r.1.to_string().len())
        .max()
        .unwrap_or(0);
    let schema_width = rows.iter().map(|r| r.2.chars().count()).max().unwrap_or(0);
    outln!("  channels:");
    for (topic, count, schema, encoding) in &rows {
        outln!(
            "    {topic:<topic_width$}  {count:>count_width$} messages  {schema:<schema_width$}  {encoding}"
        );
    }
    let channels: Vec<serde_json::Value> = rows
        .iter()
        .map(|(topic, count, schema, encoding)| {
            json!({"topic": topic, "messages": count, "schema": schema, "encoding": encoding})
        })
        .collect();
    doc.insert("channels".into(), json!(channels));
}

/// The metadata records and the attachments (the `[run]` table of the
/// configuration).
fn print_metadata(
    bytes: &[u8],
    summary: &mcap::Summary,
    doc: &mut serde_json::Map<String, serde_json::Value>,
) {
    let mut metadata_doc = serde_json::Map::new();
    let mut attachments = Vec::new();
    for index in &summary.metadata_indexes {
        if let Ok(metadata) = mcap::read::metadata(bytes, index) {
            metadata_doc.insert(metadata.name.clone(), json!(metadata.metadata));
            outln!("  metadata {}:", metadata.name);
            for (key, value) in &metadata.metadata {
                outln!("    {key}: {value}");
            }
        }
    }
    for index in &summary.attachment_indexes {
        outln!(
            "  attachment {} ({}, {} bytes)",
            index.name,
            index.media_type,
            index.data_size
        );
        attachments.push(
            json!({"name": index.name, "media_type": index.media_type, "bytes": index.data_size}),
        );
        if index.name == "config.toml" {
            if let Ok(attachment) = mcap::read::attachment(bytes, index) {
                let text = String::from_utf8_lossy(&attachment.data);
                let run: Vec<&str> = text.lines().skip_while(|l| *l != "[run]").take(8).collect();
                for line in run {
                    outln!("    {line}");
                }
            }
        }
    }
    doc.insert("metadata".into(), json!(metadata_doc));
    doc.insert("attachments".into(), json!(attachments));
}
