//! Flags shared by `run` and `demo`: they turn into the stack's one validated
//! [`RunConfig`], whose defaults they show (and do not restate).

use std::path::PathBuf;
use std::sync::LazyLock;

use clap::Args;
use detector::DetectorKind;
use predict::Metric;

use super::predictor_arg::PredictorArg;
use sim::BackendKind;
use stack::monitor::Fusion;
use stack::{RunConfig, RunOptions};

/// The defaults of a run, from the stack (stated there once).
static DEFAULTS: LazyLock<RunOptions> = LazyLock::new(RunOptions::default);

/// The set-up of the driving stack under test.
#[derive(Debug, Args, Clone)]
#[command(next_help_heading = "Driving stack and calibration")]
pub struct StackArgs {
    /// Traffic backend (default: replay for a scenario with a `[replay]` table,
    /// native otherwise).
    #[arg(long, value_name = "NAME")]
    pub backend: Option<BackendKind>,
    /// In-distribution reference of the calibration (a built-in name or a path):
    /// its errors before its onset make the pre-change pool (default: straight-id;
    /// for a replay with an onset, the recording before it).
    #[arg(long, value_name = "SCENARIO")]
    pub id_scenario: Option<String>,
    /// OOD reference of the calibration: its errors after its onset make the
    /// post-change pool (default: the scenario itself, or intersection-ood when it
    /// has no onset).
    #[arg(long, value_name = "SCENARIO")]
    pub ood_scenario: Option<String>,
    /// Predictor: cv (constant velocity); ridge or gru with --model FILE (from
    /// `oodwatch train`), or ridge:FILE, gru:FILE; onnx:FILE for any ONNX model
    /// (input [batch, L_I, 2], output [batch, L_O, 2], relative to the last
    /// observed position).
    #[arg(long, value_name = "NAME[:FILE]", default_value_t = PredictorArg::Kind(DEFAULTS.predictor.kind()))]
    pub predictor: PredictorArg,
    /// Model file of a learned predictor (from `oodwatch train`).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Detectors watching the errors, comma-separated [default: all six].
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub detectors: Option<Vec<DetectorKind>>,
    /// The error metric the detectors watch (`lateral`: across the observed path,
    /// not the paper's).
    #[arg(long, value_name = "METRIC", default_value_t = DEFAULTS.metric)]
    pub metric: Metric,
    /// The detector whose alarm hands control to the human (must be in --detectors).
    #[arg(long, value_name = "NAME", default_value_t = DEFAULTS.handover)]
    pub handover: DetectorKind,
    /// Target mean time to false alarm, in hours of driving [default: 1].
    #[arg(long, value_name = "H", conflicts_with = "mtfa_frames")]
    pub mtfa_hours: Option<f64>,
    /// Target mean time to false alarm, in monitor frames (instead of --mtfa-hours).
    #[arg(long, value_name = "N")]
    pub mtfa_frames: Option<f64>,
    /// Median length of the takeover transition, during which the automated
    /// driver keeps control.
    #[arg(long, value_name = "S", default_value_t = DEFAULTS.takeover_s)]
    pub takeover_s: f64,
    /// Spread of the takeover time: standard deviation of its log, drawn per run
    /// (0: every run takes --takeover-s).
    #[arg(long, value_name = "SD", default_value_t = DEFAULTS.takeover_log_sd)]
    pub takeover_log_sd: f64,
    /// Monte Carlo trials of the threshold calibration.
    #[arg(long, value_name = "N", default_value_t = DEFAULTS.trials)]
    pub trials: usize,
    /// Simulated runs per error pool of the calibration.
    #[arg(long, value_name = "N", default_value_t = DEFAULTS.calibration_runs)]
    pub calibration_runs: u64,
    /// Window of the Z-score and Chi-square baselines.
    #[arg(long, value_name = "W", default_value_t = DEFAULTS.window)]
    pub window: usize,
    /// Hours of in-distribution driving the handover thresholds are calibrated on
    /// (the monitor's first alarm over all its watched agents, as it runs).
    #[arg(long, value_name = "H", default_value_t = DEFAULTS.calibration_hours)]
    pub calibration_hours: f64,
    /// Hours of held-out in-distribution driving the thresholds are checked on.
    #[arg(long, value_name = "H", default_value_t = DEFAULTS.validation_hours)]
    pub validation_hours: f64,
    /// Score each prediction on its first K predicted frames, as soon as their
    /// truth has arrived: a scoring lag of K frames instead of the whole horizon
    /// (at most the scenario's future_frames; default: all of them).
    #[arg(long, value_name = "K")]
    pub score_frames: Option<usize>,
    /// How the watched agents' error streams make the handover decision: each
    /// agent's own detectors, the first alarm of any handing over (max), or one
    /// detector of the scene on the sum of the agents' log-likelihood ratios (sum);
    /// both calibrated at system level.
    #[arg(long, value_name = "RULE", default_value_t = DEFAULTS.fusion)]
    pub fusion: Fusion,
    /// Tiered alarms: a warning threshold of the handover detector at this mean
    /// time to false warning, in hours of driving (e.g. 0.1667 for 10 min;
    /// shorter than the handover's), calibrated at system level like it. From the
    /// first warning the automated driver is cautious; the tiered policy runs
    /// beside the plain one [default: no warning].
    #[arg(long, value_name = "H")]
    pub warning_mtfa_hours: Option<f64>,
}

impl StackArgs {
    /// The validated run configuration these flags give.
    ///
    /// # Errors
    /// A setting out of range, named by its flag.
    pub fn config(&self) -> anyhow::Result<RunConfig> {
        let options = RunOptions {
            backend: self.backend,
            id_scenario: self.id_scenario.clone(),
            ood_scenario: self.ood_scenario.clone(),
            predictor: self.predictor.spec(self.model.clone())?,
            detectors: self
                .detectors
                .clone()
                .unwrap_or_else(|| DEFAULTS.detectors.clone()),
            metric: self.metric,
            handover: self.handover,
            mtfa_hours: self.mtfa_hours,
            mtfa_frames: self.mtfa_frames,
            takeover_s: self.takeover_s,
            takeover_log_sd: self.takeover_log_sd,
            trials: self.trials,
            calibration_runs: self.calibration_runs,
            window: self.window,
            calibration_hours: self.calibration_hours,
            validation_hours: self.validation_hours,
            score_frames: self.score_frames,
            fusion: self.fusion,
            warning_mtfa_hours: self.warning_mtfa_hours,
        };
        Ok(RunConfig::new(options)?)
    }
}
