//! The simulated half of the reproduction, per backend and predictor: the
//! predictor (trained on the backend's in-distribution traffic when it is a learned
//! one), Table 6, the error pools, and the closed-loop runs (Fig. 8 and the study
//! beyond the paper).

use std::path::Path;

use anyhow::Context;
use detector::DetectorKind;
use predict::{
    ConstantVelocity, Dataset, Errors, Gru, GruOptions, KinematicLimits, Metric, OnnxPredictor,
    PerturbOptions, Predictor, PredictorKind, Ridge, SavedModel, Search, error_increase,
};
use scenarios::Scenario;
use serde::Serialize;
use sim::{BackendKind, Frame};

use crate::backends::BackendFactory;
use crate::calibration::{Calibration, Pools, pools_from_frames};
use crate::closed_loop::LoopConfig;
use crate::experiment::{ExperimentConfig, ExperimentResult};
use crate::prepare::{self, CalibrationPools};
use crate::record::NullRecorder;
use crate::samples::record_frames;
use crate::sources;

/// Seed of the training runs (the same as `oodwatch train`'s default).
const TRAIN_SEED: u64 = 1;
/// Seed of the run whose windows make Table 6.
const TABLE6_SEED: u64 = 7;
/// Largest displacement of the perturbed history frame (m), as in `oodwatch perturb`.
pub const PERTURB_BOUND_M: f64 = 0.5;

/// How much simulation the reproduction does per backend and predictor.
#[derive(Debug, Clone)]
pub struct StackSettings {
    /// Runs of the in-distribution scenario the learned predictors train on.
    pub train_runs: u64,
    /// GRU training epochs.
    pub gru_epochs: usize,
    /// Windows of Table 6.
    pub table6_windows: usize,
    /// Seeds per error pool.
    pub pool_runs: u64,
    /// Closed-loop seeds of the OOD scenario.
    pub loop_runs: u64,
    /// Target MTFA of the closed-loop thresholds (frames).
    pub loop_mtfa_frames: f64,
    /// Monte Carlo trials of the closed-loop calibration.
    pub loop_trials: usize,
    /// Window of the baselines.
    pub window: usize,
}

/// Mean errors, clean and attacked (Table 6).
#[derive(Debug, Clone, Serialize)]
pub struct Table6 {
    /// Windows evaluated.
    pub windows: usize,
    /// Largest displacement of the perturbed frame (m).
    pub bound_m: f64,
    /// `(metric, clean m, attacked m)`.
    pub rows: Vec<(&'static str, f64, f64)>,
}

/// The open-loop traffic of one backend, recorded once and shared by every
/// predictor (the backend drives the ego, so the traffic does not depend on the
/// predictor; behavioural deviations are in the frames, observation-level ones are
/// executed when the frames are monitored).
pub struct Recordings {
    /// ID windows of the training runs (empty when no learned predictor is asked for).
    pub train: Option<Dataset>,
    /// ID windows of the run that makes Table 6 and the perturbation limits.
    pub table6: Dataset,
    /// The ID reference's pool runs.
    pub id_pool: Vec<(Scenario, Vec<Frame>)>,
    /// The OOD scenario's pool runs.
    pub ood_pool: Vec<(Scenario, Vec<Frame>)>,
}

/// The scenarios of a reproduction.
#[derive(Clone, Copy)]
pub struct Sources<'a> {
    /// What the learned predictors train on (in-distribution, no onset).
    pub train: &'a Scenario,
    /// The pre-change pool, Table 6 and the perturbation limits.
    pub id: &'a Scenario,
    /// The post-change pool and the closed-loop (or open-loop) runs.
    pub ood: &'a Scenario,
}

/// Records the open-loop runs of `backend` the reproduction needs; a recording
/// set is used whole, every recording once ([`sources::run_seeds`]).
pub fn record(
    backends: &dyn BackendFactory,
    backend: BackendKind,
    scenarios: Sources<'_>,
    settings: &StackSettings,
    learned: bool,
) -> anyhow::Result<Recordings> {
    let Sources { train, id, ood } = scenarios;
    let runs =
        |scenario: &Scenario, first: u64, n: u64| -> anyhow::Result<Vec<(Scenario, Vec<Frame>)>> {
            let mut world = backends.make(sources::reference_backend(scenario, Some(backend)))?;
            sources::run_seeds(scenario, first, n)
                .map(|seed| {
                    let seeded = scenario.clone().with_seed(seed);
                    let frames = record_frames(world.as_mut(), &seeded).with_context(|| {
                        format!("running `{}` with seed {seed}", scenario.name())
                    })?;
                    Ok((seeded, frames))
                })
                .collect()
        };
    // What the predictors learn from and are attacked on: the observed frames.
    let frames_of = |v: Vec<(Scenario, Vec<Frame>)>| {
        v.iter()
            .map(|(s, f)| sim::perception::observe_run(s, f))
            .collect::<Vec<_>>()
    };
    let train = if learned {
        let recorded = frames_of(runs(train, TRAIN_SEED, settings.train_runs)?);
        Some(prepare::dataset_from_frames(train, &recorded)?)
    } else {
        None
    };
    let table6 = prepare::dataset_from_frames(id, &frames_of(runs(id, TABLE6_SEED, 1)?))?;
    let seeds = prepare::CALIBRATION_SEED;
    Ok(Recordings {
        train,
        table6,
        id_pool: runs(id, seeds, settings.pool_runs)?,
        ood_pool: runs(ood, seeds, settings.pool_runs)?,
    })
}

/// The error pools of `predictor` on the recorded pool runs.
pub fn pools(
    recordings: &Recordings,
    predictor: &dyn Predictor,
    experiment: &ExperimentConfig,
) -> anyhow::Result<CalibrationPools> {
    let side = |runs: &[(Scenario, Vec<Frame>)]| -> anyhow::Result<(Pools, String)> {
        let Some((scenario, _)) = runs.first() else {
            anyhow::bail!("no recorded run to collect errors from");
        };
        let config = prepare::pool_monitor(scenario, experiment, Metric::Ade);
        Ok((
            pools_from_frames(runs, predictor, &config)?,
            scenario.name().to_owned(),
        ))
    };
    let (id, id_name) = side(&recordings.id_pool)?;
    let (ood, ood_name) = side(&recordings.ood_pool)?;
    Ok(CalibrationPools {
        id,
        ood,
        sources: (id_name, ood_name),
    })
}

/// A predictor ready for the reproduction, and how it was made.
pub struct Trained {
    /// The predictor.
    pub predictor: Box<dyn Predictor>,
    /// Validation ADE of the predictor and of constant velocity, for learned ones.
    pub validation_ade_m: Option<(f64, f64)>,
}

/// Builds the predictor `kind` for `backend`: constant velocity, a ridge/GRU model
/// trained on the recorded ID traffic and saved to `models_dir`, or the ONNX model
/// in `onnx_file` (validated on the same held-out windows as the trained ones).
pub fn train(
    backend: BackendKind,
    kind: PredictorKind,
    onnx_file: Option<&Path>,
    id: &Scenario,
    recordings: &Recordings,
    settings: &StackSettings,
    models_dir: &Path,
) -> anyhow::Result<Trained> {
    let s = id.sampling();
    let cv = ConstantVelocity::new(s.history_frames, s.future_frames)?;
    let split = || -> anyhow::Result<(Dataset, Dataset)> {
        let data = recordings
            .train
            .as_ref()
            .context("no training runs were recorded")?;
        Ok(data.split(0.2, TRAIN_SEED)?)
    };
    let (model, validation) = match kind {
        PredictorKind::Cv => {
            return Ok(Trained {
                predictor: Box::new(cv),
                validation_ade_m: None,
            });
        }
        PredictorKind::Onnx => {
            let file = onnx_file.context("the onnx predictor needs its file (onnx:FILE)")?;
            let predictor: Box<dyn Predictor> = Box::new(OnnxPredictor::load(
                file,
                s.history_frames,
                s.future_frames,
            )?);
            let validation_ade_m = match recordings.train.is_some() {
                true => {
                    let (_, validation) = split()?;
                    Some((
                        validation.mean_errors(predictor.as_ref())?.ade_m,
                        validation.mean_errors(&cv)?.ade_m,
                    ))
                }
                false => None,
            };
            return Ok(Trained {
                predictor,
                validation_ade_m,
            });
        }
        PredictorKind::Ridge => {
            let (train, validation) = split()?;
            (SavedModel::Ridge(Ridge::fit(&train, 1e-2)?), validation)
        }
        PredictorKind::Gru => {
            let (train, validation) = split()?;
            let options = GruOptions {
                epochs: settings.gru_epochs,
                seed: TRAIN_SEED,
                ..GruOptions::default()
            };
            (SavedModel::Gru(Gru::fit(&train, &options)?.0), validation)
        }
    };
    let path = models_dir.join(format!("{backend}-{kind}.json"));
    let note = format!(
        "{kind} on {} runs of `{}` ({backend}) from seed {TRAIN_SEED}",
        settings.train_runs,
        id.name()
    );
    model
        .save(&path, &note)
        .with_context(|| format!("saving {}", path.display()))?;
    let predictor = model.into_predictor();
    let validation_ade_m = Some((
        validation.mean_errors(predictor.as_ref())?.ade_m,
        validation.mean_errors(&cv)?.ade_m,
    ));
    Ok(Trained {
        predictor,
        validation_ade_m,
    })
}

/// The experiment settings of the reproduction's runs, with perturbation limits
/// measured on `table6_data`.
pub fn experiment(table6_data: &Dataset, id: &Scenario) -> anyhow::Result<ExperimentConfig> {
    let limits = KinematicLimits::measure(table6_data, id.sampling().frame_step_s, 1.0)?;
    Ok(ExperimentConfig::standard(
        DetectorKind::Mix,
        LoopConfig::default(),
        limits,
        sources::SETTLE_S,
    ))
}

/// Table 6: mean errors of `predictor` on `windows` windows, clean and with one
/// history frame moved adversarially by at most [`PERTURB_BOUND_M`].
pub fn table6(
    predictor: &dyn Predictor,
    data: &Dataset,
    windows: usize,
    experiment: &ExperimentConfig,
    id: &Scenario,
) -> anyhow::Result<Table6> {
    let step = (data.len() / windows.max(1)).max(1);
    let picked: Vec<_> = data
        .samples()
        .iter()
        .step_by(step)
        .take(windows)
        .cloned()
        .collect();
    let data = Dataset::new(picked, data.history_len(), data.horizon())?;
    let options = PerturbOptions {
        bound_m: PERTURB_BOUND_M,
        limits: experiment.perturbation_limits,
        frame_step_s: id.sampling().frame_step_s,
        metric: Metric::Ade,
        search: Search::Gradient { steps: 20 },
    };
    let (clean, attacked): (Errors, Errors) = error_increase(predictor, &data, &options)?;
    Ok(Table6 {
        windows: data.len(),
        bound_m: PERTURB_BOUND_M,
        rows: Metric::PAPER
            .into_iter()
            .map(|m| (m.name(), clean.get(m), attacked.get(m)))
            .collect(),
    })
}

/// Closed-loop runs seen through one metric's detectors: `loop_runs` seeds of the
/// OOD scenario and one of the ID scenario.
pub struct LoopRuns {
    /// The OOD runs, by seed.
    pub ood: Vec<ExperimentResult>,
    /// The ID run.
    pub id: ExperimentResult,
}

/// Runs the closed loops once for every metric: the detectors of all metrics watch
/// the same runs (each calibrated on blocks of its recorded ID streams), CUSUM Mix
/// on the first metric hands over. Returns one view per metric, in `Metric::PAPER`
/// order.
#[allow(clippy::too_many_arguments)]
pub fn closed_loops(
    backends: &dyn BackendFactory,
    backend: BackendKind,
    predictor: &dyn Predictor,
    pools: &CalibrationPools,
    ood: &Scenario,
    id: &Scenario,
    experiment: &ExperimentConfig,
    settings: &StackSettings,
) -> anyhow::Result<Vec<LoopRuns>> {
    let mut merged: Option<Calibration> = None;
    for metric in Metric::PAPER {
        let spec = prepare::calibration_spec(
            DetectorKind::ALL.to_vec(),
            metric,
            settings.loop_mtfa_frames,
            settings.loop_trials,
            settings.window,
            ood,
        );
        let c = prepare::calibrate_pools(pools, &spec)?.calibration;
        match merged.as_mut() {
            None => merged = Some(c),
            Some(m) => m.detectors.extend(c.detectors),
        }
    }
    let calibration = merged.context("no metric to calibrate")?;
    let run = |scenario: Scenario| {
        prepare::run_with(
            backends,
            backend,
            predictor,
            &calibration,
            experiment,
            &scenario,
            &mut NullRecorder,
        )
        .map(|(result, _)| result)
    };
    let ood_runs = sources::run_seeds(ood, 1, settings.loop_runs)
        .map(|seed| run(ood.clone().with_seed(seed)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let id_run = run(id.clone().with_seed(1))?;
    let per = DetectorKind::ALL.len();
    Ok(Metric::PAPER
        .into_iter()
        .enumerate()
        .map(|(i, metric)| LoopRuns {
            ood: ood_runs
                .iter()
                .map(|r| view(r, i * per..(i + 1) * per, metric))
                .collect(),
            id: view(&id_run, i * per..(i + 1) * per, metric),
        })
        .collect())
}

/// `result` with only the detectors in `slots` (all watching `metric`).
fn view(
    result: &ExperimentResult,
    slots: std::ops::Range<usize>,
    metric: Metric,
) -> ExperimentResult {
    let mut out = result.clone();
    out.metric = metric;
    out.detectors = result
        .detectors
        .get(slots.clone())
        .map(<[_]>::to_vec)
        .unwrap_or_default();
    for row in &mut out.stream {
        row.statistics = row
            .statistics
            .get(slots.clone())
            .map(<[_]>::to_vec)
            .unwrap_or_default();
    }
    out
}
