//! What each subcommand does, between the parsed arguments and the library.

pub mod bench;
pub mod branches;
pub mod calibrate;
pub mod compare;
pub mod devices;
pub mod docs;
pub mod ensemble;
pub mod inspect;
mod inspect_classes;
#[cfg(test)]
mod labels;
pub mod limits;
pub mod merge;
pub mod modes;
pub mod orbits;
pub mod out;
pub mod paper;
pub mod plot;
pub mod simulate;
pub mod stop;
pub mod sweep;

use gearsweep::backend::{FallbackBackend, OpenError};
use gearsweep::model::InvalidParameter;
use gearsweep::sweep::Backend;

use crate::cli::{BackendChoice, PrecisionChoice, UsageError};
use crate::commands::out::errln;

/// The command line as typed, for provenance (lossy where an argument is not
/// UTF-8: `std::env::args` would panic on it).
pub fn command_line() -> String {
    gearsweep::output::recorder::command_line()
}

/// Opens the backend `choice` asks for (`gearsweep::backend::open`, with the
/// fall-back to the CPU on a device fault); the notice of an `auto` that
/// found no usable adapter is printed and returned for the record's log; `gpu`
/// without an adapter is a usage error.
pub fn open_backend(choice: BackendChoice) -> anyhow::Result<(FallbackBackend, Option<String>)> {
    open_backend_in(choice, PrecisionChoice::Auto)
}

/// [`open_backend`] with the GPU kernel in `precision`: f32 on the CPU
/// backend (an f64 reference) is a usage error, and so is f64 on an adapter
/// without SHADER_F64 under `--backend gpu`; under `auto` that adapter gives
/// way to the CPU with a notice.
pub fn open_backend_in(
    choice: BackendChoice,
    precision: PrecisionChoice,
) -> anyhow::Result<(FallbackBackend, Option<String>)> {
    let mut options = open_options()?;
    options.device.precision = precision.asked();
    match gearsweep::backend::open_with(choice.kind(), &options) {
        Ok((backend, notice)) => {
            if let Some(notice) = &notice {
                errln!("notice: {notice}");
            }
            Ok((backend, notice))
        }
        Err(OpenError::NoAdapter) => Err(UsageError::from(InvalidParameter::new(
            "--backend",
            "gpu",
            "only where wgpu finds a GPU adapter, and it finds none (see `gearsweep devices`; for lavapipe install mesa-vulkan-drivers libvulkan1)",
        ))
        .into()),
        Err(OpenError::F32OnCpu) => Err(UsageError::from(InvalidParameter::new(
            "--precision",
            "f32",
            "f64 or auto with --backend cpu (the CPU backend integrates in f64; f32 is the GPU kernel's)",
        ))
        .into()),
        Err(OpenError::Backend(gearsweep::sweep::BackendError::Unsupported(why))) => {
            Err(UsageError(format!("invalid --backend gpu: {why}")).into())
        }
        Err(error) => Err(error.into()),
    }
}

/// What the environment tells the backend (`WGPU_ADAPTER_NAME`,
/// `GEARSWEEP_WM_TERMS`, `GEARSWEEP_INJECT_DEVICE_FAULT`): the binary is an
/// edge that reads it, the library is not.
pub fn open_options() -> Result<gearsweep::backend::OpenOptions, UsageError> {
    Ok(gearsweep::backend::OpenOptions::from_vars(env_var)?)
}

/// The records' chunk compression (`GEARSWEEP_MCAP_COMPRESSION`).
pub fn compression() -> Result<gearsweep::output::recorder::Compression, UsageError> {
    Ok(gearsweep::output::recorder::Compression::from_vars(
        env_var,
    )?)
}

/// An environment variable's value (None when unset or not UTF-8).
pub fn env_var(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

/// [`open_backend`], boxed.
pub fn select_backend(choice: BackendChoice) -> anyhow::Result<(Box<dyn Backend>, Option<String>)> {
    let (backend, notice) = open_backend(choice)?;
    Ok((Box::new(backend), notice))
}

/// A progress bar over member-steps on stderr, hidden when stderr is not a terminal.
pub fn progress_bar(total: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    let style = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {percent:>3}%  {rate} member-steps/s  ETA {eta}",
    )
    .expect("invariant: the template is valid")
    .with_key(
        "rate",
        |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.2e}", state.per_sec());
        },
    )
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}
