//! The streaming monitor: rolling histories, predictions, causal error scores, and
//! every configured detector on each error stream.
//!
//! **Causality.** The monitor sees the world only through [`Monitor::observe`], one
//! frame at a time. A prediction made at frame `t` covers frames `t+1 ..= t+L_O`; it
//! is scored when frame `t + L_O` arrives, against the positions observed then, and
//! only then do its errors reach the detectors. No future frame is ever read; the
//! lag `L_O` frames is part of every alarm's delay. With partial-horizon scoring
//! ([`MonitorConfig::score_frames`] = `k`) only the first `k` predicted frames are
//! scored, when frame `t + k` arrives: a lag of `k` frames.
//!
//! **Perception.** A monitor made [`Monitor::perceiving`] a scenario sees the world
//! through that scenario's tracker ([`sim::Tracker`], the `[perception]` table):
//! histories are the observed positions, and predictions are scored against the
//! observed future (as datasets score them against their own annotations) or,
//! with `score_against = "truth"`, against the true positions. Without it the
//! monitor sees the true states.
//!
//! **Perturbation.** While a history perturbation is active for an agent, the history
//! its predictor sees has one frame moved adversarially ([`predict::perturb`], with
//! the clean prediction as the objective, since the attacker cannot know the future);
//! the errors are still scored against the unperturbed positions.
//!
//! **Steps.** Each frame is tracking (which agents are followed), then scoring
//! (each track's prediction due now), then prediction (each track's next one,
//! prepared), then detection (the frame's errors into the detectors, all tracks together:
//! each track's own, or with [`Fusion::Sum`] each slot's one detector of the scene)
//! and the predictions themselves, scheduled; point buffers are recycled, so a
//! frame allocates nothing in steady state.

mod config;
mod detection;
mod fusion;
mod output;
mod pool;
mod prediction;
mod scoring;
mod slot;
mod track;
mod tracking;

use detector::Detector;
use predict::{Errors, PredictError, Predictor};
use scenarios::{Scenario, ScoreAgainst};
use sim::Tracker;
use sim::frame::{AgentId, Frame};

pub use config::{MonitorConfig, PerturbationPlan, Watch};
pub use fusion::{Fusion, UnknownFusion};
pub use output::{AgentPrediction, MonitorStep, Score, Update};
pub use slot::DetectorSlot;

use detection::Alarms;
use pool::Pool;
use tracking::Tracks;

/// The streaming monitor.
pub struct Monitor<'p> {
    predictor: &'p dyn Predictor,
    config: MonitorConfig,
    tracks: Tracks,
    step: MonitorStep,
    frames_seen: u64,
    alarms: Alarms,
    /// Recycled point buffers, so that a frame allocates nothing in steady state.
    pool: Pool,
    /// The tracker between the world and the tracks, unless perception is exact.
    tracker: Option<Tracker>,
    /// Whether predictions are scored against the true positions.
    score_truth: bool,
    /// Indices of the tracks predicted on the current frame, in prediction order.
    predicted: Vec<usize>,
    /// The tracks scored on the current frame and their errors, in track order.
    scored: Vec<(usize, Errors)>,
}

impl<'p> Monitor<'p> {
    /// A monitor running `predictor` with `config`.
    pub fn new(predictor: &'p dyn Predictor, config: MonitorConfig) -> Self {
        Self {
            predictor,
            alarms: Alarms::new(&config),
            config,
            tracks: Tracks::default(),
            step: MonitorStep::default(),
            frames_seen: 0,
            pool: Pool::default(),
            tracker: None,
            score_truth: false,
            predicted: Vec::new(),
            scored: Vec::new(),
        }
    }

    /// The same monitor observing the world through `scenario`'s perception
    /// model (`[perception]`): its frames go through a [`Tracker`] seeded by the
    /// scenario, and predictions are scored against the observed or the true
    /// positions as the model says. Without this, the monitor sees the true states.
    #[must_use]
    pub fn perceiving(mut self, scenario: &Scenario) -> Self {
        // The tracks keep positions only: the tracker need not estimate motion.
        let tracker = Tracker::new(scenario).positions_only();
        self.score_truth =
            !tracker.is_exact() && tracker.model().score_against == ScoreAgainst::Truth;
        self.tracker = (!tracker.is_exact()).then_some(tracker);
        self
    }

    /// The configuration.
    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }

    /// The frame and time of the handover slot's first alarm, if any yet.
    pub fn first_alarm(&self) -> Option<(u64, f64)> {
        self.alarms.handover
    }

    /// The frame and time of the monitor's first warning, if any yet (with a
    /// [`MonitorConfig::warning_threshold`]).
    pub fn first_warning(&self) -> Option<(u64, f64)> {
        self.alarms.warning
    }

    /// The frame and time of each slot's first alarm, in slot order.
    pub fn slot_alarms(&self) -> &[Option<(u64, f64)>] {
        &self.alarms.slots
    }

    /// The current statistic of every slot of `agent`'s own detectors, if it is
    /// tracked (with [`Fusion::Sum`] they stay at their reset value: the scene's
    /// detectors take the errors, and report in [`MonitorStep::updates`]).
    pub fn statistics(&self, agent: AgentId) -> Option<Vec<f64>> {
        self.tracks
            .get(agent)
            .map(|t| t.detectors.iter().map(|d| d.statistic()).collect())
    }

    /// Takes the next true frame (frames must come at the scenario's frame step, in
    /// order) and returns what it produced.
    ///
    /// # Errors
    /// Whatever the predictor returns.
    pub fn observe(&mut self, frame: &Frame) -> Result<&MonitorStep, PredictError> {
        let k = self.frames_seen;
        self.frames_seen += 1;
        self.step.begin(k, frame.time_s, &mut self.pool);
        let window = (self.predictor.history_len(), self.predictor.horizon());
        let capacity = window.0.max(window.1) + 1;
        let scored = self.config.scored_frames(window.1);
        let observed = match &mut self.tracker {
            Some(t) => t.observe(frame),
            None => frame,
        };
        let truth = self.score_truth.then_some(frame);
        self.tracks
            .update(observed, truth, k, &self.config, capacity, &mut self.pool);
        self.predicted.clear();
        self.scored.clear();
        // Scoring first, every track, then preparing: in a loop of its own the
        // square roots of one track's errors overlap with the next track's.
        for (i, track) in self.tracks.iter_mut().enumerate() {
            let (pool, step) = (&mut self.pool, &mut self.step);
            if let Some(errors) = scoring::score_due(track, scored, pool, step) {
                self.scored.push((i, errors));
            }
        }
        for (i, track) in self.tracks.iter_mut().enumerate() {
            let (pool, step) = (&mut self.pool, &mut self.step);
            let plans = &self.config.perturbations;
            if prediction::prepare(self.predictor, window.0, track, plans, pool, step)? {
                self.predicted.push(i);
            }
        }
        self.alarms
            .feed(&mut self.tracks, &self.scored, &self.config, &mut self.step);
        prediction::predict_prepared(self.predictor, &mut self.step)?;
        let frame = self.step.frame;
        for (&i, p) in self.predicted.iter().zip(&self.step.predictions) {
            prediction::schedule(self.tracks.nth_mut(i), p, frame, window.1, &mut self.pool);
        }
        Ok(&self.step)
    }
}
