//! Command-line definitions (clap derive).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cmd;

/// oodwatch: how soon, and how reliably, can a car notice that its trajectory
/// predictor has stopped being trustworthy?
#[derive(Debug, Parser)]
#[command(
    name = "oodwatch",
    version,
    about,
    long_about = None,
    after_help = "Exit status: 0 on success, 1 when the command fails (one line `error: …` on \
                  stderr), 2 for a usage error (bad flags or values, with clap's tips)."
)]
pub struct Cli {
    /// No progress output on stderr (results and errors are still printed).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Monte Carlo MTFA and WADD of one detector at one threshold.
    Evaluate(cmd::evaluate::EvaluateArgs),
    /// Find the threshold that gives a target mean time to false alarm.
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// (MTFA, WADD) pairs over a list of thresholds: the delay-versus-MTFA curve.
    Curve(cmd::curve::CurveArgs),
    /// E[log L] and its variance before and after the change, KL divergences and the
    /// paper's correctness check (Definition 1) for the CUSUM variants.
    Moments(cmd::moments::MomentsArgs),
    /// Fit a Gaussian mixture to a file of numbers, choosing K by BIC.
    Fit(cmd::fit::FitArgs),
    /// A detector on your own error stream, online: reads a file or stdin line by
    /// line as it arrives, prints one line per alarm and restarts the detector.
    Watch(cmd::watch::WatchArgs),
    /// List, show and validate scenarios.
    Scenarios(cmd::scenarios::ScenariosArgs),
    /// One closed-loop run of a scenario: predictions, detectors, handover, outcomes.
    Run(cmd::run::RunArgs),
    /// The newcomer's tour: train a predictor, run three OOD situations in closed
    /// loop, print what the detectors saw and what the handover changed.
    Demo(cmd::demo::DemoArgs),
    /// Many closed-loop runs from a batch file, in parallel and resumable.
    Batch(cmd::batch::BatchArgs),
    /// How much a single-frame adversarial perturbation of the history hurts a
    /// predictor: mean ADE, FDE and RMSE, clean and attacked (the paper's Table 6).
    Perturb(cmd::perturb::PerturbArgs),
    /// A scenario's traffic beside recorded traffic, as a predictor sees both:
    /// error quantiles, KS and Wasserstein distances, speed, acceleration, jerk and
    /// headway, and a quantile-quantile figure.
    Realism(cmd::realism::RealismArgs),
    /// Train a learned predictor (ridge or GRU) on in-distribution traffic.
    Train(cmd::train::TrainArgs),
    /// Write a learned model (ridge or GRU) as an ONNX file, for `--predictor
    /// onnx:FILE` and for any other ONNX runtime.
    Export(cmd::export::ExportArgs),
    /// The paper's tables and figures on our backends and predictors, with each of its
    /// claims checked against our numbers (report.md, report.json, figures).
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Report the Python environment of the SUMO and highway-env backends: versions,
    /// paths, and what is missing (exits non-zero when a required part is).
    Doctor(cmd::doctor::DoctorArgs),
    /// Print a completion script for a shell (bash, zsh, fish, elvish, powershell).
    Completions(cmd::completions::CompletionsArgs),
}

/// Prints a parse error (or help/version) the clap way for help, as one line
/// otherwise, and returns the exit status.
pub fn report_parse_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
        _ => {
            eprint!("{}", usage_error(&e.render().to_string()));
            ExitCode::from(2)
        }
    }
}

/// Clap's message for a usage error without its usage block: the `error:` line,
/// the possible values and the tips (`tip: a similar argument exists: …`), then a
/// pointer to `--help`.
fn usage_error(rendered: &str) -> String {
    let mut out = String::new();
    for line in rendered.lines() {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if !line.trim().is_empty() {
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }
    if !out.starts_with("error:") {
        out.insert_str(0, "error: invalid arguments\n");
    }
    out.push_str("For more information, try '--help'.\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, Parser};

    /// `docs/cli-reference.md`: the program's own `--help` of every command.
    fn reference() -> String {
        let mut root = Cli::command();
        root.build();
        let mut out = String::from(
            "# CLI reference\n\nThe help of `oodwatch` and of each subcommand, as the program \
             prints it (`oodwatch help SUBCOMMAND`). The test suite checks that this page \
             is current; `OODWATCH_BLESS=1 cargo test -p oodwatch cli_reference` rewrites \
             it.\n",
        );
        let mut section = |title: &str, help: String| {
            out.push_str(&format!(
                "\n## {title}\n\n```text\n{}\n```\n",
                help.trim_end()
            ));
        };
        section("oodwatch", root.render_long_help().to_string());
        for sub in root.get_subcommands().filter(|c| c.get_name() != "help") {
            let name = format!("oodwatch {}", sub.get_name());
            section(&name, sub.clone().render_long_help().to_string());
        }
        out
    }

    #[test]
    fn cli_reference_is_current() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli-reference.md");
        let want = reference();
        if std::env::var_os("OODWATCH_BLESS").is_some() {
            std::fs::write(&path, &want).unwrap();
        }
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            have == want,
            "{} is out of date: run `OODWATCH_BLESS=1 cargo test -p oodwatch cli_reference`",
            path.display()
        );
    }

    fn error_of(args: &[&str]) -> String {
        let e = Cli::try_parse_from(args).map(|_| ()).unwrap_err();
        usage_error(&e.render().to_string())
    }

    #[test]
    fn usage_errors_keep_the_tips_and_drop_the_usage_block() {
        let text = error_of(&[
            "oodwatch",
            "run",
            "straight-id",
            "--out",
            "o",
            "--detector",
            "mix",
        ]);
        assert!(
            text.starts_with("error: unexpected argument '--detector' found\n"),
            "{text}"
        );
        assert!(
            text.contains("tip: a similar argument exists: '--detectors'"),
            "{text}"
        );
        assert!(!text.contains("Usage:"), "{text}");
        let text = error_of(&[
            "oodwatch",
            "run",
            "straight-id",
            "--out",
            "o",
            "--predictor",
            "lstm",
        ]);
        assert!(
            text.contains("unknown predictor 'lstm': expected cv, ridge, gru or onnx:FILE"),
            "{text}"
        );
    }
}
