//! `oodwatch fit`: a Gaussian mixture fitted to a file of numbers, K chosen by BIC.

use std::path::PathBuf;

use clap::Args;
use detector::{FitOptions, select_k};
use serde::Serialize;

use super::detector_args::Format;
use crate::model_arg::read_numbers;
use crate::output::print_json;

/// Arguments of `fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// File of numbers: one per line, or a CSV with a header (then give --column).
    #[arg(long, value_name = "FILE")]
    input: PathBuf,
    /// CSV column to read.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Largest number of components tried (K = 1..=max-k).
    #[arg(long, value_name = "K", default_value_t = 4)]
    max_k: usize,
    /// Seeded EM restarts per K.
    #[arg(long, value_name = "N", default_value_t = FitOptions::default().restarts)]
    restarts: usize,
    /// Seed of the first restart.
    #[arg(long, value_name = "S", default_value_t = FitOptions::default().seed)]
    seed: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Serialize)]
struct ComponentJson {
    weight: f64,
    mean: f64,
    sd: f64,
}

#[derive(Serialize)]
struct Candidate {
    k: usize,
    log_likelihood: f64,
    bic: f64,
    converged: bool,
}

#[derive(Serialize)]
struct Report {
    points: usize,
    k: usize,
    model: String,
    components: Vec<ComponentJson>,
    mean: f64,
    sd: f64,
    candidates: Vec<Candidate>,
}

/// Runs `fit`.
pub fn execute(args: FitArgs) -> anyhow::Result<()> {
    let data = read_numbers(&args.input, args.column.as_deref())?;
    let options = FitOptions {
        restarts: args.restarts,
        seed: args.seed,
        ..FitOptions::default()
    };
    let selection = select_k(&data, args.max_k, &options)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    let gmm = &selection.best.gmm;
    let components: Vec<ComponentJson> = gmm
        .components()
        .iter()
        .map(|c| ComponentJson {
            weight: c.weight,
            mean: c.gaussian.mean(),
            sd: c.gaussian.sd(),
        })
        .collect();
    let model = detector::spec::format_model(gmm);
    let report = Report {
        points: data.len(),
        k: gmm.k(),
        model,
        components,
        mean: gmm.mean(),
        sd: gmm.variance().sqrt(),
        candidates: selection
            .candidates
            .iter()
            .map(|(k, f)| Candidate {
                k: *k,
                log_likelihood: f.log_likelihood,
                bic: f.bic,
                converged: f.converged,
            })
            .collect(),
    };
    match args.format {
        Format::Json => print_json(&report),
        Format::Text => {
            println!("points  {}", report.points);
            println!("chosen  K = {} (smallest BIC)", report.k);
            println!("model   {}", report.model);
            println!("moments mean {:.6}, sd {:.6}", report.mean, report.sd);
            println!("{:>3} {:>16} {:>16}", "K", "log-likelihood", "BIC");
            for c in &report.candidates {
                let mark = if c.k == report.k { " *" } else { "" };
                println!(
                    "{:>3} {:>16.4} {:>16.4}{mark}",
                    c.k, c.log_likelihood, c.bic
                );
            }
            Ok(())
        }
    }
}
