//! Car following of the automated driver, which plans with predictions.
//!
//! It looks along a corridor ahead of the ego (its width plus a margin, along its
//! heading) and follows the nearest thing in it with the Intelligent Driver Model.
//! The corridor holds what the car perceives now *and* the predicted positions of
//! its neighbours, so a prediction that drifts into the ego's path brakes the car
//! for nothing and a prediction that misses a cut-in or a crossing brakes it late.

use predict::Point;

use super::encroachment::same_way;
use crate::monitor::AgentPrediction;
use sim::frame::{AgentState, Size};

/// Intelligent Driver Model parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Idm {
    /// Maximum acceleration.
    pub accel_mps2: f64,
    /// Comfortable deceleration.
    pub decel_mps2: f64,
    /// Time headway.
    pub headway_s: f64,
    /// Standstill gap.
    pub min_gap_m: f64,
    /// Strongest braking the car can do.
    pub max_brake_mps2: f64,
}

impl Idm {
    /// The acceleration at speed `v` towards `desired`, behind a leader `gap_m` ahead
    /// moving at `lead_mps` along the ego's heading (`None`: a free road).
    pub fn accel(&self, v: f64, desired: f64, lead: Option<(f64, f64)>) -> f64 {
        let free = 1.0 - (v / desired.max(0.1)).powi(4);
        let interaction = match lead {
            None => 0.0,
            Some((gap_m, lead_mps)) => {
                let dv = v - lead_mps;
                let s_star = self.min_gap_m
                    + (v * self.headway_s
                        + v * dv / (2.0 * (self.accel_mps2 * self.decel_mps2).sqrt()))
                    .max(0.0);
                (s_star / gap_m.max(0.1)).powi(2)
            }
        };
        (self.accel_mps2 * (free - interaction)).max(-self.max_brake_mps2)
    }
}

/// The corridor the ego will drive through.
#[derive(Debug, Clone, Copy)]
pub struct Corridor {
    origin: Point,
    heading_rad: f64,
    forward: Point,
    half_width_m: f64,
    length_m: f64,
    ego_half_length_m: f64,
}

impl Corridor {
    /// The corridor ahead of `ego` (of size `size`), `length_m` long, with `margin_m`
    /// on each side.
    pub fn ahead(ego: &AgentState, size: Size, length_m: f64, margin_m: f64) -> Self {
        Self {
            origin: Point::new(ego.x_m, ego.y_m),
            heading_rad: ego.heading_rad,
            forward: Point::new(ego.heading_rad.cos(), ego.heading_rad.sin()),
            half_width_m: size.width_m / 2.0 + margin_m,
            length_m,
            ego_half_length_m: size.length_m / 2.0,
        }
    }

    /// Distance along the corridor and whether a body of `other` size at `p` is
    /// laterally inside it.
    fn locate(&self, p: Point, other: Size) -> (f64, bool) {
        let d = p.minus(self.origin);
        let s = d.x_m * self.forward.x_m + d.y_m * self.forward.y_m;
        let lateral = (-d.x_m * self.forward.y_m + d.y_m * self.forward.x_m).abs();
        (s, lateral <= self.half_width_m + other.width_m / 2.0)
    }

    /// Bumper-to-bumper distance for a centre-to-centre distance `s`.
    fn bumper_gap(&self, s: f64, other: Size) -> f64 {
        s - self.ego_half_length_m - other.length_m / 2.0
    }

    /// Speed of a body moving by `delta` in `dt_s`, projected on the corridor.
    pub fn along(&self, delta: Point, dt_s: f64) -> f64 {
        (delta.x_m * self.forward.x_m + delta.y_m * self.forward.y_m) / dt_s
    }

    /// Speed of `agent` projected on the corridor.
    pub fn speed_of(&self, agent: &AgentState) -> f64 {
        agent.speed_mps
            * (agent.heading_rad.cos() * self.forward.x_m
                + agent.heading_rad.sin() * self.forward.y_m)
    }
}

/// The nearer of two `(gap, speed)` leaders, either possibly absent.
pub fn nearer(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, b) => a.or(b),
    }
}

/// A road user on the ego's line of travel: its bumper-to-bumper gap to the ego
/// and its speed along the corridor.
pub type GapAndSpeed = (f64, f64);

/// The nearest perceived agents on the ego's line of travel, each as `(gap, speed
/// along the corridor)`: the leader in the corridor ahead, and the follower in
/// its extension behind the ego (as long and as wide) heading the ego's way
/// (within [`SAME_WAY_RAD`](super::encroachment::SAME_WAY_RAD); a car crossing
/// that line behind a turning ego follows nobody), the car that would run into it
/// if it braked.
pub fn leader_and_follower(
    corridor: &Corridor,
    others: impl Iterator<Item = (AgentState, Size)>,
) -> (Option<GapAndSpeed>, Option<GapAndSpeed>) {
    let (mut leader, mut follower): (Option<GapAndSpeed>, Option<GapAndSpeed>) = (None, None);
    for (a, size) in others {
        let (s, inside) = corridor.locate(Point::new(a.x_m, a.y_m), size);
        if !inside || s == 0.0 || s.abs() > corridor.length_m {
            continue;
        }
        let (nearest, gap) = if s > 0.0 {
            (&mut leader, corridor.bumper_gap(s, size))
        } else if same_way(corridor.heading_rad, a.heading_rad) {
            (&mut follower, corridor.bumper_gap(-s, size))
        } else {
            continue;
        };
        if nearest.is_none_or(|(g, _)| gap < g) {
            *nearest = Some((gap, corridor.speed_of(&a)));
        }
    }
    (leader, follower)
}

/// Deceleration beyond which a driver no longer stops for a predicted crossing.
pub(super) const COMMIT_DECEL_MPS2: f64 = 4.0;

/// The nearest `(gap, speed along the corridor)` implied by predictions.
///
/// Each neighbour that is ahead of the ego now is followed into the future: its
/// predicted position `τ` seconds ahead (still in the future, `elapsed_s` after the
/// frame the predictions were made on), if laterally inside the corridor, is a
/// leader whose gap is measured from where the ego itself will be then (at its
/// current speed). A neighbour predicted to cut in is followed before it arrives; a
/// phantom intrusion brakes the car for nothing; a missed one, late.
pub fn nearest_predicted(
    corridor: &Corridor,
    predictions: &[AgentPrediction],
    size_of: impl Fn(u32) -> Size,
    frame_step_s: f64,
    elapsed_s: f64,
    ego_speed_mps: f64,
) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for p in predictions {
        let size = size_of(p.agent);
        let mut previous = p.history[p.history.len() - 1];
        if corridor.locate(previous, size).0 <= 0.0 {
            continue;
        }
        for (k, &q) in p.predicted.iter().enumerate() {
            let ahead_s = (k + 1) as f64 * frame_step_s - elapsed_s;
            let speed = corridor.along(q.minus(previous), frame_step_s);
            previous = q;
            let (s, inside) = corridor.locate(q, size);
            if ahead_s <= 0.0 || !inside || s > corridor.length_m {
                continue;
            }
            let gap = corridor.bumper_gap(s - ego_speed_mps * ahead_s, size);
            // A crossing conflict the car can no longer stop for comfortably is
            // driven through rather than braked into: stopping in its path is worse.
            let crossing = speed < 0.5 * ego_speed_mps;
            let committed = corridor.bumper_gap(s, size)
                < ego_speed_mps * ego_speed_mps / (2.0 * COMMIT_DECEL_MPS2);
            if crossing && committed {
                continue;
            }
            if best.is_none_or(|(g, _)| gap < g) {
                best = Some((gap, speed));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::frame::LaneId;

    const CAR: Size = Size {
        length_m: 4.6,
        width_m: 1.8,
    };

    fn car(id: u32, x_m: f64, y_m: f64, speed_mps: f64) -> (AgentState, Size) {
        let a = AgentState {
            id,
            x_m,
            y_m,
            heading_rad: 0.0,
            speed_mps,
            lane: LaneId(0),
        };
        (a, CAR)
    }

    fn crossing(id: u32, x_m: f64, y_m: f64, speed_mps: f64) -> (AgentState, Size) {
        let (mut a, size) = car(id, x_m, y_m, speed_mps);
        a.heading_rad = std::f64::consts::FRAC_PI_2;
        (a, size)
    }

    #[test]
    fn the_follower_is_the_nearest_car_behind_on_the_ego_s_line() {
        let (ego, _) = car(0, 100.0, 0.0, 20.0);
        let corridor = Corridor::ahead(&ego, CAR, 80.0, 0.3);
        let others = [
            car(1, 130.0, 0.0, 18.0),    // ahead: the leader, not a follower
            car(2, 90.0, 3.5, 25.0),     // behind, in the next lane
            car(3, 80.0, 0.4, 24.0),     // behind, slightly off the centre line
            car(4, 60.0, 0.0, 30.0),     // behind it
            car(5, 10.0, 0.0, 40.0),     // beyond the corridor's length
            crossing(6, 92.0, 0.0, 9.0), // behind, but crossing the ego's line
        ];
        let (leader, follower) = leader_and_follower(&corridor, others.into_iter());
        let (gap, speed) = follower.unwrap();
        assert!((gap - (20.0 - CAR.length_m)).abs() < 1e-9, "{gap}");
        assert_eq!(speed, 24.0);
        let (lead_gap, lead_speed) = leader.unwrap();
        assert!(
            (lead_gap - (30.0 - CAR.length_m)).abs() < 1e-9,
            "{lead_gap}"
        );
        assert_eq!(lead_speed, 18.0);
        let aside = leader_and_follower(&corridor, [others[1], others[4]].into_iter());
        assert_eq!(aside, (None, None));
    }
}
