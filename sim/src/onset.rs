//! The ground-truth onset of out-of-distribution driving as a run goes: at the
//! scenario's fixed time, or derived from the frames (`[ood] onset = "junction"`:
//! the first frame in which the intersection shapes the motion of an agent the
//! monitor watches).
//!
//! The junction rule is geometric, on the road as every backend lays it out (an
//! intersection box centred at the origin), so it reads the frames of any backend
//! and of recordings made from them.

use scenarios::{EGO_ID, Monitor, OodOnset, Scenario};

use crate::frame::{AgentState, Frame};
use crate::network::{in_junction_box, junction_half_size_m};

/// Deceleration with which the decision distance before a stop line is reckoned
/// (the central comfortable deceleration of the driver population).
const DECISION_DECEL_MPS2: f64 = 2.0;

/// Watches a run's frames for its onset.
#[derive(Debug, Clone)]
pub struct OnsetWatch {
    rule: Rule,
    onset_s: Option<f64>,
}

#[derive(Debug, Clone)]
enum Rule {
    None,
    At(f64),
    Junction { half_size_m: f64, watch: Monitor },
}

impl OnsetWatch {
    /// The watch for `scenario`'s onset.
    pub fn new(scenario: &Scenario) -> Self {
        let rule = match scenario.ood_onset() {
            None => Rule::None,
            Some(OodOnset::At(t)) => Rule::At(t),
            Some(OodOnset::Junction) => {
                // Validation admits a derived junction onset only on such a road.
                let half_size_m = scenario
                    .simulated()
                    .and_then(|s| junction_half_size_m(&s.road))
                    .unwrap_or(0.0);
                Rule::Junction {
                    half_size_m,
                    watch: scenario.monitor().clone(),
                }
            }
        };
        Self {
            rule,
            onset_s: None,
        }
    }

    /// Takes the next monitor frame; the onset once a frame has reached it (the
    /// same on every frame after).
    pub fn observe(&mut self, frame: &Frame) -> Option<f64> {
        self.observe_step(frame, true)
    }

    /// Takes the frame of a simulation step, `monitor_frame` when it is a monitor
    /// frame too: a fixed onset is reached on any step, a derived one is judged on
    /// monitor frames only (as on recorded runs, which keep only those).
    pub fn observe_step(&mut self, frame: &Frame, monitor_frame: bool) -> Option<f64> {
        if self.onset_s.is_none() {
            self.onset_s = match &self.rule {
                Rule::None => None,
                Rule::At(t) => scenarios::time::reached(frame.time_s, *t).then_some(*t),
                Rule::Junction { half_size_m, watch } => (monitor_frame
                    && shaped_by_junction(frame, *half_size_m, watch))
                .then_some(frame.time_s),
            };
        }
        self.onset_s
    }

    /// The onset, once reached.
    pub fn onset_s(&self) -> Option<f64> {
        self.onset_s
    }

    /// The onset of a recorded run: the first of `frames` that reaches it.
    pub fn of_frames(scenario: &Scenario, frames: &[Frame]) -> Option<f64> {
        let mut watch = Self::new(scenario);
        frames.iter().find_map(|f| watch.observe(f))
    }
}

/// Whether a watched agent of `frame` is in the box of half size `h`, or heading
/// for it within its decision distance of the stop line.
fn shaped_by_junction(frame: &Frame, h: f64, watch: &Monitor) -> bool {
    let Some(ego) = frame.agent(EGO_ID) else {
        return false;
    };
    frame
        .agents
        .iter()
        .filter(|a| a.id != EGO_ID && watched(a, ego, watch))
        .any(|a| near_junction(a, h))
}

fn watched(a: &AgentState, ego: &AgentState, watch: &Monitor) -> bool {
    match watch {
        Monitor::Target { agent } => a.id == *agent,
        Monitor::Agents { agents } => agents.contains(&a.id),
        Monitor::Neighbours { radius_m } => (a.x_m - ego.x_m).hypot(a.y_m - ego.y_m) <= *radius_m,
        Monitor::All => true,
    }
}

fn near_junction(a: &AgentState, h: f64) -> bool {
    let (x, y) = (a.x_m, a.y_m);
    if in_junction_box(x, y, h) {
        return true;
    }
    // On an arm: heading for the box, and the box is within the distance in which
    // a driver decides whether to stop at its line.
    let towards = -(x * a.heading_rad.cos() + y * a.heading_rad.sin());
    let to_line = x.abs().max(y.abs()) - h;
    let v = a.speed_mps;
    towards > 0.0 && to_line < v * v / (2.0 * DECISION_DECEL_MPS2) + v + 5.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::LaneId;

    fn agent(id: u32, x_m: f64, y_m: f64, heading_rad: f64, speed_mps: f64) -> AgentState {
        AgentState {
            id,
            x_m,
            y_m,
            heading_rad,
            speed_mps,
            lane: LaneId(0),
        }
    }

    fn frame(time_s: f64, agents: Vec<AgentState>) -> Frame {
        Frame {
            index: 0,
            time_s,
            agents,
        }
    }

    const WATCH: Monitor = Monitor::Neighbours { radius_m: 40.0 };
    const H: f64 = 9.5;

    #[test]
    fn a_watched_agent_in_the_box_or_deciding_at_its_line_shapes_the_motion() {
        let ego = agent(EGO_ID, -80.0, -1.75, 0.0, 12.0);
        // Heading east towards the box at 12 m/s: deciding within 12²/4 + 12 + 5 = 53 m.
        let deciding = agent(5, -60.0, -1.75, 0.0, 12.0);
        assert!(shaped_by_junction(
            &frame(0.0, vec![ego, deciding]),
            H,
            &WATCH
        ));
        let cruising = agent(5, -70.0, -1.75, 0.0, 12.0);
        assert!(!shaped_by_junction(
            &frame(0.0, vec![ego, cruising]),
            H,
            &WATCH
        ));
        // Leaving the box, away from it: not shaped by it any more.
        let leaving = agent(5, -60.0, 1.75, std::f64::consts::PI, 12.0);
        assert!(!shaped_by_junction(
            &frame(0.0, vec![ego, leaving]),
            H,
            &WATCH
        ));
        // In the box but beyond the monitor's radius of the ego: not watched.
        let far_ego = agent(EGO_ID, -200.0, -1.75, 0.0, 12.0);
        let inside = agent(5, 0.0, 0.0, 1.0, 5.0);
        assert!(!shaped_by_junction(
            &frame(0.0, vec![far_ego, inside]),
            H,
            &WATCH
        ));
        let near_ego = agent(EGO_ID, -30.0, -1.75, 0.0, 12.0);
        assert!(shaped_by_junction(
            &frame(0.0, vec![near_ego, inside]),
            H,
            &WATCH
        ));
    }

    #[test]
    fn the_derived_onset_of_the_intersection_comes_after_listening_starts_and_before_the_ego_crosses()
     {
        let s = scenarios::builtin("intersection-ood")
            .unwrap()
            .load()
            .unwrap();
        assert_eq!(s.ood_onset(), Some(OodOnset::Junction));
        assert_eq!(s.ood_onset_s(), None);
        for seed in [1, 2, 3] {
            let s = s.clone().with_seed(seed);
            let mut world = crate::NativeBackend::from_scenario(&s).unwrap();
            let summary = crate::run(&mut world, &s, |_, _, _| {
                Ok::<(), std::convert::Infallible>(())
            })
            .unwrap();
            let onset = summary.ood_onset_s.expect("the junction is reached");
            let entered = world.stats().ego_entered_intersection_s.unwrap();
            assert!(
                (30.0..entered).contains(&onset),
                "seed {seed}: {onset} s, ego in at {entered} s"
            );
        }
    }

    #[test]
    fn a_fixed_onset_is_reached_on_any_step_a_derived_one_on_monitor_frames() {
        let s = scenarios::builtin("straight-deceptive")
            .unwrap()
            .load()
            .unwrap();
        let mut watch = OnsetWatch::new(&s);
        let t = s.ood_onset_s().unwrap();
        assert_eq!(watch.observe_step(&frame(t - 0.1, vec![]), false), None);
        assert_eq!(watch.observe_step(&frame(t, vec![]), false), Some(t));
        assert_eq!(watch.observe_step(&frame(t + 5.0, vec![]), true), Some(t));
        let crossing = scenarios::builtin("intersection-ood")
            .unwrap()
            .load()
            .unwrap();
        let mut watch = OnsetWatch::new(&crossing);
        let shaped = frame(
            3.0,
            vec![
                agent(EGO_ID, -30.0, -1.75, 0.0, 12.0),
                agent(5, 0.0, 0.0, 1.0, 5.0),
            ],
        );
        assert_eq!(watch.observe_step(&shaped, false), None);
        assert_eq!(watch.observe_step(&shaped, true), Some(3.0));
        assert_eq!(OnsetWatch::of_frames(&crossing, &[shaped]), Some(3.0));
    }
}
