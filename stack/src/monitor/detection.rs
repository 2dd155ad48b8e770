//! Detection: once the monitor has settled, a scored prediction's errors feed
//! every detector slot of its track; the first alarm of each slot is kept, and
//! that of the handover slot is the monitor's alarm.
//!
//! A frame's errors go in together: each slot's detector first prepares the
//! errors of every track scored on the frame at once (the CUSUMs' log-likelihood
//! ratios, computed many at a time), then the tracks' detectors take theirs,
//! track by track, slot by slot. Every track's detector of a slot is a clone of
//! the slot's, so the steps are those of feeding each track's errors one by one,
//! bit for bit, in the same order.

use predict::Errors;

use super::config::MonitorConfig;
use super::output::{MonitorStep, Update};
use super::tracking::Tracks;
use scenarios::time::reached;

/// A first alarm: its monitor frame and time.
pub(super) type FirstAlarm = Option<(u64, f64)>;

/// The first alarms so far, on any watched agent.
pub(super) struct Alarms {
    /// The handover slot's.
    pub(super) handover: FirstAlarm,
    /// Each slot's, in slot order.
    pub(super) slots: Vec<FirstAlarm>,
    /// The frame's errors of one metric, and each slot's prepared observations
    /// of them (recycled).
    values: Vec<f64>,
    prepared: Vec<Vec<f64>>,
}

impl Alarms {
    /// No alarm yet on any of `slots` slots.
    pub(super) fn new(slots: usize) -> Self {
        Self {
            handover: None,
            slots: vec![None; slots],
            values: Vec::new(),
            prepared: vec![Vec::new(); slots],
        }
    }

    /// Feeds the errors of each `(track index, errors)` of `scored` to the
    /// detectors of that track of `tracks`, unless `step`'s frame comes before the
    /// settling time of `config`; each update goes into `step`, and a slot's first
    /// alarm is kept (the handover slot's flags `step`).
    pub(super) fn feed(
        &mut self,
        tracks: &mut Tracks,
        scored: &[(usize, Errors)],
        config: &MonitorConfig,
        step: &mut MonitorStep,
    ) {
        let settled = reached(step.time_s, config.settle_s);
        if !settled || scored.is_empty() {
            return;
        }
        for (cfg, prepared) in config.slots.iter().zip(&mut self.prepared) {
            self.values.clear();
            self.values
                .extend(scored.iter().map(|(_, e)| e.get(cfg.metric)));
            prepared.clear();
            prepared.resize(scored.len(), 0.0);
            cfg.detector.prepare_into(&self.values, prepared);
        }
        let at = (step.frame, step.time_s);
        step.updates.reserve(scored.len() * config.slots.len());
        for (k, &(i, _)) in scored.iter().enumerate() {
            let track = tracks.nth_mut(i);
            for (slot, det) in track.detectors.iter_mut().enumerate() {
                let s = det.update_prepared(self.prepared[slot][k]);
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
}
