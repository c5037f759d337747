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

/// An open MCAP file being written.
pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    partial: PathBuf,
    target: PathBuf,
    sequence: u32,
    /// Dropped last: the file is closed (and renamed or removed) before another
    /// run may take it.
    lock: OutputLock,
}

/// A channel added to a [`Recorder`].
#[derive(Clone, Copy, Debug)]
pub struct Channel(u16);

impl Recorder {
    /// Checks `target` ([`check_target`]), locks it for this process (refused
    /// with [`OutputError::Locked`] while another run writes it) and creates
    /// `<target>.partial` afresh.
    pub fn create(target: &Path) -> Result<Recorder, OutputError> {
        check_target(target)?;
        let lock = OutputLock::acquire(target, &command_line())?;
        let partial = partial_path(target);
        let file = create_partial(&partial)?;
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
            lock,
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
            lock,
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
        drop(lock);
        Ok(target)
    }

    /// Drops the unfinished file, then the lock.
    pub fn abandon(self) {
        let Recorder {
            writer,
            partial,
            lock,
            ..
        } = self;
        drop(writer);
        let _ = std::fs::remove_file(partial);
        drop(lock);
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

/// The error of a failed MCAP writer call: `cannot {action}: {error}`.
fn mcap_write(action: &'static str) -> impl FnOnce(mcap::McapError) -> OutputError {
    move |error| OutputError::McapWrite { action, error }
}
