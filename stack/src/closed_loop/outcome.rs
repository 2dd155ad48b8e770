//! What a closed-loop run measured, and when an alarm counts as false.

use serde::{Deserialize, Serialize};

use crate::control::Handover;
use scenarios::time::reached;

/// What one closed-loop run measured (read back from `result.json` too).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The handover policy.
    pub handover: Handover,
    /// Distinct contacts of the ego with another body.
    pub collisions: u32,
    /// Time of the first contact.
    pub first_collision_s: Option<f64>,
    /// Smallest time-to-collision with the leader in the ego's corridor.
    pub min_ttc_s: Option<f64>,
    /// Time spent with a time-to-collision below 1.5 s
    /// ([`SEVERE_TTC_S`](super::SEVERE_TTC_S)). Files written before it was
    /// recorded read as 0.
    #[serde(default)]
    pub time_below_severe_ttc_s: f64,
    /// Smallest time-to-collision of the nearest follower behind the ego on its
    /// line of travel (the rear-end conflict a hard brake creates; `None`: no
    /// follower ever closed in). Files written before it was recorded read as
    /// `None`.
    #[serde(default)]
    pub min_rear_ttc_s: Option<f64>,
    /// Time spent with that follower's time-to-collision below 1.5 s. Files
    /// written before it was recorded read as 0.
    #[serde(default)]
    pub time_below_severe_rear_ttc_s: f64,
    /// Smallest post-encroachment time in the intersection box with a road user
    /// whose path crossed the ego's (`None`: no shared spot, or no intersection).
    #[serde(default)]
    pub min_pet_s: Option<f64>,
    /// When the ego first entered the intersection box, where the scenario's
    /// hazard lies (`None`: no intersection, or the ego never reached it). Files
    /// written before it was recorded read as `None`.
    #[serde(default)]
    pub box_entry_s: Option<f64>,
    /// Hard-braking episodes of the ego.
    pub hard_brakes: u32,
    /// Of those, the ones that started at or after the onset. Files written
    /// before it was recorded read as 0.
    #[serde(default)]
    pub hard_brakes_after_onset: u32,
    /// Strongest deceleration of the ego.
    pub max_decel_mps2: f64,
    /// Time of the alarm (or of the oracle's handover).
    pub alarm_s: Option<f64>,
    /// Alarm time minus the OOD onset (negative: before the onset).
    pub alarm_minus_onset_s: Option<f64>,
    /// The same in monitor frames.
    pub alarm_minus_onset_frames: Option<i64>,
    /// Time the human took control.
    pub human_from_s: Option<f64>,
    /// This run's takeover time (drawn per run; the same for every policy of a
    /// seed). Files written before it was recorded read as 0.
    #[serde(default)]
    pub takeover_s: f64,
    /// The ground-truth onset as the run reached it (a derived onset differs
    /// between runs; `None` when the run never reached one).
    #[serde(default)]
    pub onset_s: Option<f64>,
    /// Whether the handover came during in-distribution driving (before the onset,
    /// or in a scenario with none).
    pub false_handover: bool,
    /// The monitor's first warning in this run (`None` without a warning
    /// threshold, or with no warning); only the tiered policy acts on it.
    #[serde(default)]
    pub warning_s: Option<f64>,
    /// Time the automated driver drove cautiously after a warning (the tiered
    /// policy; 0 under the others).
    #[serde(default)]
    pub cautious_s: f64,
    /// Distance the ego drove: what caution costs in progress. Files written
    /// before it was recorded read as 0.
    #[serde(default)]
    pub distance_m: f64,
    /// Simulated time.
    pub duration_s: f64,
}

impl Outcome {
    /// Whether a follower's time-to-collision with the ego fell below 1.5 s
    /// ([`SEVERE_TTC_S`](super::SEVERE_TTC_S)): a rear-end conflict.
    pub fn rear_conflict(&self) -> bool {
        super::below_severe(self.min_rear_ttc_s)
    }
}

/// The least time from the onset to the hazard in which a timely alarm can
/// still matter: the scoring lag (6 frames of 0.5 s), a 2.5 s takeover and as
/// long again for the detector's delay.
pub const HAZARD_LEAD_S: f64 = 8.0;

/// Whether an alarm at `alarm_s` came during in-distribution driving: before the
/// onset, or in a scenario with none.
pub fn before_onset(alarm_s: Option<f64>, onset_s: Option<f64>) -> bool {
    match (alarm_s, onset_s) {
        (Some(a), Some(o)) => !reached(a, o),
        (Some(_), None) => true,
        (None, _) => false,
    }
}
