//! The JSON files a run leaves: `result.json` (what the run measured, with its
//! calibration) and `summary.json` (what ran), each a serde type with a
//! `schema_version`.
//!
//! Both are written through `serde_json::Value`, whose maps keep their keys in
//! alphabetical order, so a file's layout does not depend on field order here.

use detector::DetectorKind;
use scenarios::Scenario;
use serde::Serialize;
use sim::BackendKind;
use stack::experiment::ExperimentResult;
use stack::prepare::Prepared;
use stack::system_calibration::SystemThreshold;
use stack::{RunConfig, RunOptions};

/// The version of the layout of `result.json` and `summary.json`; raised when a
/// field is added, changes meaning or goes (2: `result.json` records the run's
/// settings; 3: thresholds are system-level, each detector records its
/// per-stream threshold and its system calibration; 4: a batch's runs name their
/// group's calibration file, `calibration_file`, instead of repeating it, and
/// record the swept `parameters`; 5: outcomes record `time_below_severe_ttc_s`
/// and `min_pet_s`, settings `score_frames`; 6: settings `fusion`; 7: outcomes
/// record `box_entry_s`; 8: tiered alarms — settings `warning_mtfa_hours`, a
/// detector's system calibration its `warning`, outcomes `warning_s`,
/// `cautious_s` and `distance_m`, and the `tiered` policy; 9: outcomes record
/// the follower's `min_rear_ttc_s` and `time_below_severe_rear_ttc_s`; 10:
/// outcomes record `hard_brakes_after_onset`).
pub const SCHEMA_VERSION: u32 = 10;

/// The first version whose outcomes count the hard brakes after the onset.
pub const HARD_BRAKES_AFTER_ONSET_SINCE: u32 = 10;

/// The name of a run's result file, for `run` and for each run of a batch.
pub const RESULT_FILE: &str = "result.json";

/// One mixture component (weight, mean, standard deviation).
pub use stack::preparation_file::ComponentRecord as Component;
use stack::preparation_file::components;

/// One calibrated detector.
#[derive(Debug, Serialize)]
pub struct CalibratedDetector {
    /// The detector.
    pub detector: DetectorKind,
    /// The threshold the monitor used (system level).
    pub threshold: f64,
    /// The threshold calibrated for one error stream.
    pub per_stream_threshold: f64,
    /// The MTFA of one error stream at the per-stream threshold (monitor frames).
    pub mtfa_frames: f64,
    /// Its standard error.
    pub mtfa_stderr: f64,
    /// The system-level calibration: whether the target is feasible, and the
    /// false-handover rates on the calibration and the held-out runs with their
    /// Poisson 95 % intervals.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub system: Option<SystemThreshold>,
}

/// Where a run's thresholds came from.
#[derive(Debug, Serialize)]
pub struct CalibrationRecord {
    /// Scenario of the pre-change pool.
    pub pre_source: String,
    /// Scenario of the post-change pool.
    pub post_source: String,
    /// Errors in the pre-change pool.
    pub pre_pool: usize,
    /// Errors in the post-change pool.
    pub post_pool: usize,
    /// The fitted pre-change mixture.
    pub pre_mixture: Vec<Component>,
    /// The fitted post-change mixture.
    pub post_mixture: Vec<Component>,
    /// Every detector's threshold.
    pub detectors: Vec<CalibratedDetector>,
}

/// `result.json`: what one run measured (the run's [`ExperimentResult`] without
/// its error stream, which is `stream.csv`), how it was calibrated and with what
/// settings.
#[derive(Debug, Serialize)]
pub struct ResultFile<'a> {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// What the run measured.
    #[serde(flatten)]
    pub result: &'a ExperimentResult,
    /// The label of the predictor in a batch (kind and model file stem).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predictor_label: Option<String>,
    /// The scenario's length, in a batch (its exposure).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// The file a replay played, in a batch (a recording set's seeds play
    /// different files).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording: Option<String>,
    /// The values of a batch's swept parameters at this run's point.
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub parameters: std::collections::BTreeMap<String, serde_json::Value>,
    /// The calibration (of a single run; a batch's runs name their group's file
    /// instead).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<CalibrationRecord>,
    /// In a batch: the group's calibration file, relative to the batch folder
    /// (`stack::preparation_file`'s layout: mixtures, pools, every detector's
    /// thresholds and system-level calibration).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration_file: Option<String>,
    /// Every setting of the run, as a batch file would give it.
    pub settings: &'a RunOptions,
}

impl<'a> ResultFile<'a> {
    /// The result file of `result`, run with `config` and calibrated as `prepared`
    /// says.
    pub fn new(result: &'a ExperimentResult, prepared: &Prepared, config: &'a RunConfig) -> Self {
        let cal = &prepared.calibrated;
        Self {
            schema_version: SCHEMA_VERSION,
            result,
            predictor_label: None,
            duration_s: None,
            recording: None,
            parameters: Default::default(),
            calibration_file: None,
            calibration: Some(CalibrationRecord {
                pre_source: cal.sources.0.clone(),
                post_source: cal.sources.1.clone(),
                pre_pool: cal.calibration.pool_sizes.0,
                post_pool: cal.calibration.pool_sizes.1,
                pre_mixture: components(&cal.calibration.pre),
                post_mixture: components(&cal.calibration.post),
                detectors: cal
                    .calibration
                    .detectors
                    .iter()
                    .map(|d| CalibratedDetector {
                        detector: d.kind,
                        threshold: d.threshold,
                        per_stream_threshold: d.per_stream_threshold,
                        mtfa_frames: d.mtfa.mean,
                        mtfa_stderr: d.mtfa.stderr,
                        system: d.system.clone(),
                    })
                    .collect(),
            }),
            settings: config.options(),
        }
    }
}

/// A deviation of the scenario, and who executes it.
#[derive(Debug, Serialize)]
pub struct DeviationRecord {
    /// Start.
    pub time_s: f64,
    /// The deviating agent (null: a history perturbation of every watched agent).
    pub agent: Option<u32>,
    /// Its kind.
    pub kind: &'static str,
    /// `world` (behavioural) or `monitor` (observation-level).
    pub executed_by: &'static str,
}

/// The recording a replay played.
#[derive(Debug, Serialize)]
pub struct ReplayRecord {
    /// The file.
    pub file: String,
    /// Its layout.
    pub format: &'static str,
    /// Start of the span played.
    pub start_s: f64,
    /// End of the span played.
    pub end_s: f64,
    /// The vehicle playing the ego, if any.
    pub ego: Option<u32>,
}

/// The other files of a run.
#[derive(Debug, Serialize)]
pub struct FileNames {
    /// The trajectories.
    pub trajectories: &'static str,
    /// The error stream.
    pub stream: &'static str,
    /// The result.
    pub results: &'static str,
}

/// `summary.json`: what ran.
#[derive(Debug, Serialize)]
pub struct SummaryFile<'a> {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scenario name.
    pub scenario: &'a str,
    /// Its description.
    pub description: &'a str,
    /// Backend.
    pub backend: BackendKind,
    /// Seed.
    pub seed: u64,
    /// Length.
    pub duration_s: f64,
    /// Simulation step.
    pub step_s: f64,
    /// Simulation steps.
    pub steps: u64,
    /// Monitor frame step.
    pub frame_step_s: f64,
    /// Monitor frames kept.
    pub frames: usize,
    /// `L_I`.
    pub history_frames: usize,
    /// `L_O`.
    pub future_frames: usize,
    /// Distinct agents seen.
    pub agents_seen: usize,
    /// OOD onset: the scenario's fixed one, or the one the run reached.
    pub ood_onset_s: Option<f64>,
    /// The recording of a replay.
    pub replay: Option<ReplayRecord>,
    /// The deviations.
    pub deviations: Vec<DeviationRecord>,
    /// The other files.
    pub files: FileNames,
}

impl<'a> SummaryFile<'a> {
    /// The summary of a run of `scenario` on `backend` that kept `frames` frames
    /// with `agents_seen` distinct agents.
    pub fn new(
        scenario: &'a Scenario,
        backend: BackendKind,
        frames: usize,
        agents_seen: usize,
    ) -> Self {
        let s = scenario.sampling();
        Self {
            schema_version: SCHEMA_VERSION,
            scenario: scenario.name(),
            description: scenario.description(),
            backend,
            seed: scenario.seed(),
            duration_s: scenario.duration_s(),
            step_s: scenario.step_s(),
            steps: scenario.steps(),
            frame_step_s: s.frame_step_s,
            frames,
            history_frames: s.history_frames,
            future_frames: s.future_frames,
            agents_seen,
            ood_onset_s: scenario.ood_onset_s(),
            replay: scenario.replay().map(|r| ReplayRecord {
                file: r.file.display().to_string(),
                format: r.format.name(),
                start_s: r.start_s,
                end_s: r.end_s,
                ego: r.ego,
            }),
            deviations: scenario
                .deviations()
                .iter()
                .map(|d| DeviationRecord {
                    time_s: d.time_s,
                    agent: d.agent,
                    kind: d.kind.name(),
                    executed_by: if d.kind.is_behavioural() {
                        "world"
                    } else {
                        "monitor"
                    },
                })
                .collect(),
            files: FileNames {
                trajectories: "trajectories.csv",
                stream: "stream.csv",
                results: RESULT_FILE,
            },
        }
    }
}

/// `value` as pretty JSON with a final newline, keys in alphabetical order.
///
/// # Errors
/// A value serde cannot represent (a non-string map key).
pub fn to_json(value: &impl Serialize) -> serde_json::Result<String> {
    Ok(serde_json::to_string_pretty(&serde_json::to_value(value)?)? + "\n")
}
