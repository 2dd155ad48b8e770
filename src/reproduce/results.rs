//! What the reproduction measured, per backend, predictor and metric, as written to
//! `report.json`.

use serde::Serialize;

use super::delays::{DetectorCurve, RobustRow};
use super::models::{ComponentJson, KlTerms, LlrRow};
use crate::output::EstimateJson;
use stack::reproduction::Table6;

/// One backend × predictor.
#[derive(Debug, Serialize)]
pub struct StackReport {
    /// Backend.
    pub backend: sim::BackendKind,
    /// Predictor.
    pub predictor: predict::PredictorKind,
    /// Validation ADE of a learned predictor and of constant velocity (m).
    pub validation_ade_m: Option<(f64, f64)>,
    /// Table 6.
    pub table6: Table6,
    /// Scenarios of the pre- and post-change pools.
    pub pool_sources: (String, String),
    /// One entry per metric.
    pub metrics: Vec<MetricReport>,
}

impl StackReport {
    /// `backend/predictor`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.backend, self.predictor)
    }
}

/// One backend × predictor × metric.
#[derive(Debug, Serialize)]
pub struct MetricReport {
    /// Metric.
    pub metric: &'static str,
    /// Errors in the pre- and post-change pools.
    pub pool_sizes: (usize, usize),
    /// Mean error of each pool (m).
    pub pool_means_m: (f64, f64),
    /// The fitted pre-change mixture f.
    pub f: Vec<ComponentJson>,
    /// The fitted post-change mixture g.
    pub g: Vec<ComponentJson>,
    /// Tables 2–3.
    pub kl: KlTerms,
    /// Tables 8–9.
    pub llr: Vec<LlrRow>,
    /// Fig. 9 and Fig. 10, on draws from f and g.
    pub curves: Vec<DetectorCurve>,
    /// Fig. 6.
    pub robust: Vec<RobustRow>,
    /// WADD at Fig. 9's MTFA on blocks of the recorded streams instead of draws from
    /// the fitted mixtures.
    pub recorded: Vec<RecordedDelay>,
    /// The closed-loop runs.
    pub closed_loop: LoopReport,
}

/// One detector's WADD on recorded error streams (moving blocks).
#[derive(Debug, Serialize)]
pub struct RecordedDelay {
    /// Detector.
    pub detector: detector::DetectorKind,
    /// Threshold calibrated on blocks of the ID streams.
    pub threshold: f64,
    /// MTFA achieved.
    pub mtfa: EstimateJson,
    /// WADD on blocks of the OOD streams.
    pub wadd: EstimateJson,
}

/// Closed-loop runs of the OOD scenario and one ID run (open loop for a replay).
#[derive(Debug, Serialize)]
pub struct LoopReport {
    /// Whether the runs were open loop (a replay: no handover, no outcomes).
    pub open_loop: bool,
    /// OOD scenario.
    pub scenario: String,
    /// Seeds run.
    pub runs: usize,
    /// Frames between a prediction and its score.
    pub scoring_lag_frames: usize,
    /// Monitor frame step (s).
    pub frame_step_s: f64,
    /// Per detector.
    pub detectors: Vec<LoopDelay>,
    /// Per handover policy.
    pub outcomes: Vec<PolicyOutcome>,
    /// Runs with a collision with the monitor's handover and none without it, and
    /// the reverse (`None` open loop).
    pub collisions_discordant: Option<(u64, u64)>,
    /// Runs with more hard brakes with the monitor's handover than without it,
    /// and with fewer (`None` open loop).
    pub hard_brakes_discordant: Option<(u64, u64)>,
    /// Runs with a rear-end conflict with the monitor's handover and none
    /// without it, and the reverse (`None` open loop).
    pub rear_conflicts_discordant: Option<(u64, u64)>,
    /// The first OOD run's W_t of CUSUM Mix: `(onset s, alarm s)` (Fig. 8a).
    pub fig8_ood: (Option<f64>, Option<f64>),
    /// The ID run's first Mix alarm, if any (Fig. 8b).
    pub fig8_id_alarm_s: Option<f64>,
}

/// One detector over the closed-loop runs.
#[derive(Debug, Serialize)]
pub struct LoopDelay {
    /// Detector.
    pub detector: detector::DetectorKind,
    /// Runs alarmed at or after the onset.
    pub detected: usize,
    /// Runs alarmed before it (false alarms).
    pub early: usize,
    /// Runs with no alarm.
    pub missed: usize,
    /// Mean alarm − onset over detected runs, in frames (scoring lag included).
    pub mean_delay_frames: Option<f64>,
    /// Whether it alarmed in the ID run.
    pub id_false_alarm: bool,
}

/// Outcomes of one handover policy summed over the OOD runs.
#[derive(Debug, Serialize)]
pub struct PolicyOutcome {
    /// `monitor`, `never` or `oracle`.
    pub policy: stack::closed_loop::Handover,
    /// Collisions.
    pub collisions: u32,
    /// Hard brakes.
    pub hard_brakes: u32,
    /// Runs in which a follower's time-to-collision with the ego fell below
    /// 1.5 s (rear-end conflicts).
    pub rear_conflicts: usize,
    /// Runs whose handover came before the onset.
    pub false_handovers: usize,
}
