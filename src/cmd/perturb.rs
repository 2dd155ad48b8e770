//! `oodwatch perturb`: how much a single-frame adversarial perturbation of the
//! observed history hurts a predictor (the paper's Table 6).

use std::path::PathBuf;

use anyhow::bail;
use clap::Args;
use predict::{Metric, PerturbOptions, PredictorKind, Search, error_increase};

use super::predictor_arg::PredictorArg;
use sim::BackendKind;
use stack::prepare::{limits_of, predictor, training_data};
use stack::sources::{ID_REFERENCE, backend_for, reference_backend};

use crate::backends::AllBackends;

/// Arguments of `perturb`.
#[derive(Debug, Args)]
pub struct PerturbArgs {
    /// Predictor: cv; ridge or gru with --model FILE, or ridge:FILE, gru:FILE;
    /// onnx:FILE for any ONNX model (black-box search or numerical gradients work
    /// on every predictor).
    #[arg(long, value_name = "NAME[:FILE]", default_value_t = PredictorArg::Kind(PredictorKind::Cv))]
    predictor: PredictorArg,
    /// Model file of a learned predictor.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Scenario whose traffic is perturbed (in-distribution by default).
    #[arg(long, value_name = "SCENARIO", default_value = "straight-id")]
    scenario: String,
    /// Traffic backend (default: replay for a scenario with a `[replay]` table,
    /// native otherwise).
    #[arg(long, value_name = "NAME")]
    backend: Option<BackendKind>,
    /// Largest displacement of the perturbed frame.
    #[arg(long, value_name = "M", default_value_t = 0.5)]
    bound_m: f64,
    /// Metric the attack maximises.
    #[arg(long, value_name = "METRIC", default_value = "ade")]
    metric: Metric,
    /// Use the seeded black-box search instead of gradient ascent.
    #[arg(long)]
    black_box: bool,
    /// Windows evaluated (taken evenly from one run, or from every recording of
    /// a recording set).
    #[arg(long, value_name = "N", default_value_t = 500)]
    samples: usize,
    /// Seed of the run (and of the black-box search).
    #[arg(long, value_name = "S", default_value_t = 7)]
    seed: u64,
}

/// Runs `perturb`.
pub fn execute(args: PerturbArgs) -> anyhow::Result<()> {
    if !(args.bound_m.is_finite() && args.bound_m >= 0.0) || args.samples == 0 {
        bail!("--bound-m must be >= 0 and --samples at least 1");
    }
    let scenario = stack::sources::resolve(&args.scenario)?;
    let spec = args.predictor.spec(args.model.clone())?;
    let predictor = predictor(&spec, &scenario)?;
    let backend = backend_for(&scenario, args.backend)?;
    // One run; a recording set's every recording.
    let runs = scenario
        .recording_set()
        .map_or(1, |set| set.recordings.len() as u64);
    let all = training_data(&AllBackends, backend, &scenario, args.seed, runs)?;
    let step = (all.len() / args.samples).max(1);
    let picked: Vec<_> = all
        .samples()
        .iter()
        .step_by(step)
        .take(args.samples)
        .cloned()
        .collect();
    let data = predict::Dataset::new(picked, all.history_len(), all.horizon())?;
    let frame_step_s = scenario.sampling().frame_step_s;
    // Plausible kinematics come from the in-distribution data at hand: a
    // recording's own (before its onset, if it has one), else the simulated
    // in-distribution reference.
    let id = match scenario.replay() {
        Some(_) => scenario.clone(),
        None => stack::sources::resolve(ID_REFERENCE)?,
    };
    let limits = limits_of(&AllBackends, &id, reference_backend(&id, args.backend))?;
    let search = if args.black_box {
        Search::Random {
            candidates: 64,
            seed: args.seed,
        }
    } else {
        Search::Gradient { steps: 20 }
    };
    let options = PerturbOptions {
        bound_m: args.bound_m,
        limits,
        frame_step_s,
        metric: args.metric,
        search,
    };
    let (clean, attacked) = error_increase(predictor.as_ref(), &data, &options)?;
    println!(
        "{} predictor on {} windows of `{}`, one frame moved by at most {} m ({}):",
        predictor.name(),
        data.len(),
        scenario.name(),
        args.bound_m,
        if args.black_box {
            "black-box search"
        } else {
            "gradient ascent"
        }
    );
    // The paper's three, and the metric attacked when it is not one of them.
    let shown: Vec<Metric> = Metric::ALL
        .into_iter()
        .filter(|m| Metric::PAPER.contains(m) || *m == args.metric)
        .collect();
    let w = shown
        .iter()
        .map(|m| m.name().len())
        .max()
        .unwrap_or(0)
        .max(6);
    println!(
        "{:<w$} {:>10} {:>11} {:>9}",
        "metric", "clean (m)", "attacked (m)", "increase"
    );
    for m in shown {
        let (c, a) = (clean.get(m), attacked.get(m));
        println!(
            "{:<w$} {:>10.3} {:>11.3} {:>8.1}%",
            m.name(),
            c,
            a,
            100.0 * (a - c) / c.max(1e-12)
        );
    }
    Ok(())
}
