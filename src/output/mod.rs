//! Output: the MCAP record of a run (protobuf with schemas, docs/OUTPUT.md) and the figures (PNG, SVG).

pub mod colour;
pub mod ensemble_plot;
pub mod figure;
pub mod figure_files;
pub mod foxglove;
pub mod heat;
pub mod kept;
pub mod lock;
pub mod map_plot;
pub mod orbit_file;
pub mod plot;
pub mod reader;
pub mod recorded_sweep;
pub mod recorder;
pub mod run_file;
pub mod run_plot;
pub mod schema;
pub mod series_style;
pub mod sweep_file;
pub mod sweep_identity;
pub mod sweep_plot;
pub mod sweep_read;
pub mod sweep_recovery;
pub mod sweep_run;
pub mod symbols;
pub mod ticks;

use std::error::Error;
use std::fmt;
use std::path::PathBuf;

use crate::model::ModelError;

/// Why a record or a plot could not be written, or a file read back.
///
/// Each message ends with its cause and the cause's own causes (`cannot read
/// a.mcap: No such file or directory (os error 2)`), the line anyhow's `{:#}`
/// printed before these were typed; so `{}` and `{:#}` give the same line
/// wherever the error is shown, and [`Error::source`] is `None` (the cause is
/// kept in the variant, to be matched on).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file (the `.partial` of a record) could not be created.
    #[error("cannot create {}: {}", path.display(), Causes(error))]
    Create {
        path: PathBuf,
        error: std::io::Error,
    },
    /// Another run holds the lock of `path` (`lock`, docs/RELIABILITY.md);
    /// `holder` is what it wrote there (its pid and command line).
    #[error("{} is being written by another run ({holder}, holding {}); wait for it to finish", path.display(), lock.display())]
    Locked {
        path: PathBuf,
        lock: PathBuf,
        holder: String,
    },
    /// An output path that cannot be written safely (a directory, a special
    /// file, a `.partial` that is a link, a missing directory).
    #[error("cannot write {}: {reason}", path.display())]
    UnsafeOutput { path: PathBuf, reason: String },
    /// A plot could not be written whole (its `.partial` was removed).
    #[error("cannot write {}: {}", path.display(), Causes(error))]
    WritePlot {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("cannot create plot directory {}: {}", path.display(), Causes(error))]
    CreatePlotDirectory {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("cannot read {}: {}", path.display(), Causes(error))]
    Read {
        path: PathBuf,
        error: std::io::Error,
    },
    /// A stop was requested while figures were drawn: the rest are not.
    #[error("stopped before every figure was drawn (each one written is whole)")]
    Stopped,
    /// A file to read is a device, a FIFO or a directory, not a regular file.
    #[error("{} is not a regular file", path.display())]
    NotRegularFile { path: PathBuf },
    /// A file to read is larger than the readers accept (it is read whole).
    #[error("{} is {bytes} bytes, more than the {limit} bytes a gearsweep file may be", path.display())]
    TooLarge {
        path: PathBuf,
        bytes: u64,
        limit: u64,
    },
    #[error("cannot flush the MCAP file: {}", Causes(error))]
    Flush { error: std::io::Error },
    /// The finished `.partial` could not be renamed into place.
    #[error("cannot rename {} to {}: {}", from.display(), to.display(), Causes(error))]
    Rename {
        from: PathBuf,
        to: PathBuf,
        error: std::io::Error,
    },
    /// The MCAP writer refused `action` ("write an MCAP message") on the file
    /// being written.
    #[error("cannot {action} in {}: {}", path.display(), Causes(error))]
    McapWrite {
        action: &'static str,
        path: PathBuf,
        error: mcap::McapError,
    },
    /// A file read back is not MCAP, or is damaged, where no more is known.
    #[error("{}", Causes(.0))]
    Mcap(mcap::McapError),
    #[error("{} is not an MCAP file: {}", path.display(), Causes(error))]
    NotMcap {
        path: PathBuf,
        error: mcap::McapError,
    },
    /// A valid MCAP file whose chunks this build cannot decompress (another
    /// tool's lz4): not damaged, and said so.
    #[error("{} is an MCAP file whose chunks are compressed with {compression}, which this build does not read (it reads zstd and uncompressed chunks); recompress it, e.g. `mcap compress --compression zstd`", path.display())]
    UnsupportedCompression { path: PathBuf, compression: String },
    /// A record ends early or fails its CRC.
    #[error("{} is truncated or corrupt: {}", path.display(), Causes(error))]
    Damaged {
        path: PathBuf,
        error: mcap::McapError,
    },
    /// A message does not decode as its schema.
    #[error("{}", Causes(.0))]
    Decode(prost::DecodeError),
    #[error("undecodable {topic}: {}", Causes(error))]
    Undecodable {
        topic: &'static str,
        error: prost::DecodeError,
    },
    /// A `/sweep/member` message names no model variant.
    #[error("unknown model {model:?} in /sweep/member")]
    UnknownMemberModel { model: String },
    /// The `sweep` metadata names no model variant.
    #[error("unknown model {model:?}")]
    UnknownModel { model: String },
    /// The `config.toml` attachment does not parse.
    #[error("unreadable configuration: {}", Causes(error))]
    UnreadableConfiguration { error: toml::de::Error },
    /// The grid recorded in a file is not one the model accepts.
    #[error("{0}")]
    Grid(ModelError),
    /// No `config.toml` attachment or no `sweep` metadata: not a sweep file,
    /// or one whose writer never finished it.
    #[error("{} is not a finished gearsweep sweep file (no configuration or `sweep` metadata)", path.display())]
    UnfinishedSweep { path: PathBuf },
    #[error("{} cannot be resumed: it has no `config.toml` or `sweep-start.txt` attachment in its complete part (killed while it was created, or written by an older gearsweep)", path.display())]
    UnrecoverablePartial { path: PathBuf },
    #[error("{} changed between reading it and locking it (another run finished or resumed it meanwhile); run the resume again", path.display())]
    ChangedWhileStarting { path: PathBuf },
    #[error("{}: unreadable `sweep` metadata", path.display())]
    UnreadableSweepMetadata { path: PathBuf },
    #[error("{}: unreadable part {part:?}", path.display())]
    UnreadablePart { path: PathBuf, part: String },
    #[error("{}: no part in the `sweep` metadata", path.display())]
    NoPart { path: PathBuf },
    #[error("{}: unknown status {status:?}", path.display())]
    UnknownStatus {
        path: PathBuf,
        status: Option<String>,
    },
    /// plotters failed drawing `path` (its error is kept as text: it borrows
    /// the drawing backend).
    #[error("cannot draw {}: {message}", path.display())]
    Draw { path: PathBuf, message: String },
}

impl From<mcap::McapError> for OutputError {
    fn from(error: mcap::McapError) -> Self {
        OutputError::Mcap(error)
    }
}

impl From<prost::DecodeError> for OutputError {
    fn from(error: prost::DecodeError) -> Self {
        OutputError::Decode(error)
    }
}

/// An error followed by its causes, `error: cause: cause`.
struct Causes<'a>(&'a dyn Error);

impl fmt::Display for Causes<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)?;
        let mut cause = self.0.source();
        while let Some(error) = cause {
            write!(f, ": {error}")?;
            cause = error.source();
        }
        Ok(())
    }
}

/// A sink of the file side failing inside a sweep (the record's write).
impl From<OutputError> for crate::sweep::SweepError {
    fn from(error: OutputError) -> crate::sweep::SweepError {
        crate::sweep::SweepError::sink(error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_ends_with_its_cause_and_the_cause_s_causes() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let error = OutputError::McapWrite {
            action: "write an MCAP message",
            path: PathBuf::from("run.mcap.partial"),
            error: mcap::McapError::Io(io),
        };
        let expected =
            "cannot write an MCAP message in run.mcap.partial: I/O error from writing, or reading a compression stream: gone";
        assert_eq!(error.to_string(), expected);
        assert_eq!(format!("{:#}", anyhow::Error::from(error)), expected);
    }
}
