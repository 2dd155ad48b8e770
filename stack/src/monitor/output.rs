//! What the monitor produces on a frame: predictions made, predictions scored and
//! detector updates.

use predict::{Errors, Point};
use sim::frame::AgentId;

use super::pool::Pool;

/// A prediction made this frame.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentPrediction {
    /// The agent.
    pub agent: AgentId,
    /// The history the predictor saw (perturbed, if a perturbation was active).
    pub history: Vec<Point>,
    /// Index in `history` of the perturbed frame, if any.
    pub perturbed_frame: Option<usize>,
    /// The `L_O` predicted positions, one per future frame.
    pub predicted: Vec<Point>,
}

/// A prediction scored this frame, now that its last true frame has arrived.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// The agent.
    pub agent: AgentId,
    /// Monitor frame at which the prediction was made.
    pub made_frame: u64,
    /// The three errors.
    pub errors: Errors,
}

/// One detector update this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// The agent whose detector it is; `None` for the scene's detector, which
    /// takes every watched agent's errors ([`Fusion::Sum`](super::Fusion::Sum)).
    pub agent: Option<AgentId>,
    /// Index of the detector slot.
    pub slot: usize,
    /// The statistic after the update.
    pub statistic: f64,
    /// Whether it is past the threshold.
    pub alarm: bool,
}

/// What one frame produced.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MonitorStep {
    /// Monitor frame index (0 for the first frame observed).
    pub frame: u64,
    /// Frame time.
    pub time_s: f64,
    /// Predictions made.
    pub predictions: Vec<AgentPrediction>,
    /// Predictions scored.
    pub scores: Vec<Score>,
    /// Detector updates.
    pub updates: Vec<Update>,
    /// Whether the handover slot raised its first alarm on this frame.
    pub handover_alarm: bool,
    /// Whether the handover slot reached the warning threshold for the first
    /// time on this frame ([`MonitorConfig::warning_threshold`](super::MonitorConfig::warning_threshold)).
    pub warning: bool,
}

impl MonitorStep {
    /// Empties the step for frame `frame` at `time_s`, giving the buffers of the
    /// previous frame's predictions back to `pool`.
    pub(super) fn begin(&mut self, frame: u64, time_s: f64, pool: &mut Pool) {
        for p in self.predictions.drain(..) {
            pool.give(p.history);
            pool.give(p.predicted);
        }
        self.scores.clear();
        self.updates.clear();
        self.frame = frame;
        self.time_s = time_s;
        self.handover_alarm = false;
        self.warning = false;
    }
}
