//! MCAP writer (docs/OUTPUT.md): one channel per kind of message, protobuf with its
//! schema, publish_time = log_time, the resolved configuration as an attachment,
//! provenance as metadata, and `finish()` always called. The file is written under
//! `<name>.partial` and renamed only once finished, so no half-written file ever
//! carries the final name. For the whole life of a [`Recorder`] the target is
//! locked ([`OutputLock`], `<name>.lock`): a second writer of the same file
//! is refused at once. The `.partial` is created exclusively, never through a
//! link (docs/RELIABILITY.md).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::lock::OutputLock;
use super::schema::Schema;
use super::OutputError;

/// Where a [`Recorder`] closes its chunks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Chunking {
    /// Whenever a chunk passes the mcap crate's default size (mid-message
    /// group if need be): single runs and merged files, which are never
    /// recovered from their `.partial`.
    BySize,
    /// Only at [`Recorder::close_chunk`]: the caller closes chunks between
    /// groups of messages that belong together (a sweep's members), so every
    /// complete chunk of a `.partial` left by a killed run holds whole groups.
    ByCaller,
}

/// An open MCAP file being written.
///
/// Dropped unfinished (an error returned through `?`, or [`Recorder::abandon`]),
/// it removes its `.partial`, then releases the lock: no caller writes the
/// clean-up by hand. It keeps the `.partial` instead, as after a kill, so
/// that its complete chunks can be resumed, while a panic unwinds and, for a
/// file whose chunks the caller closes ([`Chunking::ByCaller`]: a sweep's
/// record), after a failed write (a full disk, the file size limit).
pub struct Recorder {
    /// None once finished.
    writer: Option<mcap::Writer<BufWriter<File>>>,
    partial: PathBuf,
    target: PathBuf,
    sequence: u32,
    /// Message bytes written since the last [`Recorder::close_chunk`].
    bytes_in_chunk: usize,
    /// The `.partial`'s complete chunks are worth keeping after a failed write.
    resumable: bool,
    /// A write failed: the drop keeps the `.partial` when it is `resumable`.
    write_failed: bool,
    /// Dropped last: the file is closed (and renamed or removed) before another
    /// run may take it.
    _lock: OutputLock,
}

/// A channel added to a [`Recorder`].
#[derive(Clone, Copy, Debug)]
pub struct Channel(u16);

/// The chunk compression of a file: zstd, or none (for a reader without
/// zstd). The binary and the Python package take it from
/// `GEARSWEEP_MCAP_COMPRESSION` ([`Compression::from_vars`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    #[default]
    Zstd,
    None,
}

impl Compression {
    /// `GEARSWEEP_MCAP_COMPRESSION=zstd|none` from the variables `lookup`
    /// finds (zstd when unset); another value (lz4 included: this build
    /// writes none) is refused, naming the variable.
    pub fn from_vars(
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<Compression, crate::model::InvalidParameter> {
        match lookup("GEARSWEEP_MCAP_COMPRESSION").as_deref() {
            None | Some("zstd") => Ok(Compression::Zstd),
            Some("none") => Ok(Compression::None),
            Some(other) => Err(crate::model::InvalidParameter::new(
                "GEARSWEEP_MCAP_COMPRESSION",
                other,
                "zstd or none (this build writes no lz4)",
            )),
        }
    }

    fn mcap(self) -> Option<mcap::Compression> {
        match self {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::None => None,
        }
    }
}

impl Recorder {
    /// Checks `target` ([`check_target`]), locks it for this process (refused
    /// with [`OutputError::Locked`] while another run writes it) and creates
    /// `<target>.partial` afresh.
    pub fn create(target: &Path, compression: Compression) -> Result<Recorder, OutputError> {
        Ok(Recorder::create_with(target, Chunking::BySize, false, compression)?.0)
    }

    /// [`Recorder::create`] closing chunks as `chunking` says. With
    /// `take_partial`, the bytes of a `.partial` left by a dead run are read
    /// (under the lock, so no live run writes them) and returned before it is
    /// replaced.
    pub fn create_with(
        target: &Path,
        chunking: Chunking,
        take_partial: bool,
        compression: Compression,
    ) -> Result<(Recorder, Option<Vec<u8>>), OutputError> {
        check_target(target)?;
        let lock = OutputLock::acquire(target, &command_line())?;
        let partial = partial_path(target);
        let left = match take_partial && partial.exists() {
            true => Some(super::reader::read_bounded(&partial)?),
            false => None,
        };
        let file = create_partial(&partial)?;
        let chunk_size = match chunking {
            Chunking::BySize => Some(mcap::WriteOptions::DEFAULT_CHUNK_SIZE),
            Chunking::ByCaller => None,
        };
        // zstd chunks (what Foxglove, the mcap readers and Rerun expect of a
        // recording; docs/OUTPUT.md says what each reader needs), compressed
        // on this thread so the bytes do not depend on the machine's cores.
        let writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("gearsweep ", env!("CARGO_PKG_VERSION")))
            .compression(compression.mcap())
            .compression_threads(0)
            .chunk_size(chunk_size)
            .create(BufWriter::new(file))
            .map_err(|error| OutputError::McapWrite {
                action: "start the MCAP file",
                path: partial.clone(),
                error,
            })?;
        let recorder = Recorder {
            writer: Some(writer),
            partial,
            target: target.to_path_buf(),
            sequence: 0,
            bytes_in_chunk: 0,
            resumable: chunking == Chunking::ByCaller,
            write_failed: false,
            _lock: lock,
        };
        Ok((recorder, left))
    }

    /// Closes the open chunk (its CRC and length written) and hands the bytes
    /// to the OS, so that they survive a kill of this process.
    pub fn close_chunk(&mut self) -> Result<(), OutputError> {
        self.bytes_in_chunk = 0;
        let flushed = self.writer().flush();
        self.wrote(flushed, "close an MCAP chunk")
    }

    /// [`Recorder::close_chunk`] once the open chunk holds `bytes` of messages.
    pub fn close_chunk_over(&mut self, bytes: usize) -> Result<(), OutputError> {
        match self.bytes_in_chunk >= bytes {
            true => self.close_chunk(),
            false => Ok(()),
        }
    }

    /// Adds the schema of `M` and a protobuf channel on `topic`.
    pub fn channel<M: Schema>(&mut self, topic: &str) -> Result<Channel, OutputError> {
        let added =
            self.writer()
                .add_schema(&M::full_name(), "protobuf", &M::file_descriptor_set());
        let schema = self.wrote(added, "add an MCAP schema")?;
        let added = self
            .writer()
            .add_channel(schema, topic, "protobuf", &BTreeMap::new());
        let id = self.wrote(added, "add an MCAP channel")?;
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
        self.bytes_in_chunk += data.len();
        let header = mcap::records::MessageHeader {
            channel_id: channel.0,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        let written = self.writer().write_to_known_channel(&header, data);
        self.wrote(written, "write an MCAP message")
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
        let written = self.writer().attach(&attachment);
        self.wrote(written, "write an MCAP attachment")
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
        let written = self.writer().write_metadata(&metadata);
        self.wrote(written, "write MCAP metadata")
    }

    /// `result` of the writer's `action`, its error naming the file; a
    /// failed write is remembered for the drop.
    fn wrote<T>(
        &mut self,
        result: Result<T, mcap::McapError>,
        action: &'static str,
    ) -> Result<T, OutputError> {
        result.map_err(|error| {
            self.write_failed = true;
            OutputError::McapWrite {
                action,
                path: self.partial.clone(),
                error,
            }
        })
    }

    /// The open writer (invariant: present until `finish` or the drop).
    fn writer(&mut self) -> &mut mcap::Writer<BufWriter<File>> {
        self.writer
            .as_mut()
            .expect("invariant: the writer lives until finish or drop")
    }

    /// Writes the summary, flushes and renames `<name>.partial` to `<name>`.
    /// A failure here keeps the `.partial` (its complete chunks can be
    /// resumed) and releases the lock.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        let mut writer = self
            .writer
            .take()
            .expect("invariant: the writer lives until finish or drop");
        let partial = self.partial.clone();
        writer.finish().map_err(|error| OutputError::McapWrite {
            action: "finish the MCAP file",
            path: partial,
            error,
        })?;
        let mut inner = writer.into_inner();
        std::io::Write::flush(&mut inner).map_err(|error| OutputError::Flush { error })?;
        drop(inner);
        if let Err(error) = std::fs::rename(&self.partial, &self.target) {
            return Err(OutputError::Rename {
                from: self.partial.clone(),
                to: self.target.clone(),
                error,
            });
        }
        Ok(self.target.clone())
    }

    /// Drops the unfinished file, then the lock (what dropping it does).
    pub fn abandon(self) {
        drop(self);
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            drop(writer);
            let keep = std::thread::panicking() || (self.resumable && self.write_failed);
            if !keep {
                let _ = std::fs::remove_file(&self.partial);
            }
        }
    }
}

/// `<target>.partial`.
pub fn partial_path(target: &Path) -> PathBuf {
    let mut partial = target.as_os_str().to_owned();
    partial.push(".partial");
    PathBuf::from(partial)
}

/// Whether `target` can be written as a record, before any work: a file name
/// (no trailing separator), in an existing directory, that is not a directory
/// or a special file, whose `.partial` and `.lock` are absent or regular files
/// (never links, which would be followed).
pub fn check_target(target: &Path) -> Result<(), OutputError> {
    let refuse = |path: &Path, reason: &str| {
        Err(OutputError::UnsafeOutput {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        })
    };
    let text = target.as_os_str().as_encoded_bytes();
    if text.is_empty()
        || text.ends_with(b"/")
        || text.ends_with(std::path::MAIN_SEPARATOR_STR.as_bytes())
    {
        return refuse(target, "it names a directory, not a file (FILE.mcap)");
    }
    let parent = match target.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        return refuse(
            target,
            &format!("its directory {} does not exist", parent.display()),
        );
    }
    match std::fs::metadata(target) {
        Ok(metadata) if metadata.is_dir() => {
            return refuse(
                target,
                "it is a directory; name a file in it (DIR/FILE.mcap)",
            )
        }
        Ok(metadata) if !metadata.is_file() => {
            return refuse(
                target,
                "it is a special file (a device, a pipe or a socket), not a regular file",
            )
        }
        _ => {}
    }
    for path in [partial_path(target), super::lock::lock_path(target)] {
        if let Ok(metadata) = std::fs::symlink_metadata(&path) {
            if !metadata.file_type().is_file() {
                return refuse(
                    &path,
                    "it exists and is not a regular file (a link, a directory or a special file), so it would be followed or clobbered; remove it",
                );
            }
        }
    }
    Ok(())
}

/// A fresh `.partial`: a regular file left by a dead run (we hold the lock,
/// so no live run writes it) is removed; the new one is created exclusively
/// (`O_EXCL`: never through a link that appeared meanwhile).
fn create_partial(partial: &Path) -> Result<File, OutputError> {
    let create = |error| OutputError::Create {
        path: partial.to_path_buf(),
        error,
    };
    match std::fs::symlink_metadata(partial) {
        Ok(metadata) if metadata.file_type().is_file() => {
            std::fs::remove_file(partial).map_err(create)?
        }
        Ok(_) => {
            return Err(OutputError::UnsafeOutput {
                path: partial.to_path_buf(),
                reason: "it exists and is not a regular file (a link, a directory or a special file); remove it".to_string(),
            })
        }
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {}
        Err(error) => return Err(create(error)),
    }
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(partial)
        .map_err(create)
}

/// This process's command line, for the lock file (lossy where not UTF-8).
pub fn command_line() -> String {
    std::env::args_os()
        .map(|arg| arg.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ")
}
