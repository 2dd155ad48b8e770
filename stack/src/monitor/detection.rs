//! Detection: once the monitor has settled, a scored prediction's errors feed
//! every detector slot of its track; the first alarm of each slot is kept, and
//! that of the handover slot is the monitor's alarm.

use detector::Detector;
use predict::Errors;

use super::config::MonitorConfig;
use super::output::{MonitorStep, Update};
use super::track::Track;
use scenarios::time::reached;

/// A first alarm: its monitor frame and time.
pub(super) type FirstAlarm = Option<(u64, f64)>;

/// The first alarms so far, on any watched agent.
pub(super) struct Alarms {
    /// The handover slot's.
    pub(super) handover: FirstAlarm,
    /// Each slot's, in slot order.
    pub(super) slots: Vec<FirstAlarm>,
}

impl Alarms {
    /// No alarm yet on any of `slots` slots.
    pub(super) fn new(slots: usize) -> Self {
        Self {
            handover: None,
            slots: vec![None; slots],
        }
    }

    /// Feeds `errors` of `track` to each of its detectors, unless `step`'s frame
    /// comes before the settling time of `config`; each update goes into `step`,
    /// and a slot's first alarm is kept (the handover slot's flags `step`).
    pub(super) fn feed(
        &mut self,
        track: &mut Track,
        errors: Errors,
        config: &MonitorConfig,
        step: &mut MonitorStep,
    ) {
        let settled = reached(step.time_s, config.settle_s);
        if !settled {
            return;
        }
        let at = (step.frame, step.time_s);
        let live = config.slots.iter().zip(&mut track.detectors).enumerate();
        for (slot, (cfg, det)) in live {
            let s = det.update(errors.get(cfg.metric));
            step.updates.push(Update {
                agent: track.agent,
                slot,
                statistic: s.statistic,
                alarm: s.alarm,
            });
            if s.alarm && self.slots[slot].is_none() {
                self.slots[slot] = Some(at);
            }
            if Some(slot) == config.handover_slot && s.alarm && self.handover.is_none() {
                self.handover = Some(at);
                step.handover_alarm = true;
            }
        }
    }
}
