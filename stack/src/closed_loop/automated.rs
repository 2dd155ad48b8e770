//! The automated driver: car following behind the nearer of the leader it
//! perceives and the leader the monitored predictor's latest predictions imply,
//! and right of way at intersections judged from the same predictions.

use predict::Point;

use super::config::Caution;
use super::driver::{self, Idm, nearest_predicted};
use super::junction::{self, Ego, Expected, GAP_MARGIN_S};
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

    /// The acceleration in `scene`, driving with `caution` if given (after a
    /// warning): a lower desired speed, a longer headway, a wider gap at
    /// intersections.
    pub(super) fn accel(&self, scene: &Scene<'_>, caution: Option<&Caution>) -> f64 {
        let (idm, desired_mps, gap_margin_s) = match caution {
            None => (self.idm, self.desired_mps, GAP_MARGIN_S),
            Some(c) => (
                Idm {
                    headway_s: self.idm.headway_s * c.headway_factor,
                    ..self.idm
                },
                self.desired_mps * c.speed_factor,
                c.gap_margin_s,
            ),
        };
        let predicted = nearest_predicted(
            &scene.corridor,
            &self.predictions,
            |id| scene.size_of(id),
            self.frame_step_s,
            scene.time_s - self.predicted_at,
            scene.ego.speed_mps,
        );
        let lead = driver::nearer(scene.perceived, predicted);
        let follow = idm.accel(scene.ego.speed_mps, desired_mps, lead);
        let Some(crossing) = &scene.junction else {
            return follow;
        };
        let ego = Ego {
            speed_mps: scene.ego.speed_mps,
            desired_mps,
            size: scene.ego_size,
            gap_margin_s,
        };
        match junction::hold_at_stop_line(crossing, ego, &idm, || self.expected(scene)) {
            Some(stop) => follow.min(stop),
            None => follow,
        }
    }

    /// Where the other road users are expected: each predicted agent at its true
    /// position now, then along its prediction; every other one at constant
    /// velocity from its true state, over the prediction horizon.
    fn expected(&self, scene: &Scene<'_>) -> Vec<Expected> {
        let elapsed_s = scene.time_s - self.predicted_at;
        let horizon_s = self
            .predictions
            .first()
            .map_or(3.0, |p| p.predicted.len() as f64 * self.frame_step_s);
        scene
            .others()
            .map(|(a, size)| {
                let now = Point::new(a.x_m, a.y_m);
                let mut positions = vec![(0.0, now)];
                match self.predictions.iter().find(|p| p.agent == a.id) {
                    Some(p) => {
                        positions.extend(p.predicted.iter().enumerate().filter_map(|(k, &q)| {
                            let t = (k + 1) as f64 * self.frame_step_s - elapsed_s;
                            (t > 0.0).then_some((t, q))
                        }))
                    }
                    None => {
                        let v = Point::new(a.heading_rad.cos(), a.heading_rad.sin())
                            .scaled(a.speed_mps);
                        positions.push((horizon_s, now.plus(v.scaled(horizon_s))));
                    }
                }
                Expected { size, positions }
            })
            .collect()
    }
}
