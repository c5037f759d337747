//! What a `.partial` left by a killed run still holds: the messages of its
//! complete chunks, CRC-checked, and its identity and members
//! ([`recovered_parts_of`]), for `--resume` and `inspect`.

use std::collections::BTreeMap;
use std::path::Path;

use super::schema::MemberSummary;
use super::sweep_file::START_ATTACHMENT;
use super::sweep_identity::{part_of, Status, SweepIdentity, SweepParts};
use super::OutputError;

/// One message of a `.partial` left by a killed run.
pub struct RecoveredMessage {
    pub topic: String,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// What a `.partial` left by a killed run still holds: the messages of its
/// complete chunks (each chunk's CRC checked before any of its records is
/// taken) up to the first record that ends early or fails a check, and its
/// attachments (each with its CRC) up to there.
pub struct Recovered {
    pub messages: Vec<RecoveredMessage>,
    pub attachments: BTreeMap<String, Vec<u8>>,
    /// What ended the read (None: the file is whole).
    pub end: Option<mcap::McapError>,
}

/// Reads a `.partial` as [`Recovered`] describes. The sweep writer closes
/// chunks only between members ([`CHUNK_BYTES`]), so the messages hold whole
/// members.
pub fn recovered_messages(bytes: &[u8]) -> Recovered {
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut messages = Vec::new();
    let mut attachments = BTreeMap::new();
    let end = super::reader::for_each_verified_record(bytes, |record| match record {
        mcap::records::Record::Channel(channel) => {
            topics.insert(channel.id, channel.topic);
        }
        mcap::records::Record::Message { header, data } => {
            if let Some(topic) = topics.get(&header.channel_id) {
                messages.push(RecoveredMessage {
                    topic: topic.clone(),
                    log_time: header.log_time,
                    data: data.into_owned(),
                });
            }
        }
        mcap::records::Record::Attachment { header, data, .. } => {
            attachments.insert(header.name, data.into_owned());
        }
        _ => {}
    })
    .err();
    Recovered {
        messages,
        attachments,
        end,
    }
}

/// [`read_sweep_parts`] of the `.partial` `bytes` a killed run left at `path`:
/// the identity and part from its start attachment, the members of its
/// complete chunks, status interrupted.
pub fn recovered_parts_of(bytes: &[u8], path: &Path) -> Result<SweepParts, OutputError> {
    use prost::Message;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(OutputError::NotMcap {
            path: path.to_path_buf(),
            error: mcap::McapError::BadMagic,
        });
    }
    let recovered = recovered_messages(bytes);
    let attachment = |name: &str| {
        recovered
            .attachments
            .get(name)
            .map(|data| String::from_utf8_lossy(data).into_owned())
    };
    let (Some(config_toml), Some(start)) =
        (attachment("config.toml"), attachment(START_ATTACHMENT))
    else {
        return Err(OutputError::UnrecoverablePartial {
            path: path.to_path_buf(),
        });
    };
    let entries: BTreeMap<String, String> = start
        .lines()
        .filter_map(|line| line.split_once('='))
        .map(|(key, value)| (key.to_string(), value.to_string()))
        .collect();
    let identity = SweepIdentity::from_entries(&entries, config_toml).ok_or_else(|| {
        OutputError::UnreadableSweepMetadata {
            path: path.to_path_buf(),
        }
    })?;
    let part = part_of(&entries, path)?;
    let mut members = std::collections::BTreeSet::new();
    for message in &recovered.messages {
        if message.topic == "/sweep/member" {
            members.insert(MemberSummary::decode(&message.data[..])?.index);
        }
    }
    Ok(SweepParts {
        identity,
        provenance: BTreeMap::new(),
        part,
        status: Status::Interrupted,
        members,
    })
}
