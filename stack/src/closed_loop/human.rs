//! The human-driver model: true states only, a reaction time between pedal
//! updates, and the expectation that each neighbour keeps its true speed and turn
//! rate.

use sim::frame::Frame;

use super::config::LoopConfig;
use super::driver::{self, Idm, nearest_predicted};
use super::scene::Scene;
use scenarios::time::reached;

/// The human driver, its pedal and the frame before the current one.
pub(super) struct Human {
    idm: Idm,
    desired_mps: f64,
    reaction_s: f64,
    horizon_s: f64,
    radius_m: f64,
    step_s: f64,
    frame_step_s: f64,
    /// Since when the pedal holds which acceleration.
    pedal: Option<(f64, f64)>,
    /// The previous step's frame, to measure turn rates.
    previous: Option<Frame>,
}

impl Human {
    /// The human of `config` driving towards `desired_mps`, in a world stepping by
    /// `step_s` with monitor frames every `frame_step_s`.
    pub(super) fn new(
        config: &LoopConfig,
        desired_mps: f64,
        step_s: f64,
        frame_step_s: f64,
    ) -> Self {
        Self {
            idm: config.human,
            desired_mps,
            reaction_s: config.human_reaction_s,
            horizon_s: config.human_horizon_s,
            radius_m: config.corridor_length_m,
            step_s,
            frame_step_s,
            pedal: None,
            previous: None,
        }
    }

    /// The acceleration in `scene`: the pedal is held for the reaction time, then
    /// set behind the nearer of the perceived leader and the anticipated one.
    pub(super) fn accel(&mut self, scene: &Scene<'_>) -> f64 {
        match self.pedal {
            Some((since, a)) if !reached(scene.time_s, since + self.reaction_s) => a,
            _ => {
                let anticipated = self.previous.as_ref().map(|before| {
                    driver::anticipate(
                        before,
                        scene.frame,
                        self.step_s,
                        self.frame_step_s,
                        self.horizon_s,
                        self.radius_m,
                    )
                });
                let ego_mps = scene.ego.speed_mps;
                let expected = anticipated.as_deref().and_then(|a| {
                    let size_of = |id| scene.size_of(id);
                    nearest_predicted(&scene.corridor, a, size_of, self.frame_step_s, 0.0, ego_mps)
                });
                let lead = driver::nearer(scene.perceived, expected);
                let a = self.idm.accel(ego_mps, self.desired_mps, lead);
                self.pedal = Some((scene.time_s, a));
                a
            }
        }
    }

    /// Remembers `frame`, from which the next step's turn rates are measured.
    pub(super) fn remember(&mut self, frame: &Frame) {
        self.previous = Some(frame.clone());
    }
}
