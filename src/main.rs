//! `oodwatch`: the command-line program of the oodwatch testbed.
//!
//! A thin shell by design: arguments → one validated `stack::RunConfig` → the
//! `stack` pipeline (with every backend, the Python ones included, behind
//! [`backends::AllBackends`]) → outputs (result files, CSVs, figures, batches, the
//! reproduction's report, Rerun recordings). Every error is reported once, as one line on stderr, with a
//! non-zero exit status.

// Errors are reported, never `unwrap`ped (tests exempt, see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

mod backends;
mod batch;
mod cli;
mod cmd;
mod model_arg;
mod output;
mod plots;
mod progress;
mod recording;
mod reproduce;
mod result_file;
mod run_output;
mod stream;
mod tables;
mod tee;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    quiet_on_closed_stdout();
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return cli::report_parse_error(&e),
    };
    output::set_quiet(cli.quiet);
    match cmd::execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&format!("{e:#}")));
            ExitCode::FAILURE
        }
    }
}

/// `oodwatch … | head` closes our stdout early; then end quietly, with the status
/// a shell gives a process stopped by SIGPIPE, instead of reporting a panic.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

/// Folds a multi-line message into one line.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
