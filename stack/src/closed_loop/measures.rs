//! The outcome measures of a closed-loop run, on true states: hard braking,
//! time-to-collision with the perceived leader and of the nearest follower (the
//! rear-end conflict a hard brake creates; for each its minimum, and how long it
//! stays below [`SEVERE_TTC_S`]), post-encroachment time in an intersection box,
//! and contacts.

use sim::frame::AgentId;

use super::contact;
use super::encroachment::Encroachments;
use super::scene::Scene;
use crate::record::{Event, Recorder};

/// Time-to-collision below this is a serious conflict (the usual critical value
/// of traffic-conflict studies).
pub const SEVERE_TTC_S: f64 = 1.5;

/// Whether a run's smallest time-to-collision (or post-encroachment time, held
/// to the same critical value) fell below [`SEVERE_TTC_S`]; `None`, never
/// measured, did not.
pub fn below_severe(smallest_s: Option<f64>) -> bool {
    smallest_s.is_some_and(|t| t < SEVERE_TTC_S)
}

/// Time-to-collision of one pair of bodies on a line, as the run goes.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Ttc {
    /// The smallest so far (`None`: they never closed in).
    pub(super) min_s: Option<f64>,
    /// Time spent below [`SEVERE_TTC_S`].
    pub(super) below_severe_s: f64,
}

impl Ttc {
    /// Takes a step of `step_s` with the rear body `gap_m` behind the front one,
    /// closing in at `closing_mps` (nothing when there is no such pair).
    fn observe(&mut self, pair: Option<(f64, f64)>, step_s: f64) {
        let Some((gap_m, closing_mps)) = pair else {
            return;
        };
        if closing_mps <= 0.0 {
            return;
        }
        let ttc = gap_m.max(0.0) / closing_mps;
        self.min_s = Some(self.min_s.map_or(ttc, |x| x.min(ttc)));
        if ttc < SEVERE_TTC_S {
            self.below_severe_s += step_s;
        }
    }
}

/// What the run has measured so far.
pub(super) struct Measures {
    step_s: f64,
    hard_brake_mps2: f64,
    previous_speed: Option<f64>,
    last_accel_mps2: f64,
    pub(super) collisions: u32,
    pub(super) first_collision_s: Option<f64>,
    touching: Vec<AgentId>,
    /// The ego closing in on its perceived leader.
    pub(super) ttc: Ttc,
    /// The nearest follower closing in on the ego.
    pub(super) rear_ttc: Ttc,
    pub(super) encroachments: Encroachments,
    pub(super) hard_brakes: u32,
    /// Of those, the ones that started at or after the OOD onset.
    pub(super) hard_brakes_after_onset: u32,
    braking_hard: bool,
    pub(super) max_decel_mps2: f64,
    /// Distance the ego has driven.
    pub(super) distance_m: f64,
}

impl Measures {
    /// Nothing measured yet, in a world stepping by `step_s`, where decelerations
    /// beyond `hard_brake_mps2` count as hard braking, with an intersection box of
    /// half side `box_half_size_m` (if any).
    pub(super) fn new(step_s: f64, hard_brake_mps2: f64, box_half_size_m: Option<f64>) -> Self {
        Self {
            step_s,
            hard_brake_mps2,
            previous_speed: None,
            last_accel_mps2: 0.0,
            collisions: 0,
            first_collision_s: None,
            touching: Vec::new(),
            ttc: Ttc::default(),
            rear_ttc: Ttc::default(),
            encroachments: Encroachments::new(box_half_size_m),
            hard_brakes: 0,
            hard_brakes_after_onset: 0,
            braking_hard: false,
            max_decel_mps2: 0.0,
            distance_m: 0.0,
        }
    }

    /// Measures `scene` (`after_onset`: the run has reached its OOD onset),
    /// reporting hard brakes and contacts as they start.
    pub(super) fn observe(
        &mut self,
        scene: &Scene<'_>,
        after_onset: bool,
        recorder: &mut dyn Recorder,
    ) {
        let (t, ego) = (scene.time_s, &scene.ego);
        if let Some(v0) = self.previous_speed {
            self.last_accel_mps2 = (ego.speed_mps - v0) / self.step_s;
            self.decel(-self.last_accel_mps2, t, after_onset, recorder);
        }
        self.previous_speed = Some(ego.speed_mps);
        self.distance_m += ego.speed_mps * self.step_s;
        let v = ego.speed_mps;
        self.ttc.observe(
            scene.perceived.map(|(gap, lead)| (gap, v - lead)),
            self.step_s,
        );
        self.rear_ttc.observe(
            scene.follower.map(|(gap, follower)| (gap, follower - v)),
            self.step_s,
        );
        let others = scene.frame.agents.iter().filter(|a| a.id != ego.id);
        self.encroachments.observe(t, ego, others);
        for (a, size) in scene.others() {
            let touching = contact::overlaps(ego, scene.ego_size, &a, size);
            self.contact(a.id, touching, t, recorder);
        }
    }

    /// The ego's acceleration over the last step (0 before the second).
    pub(super) fn last_accel_mps2(&self) -> f64 {
        self.last_accel_mps2
    }

    fn decel(&mut self, decel: f64, t: f64, after_onset: bool, recorder: &mut dyn Recorder) {
        self.max_decel_mps2 = self.max_decel_mps2.max(decel);
        let hard = decel > self.hard_brake_mps2;
        if hard && !self.braking_hard {
            self.hard_brakes += 1;
            self.hard_brakes_after_onset += u32::from(after_onset);
            recorder.event(t, &Event::HardBrake { decel_mps2: decel });
        }
        self.braking_hard = hard;
    }

    fn contact(&mut self, agent: AgentId, touching: bool, t: f64, recorder: &mut dyn Recorder) {
        let known = self.touching.iter().position(|&a| a == agent);
        match (touching, known) {
            (true, None) => {
                self.touching.push(agent);
                self.collisions += 1;
                self.first_collision_s.get_or_insert(t);
                recorder.event(t, &Event::Collision { agent });
            }
            (false, Some(i)) => {
                self.touching.swap_remove(i);
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_measured_value_under_the_critical_one_is_severe() {
        assert!(below_severe(Some(1.49)));
        assert!(!below_severe(Some(SEVERE_TTC_S)));
        assert!(!below_severe(None));
    }

    #[test]
    fn time_to_collision_counts_only_a_pair_closing_in() {
        let mut ttc = Ttc::default();
        ttc.observe(None, 0.1);
        ttc.observe(Some((10.0, -2.0)), 0.1);
        ttc.observe(Some((10.0, 0.0)), 0.1);
        assert_eq!((ttc.min_s, ttc.below_severe_s), (None, 0.0));
        ttc.observe(Some((10.0, 5.0)), 0.1);
        ttc.observe(Some((4.0, 4.0)), 0.1);
        ttc.observe(Some((-0.5, 4.0)), 0.1);
        assert_eq!(ttc.min_s, Some(0.0));
        assert!(
            (ttc.below_severe_s - 0.2).abs() < 1e-12,
            "{}",
            ttc.below_severe_s
        );
    }
}
