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
use crate::commands::out::outln;

/// Messages per topic in the chunks whose CRC verified, in file order, and
/// the check that failed first, if any (the scan stops there): the one
/// verified reading every command uses ([`reader::for_each_verified_record`]).
fn scan(bytes: &[u8]) -> (BTreeMap<String, u64>, Option<String>) {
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
    (counts, outcome.err().map(|error| error.to_string()))
}

pub fn run(path: &Path) -> Result<()> {
    // A device, a FIFO or an oversized file is refused before it is read.
    let bytes = reader::read_bounded(path).map_err(|e| {
        UsageError::from(InvalidParameter::refused(
            "FILE",
            path.display(),
            format_args!("cannot read it ({e})"),
        ))
    })?;
    outln!("{}: {} bytes", path.display(), bytes.len());
    let (counts, scan_error) = scan(&bytes);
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
            outln!("  verified from the start (whole chunks whose CRC matched):");
            for (topic, n) in &counts {
                outln!("    {topic}: {n} messages");
            }
            if let Some(error) = scan_error {
                outln!("  the scan stopped at: {error}");
            }
            if let Ok(parts) = recovered_parts_of(&bytes, path) {
                outln!(
                    "  a sweep cut short (the .partial of a killed run?): `gearsweep sweep … --resume` keeps the {} members of its complete chunks",
                    parts.members.len()
                );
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
    }
    let mut channels: Vec<_> = summary.channels.values().collect();
    channels.sort_by_key(|c| c.id);
    outln!("  channels:");
    for channel in channels {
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
        outln!(
            "    {:<18} {count:>9} messages  {schema}, {}",
            channel.topic,
            channel.message_encoding
        );
    }
    for index in &summary.metadata_indexes {
        if let Ok(metadata) = mcap::read::metadata(&bytes, index) {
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
        if index.name == "config.toml" {
            if let Ok(attachment) = mcap::read::attachment(&bytes, index) {
                let text = String::from_utf8_lossy(&attachment.data);
                let run: Vec<&str> = text.lines().skip_while(|l| *l != "[run]").take(8).collect();
                for line in run {
                    outln!("    {line}");
                }
            }
        }
    }
    Ok(())
}
