//! One finished run as the summaries and the sweep figures see it: its key, the
//! values of the swept parameters, the handover's alarm and verdict, exposure
//! and, closed loop, the outcomes per policy.

use stack::closed_loop::Handover;

use super::record::{RunRecord, cell};

/// One finished run.
pub(super) struct Row {
    pub(super) scenario: String,
    pub(super) predictor: String,
    pub(super) handover: String,
    pub(super) seed: u64,
    /// The values of the swept parameters, in the batch's order.
    pub(super) parameters: Vec<String>,
    pub(super) onset_s: Option<f64>,
    pub(super) duration_s: f64,
    pub(super) alarm_s: Option<f64>,
    pub(super) delay_s: Option<f64>,
    pub(super) false_handover: bool,
    /// When the detectors started listening.
    pub(super) listen_from_s: f64,
    /// (collisions, hard brakes) with the monitor, with none, with the oracle; none
    /// for an open-loop run.
    pub(super) outcomes: Option<[(u64, u64); 3]>,
    /// The conflict measures of the same three runs.
    pub(super) severity: Option<[Severity; 3]>,
    /// When the hard brakes of the same three runs came (none for files
    /// written before they were split at the onset).
    pub(super) braking: Option<[Braking; 3]>,
    /// In the run without a handover, the ego's entry into the intersection box
    /// minus the onset: how long a timely alarm has before the hazard (none on a
    /// road without a box, or when the run reached no onset or no box).
    pub(super) hazard_lead_s: Option<f64>,
    /// The tiered policy's run, when the batch asked for a warning threshold.
    pub(super) tiered: Option<TieredRun>,
}

/// A run under the tiered policy beside the plain monitor's of the same seed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct TieredRun {
    /// Collisions and hard brakes.
    pub(super) outcome: (u64, u64),
    /// The monitor's first warning in the tiered run.
    pub(super) warning_s: Option<f64>,
    /// Whether that warning came during in-distribution driving.
    pub(super) false_warning: bool,
    /// The onset as the tiered run reached it (a derived onset may come at
    /// another time than in the plain run, whose ego drove otherwise).
    pub(super) onset_s: Option<f64>,
    /// Time driven cautiously.
    pub(super) cautious_s: f64,
    /// Distance driven, tiered and plain.
    pub(super) distance_m: (f64, f64),
    /// Whether a follower's time-to-collision with the ego fell below 1.5 s.
    pub(super) rear_conflict: bool,
}

/// When one closed-loop run's hard brakes came: before its onset or after.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Braking {
    /// Hard brakes in the whole run.
    pub(super) hard_brakes: u64,
    /// Of those, the ones that started at or after the onset.
    pub(super) after_onset: u64,
    /// The onset as this run reached it.
    pub(super) onset_s: Option<f64>,
}

impl Braking {
    /// Hard brakes before the onset, and the hours they came in (the whole run
    /// without an onset).
    pub(super) fn before(&self, duration_s: f64) -> (u64, f64) {
        let end_s = self.onset_s.unwrap_or(duration_s).min(duration_s);
        // A file whose split exceeds its total (edited by hand) counts none.
        (
            self.hard_brakes.saturating_sub(self.after_onset),
            end_s / 3600.0,
        )
    }

    /// Hard brakes at or after the onset, and the hours they came in (none
    /// without an onset).
    pub(super) fn after(&self, duration_s: f64) -> (u64, f64) {
        let hours = self
            .onset_s
            .map_or(0.0, |o| (duration_s - o).max(0.0) / 3600.0);
        (self.after_onset, hours)
    }
}

/// How close one closed-loop run came to a collision.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Severity {
    /// Time with a time-to-collision below 1.5 s.
    pub(super) below_severe_ttc_s: f64,
    /// The smallest time-to-collision.
    pub(super) min_ttc_s: Option<f64>,
    /// Time with a follower's time-to-collision below 1.5 s.
    pub(super) below_severe_rear_ttc_s: f64,
    /// The smallest time-to-collision of a follower.
    pub(super) min_rear_ttc_s: Option<f64>,
    /// The smallest post-encroachment time in an intersection box.
    pub(super) min_pet_s: Option<f64>,
}

impl Row {
    /// Whether a follower's time-to-collision with the ego fell below 1.5 s, under
    /// the monitor's handover, none and the oracle's (`None` open loop): the
    /// rear-end conflicts the summary pairs and the outcome figure shows.
    pub(super) fn rear_conflicts(&self) -> Option<stack::paired::Paired> {
        self.severity
            .map(|s| s.map(|p| stack::closed_loop::below_severe(p.min_rear_ttc_s)))
    }

    /// Hours of in-distribution listening: from the settling time to the onset
    /// (or the end), or to a false handover, which ends listening.
    pub(super) fn listening_hours(&self) -> f64 {
        let mut end = self.onset_s.unwrap_or(self.duration_s).min(self.duration_s);
        if self.false_handover
            && let Some(a) = self.alarm_s
        {
            end = end.min(a);
        }
        (end - self.listen_from_s).max(0.0) / 3600.0
    }

    /// Hours of in-distribution listening for warnings, in the tiered run: from
    /// the settling time to the onset (or the end), or to a false warning, which
    /// ends it (warnings are counted as first warnings, as they are calibrated).
    pub(super) fn warning_listening_hours(&self) -> Option<f64> {
        let t = self.tiered?;
        let mut end = t.onset_s.unwrap_or(self.duration_s).min(self.duration_s);
        if t.false_warning
            && let Some(w) = t.warning_s
        {
            end = end.min(w);
        }
        Some((end - self.listen_from_s).max(0.0) / 3600.0)
    }

    pub(super) fn of(v: &RunRecord) -> Self {
        let outcome = |i: usize| {
            v.outcomes.get(i).map_or((0, 0), |o| {
                (u64::from(o.collisions), u64::from(o.hard_brakes))
            })
        };
        let severity = |i: usize| {
            v.outcomes.get(i).map_or(Severity::default(), |o| Severity {
                below_severe_ttc_s: o.time_below_severe_ttc_s,
                min_ttc_s: o.min_ttc_s,
                below_severe_rear_ttc_s: o.time_below_severe_rear_ttc_s,
                min_rear_ttc_s: o.min_rear_ttc_s,
                min_pet_s: o.min_pet_s,
            })
        };
        let braking = |i: usize| {
            v.outcomes.get(i).map_or(Braking::default(), |o| Braking {
                hard_brakes: u64::from(o.hard_brakes),
                after_onset: u64::from(o.hard_brakes_after_onset),
                onset_s: o.onset_s,
            })
        };
        let (alarm_s, delay_s, false_handover) = if v.open_loop {
            v.detectors
                .iter()
                .find(|d| d.detector == v.handover_detector)
                .map_or((None, None, false), |d| {
                    (d.alarm_s, d.delay_s, d.false_alarm)
                })
        } else {
            v.outcomes.first().map_or((None, None, false), |m| {
                (m.alarm_s, m.alarm_minus_onset_s, m.false_handover)
            })
        };
        let policy = |p: Handover| v.outcomes.iter().find(|o| o.handover == p);
        let tiered = policy(Handover::Tiered).map(|t| TieredRun {
            outcome: (u64::from(t.collisions), u64::from(t.hard_brakes)),
            warning_s: t.warning_s,
            false_warning: stack::closed_loop::before_onset(t.warning_s, t.onset_s),
            onset_s: t.onset_s,
            cautious_s: t.cautious_s,
            distance_m: (
                t.distance_m,
                policy(Handover::Monitor).map_or(0.0, |m| m.distance_m),
            ),
            rear_conflict: stack::closed_loop::below_severe(t.min_rear_ttc_s),
        });
        let hazard_lead_s = v
            .outcomes
            .iter()
            .find(|o| o.handover == Handover::Never)
            .and_then(|o| Some(o.box_entry_s? - o.onset_s?));
        Row {
            scenario: v.scenario.clone(),
            predictor: v.predictor_label.clone(),
            handover: v.handover_detector.name().to_owned(),
            seed: v.seed,
            parameters: v.parameters.values().map(cell).collect(),
            onset_s: v.onset_s,
            duration_s: v.duration_s,
            listen_from_s: v.listen_from_s,
            alarm_s,
            delay_s,
            false_handover,
            outcomes: (!v.open_loop).then(|| [outcome(0), outcome(1), outcome(2)]),
            severity: (!v.open_loop).then(|| [severity(0), severity(1), severity(2)]),
            // Older files did not split their hard brakes at the onset.
            braking: (!v.open_loop
                && v.schema_version >= crate::result_file::HARD_BRAKES_AFTER_ONSET_SINCE)
                .then(|| [braking(0), braking(1), braking(2)]),
            hazard_lead_s,
            tiered,
        }
    }
}

/// The delays of the handovers of `rows` that came at or after the onset,
/// sorted.
pub(super) fn sorted_delays<'a>(rows: impl IntoIterator<Item = &'a Row>) -> Vec<f64> {
    let mut delays: Vec<f64> = rows
        .into_iter()
        .filter(|r| !r.false_handover)
        .filter_map(|r| r.delay_s)
        .collect();
    delays.sort_by(f64::total_cmp);
    delays
}

/// The `q` quantile of `sorted` (the nearest rank), none when it is empty.
pub(super) fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    (!sorted.is_empty()).then(|| sorted[((sorted.len() - 1) as f64 * q).round() as usize])
}

/// A run of `scenario` by `predictor` for the summaries' tests: handover on Mix,
/// seed 7, its onset at 30 s of 60 and the alarm 1.25 s after it, closed loop
/// with `outcomes` (open loop without).
#[cfg(test)]
pub(super) fn test_row(scenario: &str, predictor: &str, outcomes: Option<[(u64, u64); 3]>) -> Row {
    Row {
        scenario: scenario.to_owned(),
        predictor: predictor.to_owned(),
        handover: "mix".to_owned(),
        seed: 7,
        parameters: Vec::new(),
        onset_s: Some(30.0),
        duration_s: 60.0,
        alarm_s: Some(31.25),
        delay_s: Some(1.25),
        false_handover: false,
        listen_from_s: 10.0,
        outcomes,
        severity: outcomes.map(|_| [Severity::default(); 3]),
        braking: outcomes.map(|o| {
            o.map(|(_, hard_brakes)| Braking {
                hard_brakes,
                after_onset: 0,
                onset_s: Some(30.0),
            })
        }),
        hazard_lead_s: None,
        tiered: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed-loop `result.json` of layout `version`, as the summaries read
    /// it: 5 hard brakes without a handover, 2 of them after the onset at 30 s.
    fn record(version: u32) -> RunRecord {
        let policy = |handover: &str| {
            format!(
                r#"{{"handover": "{handover}", "collisions": 0, "hard_brakes": 5,
                "hard_brakes_after_onset": 2, "max_decel_mps2": 6.0, "onset_s": 30.0,
                "false_handover": false, "duration_s": 60.0}}"#
            )
        };
        let text = format!(
            r#"{{"scenario": "junction", "handover_detector": "mix", "seed": 1,
            "onset_s": 30.0, "duration_s": 60.0, "detectors": [], "schema_version": {version},
            "outcomes": [{}, {}, {}]}}"#,
            policy("monitor"),
            policy("never"),
            policy("oracle")
        );
        serde_json::from_str(&text).unwrap()
    }

    #[test]
    fn hard_brakes_are_split_at_the_onset_only_where_the_file_recorded_it() {
        let row = Row::of(&record(crate::result_file::SCHEMA_VERSION));
        let none = row.braking.unwrap()[1];
        assert_eq!(none.before(60.0), (3, 30.0 / 3600.0));
        assert_eq!(none.after(60.0), (2, 30.0 / 3600.0));
        // An older file read its split as 0: it is left out, not counted as
        // every hard brake before the onset.
        assert_eq!(Row::of(&record(9)).braking, None);
    }
}
