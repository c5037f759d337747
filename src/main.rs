//! gearsweep: parse, run, map errors to exit codes (2 for bad input, 130 for
//! an interrupted run, which kept its finished work and removed its unfinished
//! files, 1 otherwise; an output another run holds or that cannot be written
//! safely is bad input). Printing goes through `commands::out`, so a closed
//! stdout or stderr never costs a run its file.

mod cli;
mod commands;

use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;

use cli::{Cli, Command, Interrupted, UsageError};
use commands::out::{errln, out};
use gearsweep::model::{InvalidParameter, ModelError};
use gearsweep::output::OutputError;

fn main() -> ExitCode {
    let cli = Cli::parse();
    commands::stop::install();
    ignore_file_size_signal();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            if let Some(usage) = error.downcast_ref::<UsageError>() {
                errln!("error: {usage}");
                ExitCode::from(2)
            } else if let Some(invalid) = error.downcast_ref::<InvalidParameter>() {
                errln!("error: {invalid}");
                ExitCode::from(2)
            } else if let Some(invalid) = error.downcast_ref::<ModelError>() {
                errln!("error: {invalid}");
                ExitCode::from(2)
            } else if let Some(
                refused @ (OutputError::Locked { .. } | OutputError::UnsafeOutput { .. }),
            ) = error.downcast_ref::<OutputError>()
            {
                errln!("error: {refused}");
                ExitCode::from(2)
            } else if let Some(stopped) = error.downcast_ref::<Interrupted>() {
                errln!("{stopped}");
                ExitCode::from(130)
            } else {
                errln!("error: {error:#}");
                ExitCode::from(1)
            }
        }
    }
}

/// A write past the file size limit (`ulimit -f`) raises SIGXFSZ, whose
/// default action ends the process without a word and leaves the record's
/// `.partial` unsaid; ignored, the write fails with EFBIG like a full disk
/// (`No space left on device`), and the sweep keeps its complete chunks and
/// says where they are.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN before any thread is
    // started; no handler runs.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

fn run(cli: Cli) -> Result<()> {
    if let Some(output) = cli.output_flags() {
        commands::out::set_mode(output.json, output.quiet);
    }
    match cli.command {
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::Compare {
            reference,
            candidate,
            ..
        } => commands::compare::run(&reference, &candidate),
        Command::Inspect { file, .. } => commands::inspect::run(&file),
        Command::Merge {
            out,
            inputs,
            limits,
        } => commands::merge::run(&out, &inputs, &limits),
        Command::Paper(args) => commands::paper::run(&args),
        Command::Modes(args) => commands::modes::run(&args),
        Command::Orbits(args) => commands::orbits::run(&args),
        Command::Plot(args) => commands::plot::run(&args),
        Command::Calibrate(args) => commands::calibrate::run(&args),
        Command::Devices => commands::devices::run(),
        Command::Bench(args) => commands::bench::run(&args),
        Command::Config { config } => {
            // The configuration in full, and a study file's [sweep] table as given.
            let (config, study) = cli::load_study(config.as_deref())?;
            config.validate().map_err(UsageError::from)?;
            out!("{}", config.to_toml());
            if let Some(table) = study.to_toml() {
                out!("\n{table}");
            }
            Ok(())
        }
        Command::Completions { shell } => commands::docs::completions(shell),
        Command::Man => commands::docs::man(),
    }
}
