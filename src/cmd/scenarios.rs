//! `oodwatch scenarios`: list, show and validate scenario files.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::{Args, Subcommand};
use scenarios::{BUILTINS, ScenarioText, builtin};

/// Arguments of `scenarios`.
#[derive(Debug, Args)]
pub struct ScenariosArgs {
    /// What to do with scenarios.
    #[command(subcommand)]
    command: ScenariosCommand,
}

#[derive(Debug, Subcommand)]
enum ScenariosCommand {
    /// One line per built-in scenario: its name and description.
    List,
    /// Print the TOML of a built-in scenario.
    Show {
        /// Built-in name (see `scenarios list`).
        name: String,
    },
    /// Check a scenario file; prints a one-line summary, or the error.
    Validate {
        /// Path to a `.toml` scenario.
        file: PathBuf,
    },
}

/// Runs `scenarios`.
pub fn execute(args: ScenariosArgs) -> anyhow::Result<()> {
    match args.command {
        ScenariosCommand::List => {
            let width = BUILTINS.iter().map(|b| b.name.len()).max().unwrap_or(0);
            for b in BUILTINS {
                let scenario = b.load().with_context(|| format!("built-in `{}`", b.name))?;
                println!("{:width$}  {}", b.name, scenario.description());
            }
        }
        ScenariosCommand::Show { name } => print!("{}", builtin(&name)?.toml),
        ScenariosCommand::Validate { file } => {
            let text = ScenarioText {
                toml: std::fs::read_to_string(&file)
                    .with_context(|| format!("reading {}", file.display()))?,
                origin: file.display().to_string(),
                base: file.parent().map(Path::to_owned).unwrap_or_default(),
            };
            println!("ok: {}", text.load_with(&sim::replay::FactsReader)?);
        }
    }
    Ok(())
}
