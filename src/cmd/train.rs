//! `oodwatch train`: fit a learned predictor on in-distribution traffic.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use predict::{ConstantVelocity, Gru, GruOptions, Ridge, SavedModel};

/// The learned predictors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Learned {
    /// Ridge regression on history displacements.
    Ridge,
    /// A GRU sequence model.
    Gru,
}

/// Arguments of `train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Scenario whose traffic is the training data (a built-in name or a path).
    #[arg(long, value_name = "SCENARIO", default_value = "straight-id")]
    scenario: String,
    /// Which predictor to train.
    #[arg(long, value_enum)]
    predictor: Learned,
    /// Where to save the model (a versioned JSON file).
    #[arg(long, value_name = "MODEL")]
    out: PathBuf,
    /// Traffic backend that generates the data (default: replay for a scenario with
    /// a `[replay]` table, native otherwise).
    #[arg(long, value_name = "NAME")]
    backend: Option<sim::BackendKind>,
    /// Seed of the first run; the runs use consecutive seeds, the validation split too.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Runs of the scenario (default: 3 simulated runs; every recording of a
    /// recording set).
    #[arg(long, value_name = "N")]
    runs: Option<u64>,
    /// Ridge regularisation.
    #[arg(long, value_name = "L", default_value_t = 1e-2)]
    lambda: f64,
    /// GRU training passes.
    #[arg(long, value_name = "N", default_value_t = GruOptions::default().epochs)]
    epochs: usize,
    /// GRU hidden units.
    #[arg(long, value_name = "N", default_value_t = GruOptions::default().hidden)]
    hidden: usize,
}

/// Runs `train`.
pub fn execute(args: TrainArgs) -> anyhow::Result<()> {
    if args.runs == Some(0) {
        bail!("--runs must be at least 1");
    }
    // The model's folder first, so that a path that cannot be written fails
    // before the training, not after it.
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the folder of {}", args.out.display()))?;
    }
    let scenario = stack::sources::resolve(&args.scenario)?;
    let set = scenario.recording_set().map(|s| s.recordings.len() as u64);
    let runs = args.runs.unwrap_or(set.unwrap_or(3));
    if scenario.is_ood() {
        bail!(
            "`{}` has an OOD onset; learned predictors are trained on in-distribution scenarios only",
            scenario.name()
        );
    }
    let backend = stack::sources::backend_for(&scenario, args.backend)?;
    let data = stack::prepare::training_data(
        &crate::backends::AllBackends,
        backend,
        &scenario,
        args.seed,
        runs,
    )?;
    let (train, validation) = data.split(0.2, args.seed)?;
    let model = match args.predictor {
        Learned::Ridge => SavedModel::Ridge(Ridge::fit(&train, args.lambda)?),
        Learned::Gru => {
            let options = GruOptions {
                hidden: args.hidden,
                epochs: args.epochs,
                seed: args.seed,
                ..GruOptions::default()
            };
            SavedModel::Gru(Gru::fit(&train, &options)?.0)
        }
    };
    let predictor = model.clone().into_predictor();
    let cv = ConstantVelocity::new(data.history_len(), data.horizon())?;
    let (fit, val, base) = (
        train.mean_errors(predictor.as_ref())?,
        validation.mean_errors(predictor.as_ref())?,
        validation.mean_errors(&cv)?,
    );
    let note = match (scenario.recording_set(), scenario.replay()) {
        (Some(set), _) => format!(
            "{} on {} of the {} recording(s) of `{}` from seed {}",
            predictor.name(),
            stack::sources::distinct_runs(&scenario, runs),
            set.recordings.len(),
            scenario.name(),
            args.seed
        ),
        (None, Some(r)) => format!(
            "{} on the recording of `{}` ({}, {} s to {} s)",
            predictor.name(),
            scenario.name(),
            r.file.display(),
            r.start_s,
            r.end_s
        ),
        (None, None) => format!(
            "{} on {} runs of `{}` from seed {}",
            predictor.name(),
            runs,
            scenario.name(),
            args.seed
        ),
    };
    model.save(&args.out, &note)?;
    println!(
        "trained {note}: {} windows ({} train, {} validation)",
        data.len(),
        train.len(),
        validation.len()
    );
    println!(
        "ADE train {:.3} m, validation {:.3} m (constant velocity {:.3} m); FDE validation {:.3} m",
        fit.ade_m, val.ade_m, base.ade_m, val.fde_m
    );
    println!("saved {}", args.out.display());
    Ok(())
}
