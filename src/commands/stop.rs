//! Ctrl-C and SIGTERM for every command. While a command holds a [`Saving`]
//! guard (it has a `.partial` file open, or a sweep whose completed chunks it
//! keeps), a signal only requests a stop of the process's [`token`] (the
//! library's `StopToken`, which the command hands to its sweeps): the sweep
//! pipeline drops the chunk in flight, and the command, at its next safe
//! point ([`check`]), keeps or abandons its file and ends with
//! [`Interrupted`] (exit 130). Outside such a guard there is nothing to save
//! or clean up, so the process ends at once with 130, as an integration that
//! has no poll point cannot be stopped otherwise.

use std::sync::Mutex;

use std::sync::LazyLock;

use gearsweep::sweep::StopToken;

use super::out::errln;
use crate::cli::Interrupted;

/// What each live [`Saving`] guard says a stop will do, newest last; the
/// handler holds the lock while it decides, so that no file is created after
/// it chose to exit.
static SAVING: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());

fn saving() -> std::sync::MutexGuard<'static, Vec<&'static str>> {
    SAVING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The stop token of this process's command: the signal handler requests it.
static TOKEN: LazyLock<StopToken> = LazyLock::new(StopToken::new);

/// The token a command gives its sweeps (`Sweep::with_stop`, `SweepSpec`).
pub fn token() -> StopToken {
    TOKEN.clone()
}

/// Installs the handler (once per process, before the command runs).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        let saving = saving();
        match saving.last() {
            None => {
                errln!("\ninterrupted: nothing to save");
                std::process::exit(130);
            }
            Some(what) => {
                errln!("\nstopping: {what}…");
                TOKEN.request();
            }
        }
    });
}

/// While alive, a Ctrl-C or SIGTERM requests a stop instead of ending the
/// process: take it before creating a `.partial` file, drop it after the
/// file was finished or abandoned. `what` is what the stop will do, for the
/// message ("removing the unfinished merge").
pub struct Saving(());

impl Saving {
    pub fn begin(what: &'static str) -> Saving {
        saving().push(what);
        Saving(())
    }
}

impl Drop for Saving {
    fn drop(&mut self) {
        saving().pop();
    }
}

/// An [`Interrupted`] error saying `what` when a stop was requested: the
/// check of a command's safe points.
pub fn check(what: impl FnOnce() -> String) -> Result<(), Interrupted> {
    if TOKEN.is_requested() {
        Err(Interrupted(format!("interrupted: {}", what())))
    } else {
        Ok(())
    }
}
