//! MCAP writer (docs/OUTPUT.md): one channel per kind of message, protobuf with its
//! schema, publish_time = log_time, the resolved configuration as an attachment,
//! provenance as metadata, and `finish()` always called. The file is written under
//! `<name>.partial` and renamed only once finished, so no half-written file ever
//! carries the final name.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::schema::Schema;
use super::OutputError;

/// An open MCAP file being written.
pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    partial: PathBuf,
    target: PathBuf,
    sequence: u32,
}

/// A channel added to a [`Recorder`].
#[derive(Clone, Copy, Debug)]
pub struct Channel(u16);

impl Recorder {
    pub fn create(target: &Path) -> Result<Recorder, OutputError> {
        let mut partial = target.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = File::create(&partial).map_err(|error| OutputError::Create {
            path: partial.clone(),
            error,
        })?;
        let writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("gearsweep ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_write("start the MCAP file"))?;
        Ok(Recorder {
            writer,
            partial,
            target: target.to_path_buf(),
            sequence: 0,
        })
    }

    /// Adds the schema of `M` and a protobuf channel on `topic`.
    pub fn channel<M: Schema>(&mut self, topic: &str) -> Result<Channel, OutputError> {
        let schema = self
            .writer
            .add_schema(&M::full_name(), "protobuf", &M::file_descriptor_set())
            .map_err(mcap_write("add an MCAP schema"))?;
        let id = self
            .writer
            .add_channel(schema, topic, "protobuf", &BTreeMap::new())
            .map_err(mcap_write("add an MCAP channel"))?;
        Ok(Channel(id))
    }

    /// Writes one message with log_time = publish_time = `time_ns`.
    pub fn write<M: Schema>(
        &mut self,
        channel: Channel,
        time_ns: u64,
        message: &M,
    ) -> Result<(), OutputError> {
        self.write_raw(channel, time_ns, &message.encode_to_vec())
    }

    /// Writes an already encoded message (copied from another file).
    pub fn write_raw(
        &mut self,
        channel: Channel,
        time_ns: u64,
        data: &[u8],
    ) -> Result<(), OutputError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel.0,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(mcap_write("write an MCAP message"))
    }

    pub fn attach(
        &mut self,
        name: &str,
        media_type: &str,
        data: &[u8],
        time_ns: u64,
    ) -> Result<(), OutputError> {
        let attachment = mcap::Attachment {
            log_time: time_ns,
            create_time: time_ns,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: std::borrow::Cow::Borrowed(data),
        };
        self.writer
            .attach(&attachment)
            .map_err(mcap_write("write an MCAP attachment"))
    }

    pub fn metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), OutputError> {
        let metadata = mcap::records::Metadata {
            name: name.to_string(),
            metadata: entries,
        };
        self.writer
            .write_metadata(&metadata)
            .map_err(mcap_write("write MCAP metadata"))
    }

    /// Writes the summary, flushes and renames `<name>.partial` to `<name>`.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        self.writer
            .finish()
            .map_err(mcap_write("finish the MCAP file"))?;
        let Recorder {
            writer,
            partial,
            target,
            ..
        } = self;
        let mut inner = writer.into_inner();
        std::io::Write::flush(&mut inner).map_err(|error| OutputError::Flush { error })?;
        drop(inner);
        if let Err(error) = std::fs::rename(&partial, &target) {
            return Err(OutputError::Rename {
                from: partial,
                to: target,
                error,
            });
        }
        Ok(target)
    }

    /// Drops the unfinished file.
    pub fn abandon(self) {
        let partial = self.partial.clone();
        drop(self);
        let _ = std::fs::remove_file(partial);
    }
}

/// The error of a failed MCAP writer call: `cannot {action}: {error}`.
fn mcap_write(action: &'static str) -> impl FnOnce(mcap::McapError) -> OutputError {
    move |error| OutputError::McapWrite { action, error }
}
