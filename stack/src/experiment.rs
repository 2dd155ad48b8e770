//! One experiment: a scenario in closed loop three times — with the monitor's
//! handover, with no handover, and with an oracle handover at the OOD onset — with
//! calibrated detectors watching the predictor's errors, and a fourth time with
//! tiered alarms (the monitor's handover, cautious from its warning on) when the
//! handover detector has a warning threshold. A replay runs once, open loop: its
//! recorded traffic cannot react, so it has alarms but no handover outcomes.

use detector::DetectorKind;
use predict::{KinematicLimits, Metric, PerturbOptions, Predictor, PredictorKind, Search};
use scenarios::{DeviationKind, Scenario};
use serde::Serialize;

use crate::calibration::Calibration;
use crate::closed_loop::{Handover, LoopConfig, LoopError, Outcome, before_onset, closed_loop};
use crate::monitor::{Fusion, Monitor, MonitorConfig, MonitorStep, PerturbationPlan, Watch};
use crate::record::{NullRecorder, Recorder};
use sim::BackendKind;
use sim::backend::{BackendError, TrafficBackend};

/// Settings shared by every run of an experiment.
#[derive(Debug, Clone)]
pub struct ExperimentConfig {
    /// The detector whose alarm hands control over.
    pub handover: DetectorKind,
    /// The closed loop.
    pub loop_config: LoopConfig,
    /// Neighbours within this distance of the ego are predicted for the planner.
    pub predict_radius_m: f64,
    /// Kinematic limits of adversarial history perturbations (measured on ID data).
    pub perturbation_limits: KinematicLimits,
    /// How perturbations are searched.
    pub perturbation_search: Search,
    /// Scores before this time do not reach the detectors (see [`MonitorConfig`]).
    pub settle_s: f64,
    /// Partial-horizon scoring: the predicted frames scored (see
    /// [`MonitorConfig::score_frames`]); `None` for the whole horizon.
    pub score_frames: Option<usize>,
    /// How the watched agents' error streams make the handover decision.
    pub fusion: Fusion,
}

/// Neighbours this close to the ego are predicted for its planner.
pub const PREDICT_RADIUS_M: f64 = 80.0;

impl ExperimentConfig {
    /// The settings every pipeline run uses: `handover` in the closed loop of
    /// `loop_config`, neighbours within [`PREDICT_RADIUS_M`] predicted, perturbations
    /// within `perturbation_limits` found by 8 steps of gradient ascent, detectors
    /// listening from `settle_s`.
    pub fn standard(
        handover: DetectorKind,
        loop_config: LoopConfig,
        perturbation_limits: KinematicLimits,
        settle_s: f64,
    ) -> Self {
        Self {
            handover,
            loop_config,
            predict_radius_m: PREDICT_RADIUS_M,
            perturbation_limits,
            perturbation_search: Search::Gradient { steps: 8 },
            settle_s,
            score_frames: None,
            fusion: Fusion::default(),
        }
    }

    /// The same settings with predictions scored on their first `score_frames`
    /// frames (`None`: the whole horizon).
    #[must_use]
    pub fn with_score_frames(self, score_frames: Option<usize>) -> Self {
        Self {
            score_frames,
            ..self
        }
    }

    /// The same settings with the watched agents' streams fused by `fusion`.
    #[must_use]
    pub fn with_fusion(self, fusion: Fusion) -> Self {
        Self { fusion, ..self }
    }
}

/// One detector's verdict in the monitored run.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct DetectorResult {
    /// The detector.
    pub detector: DetectorKind,
    /// Its calibrated threshold.
    pub threshold: f64,
    /// Time of its first alarm.
    pub alarm_s: Option<f64>,
    /// First alarm minus the OOD onset, in seconds (scoring lag included).
    pub delay_s: Option<f64>,
    /// The same in monitor frames.
    pub delay_frames: Option<i64>,
    /// Whether it alarmed during in-distribution driving.
    pub false_alarm: bool,
}

/// One scored prediction with every detector's statistic after it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StreamRow {
    /// Monitor frame at which the error was scored.
    pub frame: u64,
    /// Its time.
    pub time_s: f64,
    /// The agent.
    pub agent: u32,
    /// Frame the prediction was made on.
    pub made_frame: u64,
    /// ADE.
    pub ade_m: f64,
    /// FDE.
    pub fde_m: f64,
    /// RMSE.
    pub rmse_m: f64,
    /// Lateral error.
    pub lateral_m: f64,
    /// `W_t` (or the baseline's statistic) of each detector, in detector order.
    pub statistics: Vec<f64>,
}

/// Everything an experiment measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentResult {
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Backend.
    pub backend: BackendKind,
    /// Predictor.
    pub predictor: PredictorKind,
    /// Metric watched.
    pub metric: Metric,
    /// OOD onset.
    pub onset_s: Option<f64>,
    /// When the detectors start listening (the settling time): false handovers
    /// are counted per hour from here.
    pub listen_from_s: f64,
    /// Monitor frame step.
    pub frame_step_s: f64,
    /// Frames between a prediction and its score (`L_O`, or the scored frames of
    /// partial-horizon scoring).
    pub scoring_lag_frames: usize,
    /// The detector that hands over.
    pub handover_detector: DetectorKind,
    /// Whether the run was open loop (a replay): no handover, no outcomes.
    pub open_loop: bool,
    /// Outcomes with the monitor's handover, with none, with the oracle's and,
    /// with a warning threshold, with tiered alarms; empty for an open-loop run,
    /// where they do not apply.
    pub outcomes: Vec<Outcome>,
    /// Each detector's alarms in the monitored run.
    pub detectors: Vec<DetectorResult>,
    /// The monitored run's error stream (not serialised with the rest: it is a
    /// table of its own).
    #[serde(skip)]
    pub stream: Vec<StreamRow>,
}

impl ExperimentResult {
    /// The handover detector's verdict.
    pub fn handover(&self) -> Option<&DetectorResult> {
        self.detectors
            .iter()
            .find(|d| d.detector == self.handover_detector)
    }
}

/// Perturbation plans for the scenario's observation-level deviations.
pub fn perturbation_plans(
    scenario: &Scenario,
    config: &ExperimentConfig,
    metric: Metric,
) -> Vec<PerturbationPlan> {
    scenario
        .deviations()
        .iter()
        .filter_map(|d| match d.kind {
            DeviationKind::HistoryPerturbation { magnitude_m } => Some(PerturbationPlan {
                agent: d.agent,
                start_s: d.time_s,
                end_s: d.time_s + d.duration_s,
                options: PerturbOptions {
                    bound_m: magnitude_m,
                    limits: config.perturbation_limits,
                    frame_step_s: scenario.sampling().frame_step_s,
                    metric,
                    search: config.perturbation_search,
                },
            }),
            _ => None,
        })
        .collect()
}

/// Collects the error stream of the monitored run.
struct StreamRecorder<'r> {
    inner: &'r mut dyn Recorder,
    slots: usize,
    rows: Vec<StreamRow>,
}

impl Recorder for StreamRecorder<'_> {
    fn start(&mut self, info: &crate::record::RunInfo) {
        self.inner.start(info);
    }
    fn agent(&mut self, id: sim::AgentId, size: sim::Size) {
        self.inner.agent(id, size);
    }
    fn frame(&mut self, frame: &sim::Frame) {
        self.inner.frame(frame);
    }
    fn monitor(&mut self, time_s: f64, step: &MonitorStep) {
        for s in &step.scores {
            // Before the monitor settles the detectors sit at their reset value.
            let mut statistics = vec![0.0; self.slots];
            for u in step
                .updates
                .iter()
                .filter(|u| u.agent.is_none_or(|a| a == s.agent))
            {
                statistics[u.slot] = u.statistic;
            }
            self.rows.push(StreamRow {
                frame: step.frame,
                time_s,
                agent: s.agent,
                made_frame: s.made_frame,
                ade_m: s.errors.ade_m,
                fde_m: s.errors.fde_m,
                rmse_m: s.errors.rmse_m,
                lateral_m: s.errors.lateral_m,
                statistics,
            });
        }
        self.inner.monitor(time_s, step);
    }
    fn control(&mut self, time_s: f64, control: crate::closed_loop::Control, accel_mps2: f64) {
        self.inner.control(time_s, control, accel_mps2);
    }
    fn event(&mut self, time_s: f64, event: &crate::record::Event) {
        self.inner.event(time_s, event);
    }
}

/// Runs `scenario` three times on fresh backends from `backend` (four with a
/// warning threshold), with `predictor` and the detectors of `calibration`;
/// `recorder` sees the monitored run, whose backend is returned with the result
/// (for its lane names). A replay runs once, open loop
/// ([`open_loop`](crate::open_loop::open_loop)), with no outcomes.
///
/// # Errors
/// The first backend or predictor error.
pub fn run_experiment(
    backend: &mut dyn FnMut() -> Result<Box<dyn TrafficBackend>, BackendError>,
    scenario: &Scenario,
    predictor: &dyn Predictor,
    calibration: &Calibration,
    config: &ExperimentConfig,
    recorder: &mut dyn Recorder,
) -> Result<(ExperimentResult, Box<dyn TrafficBackend>), LoopError> {
    let slots: Vec<_> = calibration
        .detectors
        .iter()
        .map(|c| c.slot.clone())
        .collect();
    let metric = slots.first().map_or(Metric::Ade, |s| s.metric);
    let handover_slot = calibration
        .detectors
        .iter()
        .position(|c| c.kind == config.handover);
    // Tiered alarms, when the handover detector was calibrated with a warning (an
    // infeasible one never fires: the tiered run is then the plain one).
    let warning = handover_slot
        .and_then(|i| calibration.detectors[i].system.as_ref())
        .and_then(|s| s.warning.as_ref());
    let monitor_config = MonitorConfig {
        watch: Watch::from(scenario.monitor()),
        predict_radius_m: config.predict_radius_m,
        slots,
        handover_slot,
        warning_threshold: warning.filter(|w| w.feasible).map(|w| w.threshold),
        perturbations: perturbation_plans(scenario, config, metric),
        settle_s: config.settle_s,
        score_frames: config.score_frames,
        fusion: config.fusion,
    };
    let frame_step_s = scenario.sampling().frame_step_s;
    // The monitored run, recorded, then the two comparison runs.
    let mut world = backend()?;
    let mut monitor = Monitor::new(predictor, monitor_config.clone()).perceiving(scenario);
    let mut rec = StreamRecorder {
        inner: &mut *recorder,
        slots: monitor_config.slots.len(),
        rows: Vec::new(),
    };
    let open_loop = scenario.replay().is_some();
    let mut outcomes = Vec::new();
    if open_loop {
        crate::open_loop::open_loop(world.as_mut(), scenario, &mut monitor, &mut rec)?;
    } else {
        outcomes.push(closed_loop(
            world.as_mut(),
            scenario,
            &mut monitor,
            Handover::Monitor,
            &config.loop_config,
            &mut rec,
        )?);
    }
    let stream = rec.rows;
    // A derived onset is the one the monitored run reached (a replay's is fixed).
    let onset_s = outcomes
        .first()
        .map_or(scenario.ood_onset_s(), |o: &Outcome| o.onset_s);
    let onset_frame = onset_s.map(|o| (o / frame_step_s).round() as i64);
    let detectors = calibration
        .detectors
        .iter()
        .zip(monitor.slot_alarms())
        .map(|(c, alarm)| {
            let alarm_s = alarm.map(|(_, t)| t);
            DetectorResult {
                detector: c.kind,
                threshold: c.threshold,
                alarm_s,
                delay_s: alarm_s.zip(onset_s).map(|(a, o)| a - o),
                delay_frames: alarm.zip(onset_frame).map(|((f, _), o)| f as i64 - o),
                false_alarm: before_onset(alarm_s, onset_s),
            }
        })
        .collect();
    let comparisons = match (open_loop, warning) {
        (true, _) => &[][..],
        (false, None) => &[Handover::Never, Handover::Oracle][..],
        (false, Some(_)) => &[Handover::Never, Handover::Oracle, Handover::Tiered][..],
    };
    for &handover in comparisons {
        let mut monitor = Monitor::new(predictor, monitor_config.clone()).perceiving(scenario);
        let mut other = backend()?;
        outcomes.push(closed_loop(
            other.as_mut(),
            scenario,
            &mut monitor,
            handover,
            &config.loop_config,
            &mut NullRecorder,
        )?);
    }
    let result = ExperimentResult {
        scenario: scenario.name().to_owned(),
        seed: scenario.seed(),
        backend: world.kind(),
        predictor: predictor.kind(),
        metric,
        onset_s,
        listen_from_s: config.settle_s,
        frame_step_s,
        scoring_lag_frames: monitor_config.scored_frames(predictor.horizon()),
        handover_detector: config.handover,
        open_loop,
        outcomes,
        detectors,
        stream,
    };
    Ok((result, world))
}
