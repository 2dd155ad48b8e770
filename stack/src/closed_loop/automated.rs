//! The automated driver: car following behind the nearer of the leader it
//! perceives and the leader the monitored predictor's latest predictions imply.

use super::driver::{self, Idm, nearest_predicted};
use super::scene::Scene;
use crate::monitor::{AgentPrediction, MonitorStep};

/// The automated driver and the predictions it plans with.
pub(super) struct Automated {
    idm: Idm,
    desired_mps: f64,
    frame_step_s: f64,
    predictions: Vec<AgentPrediction>,
    /// Time of the monitor frame the predictions were made on.
    predicted_at: f64,
}

impl Automated {
    /// A driver following with `idm` towards `desired_mps`, with predictions every
    /// `frame_step_s`.
    pub(super) fn new(idm: Idm, desired_mps: f64, frame_step_s: f64) -> Self {
        Self {
            idm,
            desired_mps,
            frame_step_s,
            predictions: Vec::new(),
            predicted_at: 0.0,
        }
    }

    /// Takes the predictions of the monitor frame at `time_s`.
    pub(super) fn observed(&mut self, time_s: f64, step: &MonitorStep) {
        self.predictions.clear();
        self.predictions.extend(step.predictions.iter().cloned());
        self.predicted_at = time_s;
    }

    /// The acceleration in `scene`.
    pub(super) fn accel(&self, scene: &Scene<'_>) -> f64 {
        let predicted = nearest_predicted(
            &scene.corridor,
            &self.predictions,
            |id| scene.size_of(id),
            self.frame_step_s,
            scene.time_s - self.predicted_at,
            scene.ego.speed_mps,
        );
        let lead = driver::nearer(scene.perceived, predicted);
        self.idm.accel(scene.ego.speed_mps, self.desired_mps, lead)
    }
}
