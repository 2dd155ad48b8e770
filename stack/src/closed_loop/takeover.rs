//! The control state: who drives, from the alarm (the monitor's, or the
//! oracle's at the onset) and the takeover window after it.

use crate::control::{Control, Handover};
use crate::record::{Event, Recorder};
use scenarios::time::reached;

/// The alarm, the takeover after it and the moment the human took control.
pub(super) struct Takeover {
    handover: Handover,
    /// This run's takeover time.
    pub(super) takeover_s: f64,
    /// Time and monitor frame of the alarm.
    pub(super) alarm: Option<(f64, u64)>,
    /// Monitor frames observed so far.
    frames: u64,
    /// When the human took control.
    pub(super) human_from_s: Option<f64>,
}

impl Takeover {
    /// Automated control under the `handover` policy, with a takeover window of
    /// `takeover_s`.
    pub(super) fn new(handover: Handover, takeover_s: f64) -> Self {
        Self {
            handover,
            takeover_s,
            alarm: None,
            frames: 0,
            human_from_s: None,
        }
    }

    /// Takes the monitor frame at `time_s`: under the monitor and the tiered
    /// policies, the first `handover_alarm` is the alarm, reported.
    pub(super) fn observed(
        &mut self,
        time_s: f64,
        handover_alarm: bool,
        recorder: &mut dyn Recorder,
    ) {
        if self.handover.on_alarm() && handover_alarm && self.alarm.is_none() {
            self.alarm = Some((time_s, self.frames));
            recorder.event(time_s, &Event::Alarm);
        }
        self.frames += 1;
    }

    /// Who drives at `time_s`. Under the oracle policy the first step that has
    /// seen the onset (`onset_seen`) is the alarm; the human drives from the end
    /// of the takeover time, reported the first time.
    pub(super) fn control(
        &mut self,
        time_s: f64,
        onset_seen: bool,
        recorder: &mut dyn Recorder,
    ) -> Control {
        if self.handover == Handover::Oracle && self.alarm.is_none() && onset_seen {
            self.alarm = Some((time_s, self.frames.saturating_sub(1)));
            recorder.event(time_s, &Event::Alarm);
        }
        let control = match self.alarm {
            Some((a, _)) if reached(time_s, a + self.takeover_s) => Control::Human,
            Some(_) => Control::Takeover,
            None => Control::Automated,
        };
        if control == Control::Human && self.human_from_s.is_none() {
            self.human_from_s = Some(time_s);
            recorder.event(time_s, &Event::HumanInControl);
        }
        control
    }
}
