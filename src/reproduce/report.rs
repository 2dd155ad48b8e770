//! The whole report of a reproduction, as `report.json` holds it.

use predict::PredictorKind;
use serde::Serialize;
use sim::BackendKind;

use super::claims::Claim;
use super::results::StackReport;

/// The whole report.
#[derive(Debug, Serialize)]
pub struct Report {
    /// oodwatch version.
    pub version: &'static str,
    /// Whether this is the quick variant.
    pub quick: bool,
    /// Backends.
    pub backends: Vec<BackendKind>,
    /// Predictors.
    pub predictors: Vec<PredictorKind>,
    /// ID and OOD scenarios.
    pub scenarios: (String, String),
    /// The scenario the learned predictors trained on.
    pub train_scenario: String,
    /// The mixtures of the model-based part.
    pub components: super::models::Components,
    /// Fig. 9's MTFA (samples).
    pub mtfa: f64,
    /// Fig. 10's MTFAs.
    pub curve_targets: Vec<f64>,
    /// Monte Carlo trials of Fig. 9 and 10.
    pub trials: usize,
    /// Monte Carlo trials of Fig. 6 and of the delays on recorded streams.
    pub aux_trials: usize,
    /// Runs of each error pool: pre-change, post-change (a recording set's every
    /// recording).
    pub pool_runs: (u64, u64),
    /// Closed-loop (for a replay, open-loop) runs.
    pub loop_runs: u64,
    /// Per backend × predictor that completed.
    pub stacks: Vec<StackReport>,
    /// Backends or backend × predictor pairs that failed, with why; the report
    /// holds everything else.
    pub failures: Vec<String>,
    /// The paper's claims.
    pub claims: Vec<Claim>,
}
