//! `gearsweep completions SHELL` and `gearsweep man`: the shell completion
//! scripts (clap_complete) and the manual page (clap_mangen), both generated
//! from the clap definition of the command line, so they cannot drift.

use anyhow::Result;
use clap::CommandFactory;

use crate::cli::{Cli, ShellArg};
use crate::commands::out::out;

pub fn completions(shell: ShellArg) -> Result<()> {
    let shell = match shell {
        ShellArg::Bash => clap_complete::Shell::Bash,
        ShellArg::Zsh => clap_complete::Shell::Zsh,
        ShellArg::Fish => clap_complete::Shell::Fish,
    };
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "gearsweep", &mut script);
    out!("{}", String::from_utf8_lossy(&script));
    Ok(())
}

pub fn man() -> Result<()> {
    let mut page = Vec::new();
    clap_mangen::Man::new(Cli::command()).render(&mut page)?;
    out!("{}", String::from_utf8_lossy(&page));
    Ok(())
}
