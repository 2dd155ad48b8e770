//! The automated driver's right of way at an intersection, judged from where it
//! *predicts* the other road users will be.
//!
//! Within its decision distance of the stop line, the ego works out when it would
//! pass each point of its way through the box if it went now (accelerating to the
//! box's speed limit). It goes only if no other road user is expected on that way
//! from [`GAP_MARGIN_S`] before the ego reaches the spot until [`GAP_MARGIN_S`] after
//! it has left it (the native drivers' own margin; a cautious ego keeps more);
//! otherwise it stops at the line and asks again on the next step. Road users
//! moving along the ego's way (a car ahead on the same route) are left to car
//! following. Once it could no longer stop comfortably, it is committed and drives
//! through.
//!
//! Where the others will be comes from the monitored predictor for the agents it
//! predicts, and from constant velocity on true states for the others. A predictor
//! that misses a turn into the ego's way lets the ego go into a conflict; one that
//! sends a car into it by mistake makes the ego wait for nothing.

use predict::Point;
use sim::JunctionAhead;
use sim::frame::Size;
use sim::idm::earliest_time_s;

use super::driver::{COMMIT_DECEL_MPS2, Idm};

/// Time the ego keeps between itself and another road user on the same spot.
pub const GAP_MARGIN_S: f64 = 1.5;

/// Where the ego stops without the right of way: this far before the line.
const STOP_MARGIN_M: f64 = 1.0;

/// Lateral margin added to both half widths when testing whether a road user is
/// on the ego's way.
const WAY_MARGIN_M: f64 = 0.5;

/// Time step at which expected positions are tested (finer than monitor frames,
/// so that fast crossing traffic is not stepped over).
const SAMPLE_S: f64 = 0.1;

/// A road user moving this closely along the ego's way (cosine of the angle)
/// follows or leads it: car following handles it.
const ALONG_COS: f64 = 0.7;

/// Below this speed a road user has no direction of travel.
const STANDING_MPS: f64 = 0.5;

/// Where another road user is expected: `(seconds from now, position)` in time
/// order, the first at 0 (now).
#[derive(Debug, Clone)]
pub struct Expected {
    /// Its body.
    pub size: Size,
    /// Its expected positions.
    pub positions: Vec<(f64, Point)>,
}

/// The ego as the crossing logic needs it.
#[derive(Debug, Clone, Copy)]
pub struct Ego {
    /// Its speed.
    pub speed_mps: f64,
    /// Its desired speed.
    pub desired_mps: f64,
    /// Its body.
    pub size: Size,
    /// The time it keeps between itself and another road user on the same spot
    /// ([`GAP_MARGIN_S`], more when cautious).
    pub gap_margin_s: f64,
}

/// The acceleration that stops the ego at the stop line of `junction`, when it
/// must wait for the road users `others()` expects; `None` when it may go (or is
/// committed, or not yet deciding, in which case `others` is not called).
pub fn hold_at_stop_line(
    junction: &JunctionAhead,
    ego: Ego,
    idm: &Idm,
    others: impl FnOnce() -> Vec<Expected>,
) -> Option<f64> {
    let d = junction.to_stop_line_m;
    let v = ego.speed_mps;
    let deciding = v * v / (2.0 * idm.decel_mps2) + v + 5.0;
    let committed = d < v * v / (2.0 * COMMIT_DECEL_MPS2);
    if d < 0.0 || d > deciding || committed {
        return None;
    }
    let way = Way::new(&junction.path);
    let v_max = junction.speed_limit_mps.min(ego.desired_mps);
    // When the ego's front reaches, and its rear leaves, arc `u` of its way.
    let front_at = |u: f64| earliest_time_s(d + u, v, idm.accel_mps2, v_max);
    let rear_at = |u: f64| earliest_time_s(d + u + ego.size.length_m, v, idm.accel_mps2, v_max);
    let margin_s = ego.gap_margin_s;
    let until_s = rear_at(way.length_m) + margin_s;
    let conflict = others().iter().any(|o| {
        samples(&o.positions, until_s).any(|(t, p, velocity)| {
            let Some((u, tangent)) = way.locate(p, (ego.size.width_m + o.size.width_m) / 2.0)
            else {
                return false;
            };
            let speed = velocity.norm();
            let along = velocity.x_m * tangent.x_m + velocity.y_m * tangent.y_m;
            if speed > STANDING_MPS && along > ALONG_COS * speed {
                return false;
            }
            let half = o.size.length_m / 2.0;
            let enter = front_at(u - half) - margin_s;
            let leave = rear_at(u + half) + margin_s;
            (enter..=leave).contains(&t)
        })
    });
    conflict.then(|| {
        let gap = d - STOP_MARGIN_M + idm.min_gap_m;
        idm.accel(v, ego.desired_mps, Some((gap, 0.0)))
    })
}

/// Expected positions every [`SAMPLE_S`] up to `until_s`, with their velocity:
/// linear between the given ones, then on at the last velocity.
fn samples(positions: &[(f64, Point)], until_s: f64) -> impl Iterator<Item = (f64, Point, Point)> {
    let n = (until_s / SAMPLE_S).ceil().max(0.0) as usize;
    (0..=n).filter_map(move |k| {
        let t = k as f64 * SAMPLE_S;
        at(positions, t).map(|(p, vel)| (t, p, vel))
    })
}

/// Position and velocity at `t` along `positions` (extrapolated past the last).
fn at(positions: &[(f64, Point)], t: f64) -> Option<(Point, Point)> {
    let (&(t0, p0), rest) = positions.split_first()?;
    if rest.is_empty() {
        return (t >= t0).then_some((p0, Point::new(0.0, 0.0)));
    }
    let k = positions
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(positions.len() - 2);
    let ((ta, a), (tb, b)) = (positions[k], positions[k + 1]);
    let dt = (tb - ta).max(f64::EPSILON);
    let velocity = b.minus(a).scaled(1.0 / dt);
    Some((a.plus(velocity.scaled(t - ta)), velocity))
}

/// The ego's way through the box as a polyline with arc lengths.
struct Way<'a> {
    points: &'a [sim::geometry::Vec2],
    arc: Vec<f64>,
    length_m: f64,
}

impl<'a> Way<'a> {
    fn new(points: &'a [sim::geometry::Vec2]) -> Self {
        let mut arc = Vec::with_capacity(points.len());
        let mut s = 0.0;
        for (k, p) in points.iter().enumerate() {
            if k > 0 {
                let q = points[k - 1];
                s += (p.x - q.x).hypot(p.y - q.y);
            }
            arc.push(s);
        }
        Self {
            points,
            arc,
            length_m: s,
        }
    }

    /// Arc length and unit tangent of the nearest point of the way to `p`, when `p`
    /// is within `reach_m` (plus the margin) of it.
    fn locate(&self, p: Point, reach_m: f64) -> Option<(f64, Point)> {
        let mut best: Option<(f64, f64, Point)> = None;
        for k in 1..self.points.len() {
            let (a, b) = (self.points[k - 1], self.points[k]);
            let (dx, dy) = (b.x - a.x, b.y - a.y);
            let len = dx.hypot(dy);
            if len <= 0.0 {
                continue;
            }
            let along = (((p.x_m - a.x) * dx + (p.y_m - a.y) * dy) / len).clamp(0.0, len);
            let (cx, cy) = (a.x + dx * along / len, a.y + dy * along / len);
            let dist = (p.x_m - cx).hypot(p.y_m - cy);
            if best.is_none_or(|(d, _, _)| dist < d) {
                best = Some((
                    dist,
                    self.arc[k - 1] + along,
                    Point::new(dx / len, dy / len),
                ));
            }
        }
        best.and_then(|(dist, u, tangent)| (dist <= reach_m + WAY_MARGIN_M).then_some((u, tangent)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::geometry::Vec2;

    const CAR: Size = Size {
        length_m: 4.5,
        width_m: 1.8,
    };

    /// A straight way along +x from the stop line at x = 0, 20 m long, with the
    /// ego 10 m before the line at 5 m/s.
    fn junction() -> JunctionAhead {
        JunctionAhead {
            to_stop_line_m: 10.0,
            path: (0..=20).map(|k| Vec2::new(f64::from(k), 0.0)).collect(),
            speed_limit_mps: 10.0,
        }
    }

    fn ego() -> Ego {
        Ego {
            speed_mps: 5.0,
            desired_mps: 12.0,
            size: CAR,
            gap_margin_s: GAP_MARGIN_S,
        }
    }

    /// A road user crossing the way at x = 10 along +y at `speed`, `start_m` before
    /// the way, as `positions` every 0.5 s for 3 s.
    fn crossing(start_m: f64, speed: f64) -> Expected {
        Expected {
            size: CAR,
            positions: (0..=6)
                .map(|k| {
                    let t = f64::from(k) * 0.5;
                    (t, Point::new(10.0, -start_m + speed * t))
                })
                .collect(),
        }
    }

    fn idm() -> Idm {
        super::super::LoopConfig::default().automated
    }

    #[test]
    fn the_ego_waits_for_crossing_traffic_expected_on_its_way_and_goes_without() {
        assert!(hold_at_stop_line(&junction(), ego(), &idm(), Vec::new).is_none());
        let stop = hold_at_stop_line(&junction(), ego(), &idm(), || vec![crossing(20.0, 10.0)]);
        assert!(stop.is_some_and(|a| a < 0.0), "{stop:?}");
        // Far away and slow: through long before it arrives.
        assert!(
            hold_at_stop_line(&junction(), ego(), &idm(), || vec![crossing(200.0, 5.0)]).is_none()
        );
    }

    #[test]
    fn a_wider_margin_waits_for_gaps_the_usual_one_takes_and_never_the_other_way() {
        let cautious = Ego {
            gap_margin_s: 2.0 * GAP_MARGIN_S,
            ..ego()
        };
        let (mut only_cautious, mut only_usual) = (0, 0);
        for start in (10..=120).map(f64::from) {
            let holds = |e: Ego| {
                hold_at_stop_line(&junction(), e, &idm(), || vec![crossing(start, 10.0)]).is_some()
            };
            match (holds(ego()), holds(cautious)) {
                (false, true) => only_cautious += 1,
                (true, false) => only_usual += 1,
                _ => {}
            }
        }
        assert!(
            only_cautious > 0,
            "the wider margin never made a difference"
        );
        assert_eq!(only_usual, 0);
    }

    #[test]
    fn traffic_along_the_way_is_left_to_car_following() {
        let ahead = Expected {
            size: CAR,
            positions: vec![(0.0, Point::new(5.0, 0.0)), (1.0, Point::new(12.0, 0.0))],
        };
        assert!(hold_at_stop_line(&junction(), ego(), &idm(), || vec![ahead]).is_none());
    }

    #[test]
    fn a_car_standing_on_the_way_makes_the_ego_wait() {
        let standing = Expected {
            size: CAR,
            positions: vec![(0.0, Point::new(8.0, 0.5))],
        };
        assert!(hold_at_stop_line(&junction(), ego(), &idm(), || vec![standing]).is_some());
    }

    #[test]
    fn the_ego_decides_only_near_the_line_and_not_once_committed() {
        let far = JunctionAhead {
            to_stop_line_m: 60.0,
            ..junction()
        };
        assert!(hold_at_stop_line(&far, ego(), &idm(), || vec![crossing(20.0, 10.0)]).is_none());
        let fast = Ego {
            speed_mps: 12.0,
            ..ego()
        };
        let close = JunctionAhead {
            to_stop_line_m: 5.0,
            ..junction()
        };
        assert!(hold_at_stop_line(&close, fast, &idm(), || vec![crossing(20.0, 10.0)]).is_none());
        let inside = JunctionAhead {
            to_stop_line_m: -2.0,
            ..junction()
        };
        assert!(hold_at_stop_line(&inside, ego(), &idm(), || vec![crossing(20.0, 10.0)]).is_none());
    }

    #[test]
    fn positions_are_interpolated_and_extrapolated_at_the_last_velocity() {
        let track = [(0.0, Point::new(0.0, 0.0)), (1.0, Point::new(10.0, 0.0))];
        let (p, v) = at(&track, 0.5).unwrap();
        assert!((p.x_m - 5.0).abs() < 1e-12 && (v.x_m - 10.0).abs() < 1e-12);
        let (p, _) = at(&track, 3.0).unwrap();
        assert!((p.x_m - 30.0).abs() < 1e-12);
    }
}
