//! Detection: once the monitor has settled, a scored prediction's errors feed
//! every detector slot of its track, or, with [`Fusion::Sum`], each slot's one
//! detector of the scene; the first alarm of each slot is kept, and that of the
//! handover slot is the monitor's alarm, and the first time a statistic of that
//! slot reaches the warning threshold (if one is set), its warning.
//!
//! A frame's errors go in together: each slot's detector first prepares the
//! errors of every track scored on the frame at once (the CUSUMs' log-likelihood
//! ratios, computed many at a time), then the tracks' detectors take theirs,
//! track by track, slot by slot. Every track's detector of a slot is a clone of
//! the slot's, so the steps are those of feeding each track's errors one by one,
//! bit for bit, in the same order. The scene's CUSUM takes the sum of the
//! frame's ratios in track order (NaN ones left out; none at all, a skipped step),
//! the scene's Z-score and Chi-square the frame's errors one by one in track order.

use predict::Errors;

use detector::{AnyDetector, Detector};

use super::config::MonitorConfig;
use super::fusion::Fusion;
use super::output::{MonitorStep, Update};
use super::tracking::Tracks;
use scenarios::time::reached;

/// A first alarm: its monitor frame and time.
pub(super) type FirstAlarm = Option<(u64, f64)>;

/// The first alarms so far, on any watched agent.
pub(super) struct Alarms {
    /// The handover slot's.
    pub(super) handover: FirstAlarm,
    /// The handover slot's first statistic at the warning threshold.
    pub(super) warning: FirstAlarm,
    /// Each slot's, in slot order.
    pub(super) slots: Vec<FirstAlarm>,
    /// The frame's errors of one metric, and each slot's prepared observations
    /// of them (recycled).
    values: Vec<f64>,
    prepared: Vec<Vec<f64>>,
    /// With [`Fusion::Sum`], each slot's detector of the scene.
    scene: Vec<AnyDetector>,
}

impl Alarms {
    /// No alarm yet on any slot of `config`.
    pub(super) fn new(config: &MonitorConfig) -> Self {
        let slots = config.slots.len();
        let scene = match config.fusion {
            Fusion::Max => Vec::new(),
            Fusion::Sum => config.slots.iter().map(|s| s.detector.clone()).collect(),
        };
        Self {
            handover: None,
            warning: None,
            slots: vec![None; slots],
            values: Vec::new(),
            prepared: vec![Vec::new(); slots],
            scene,
        }
    }

    /// Keeps `alarm` on `slot` at `at` if it is the slot's first (and, on the
    /// handover slot, the monitor's, flagged on `step`); on the handover slot, a
    /// `statistic` at the warning threshold is the monitor's warning if it is the
    /// first.
    fn note(
        &mut self,
        slot: usize,
        (statistic, alarm): (f64, bool),
        at: (u64, f64),
        config: &MonitorConfig,
        step: &mut MonitorStep,
    ) {
        if Some(slot) == config.handover_slot
            && self.warning.is_none()
            && let Some(w) = config.warning_threshold
            && (alarm || config.slots[slot].detector.alarm_rule().fires(statistic, w))
        {
            self.warning = Some(at);
            step.warning = true;
        }
        if !alarm {
            return;
        }
        if self.slots[slot].is_none() {
            self.slots[slot] = Some(at);
        }
        if Some(slot) == config.handover_slot && self.handover.is_none() {
            self.handover = Some(at);
            step.handover_alarm = true;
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
        if config.fusion == Fusion::Sum {
            self.feed_scene(at, config, step);
            return;
        }
        step.updates.reserve(scored.len() * config.slots.len());
        for (k, &(i, _)) in scored.iter().enumerate() {
            let track = tracks.nth_mut(i);
            let agent = Some(track.agent);
            for (slot, det) in track.detectors.iter_mut().enumerate() {
                let s = det.update_prepared(self.prepared[slot][k]);
                step.updates.push(Update {
                    agent,
                    slot,
                    statistic: s.statistic,
                    alarm: s.alarm,
                });
                self.note(slot, (s.statistic, s.alarm), at, config, step);
            }
        }
    }

    /// [`Fusion::Sum`]: each slot's scene detector takes the frame's prepared
    /// observations (a CUSUM their sum, the others one by one), one update per
    /// slot into `step`.
    fn feed_scene(&mut self, at: (u64, f64), config: &MonitorConfig, step: &mut MonitorStep) {
        for slot in 0..self.scene.len() {
            let (det, prepared) = (&mut self.scene[slot], &self.prepared[slot]);
            let (statistic, alarm) = match det {
                AnyDetector::Cusum(_) => {
                    let mut kept = prepared.iter().filter(|r| !r.is_nan()).peekable();
                    let sum = if kept.peek().is_some() {
                        kept.sum()
                    } else {
                        f64::NAN
                    };
                    let s = det.update_prepared(sum);
                    (s.statistic, s.alarm)
                }
                AnyDetector::ZScore(_) | AnyDetector::ChiSquare(_) => {
                    let mut alarm = false;
                    for &x in prepared {
                        alarm |= det.update_prepared(x).alarm;
                    }
                    (det.statistic(), alarm)
                }
            };
            step.updates.push(Update {
                agent: None,
                slot,
                statistic,
                alarm,
            });
            self.note(slot, (statistic, alarm), at, config, step);
        }
    }
}
