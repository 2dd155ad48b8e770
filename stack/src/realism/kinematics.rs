//! The motion of observed traffic, measured as a predictor sees it: from
//! positions at the prediction frame step.

use scenarios::EGO_ID;
use sim::frame::Frame;

use crate::samples::tracks;

/// Half a lane: another agent within this distance of an agent's heading line
/// counts as ahead of it in its lane.
const SAME_LANE_M: f64 = 1.75;

/// An agent this slow has no meaningful time headway.
const MOVING_MPS: f64 = 1.0;

/// Leaders farther than this are not followed.
const LEADER_RANGE_M: f64 = 150.0;

/// Samples of the motion of every agent but the ego.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Speed from consecutive positions.
    pub speed_mps: Vec<f64>,
    /// Change of that speed per second.
    pub accel_mps2: Vec<f64>,
    /// Change of that acceleration per second.
    pub jerk_mps3: Vec<f64>,
    /// Distance between centres to the nearest agent ahead in the same lane
    /// (within half a lane of the heading line, at most 150 m).
    pub gap_m: Vec<f64>,
    /// That distance over the follower's speed (followers moving at 1 m/s or more).
    pub headway_s: Vec<f64>,
}

impl Kinematics {
    /// Adds the motion in `frames` (one run, consecutive frames `frame_step_s`
    /// apart) from time `from_s` on.
    pub fn add(&mut self, frames: &[Frame], frame_step_s: f64, from_s: f64) {
        let dt = frame_step_s;
        for piece in tracks(frames) {
            let mut last_speed: Option<f64> = None;
            let mut last_accel: Option<f64> = None;
            for (k, w) in piece.positions.windows(2).enumerate() {
                let v = w[1].distance(w[0]) / dt;
                let counted = piece.times_s[k + 1] >= from_s;
                if counted {
                    self.speed_mps.push(v);
                }
                let a = last_speed.map(|u| (v - u) / dt);
                if let (Some(a), true) = (a, counted) {
                    self.accel_mps2.push(a);
                    if let Some(b) = last_accel {
                        self.jerk_mps3.push((a - b) / dt);
                    }
                }
                last_speed = Some(v);
                last_accel = a;
            }
        }
        for f in frames.iter().filter(|f| f.time_s >= from_s) {
            self.add_headways(f);
        }
    }

    fn add_headways(&mut self, f: &Frame) {
        for a in f.agents.iter().filter(|a| a.id != EGO_ID) {
            let (c, s) = (a.heading_rad.cos(), a.heading_rad.sin());
            let ahead = f
                .agents
                .iter()
                .filter(|b| b.id != a.id)
                .filter_map(|b| {
                    let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
                    let along = dx * c + dy * s;
                    let across = -dx * s + dy * c;
                    (along > 0.0 && along <= LEADER_RANGE_M && across.abs() <= SAME_LANE_M)
                        .then_some(along)
                })
                .min_by(f64::total_cmp);
            if let Some(gap) = ahead {
                self.gap_m.push(gap);
                if a.speed_mps >= MOVING_MPS {
                    self.headway_s.push(gap / a.speed_mps);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::frame::{AgentState, LaneId};

    fn state(id: u32, x: f64, speed: f64) -> AgentState {
        AgentState {
            id,
            x_m: x,
            y_m: 0.0,
            heading_rad: 0.0,
            speed_mps: speed,
            lane: LaneId(0),
        }
    }

    #[test]
    fn constant_acceleration_has_zero_jerk_and_headways_follow_the_leader() {
        // Agent 1 accelerates at 2 m/s² from 10 m/s; agent 2 drives 20 m ahead of it.
        let frames: Vec<Frame> = (0..6_u32)
            .map(|k| {
                let t = f64::from(k) * 0.5;
                let x = 10.0 * t + t * t;
                Frame {
                    index: k.into(),
                    time_s: t,
                    agents: vec![state(1, x, 10.0 + 2.0 * t), state(2, x + 20.0, 10.0)],
                }
            })
            .collect();
        let mut k = Kinematics::default();
        k.add(&frames, 0.5, 0.0);
        assert_eq!(k.speed_mps.len(), 10);
        assert!(
            k.accel_mps2.iter().take(4).all(|a| (a - 2.0).abs() < 1e-9),
            "{:?}",
            k.accel_mps2
        );
        assert!(
            k.jerk_mps3.iter().take(3).all(|j| j.abs() < 1e-9),
            "{:?}",
            k.jerk_mps3
        );
        assert_eq!(k.gap_m, vec![20.0; 6]);
        assert!((k.headway_s[0] - 2.0).abs() < 1e-12);
    }
}
