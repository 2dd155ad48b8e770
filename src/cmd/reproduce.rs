//! `oodwatch reproduce`: the paper's tables and figures on our backends, with each
//! of its claims checked.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::bail;
use clap::Args;
use predict::PredictorKind;

use super::predictor_arg::PredictorArg;
use sim::BackendKind;

use crate::reproduce::{self, Components, DelaySettings, Settings, StackSettings};

/// Arguments of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Backends, comma-separated: native, sumo, highway-env, replay (default: native
    /// and sumo; with --quick, native). highway-env steps some 5,000 times slower
    /// than native and adds about 16 minutes.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    backends: Option<Vec<BackendKind>>,
    /// Predictors, comma-separated: cv, ridge, gru (trained here), onnx:FILE (an
    /// ONNX model of yours; default: cv, ridge and gru; with --quick, cv and ridge).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    predictors: Option<Vec<PredictorArg>>,
    /// Monte Carlo trials per model-based estimate (default 10000; with --quick, 2000).
    #[arg(long, value_name = "N")]
    trials: Option<usize>,
    /// A reduced run (one backend, two predictors, fewer trials, seeds and MTFA
    /// points) that finishes in seconds.
    #[arg(long)]
    quick: bool,
    /// The MTFA (in samples) at which Fig. 9 compares the detectors.
    #[arg(long, value_name = "N", default_value_t = 1000.0)]
    mtfa: f64,
    /// The in-distribution scenario (no onset): its errors are the pre-change pool and
    /// Table 6's, and the learned predictors train on it unless --train-scenario
    /// names another. A name or a TOML file; a recording set is used whole.
    #[arg(long, value_name = "SCENARIO", default_value = "straight-id")]
    id_scenario: String,
    /// The in-distribution scenario the learned predictors train on (default: the
    /// ID scenario), e.g. the training part of a recording set whose validation
    /// part is --id-scenario.
    #[arg(long, value_name = "SCENARIO")]
    train_scenario: Option<String>,
    /// The scenario whose post-onset errors are the post-change pool and whose
    /// closed-loop runs measure the real delays (open loop for a replay). A name or
    /// a TOML file.
    #[arg(long, value_name = "SCENARIO", default_value = "straight-perturbed")]
    ood: String,
    /// Mixtures of the model-based part (Fig. 5 to 10): `2` components, the
    /// paper's, or `bic`, BIC's choice of K ≤ 3 as `run` and `batch` calibrate.
    #[arg(long, value_name = "K", value_enum, default_value = "2")]
    components: Components,
    /// Closed-loop seeds of the OOD scenario (default 5; with --quick, 2).
    #[arg(long, value_name = "N")]
    loop_runs: Option<u64>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
    out: PathBuf,
}

impl ReproduceArgs {
    fn settings(&self) -> anyhow::Result<Settings> {
        let q = self.quick;
        let backends = self.backends.clone().unwrap_or_else(|| {
            if q {
                vec![BackendKind::Native]
            } else {
                vec![BackendKind::Native, BackendKind::Sumo]
            }
        });
        let (predictors, onnx) = match &self.predictors {
            Some(list) => predictor_list(list)?,
            None if q => (vec![PredictorKind::Cv, PredictorKind::Ridge], None),
            None => (
                vec![PredictorKind::Cv, PredictorKind::Ridge, PredictorKind::Gru],
                None,
            ),
        };
        if backends.is_empty() || predictors.is_empty() {
            bail!("--backends and --predictors need at least one name each");
        }
        let trials = self.trials.unwrap_or(if q { 2000 } else { 10_000 });
        if trials < 2 {
            bail!("--trials must be at least 2");
        }
        if !(self.mtfa.is_finite() && self.mtfa >= 10.0) {
            bail!("--mtfa must be at least 10 samples, got {}", self.mtfa);
        }
        let curve_targets: Vec<f64> = if q {
            vec![100.0, 300.0, 1000.0]
        } else {
            vec![50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0]
        };
        Ok(Settings {
            backends,
            predictors,
            onnx,
            id: self.id_scenario.clone(),
            train: self.train_scenario.clone(),
            components: self.components,
            ood: self.ood.clone(),
            quick: q,
            delays: DelaySettings {
                trials,
                aux_trials: trials.min(if q { 500 } else { 2000 }),
                mtfa: self.mtfa,
                curve_targets,
                window: 30,
                seed: 42,
            },
            stack: StackSettings {
                train_runs: if q { 1 } else { 3 },
                gru_epochs: if q { 10 } else { 30 },
                table6_windows: if q { 100 } else { 500 },
                pool_runs: if q { 2 } else { 3 },
                loop_runs: self.loop_runs.unwrap_or(if q { 2 } else { 5 }),
                loop_mtfa_frames: self.mtfa,
                loop_trials: if q { 300 } else { 1000 },
                window: 30,
            },
            out: self.out.clone(),
        })
    }
}

/// Runs `reproduce`.
pub fn execute(args: ReproduceArgs) -> anyhow::Result<()> {
    let settings = args.settings()?;
    let started = Instant::now();
    let report = reproduce::run(&settings)?;
    println!();
    println!("{:<44} {:<18} {:>9}", "claim", "verdict", "holds in");
    for c in &report.claims {
        println!("{:<44} {:<18} {:>9}", c.id, c.verdict, c.holds_in());
    }
    println!();
    println!(
        "report -> {} (and report.json, figures/, models/) in {:.0} s",
        settings.out.join("report.md").display(),
        started.elapsed().as_secs_f64()
    );
    if !report.failures.is_empty() {
        bail!(
            "the reproduction is incomplete, {} part(s) failed (listed in the report): {}",
            report.failures.len(),
            report.failures.join("; ")
        );
    }
    Ok(())
}

/// The kinds of `--predictors` and the file of its `onnx:FILE` entry.
fn predictor_list(list: &[PredictorArg]) -> anyhow::Result<(Vec<PredictorKind>, Option<PathBuf>)> {
    let mut kinds = Vec::new();
    let mut onnx = None;
    for p in list {
        let kind = match p {
            PredictorArg::Kind(PredictorKind::Onnx) => {
                bail!("--predictors: onnx needs its file, onnx:FILE")
            }
            PredictorArg::Kind(kind) => *kind,
            PredictorArg::Spec(spec) => match spec.model() {
                Some(file) if spec.kind() == PredictorKind::Onnx => {
                    if onnx.replace(file.to_path_buf()).is_some() {
                        bail!("--predictors names more than one onnx:FILE; give one per run");
                    }
                    PredictorKind::Onnx
                }
                _ => bail!(
                    "--predictors: the reproduction trains {} itself; give `{}` without a file",
                    spec.kind(),
                    spec.kind()
                ),
            },
        };
        if kinds.contains(&kind) {
            bail!("--predictors names {kind} twice");
        }
        kinds.push(kind);
    }
    Ok((kinds, onnx))
}
