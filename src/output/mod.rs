//! Output: the MCAP record of a run (protobuf with schemas, DESIGN §5) and PNG plots.

pub mod colour;
pub mod foxglove;
pub mod plot;
pub mod recorder;
pub mod run_file;
pub mod schema;
pub mod sweep_file;
pub mod sweep_run;

/// An output that could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    Other(#[from] anyhow::Error),
}
