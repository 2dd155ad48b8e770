//! From simulated traffic to calibrated detectors: collect the errors the monitor
//! scores before and after a scenario's OOD onset (the error pools), fit the pre-
//! and post-change mixtures (`detector`'s EM, K by BIC), build each detector, and
//! calibrate its threshold to one target mean time to false alarm.

use detector::{
    AnyDetector, BlockPool, DetectorError, DetectorKind, DetectorOptions, Estimate, EvalError,
    FitError, FitOptions, Gmm, Law, McOptions, calibrate, select_k,
};
use predict::{Errors, Metric, PredictError, Predictor};
use scenarios::Scenario;
use sim::onset::OnsetWatch;

use crate::monitor::{DetectorSlot, Monitor, MonitorConfig};
use crate::samples::record_frames;
use scenarios::time::{past, reached};
use sim::backend::{BackendError, TrafficBackend};
use sim::frame::Frame;

/// Errors scored before and after the OOD onset, kept as streams: one per agent
/// and run, in scoring order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pools {
    /// Scored before the onset (all of them when there is none).
    pub pre: Vec<Vec<Errors>>,
    /// Scored at or after the onset.
    pub post: Vec<Vec<Errors>>,
}

impl Pools {
    /// One metric's streams on one side.
    pub fn streams(side: &[Vec<Errors>], metric: Metric) -> Vec<Vec<f64>> {
        side.iter()
            .map(|s| s.iter().map(|e| e.get(metric)).collect())
            .collect()
    }

    /// One metric's values on each side, streams concatenated.
    pub fn values(&self, metric: Metric) -> (Vec<f64>, Vec<f64>) {
        let flat = |side: &[Vec<Errors>]| Self::streams(side, metric).concat();
        (flat(&self.pre), flat(&self.post))
    }
}

/// Why the pools could not be collected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PoolError {
    /// The backend failed.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The predictor failed.
    #[error(transparent)]
    Predict(#[from] PredictError),
}

/// Runs `scenario` open loop (the backend drives the ego) once per seed and
/// collects the errors the monitor scores under `config` (its slots are ignored;
/// a replay is the same recording whatever the seed, so it runs once, with the
/// first seed;
/// perturbations are executed; scores before `settle_s` are left out), split at the
/// scenario's onset by scoring time. When the scenario's OOD comes from deviations,
/// the post-change pool ends with them (plus the scoring lag): what follows a brief
/// deviation is ordinary driving again and belongs to neither pool.
///
/// # Errors
/// The first backend or predictor error.
pub fn collect_pools(
    backend: &mut dyn TrafficBackend,
    scenario: &Scenario,
    seeds: impl IntoIterator<Item = u64>,
    predictor: &dyn Predictor,
    config: &MonitorConfig,
) -> Result<Pools, PoolError> {
    let runs = crate::sources::distinct_runs(scenario, u64::MAX);
    let mut recorded = Vec::new();
    for seed in seeds
        .into_iter()
        .take(usize::try_from(runs).unwrap_or(usize::MAX))
    {
        let seeded = scenario.clone().with_seed(seed);
        let frames = record_frames(backend, &seeded)?;
        recorded.push((seeded, frames));
    }
    pools_from_frames(&recorded, predictor, config)
}

/// [`collect_pools`] on runs already recorded: each `(seeded scenario, its frames)`
/// (as [`record_frames`] gives them; behavioural deviations are in the frames,
/// observation-level ones are executed here), so one recording serves several
/// predictors.
///
/// # Errors
/// The first predictor error.
pub fn pools_from_frames(
    runs: &[(Scenario, Vec<Frame>)],
    predictor: &dyn Predictor,
    config: &MonitorConfig,
) -> Result<Pools, PoolError> {
    let mut pools = Pools::default();
    let config = MonitorConfig {
        slots: Vec::new(),
        handover_slot: None,
        ..config.clone()
    };
    for (seeded, frames) in runs {
        let lag_frames = config.scored_frames(seeded.sampling().future_frames);
        let lag_s = lag_frames as f64 * seeded.sampling().frame_step_s;
        let post_end_s = seeded
            .deviations()
            .iter()
            .map(|d| d.time_s + d.duration_s + lag_s)
            .reduce(f64::max);
        let mut monitor = Monitor::new(predictor, config.clone()).perceiving(seeded);
        let mut onset = OnsetWatch::new(seeded);
        // (agent, after the onset) → index of its stream in this run.
        let mut open: std::collections::BTreeMap<(u32, bool), usize> = Default::default();
        for frame in frames {
            let after = onset.observe(frame).is_some();
            let step = monitor.observe(frame)?;
            if !reached(step.time_s, config.settle_s) {
                continue;
            }
            if after && post_end_s.is_some_and(|end| past(step.time_s, end)) {
                continue;
            }
            let side = if after {
                &mut pools.post
            } else {
                &mut pools.pre
            };
            for s in &step.scores {
                let i = *open.entry((s.agent, after)).or_insert_with(|| {
                    side.push(Vec::new());
                    side.len() - 1
                });
                side[i].push(s.errors);
            }
        }
    }
    Ok(pools)
}

/// What to calibrate.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSpec {
    /// Detectors, each on `metric`.
    pub detectors: Vec<DetectorKind>,
    /// The error metric watched.
    pub metric: Metric,
    /// Target MTFA, in monitor frames.
    pub mtfa_frames: f64,
    /// Monte Carlo settings of the calibration.
    pub mc: McOptions,
    /// Windows, κ and bins.
    pub options: DetectorOptions,
    /// Largest K tried by the mixture fits.
    pub max_k: usize,
    /// Calibrate on blocks of this many consecutive recorded pre-change errors
    /// (keeping their dependence) instead of on the fitted pre-change mixture.
    pub block_frames: Option<usize>,
}

/// One calibrated detector.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// The detector, ready for the monitor.
    pub slot: DetectorSlot,
    /// Its kind.
    pub kind: DetectorKind,
    /// The threshold the monitor uses: the system-level one once
    /// [`system`](Calibrated::system) is set, the per-stream one before.
    pub threshold: f64,
    /// The threshold calibrated per error stream (on blocks of recorded
    /// in-distribution errors).
    pub per_stream_threshold: f64,
    /// The MTFA of one error stream at the per-stream threshold.
    pub mtfa: Estimate,
    /// The system-level calibration, when it was made.
    pub system: Option<crate::handover_rate::SystemThreshold>,
}

/// The fitted models and the calibrated detectors.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// Pre-change mixture f.
    pub pre: Gmm,
    /// Post-change mixture g.
    pub post: Gmm,
    /// Points in each pool.
    pub pool_sizes: (usize, usize),
    /// The detectors, in the order asked.
    pub detectors: Vec<Calibrated>,
}

/// Why calibration failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// A pool could not be fitted.
    #[error("fitting the {side}-change errors ({points} values): {source}")]
    Fit {
        /// `pre` or `post`.
        side: &'static str,
        /// Pool size.
        points: usize,
        /// Why.
        source: FitError,
    },
    /// A detector could not be built.
    #[error("building {kind}: {source}")]
    Detector {
        /// The detector.
        kind: DetectorKind,
        /// Why.
        source: DetectorError,
    },
    /// The pre-change streams cannot be resampled in blocks.
    #[error("resampling the pre-change streams: {0}")]
    Blocks(EvalError),
    /// A threshold could not be calibrated.
    #[error("calibrating {kind}: {source}")]
    Threshold {
        /// The detector.
        kind: DetectorKind,
        /// Why.
        source: EvalError,
    },
}

/// Fits the pools and calibrates every detector of `spec`: on the fitted
/// pre-change mixture (the paper's way), or on blocks of the recorded pre-change
/// streams when `spec.block_frames` is set.
///
/// # Errors
/// [`CalibrationError`] naming the step that failed.
pub fn calibrate_detectors(
    pre_streams: &[Vec<f64>],
    post_pool: &[f64],
    spec: &CalibrationSpec,
) -> Result<Calibration, CalibrationError> {
    let pre_pool = pre_streams.concat();
    let fit = |side, pool: &[f64]| {
        select_k(pool, spec.max_k, &FitOptions::default())
            .map(|s| s.best.gmm)
            .map_err(|source| CalibrationError::Fit {
                side,
                points: pool.len(),
                source,
            })
    };
    let pre = fit("pre", &pre_pool)?;
    let post = fit("post", post_pool)?;
    let law = match spec.block_frames {
        None => Law::Mixture(pre.clone()),
        Some(block) => Law::Blocks(
            BlockPool::new(pre_streams.to_vec(), block).map_err(CalibrationError::Blocks)?,
        ),
    };
    let mut detectors = Vec::new();
    for &kind in &spec.detectors {
        let build = |b| {
            AnyDetector::build(kind, &pre, &post, &spec.options, b)
                .map_err(|source| CalibrationError::Detector { kind, source })
        };
        let cal = calibrate(&build(0.0)?, &law, spec.mtfa_frames, &spec.mc)
            .map_err(|source| CalibrationError::Threshold { kind, source })?;
        detectors.push(Calibrated {
            slot: DetectorSlot {
                metric: spec.metric,
                detector: build(cal.threshold)?,
            },
            kind,
            threshold: cal.threshold,
            per_stream_threshold: cal.threshold,
            mtfa: cal.mtfa,
            system: None,
        });
    }
    Ok(Calibration {
        pre,
        post,
        pool_sizes: (pre_pool.len(), post_pool.len()),
        detectors,
    })
}
