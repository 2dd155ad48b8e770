//! One module per subcommand; `execute` dispatches.

pub mod batch;
pub mod calibrate;
pub mod completions;
pub mod curve;
pub mod demo;
pub mod detector_args;
pub mod doctor;
pub mod evaluate;
pub mod experiment_args;
pub mod export;
pub mod fit;
pub mod moments;
pub mod perturb;
pub mod predictor_arg;
pub mod realism;
pub mod reproduce;
pub mod run;
pub mod scenarios;
pub mod train;
pub mod viewer_args;
pub mod watch;

use crate::cli::Command;

/// Runs one subcommand.
pub fn execute(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Evaluate(args) => evaluate::execute(args),
        Command::Calibrate(args) => calibrate::execute(args),
        Command::Curve(args) => curve::execute(args),
        Command::Moments(args) => moments::execute(args),
        Command::Fit(args) => fit::execute(args),
        Command::Scenarios(args) => scenarios::execute(args),
        Command::Run(args) => run::execute(args),
        Command::Train(args) => train::execute(args),
        Command::Export(args) => export::execute(args),
        Command::Batch(args) => batch::execute(args),
        Command::Demo(args) => demo::execute(args),
        Command::Perturb(args) => perturb::execute(args),
        Command::Realism(args) => realism::execute(args),
        Command::Reproduce(args) => reproduce::execute(args),
        Command::Watch(args) => watch::execute(args),
        Command::Doctor(args) => doctor::execute(args),
        Command::Completions(args) => {
            completions::execute(args, <crate::cli::Cli as clap::CommandFactory>::command())
        }
    }
}
