//! The outcome measures of a closed-loop run, on true states: hard braking,
//! time-to-collision with the perceived leader (its minimum, and how long it stays
//! below [`SEVERE_TTC_S`]), post-encroachment time in an intersection box, and
//! contacts.

use sim::frame::AgentId;

use super::contact;
use super::encroachment::Encroachments;
use super::scene::Scene;
use crate::record::{Event, Recorder};

/// Time-to-collision below this is a serious conflict (the usual critical value
/// of traffic-conflict studies).
pub const SEVERE_TTC_S: f64 = 1.5;

/// What the run has measured so far.
pub(super) struct Measures {
    step_s: f64,
    hard_brake_mps2: f64,
    previous_speed: Option<f64>,
    last_accel_mps2: f64,
    pub(super) collisions: u32,
    pub(super) first_collision_s: Option<f64>,
    touching: Vec<AgentId>,
    pub(super) min_ttc_s: Option<f64>,
    /// Time spent with a time-to-collision below [`SEVERE_TTC_S`].
    pub(super) below_severe_ttc_s: f64,
    pub(super) encroachments: Encroachments,
    pub(super) hard_brakes: u32,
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
            min_ttc_s: None,
            below_severe_ttc_s: 0.0,
            encroachments: Encroachments::new(box_half_size_m),
            hard_brakes: 0,
            braking_hard: false,
            max_decel_mps2: 0.0,
            distance_m: 0.0,
        }
    }

    /// Measures `scene`, reporting hard brakes and contacts as they start.
    pub(super) fn observe(&mut self, scene: &Scene<'_>, recorder: &mut dyn Recorder) {
        let (t, ego) = (scene.time_s, &scene.ego);
        if let Some(v0) = self.previous_speed {
            self.last_accel_mps2 = (ego.speed_mps - v0) / self.step_s;
            self.decel(-self.last_accel_mps2, t, recorder);
        }
        self.previous_speed = Some(ego.speed_mps);
        self.distance_m += ego.speed_mps * self.step_s;
        if let Some((gap, lead_mps)) = scene.perceived
            && ego.speed_mps > lead_mps
        {
            let ttc = gap.max(0.0) / (ego.speed_mps - lead_mps);
            self.min_ttc_s = Some(self.min_ttc_s.map_or(ttc, |x: f64| x.min(ttc)));
            if ttc < SEVERE_TTC_S {
                self.below_severe_ttc_s += self.step_s;
            }
        }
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

    fn decel(&mut self, decel: f64, t: f64, recorder: &mut dyn Recorder) {
        self.max_decel_mps2 = self.max_decel_mps2.max(decel);
        let hard = decel > self.hard_brake_mps2;
        if hard && !self.braking_hard {
            self.hard_brakes += 1;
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
