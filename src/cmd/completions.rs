//! `oodwatch completions SHELL`: a completion script for the shell, on stdout.

use clap::Args;
use clap_complete::Shell;

/// Arguments of `completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell: bash, zsh, fish, elvish or powershell. Install e.g. with
    /// `oodwatch completions bash > ~/.local/share/bash-completion/completions/oodwatch`.
    shell: Shell,
}

/// Runs `completions` for the program's `command` line.
pub fn execute(args: CompletionsArgs, mut command: clap::Command) -> anyhow::Result<()> {
    clap_complete::generate(args.shell, &mut command, "oodwatch", &mut std::io::stdout());
    Ok(())
}
