//! What each subcommand does, between the parsed arguments and the library.

pub mod bench;
pub mod compare;
pub mod devices;
pub mod inspect;
pub mod merge;
pub mod paper;
pub mod simulate;
pub mod sweep;

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::backend::gpu::{GpuBackend, GpuContext};
use gearsweep::sweep::Backend;

use crate::cli::{BackendChoice, UsageError};

/// Provenance of a run on `info`'s backend that started at `start_time` and
/// ends now.
pub fn provenance(
    info: &gearsweep::sweep::BackendInfo,
    start_time: String,
) -> gearsweep::output::run_file::Provenance {
    gearsweep::output::run_file::Provenance {
        command_line: command_line(),
        backend: info.backend.clone(),
        adapter: info.adapter.clone(),
        precision: info.precision.clone(),
        start_time,
        end_time: gearsweep::output::run_file::now_utc(),
    }
}

/// The command line as typed, for provenance.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// The backend DESIGN §6 asks for: `auto` takes a GPU adapter when wgpu finds
/// one (a real one before a software one) and otherwise the CPU, with a one-line
/// notice (printed, and returned for the record's log); `gpu` without an
/// adapter is a usage error.
pub fn select_backend(choice: BackendChoice) -> anyhow::Result<(Box<dyn Backend>, Option<String>)> {
    let fallback = |notice: String| {
        eprintln!("notice: {notice}");
        Ok((Box::new(CpuBackend) as Box<dyn Backend>, Some(notice)))
    };
    match choice {
        BackendChoice::Cpu => Ok((Box::new(CpuBackend), None)),
        BackendChoice::Gpu => match GpuContext::new()? {
            Some(context) => Ok((Box::new(GpuBackend::new(context)), None)),
            None => Err(UsageError(
                "invalid parameter --backend = gpu: allowed only where wgpu finds a GPU adapter, and it finds none (see `gearsweep devices`; for lavapipe install mesa-vulkan-drivers libvulkan1)".to_string(),
            )
            .into()),
        },
        BackendChoice::Auto => match GpuContext::new() {
            Ok(Some(context)) => Ok((Box::new(GpuBackend::new(context)), None)),
            Ok(None) => {
                fallback("no GPU adapter found; running on the CPU backend (f64)".to_string())
            }
            Err(error) => fallback(format!(
                "the GPU adapter cannot run the kernel ({error}); running on the CPU backend (f64)"
            )),
        },
    }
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
