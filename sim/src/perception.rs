//! What a tracker reports of the world: the frames the predictors and the monitor
//! observe, made from the true frames by the scenario's `[perception]` model.
//!
//! Every agent but the ego gets a position error per axis that follows a
//! stationary AR(1) process (the Ornstein–Uhlenbeck process sampled at the frame
//! step): `e_k = ρ e_{k−1} + σ √(1−ρ²) z_k`, `ρ = exp(−Δt / τ)`, with `σ` drawn per
//! agent from `perception.position_noise_m` and `τ = perception.correlation_s`. A
//! new track starts from the stationary distribution. Heading and speed are those
//! of the noisy track (the displacement since the previous observation), as a
//! tracker estimates them; a track's first observation keeps the true ones. With
//! probability `perception.dropout_prob` an agent is missing from a frame (its
//! error process runs on). The ego, localised by its own sensors, is exact.
//!
//! Randomness comes from its own stream, seeded by the scenario's seed, so the
//! traffic of a seed is the same with and without perception.

use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;
use scenarios::{EGO_ID, Perception, Scenario};

use crate::frame::{AgentId, AgentState, Frame};
use crate::geometry::wrap_angle;

/// Mixed into the scenario seed so the tracker's stream differs from the world's.
const STREAM: u64 = 0x7065_7263_6570_7431;

/// Below this displacement between frames the track's heading is kept.
const STILL_M: f64 = 1e-6;

/// One agent's tracker state.
#[derive(Clone, Copy, Debug)]
struct AgentNoise {
    id: AgentId,
    sigma_m: f64,
    error: (f64, f64),
    /// Observed position on the previous frame, if it was observed then.
    last: Option<(f64, f64)>,
}

/// The tracker of one run: feed it the true frames at the frame step, in order.
#[derive(Clone, Debug)]
pub struct Tracker {
    model: Perception,
    frame_step_s: f64,
    rng: Pcg64,
    /// Sorted by id; agents that left the world are dropped.
    agents: Vec<AgentNoise>,
    next: Vec<AgentNoise>,
    observed: Frame,
    /// Whether heading and speed are left true (see [`Tracker::positions_only`]).
    positions_only: bool,
}

impl Tracker {
    /// The tracker of `scenario` (its perception model, seed and frame step).
    pub fn new(scenario: &Scenario) -> Self {
        Tracker::with_model(
            *scenario.perception(),
            scenario.seed(),
            scenario.sampling().frame_step_s,
        )
    }

    /// A tracker with an explicit model, seed and frame step.
    pub fn with_model(model: Perception, seed: u64, frame_step_s: f64) -> Self {
        Tracker {
            model,
            frame_step_s,
            rng: Pcg64::seed_from_u64(seed ^ STREAM),
            agents: Vec::new(),
            next: Vec::new(),
            observed: Frame::default(),
            positions_only: false,
        }
    }

    /// The same tracker for a consumer that reads observed positions only (the
    /// monitor): the observed states keep the true heading and speed instead of
    /// estimating them from the noisy track, which costs a square root and an
    /// arc tangent per agent and frame. Positions, and the random stream, are
    /// those of [`observe`](Self::observe) without it.
    #[must_use]
    pub fn positions_only(self) -> Self {
        Tracker {
            positions_only: true,
            ..self
        }
    }

    /// Whether the tracker reports the true frames unchanged.
    pub fn is_exact(&self) -> bool {
        self.model.is_exact()
    }

    /// The model.
    pub fn model(&self) -> &Perception {
        &self.model
    }

    /// The observed frame for the true frame `truth` (the next one at the frame
    /// step).
    pub fn observe(&mut self, truth: &Frame) -> &Frame {
        self.observed.index = truth.index;
        self.observed.time_s = truth.time_s;
        self.observed.agents.clear();
        if self.model.is_exact() {
            self.observed.agents.extend_from_slice(&truth.agents);
            return &self.observed;
        }
        let rho = (-self.frame_step_s / self.model.correlation_s).exp();
        let keep = (1.0 - rho * rho).sqrt();
        self.next.clear();
        let mut old = 0;
        for a in &truth.agents {
            if a.id == EGO_ID {
                self.observed.agents.push(*a);
                continue;
            }
            while old < self.agents.len() && self.agents[old].id < a.id {
                old += 1;
            }
            let mut n = match self.agents.get(old) {
                Some(n) if n.id == a.id => {
                    let mut n = *n;
                    let (zx, zy) = self.normal_pair();
                    n.error = (
                        rho * n.error.0 + n.sigma_m * keep * zx,
                        rho * n.error.1 + n.sigma_m * keep * zy,
                    );
                    n
                }
                _ => self.new_track(a.id),
            };
            let dropped =
                self.model.dropout_prob > 0.0 && self.rng.random::<f64>() < self.model.dropout_prob;
            if dropped {
                n.last = None;
            } else {
                let p = (a.x_m + n.error.0, a.y_m + n.error.1);
                self.observed.agents.push(self.observed_state(a, p, n.last));
                n.last = Some(p);
            }
            self.next.push(n);
        }
        std::mem::swap(&mut self.agents, &mut self.next);
        &self.observed
    }

    fn normal_pair(&mut self) -> (f64, f64) {
        (
            self.rng.sample(StandardNormal),
            self.rng.sample(StandardNormal),
        )
    }

    fn new_track(&mut self, id: AgentId) -> AgentNoise {
        let spread = self.model.position_noise_m;
        let sigma_m = if spread.is_fixed() {
            spread.central()
        } else {
            let (u, z) = (self.rng.random::<f64>(), self.rng.sample(StandardNormal));
            spread.value(u, z)
        };
        let (zx, zy) = self.normal_pair();
        AgentNoise {
            id,
            sigma_m,
            error: (sigma_m * zx, sigma_m * zy),
            last: None,
        }
    }

    /// The agent at its observed position `p`, with the heading and speed of the
    /// displacement from `last` (the true ones on a track's first frame).
    fn observed_state(
        &self,
        a: &AgentState,
        p: (f64, f64),
        last: Option<(f64, f64)>,
    ) -> AgentState {
        let mut o = AgentState {
            x_m: p.0,
            y_m: p.1,
            ..*a
        };
        if let Some((x0, y0)) = last.filter(|_| !self.positions_only) {
            let (dx, dy) = (p.0 - x0, p.1 - y0);
            let d = dx.hypot(dy);
            o.speed_mps = d / self.frame_step_s;
            if d > STILL_M {
                o.heading_rad = wrap_angle(dy.atan2(dx));
            }
        }
        o
    }
}

/// The observed frames of a run whose true frames, at the frame step, are
/// `frames` (a copy when the scenario's perception is exact).
pub fn observe_run(scenario: &Scenario, frames: &[Frame]) -> Vec<Frame> {
    let mut tracker = Tracker::new(scenario);
    frames.iter().map(|f| tracker.observe(f).clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::LaneId;
    use scenarios::{ScoreAgainst, Spread};

    fn frame(k: u64, xs: &[(AgentId, f64)]) -> Frame {
        Frame {
            index: k,
            time_s: k as f64 * 0.5,
            agents: xs
                .iter()
                .map(|&(id, x)| AgentState {
                    id,
                    x_m: x,
                    y_m: 0.0,
                    heading_rad: 0.0,
                    speed_mps: 10.0,
                    lane: LaneId(0),
                })
                .collect(),
        }
    }

    fn noisy(sigma: f64, tau: f64, dropout: f64) -> Perception {
        Perception {
            position_noise_m: Spread::Fixed(sigma),
            correlation_s: tau,
            dropout_prob: dropout,
            score_against: ScoreAgainst::Observed,
        }
    }

    #[test]
    fn exact_perception_copies_the_frame() {
        let mut t = Tracker::with_model(Perception::EXACT, 1, 0.5);
        let f = frame(0, &[(0, 1.0), (3, 2.0)]);
        assert_eq!(t.observe(&f), &f);
    }

    #[test]
    fn the_error_has_the_configured_deviation_and_correlation() {
        let (sigma, tau, dt) = (0.4, 1.0, 0.5);
        let mut t = Tracker::with_model(noisy(sigma, tau, 0.0), 7, dt);
        let n = 40_000;
        let errors: Vec<f64> = (0..n)
            .map(|k| {
                t.observe(&frame(k, &[(0, 0.0), (1, 5.0 * k as f64)]))
                    .agents[1]
                    .x_m
                    - 5.0 * k as f64
            })
            .collect();
        let mean = errors.iter().sum::<f64>() / n as f64;
        let var = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n as f64;
        let lag1 = errors
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (n as f64 - 1.0)
            / var;
        assert!((var.sqrt() - sigma).abs() < 0.02, "std {}", var.sqrt());
        assert!(
            (lag1 - (-dt / tau).exp()).abs() < 0.02,
            "lag-1 correlation {lag1}"
        );
        assert!(mean.abs() < 0.05, "mean {mean}");
    }

    #[test]
    fn the_ego_is_exact_and_speed_follows_the_track() {
        let mut t = Tracker::with_model(noisy(0.3, 1.0, 0.0), 2, 0.5);
        let a = t.observe(&frame(0, &[(0, 0.0), (1, 10.0)])).clone();
        let b = t.observe(&frame(1, &[(0, 5.0), (1, 15.0)])).clone();
        assert_eq!(a.agents[0].x_m, 0.0);
        assert_eq!(b.agents[0].x_m, 5.0);
        assert_eq!(
            a.agents[1].speed_mps, 10.0,
            "a first observation keeps the truth"
        );
        let (dx, dy) = (
            b.agents[1].x_m - a.agents[1].x_m,
            b.agents[1].y_m - a.agents[1].y_m,
        );
        assert!((b.agents[1].speed_mps - dx.hypot(dy) / 0.5).abs() < 1e-12);
        assert!((b.agents[1].heading_rad - dy.atan2(dx)).abs() < 1e-12);
    }

    #[test]
    fn a_positions_only_tracker_observes_the_same_positions_with_the_true_motion() {
        let model = noisy(0.3, 1.0, 0.1);
        let (mut full, mut bare) = (
            Tracker::with_model(model, 5, 0.5),
            Tracker::with_model(model, 5, 0.5).positions_only(),
        );
        for k in 0..20 {
            let truth = frame(k, &[(0, 5.0 * k as f64), (1, 10.0 + 6.0 * k as f64)]);
            let (a, b) = (full.observe(&truth).clone(), bare.observe(&truth).clone());
            assert_eq!(a.agents.len(), b.agents.len());
            for (x, y) in a.agents.iter().zip(&b.agents) {
                assert_eq!((x.id, x.x_m, x.y_m), (y.id, y.x_m, y.y_m));
                let t = truth.agent(y.id).unwrap();
                assert_eq!((y.speed_mps, y.heading_rad), (t.speed_mps, t.heading_rad));
            }
        }
    }

    #[test]
    fn dropouts_remove_agents_at_the_configured_rate() {
        let mut t = Tracker::with_model(noisy(0.1, 1.0, 0.2), 3, 0.5);
        let n = 20_000;
        let seen: usize = (0..n)
            .map(|k| t.observe(&frame(k, &[(1, 0.0)])).agents.len())
            .sum();
        let rate = 1.0 - seen as f64 / n as f64;
        assert!((rate - 0.2).abs() < 0.02, "dropout rate {rate}");
    }

    #[test]
    fn the_same_seed_gives_the_same_observations() {
        let run = |seed| {
            let mut t = Tracker::with_model(noisy(0.3, 2.0, 0.1), seed, 0.5);
            (0..50)
                .map(|k| t.observe(&frame(k, &[(1, 0.0), (2, 3.0)])).clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }
}
