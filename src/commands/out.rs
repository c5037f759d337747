//! The commands' printing, which must never cost a run its file: a write to a
//! closed stdout or stderr (`gearsweep sweep … | head -3`, a terminal that went
//! away, a full disk behind a redirect) does not panic as `println!` does; it
//! marks that stream closed and every later write to it is skipped, while the
//! command goes on to finish and rename its file and exits as it would have.
//!
//! With `--json` the human text goes to stderr and stdout carries one JSON
//! document ([`json`]); with `--quiet` the human text is left out (errors
//! and warnings, which go to stderr, stay).

use std::fmt;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
static STDERR_CLOSED: AtomicBool = AtomicBool::new(false);
/// `--json`: the human text goes to stderr.
static HUMAN_TO_STDERR: AtomicBool = AtomicBool::new(false);
/// `--quiet`: the human text is not printed.
static HUMAN_QUIET: AtomicBool = AtomicBool::new(false);

/// Where the human text goes from now on (`--json`, `--quiet`).
pub fn set_mode(json: bool, quiet: bool) {
    HUMAN_TO_STDERR.store(json, Ordering::SeqCst);
    HUMAN_QUIET.store(quiet, Ordering::SeqCst);
}

/// Whether a JSON document is to be printed (`--json`).
pub fn json_wanted() -> bool {
    HUMAN_TO_STDERR.load(Ordering::SeqCst)
}

/// `document` on stdout, pretty-printed, when `--json` asked for it.
pub fn json(document: &serde_json::Value) {
    if json_wanted() {
        let text = serde_json::to_string_pretty(document)
            .expect("invariant: a serde_json::Value always serialises");
        write_unless_closed(
            &STDOUT_CLOSED,
            std::io::stdout().lock(),
            format_args!("{text}"),
            true,
        );
    }
}

/// The human text `args` (and a newline when `newline`) on stdout, unless
/// it has closed; on stderr under `--json`; nowhere under `--quiet`.
pub fn stdout(args: fmt::Arguments<'_>, newline: bool) {
    if HUMAN_QUIET.load(Ordering::SeqCst) {
        return;
    }
    if HUMAN_TO_STDERR.load(Ordering::SeqCst) {
        return stderr(args, newline);
    }
    write_unless_closed(&STDOUT_CLOSED, std::io::stdout().lock(), args, newline);
}

/// `args` (and a newline when `newline`) on stderr, unless it has closed.
pub fn stderr(args: fmt::Arguments<'_>, newline: bool) {
    write_unless_closed(&STDERR_CLOSED, std::io::stderr().lock(), args, newline);
}

fn write_unless_closed(
    closed: &AtomicBool,
    mut stream: impl Write,
    args: fmt::Arguments<'_>,
    newline: bool,
) {
    if closed.load(Ordering::SeqCst) {
        return;
    }
    let written = stream
        .write_fmt(args)
        .and_then(|()| {
            if newline {
                stream.write_all(b"\n")
            } else {
                Ok(())
            }
        })
        .and_then(|()| stream.flush());
    if written.is_err() {
        // EPIPE above all; any failed write means nobody reads this stream.
        closed.store(true, Ordering::SeqCst);
    }
}

/// `println!` that stops printing when stdout has closed, instead of panicking.
macro_rules! outln {
    () => {
        $crate::commands::out::stdout(format_args!(""), true)
    };
    ($($arg:tt)*) => {
        $crate::commands::out::stdout(format_args!($($arg)*), true)
    };
}

/// `print!` that stops printing when stdout has closed, instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::commands::out::stdout(format_args!($($arg)*), false)
    };
}

/// `eprintln!` that stops printing when stderr has closed, instead of panicking.
macro_rules! errln {
    () => {
        $crate::commands::out::stderr(format_args!(""), true)
    };
    ($($arg:tt)*) => {
        $crate::commands::out::stderr(format_args!($($arg)*), true)
    };
}

pub(crate) use {errln, out, outln};
