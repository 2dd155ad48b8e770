//! The closed loop's policy: on every step, the control state from the alarm,
//! the driver in control's acceleration (commanded to the ego), and the outcome
//! measures.

use scenarios::{Scenario, Simulated};
use sim::backend::{EgoCommand, TrafficBackend};
use sim::frame::{Frame, Size};

use super::automated::Automated;
use super::config::LoopConfig;
use super::human::Human;
use super::measures::Measures;
use super::outcome::{Outcome, before_onset};
use super::scene::Scene;
use super::takeover::Takeover;
use crate::control::{Control, Handover};
use crate::monitor::MonitorStep;
use crate::record::{Event, Recorder};
use crate::stepping::{LoopError, Policy};

/// The state of a closed-loop run.
pub(super) struct ClosedLoop {
    handover: Handover,
    config: LoopConfig,
    ego_size: Size,
    onset_s: Option<f64>,
    frame_step_s: f64,
    duration_s: f64,
    takeover: Takeover,
    automated: Automated,
    human: Human,
    measures: Measures,
    /// Whether the run ends at the onset.
    until_onset: bool,
    /// Whether the run measures its outcome (a calibration run does not).
    measured: bool,
    /// The monitor's first warning.
    warning_s: Option<f64>,
    /// Time driven cautiously so far.
    cautious_s: f64,
    step_s: f64,
}

impl ClosedLoop {
    /// A run of `scenario` (whose ego is that of `simulated`) under the `handover`
    /// policy with `config`.
    pub(super) fn new(
        scenario: &Scenario,
        simulated: &Simulated,
        handover: Handover,
        config: &LoopConfig,
    ) -> Self {
        let step_s = scenario.step_s();
        let frame_step_s = scenario.sampling().frame_step_s;
        let desired = simulated.ego.desired_speed_mps;
        Self {
            handover,
            config: *config,
            ego_size: Size {
                length_m: simulated.ego.length_m,
                width_m: simulated.ego.width_m,
            },
            onset_s: None,
            frame_step_s,
            duration_s: scenario.steps() as f64 * step_s,
            takeover: Takeover::new(handover, config.takeover_for(scenario.seed())),
            automated: Automated::new(config.automated, desired, frame_step_s),
            human: Human::new(config),
            measures: Measures::new(
                step_s,
                config.hard_brake_mps2,
                sim::network::junction_half_size_m(&simulated.road),
            ),
            until_onset: false,
            measured: true,
            warning_s: None,
            cautious_s: 0.0,
            step_s,
        }
    }

    /// The same run, ending at the onset.
    pub(super) fn until_onset(self) -> Self {
        Self {
            until_onset: true,
            ..self
        }
    }

    /// The same run, measuring no outcome: contacts, times-to-collision,
    /// encroachments and hard brakes are left uncounted (a calibration run
    /// keeps only what the monitor reports, and they were a seventh of its time).
    pub(super) fn unmeasured(self) -> Self {
        Self {
            measured: false,
            ..self
        }
    }

    /// What the run measured.
    pub(super) fn outcome(&self) -> Outcome {
        let (m, alarm, onset_s) = (&self.measures, self.takeover.alarm, self.onset_s);
        let alarm_s = alarm.map(|(a, _)| a);
        let onset_frame = onset_s.map(|o| (o / self.frame_step_s).round() as i64);
        Outcome {
            handover: self.handover,
            collisions: m.collisions,
            first_collision_s: m.first_collision_s,
            min_ttc_s: m.ttc.min_s,
            time_below_severe_ttc_s: m.ttc.below_severe_s,
            min_rear_ttc_s: m.rear_ttc.min_s,
            time_below_severe_rear_ttc_s: m.rear_ttc.below_severe_s,
            min_pet_s: m.encroachments.min_pet_s(),
            box_entry_s: m.encroachments.ego_entry_s(),
            hard_brakes: m.hard_brakes,
            hard_brakes_after_onset: m.hard_brakes_after_onset,
            max_decel_mps2: m.max_decel_mps2,
            alarm_s,
            alarm_minus_onset_s: alarm_s.zip(onset_s).map(|(a, o)| a - o),
            alarm_minus_onset_frames: alarm.zip(onset_frame).map(|((_, f), o)| f as i64 - o),
            human_from_s: self.takeover.human_from_s,
            takeover_s: self.takeover.takeover_s,
            onset_s,
            false_handover: before_onset(alarm_s, onset_s),
            warning_s: self.warning_s,
            cautious_s: self.cautious_s,
            distance_m: m.distance_m,
            duration_s: self.duration_s,
        }
    }
}

impl Policy for ClosedLoop {
    fn handover(&self) -> Handover {
        self.handover
    }

    fn ends_at_onset(&self) -> bool {
        self.until_onset
    }

    fn takeover_s(&self) -> f64 {
        self.takeover.takeover_s
    }

    fn observed(&mut self, time_s: f64, step: &MonitorStep, recorder: &mut dyn Recorder) {
        self.automated.observed(time_s, step);
        if step.warning && self.warning_s.is_none() {
            self.warning_s = Some(time_s);
            recorder.event(time_s, &Event::Warning);
        }
        self.takeover
            .observed(time_s, step.handover_alarm, recorder);
    }

    fn act<B: TrafficBackend + ?Sized>(
        &mut self,
        backend: &B,
        frame: &Frame,
        onset_s: Option<f64>,
        recorder: &mut dyn Recorder,
    ) -> Result<Option<EgoCommand>, LoopError> {
        self.onset_s = self.onset_s.or(onset_s);
        let control = self
            .takeover
            .control(frame.time_s, onset_s.is_some(), recorder);
        let sizes = |id| backend.agent_size(id);
        // Only the automated driver takes the right of way itself.
        let junction = match control {
            Control::Human => None,
            Control::Automated | Control::Takeover => backend.ego_junction(),
        };
        let scene = Scene::new(frame, self.ego_size, &self.config, &sizes, junction)?;
        // Under the tiered policy, from the warning on (and through the takeover
        // window) the automated driver is cautious.
        let caution = (self.handover == Handover::Tiered && self.warning_s.is_some())
            .then_some(&self.config.caution);
        let command = match (control, self.takeover.human_from_s) {
            (Control::Human, Some(since_s)) => self.human.command(scene.time_s, since_s),
            _ => {
                if caution.is_some() {
                    self.cautious_s += self.step_s;
                }
                EgoCommand::Acceleration {
                    accel_mps2: self.automated.accel(&scene, caution),
                }
            }
        };
        let accel = match command {
            EgoCommand::Acceleration { accel_mps2 } => accel_mps2,
            _ => self.measures.last_accel_mps2(),
        };
        recorder.control(scene.time_s, control, accel);
        if self.measured {
            self.measures
                .observe(&scene, self.onset_s.is_some(), recorder);
        }
        Ok(Some(command))
    }
}
