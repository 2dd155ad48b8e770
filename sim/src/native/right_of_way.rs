//! Right of way at intersections: first come, first served, with gap acceptance
//! at the level of conflict zones.
//!
//! A vehicle within its decision distance of the stop line asks for its connector.
//! Requests are served in the order they were first made; no request is served
//! while an earlier one that conflicts with it still waits (so no one starves), and
//! only when its exit lane has room. For every vehicle already holding a
//! conflicting connector, the request needs one of:
//! - the holder has cleared the shared zone (its rear is past it), or
//! - the gap is acceptable: the requester can clear the zone, with a margin, before
//!   the holder could possibly reach it (holder at full acceleration up to its
//!   desired speed), and the holder can still stop comfortably before it. The
//!   holder then *yields*: it stops before the zone until the requester is through.
//!
//! A vehicle that enters the box without the right of way (an ego not driven by
//! this logic) is seen: it takes a grant on entering, and every holder that can
//! still stop before a zone shared with it, braking hard one reaction time late,
//! yields to it, until it has cleared the zone, waits short of it, or has waited
//! in it for 5 s; it yields to the other holders while it can still stop before
//! their zone (which matters once the simulator's logic drives it: a human who
//! takes over in the box; one who can no longer stop clears the zone instead).
//!
//! A yield the right of way assigns always points from an earlier grant to a later
//! one, so those never form a cycle, and a vehicle only enters a zone after every
//! conflicting vehicle ahead of it in that zone has left it. The yields of a car
//! that entered unbidden point the other way; a cycle they close is undone when
//! that car, waiting, lets the yields to it lapse.

use scenarios::EGO_ID;

use super::vehicle::{Yield, YieldKind};
use super::world::World;
use crate::backend::JunctionAhead;
use crate::idm::{MAX_BRAKING_MPS2, earliest_time_s};
use crate::network::{LaneIndex, LaneKind};

/// Spacing of the points of the ego's path through an intersection.
const PATH_SPACING_M: f64 = 1.0;

/// Speed below which a car that entered the box unbidden counts as waiting (it
/// stands or creeps).
const WAITING_MPS: f64 = 1.0;

/// How long a driver yields to a car that entered the box unbidden and waits in
/// the shared zone: then it goes (waiting longer could wait for ever, if the car
/// waits for the one that yields). One waiting short of the zone is driven past
/// at once.
const PATIENCE_S: f64 = 5.0;

/// Extra time the requester must have cleared a zone before a holder could reach it.
const GAP_MARGIN_S: f64 = 1.5;

impl World {
    /// Position of vehicle `i` along connector `c` (negative before it).
    pub(crate) fn position_on(&self, i: usize, c: LaneIndex) -> f64 {
        let v = &self.vehicles[i];
        let lanes = &self.network.lanes;
        // Connectors start at an approach; without one, only the vehicle's own lane
        // lies before the connector.
        let approach = lanes[c].predecessor;
        let approach_m = approach.map_or(0.0, |a| lanes[a].length_m());
        if v.lane == c {
            v.s_m
        } else if lanes[c].successors.contains(&v.lane) {
            lanes[c].length_m() + v.s_m
        } else if Some(v.lane) == approach {
            v.s_m - approach_m
        } else {
            v.s_m - lanes[v.lane].length_m() - approach_m
        }
    }

    /// Position of the front of vehicle `i` along connector `c` (negative before it).
    fn front_on(&self, i: usize, c: LaneIndex) -> f64 {
        self.position_on(i, c) + self.vehicles[i].length_m / 2.0
    }

    /// Whether vehicle `j` on connector `cj` is past its zone with `ci`.
    pub(crate) fn has_cleared(&self, j: usize, cj: LaneIndex, ci: LaneIndex) -> bool {
        let Some(zone) = self.network.conflicts[cj].iter().find(|z| z.other == ci) else {
            return true;
        };
        self.position_on(j, cj) - self.vehicles[j].length_m / 2.0 > zone.exit_m
    }

    fn zone(&self, a: LaneIndex, b: LaneIndex) -> Option<(f64, f64)> {
        self.network.conflicts[a]
            .iter()
            .find(|z| z.other == b)
            .map(|z| (z.enter_m, z.exit_m))
    }

    /// Whether requester `i` (for `ci`) may go before holder `j` (on `cj`), which has
    /// not reached the shared zone yet.
    fn gap_acceptable(&self, i: usize, ci: LaneIndex, j: usize, cj: LaneIndex) -> bool {
        let (Some((_, exit_i)), Some((enter_j, _))) = (self.zone(ci, cj), self.zone(cj, ci)) else {
            return true;
        };
        let (vi, vj) = (&self.vehicles[i], &self.vehicles[j]);
        let p = &vj.driver;
        let front_j = self.front_on(j, cj);
        let stop_j = vj.speed_mps * vj.speed_mps / (2.0 * p.comfort_decel_mps2) + 2.0;
        if enter_j - front_j < stop_j {
            return false;
        }
        let arrive_j = earliest_time_s(
            enter_j - front_j,
            vj.speed_mps,
            p.max_accel_mps2,
            vj.desired_mps,
        );
        let limit_i = self.network.lanes[ci].speed_limit_mps.min(vi.desired_mps);
        let rear_i = self.position_on(i, ci) - vi.length_m / 2.0;
        let accel_i = vi.driver.max_accel_mps2;
        let clear_i = earliest_time_s(exit_i - rear_i, vi.speed_mps, accel_i, limit_i);
        clear_i + GAP_MARGIN_S < arrive_j
    }

    /// Releases grants of vehicles that are through, drops yields that are done,
    /// records new requests and grants those that may go.
    pub(crate) fn right_of_way(&mut self) {
        let t = self.time_s();
        for v in &mut self.vehicles {
            if let Some(c) = v.grant {
                let on_exit = self.network.lanes[c].successors.contains(&v.lane);
                if on_exit && v.s_m - v.length_m / 2.0 > 0.0 {
                    v.grant = None;
                    v.request_s = None;
                    v.yield_to.clear();
                }
            }
        }
        for k in 0..self.vehicles.len() {
            if self.vehicles[k].yield_to.is_empty() {
                continue;
            }
            let Some(mine) = self.vehicles[k].grant else {
                continue;
            };
            let keep: Vec<Yield> = self.vehicles[k]
                .yield_to
                .iter()
                .filter_map(|&y| {
                    let o = self.index_of(y.other)?;
                    if self.has_cleared(o, y.other_connector, mine) {
                        return None;
                    }
                    if y.kind != YieldKind::ToUnbidden {
                        return Some(y);
                    }
                    let waiting_since = (self.vehicles[o].speed_mps < WAITING_MPS)
                        .then(|| y.waiting_since.unwrap_or(t));
                    let out_of_the_way =
                        waiting_since.is_some() && self.short_of(o, y.other_connector, mine);
                    let patient = waiting_since.is_none_or(|w| t - w < PATIENCE_S);
                    (patient && !out_of_the_way).then_some(Yield { waiting_since, ..y })
                })
                .collect();
            self.vehicles[k].yield_to = keep;
        }
        self.yield_to_unbidden();
        // Requests: the front-most vehicle without a grant on each approach (or on
        // the lane feeding it), within its decision distance.
        let mut requests: Vec<(f64, u32, usize, LaneIndex)> = Vec::new();
        for (a, lane) in self.network.lanes.iter().enumerate() {
            if !matches!(lane.kind, LaneKind::Approach { .. }) {
                continue;
            }
            let mut lists = vec![a];
            lists.extend(lane.predecessor);
            let waiting = lists.iter().find_map(|&l| {
                self.order[l]
                    .iter()
                    .rev()
                    .copied()
                    .find(|&i| self.vehicles[i].grant.is_none())
            });
            let Some(i) = waiting else { continue };
            let Some(d) = self.to_stop_line(i) else {
                continue;
            };
            if d >= self.decision_distance_m(i) {
                continue;
            }
            let v = &self.vehicles[i];
            // Approaches have connectors; a lane without one has nowhere to request.
            let Some(connector) = self.network.next_lane(a, v.turn) else {
                continue;
            };
            requests.push((v.request_s.unwrap_or(t), v.id, i, connector));
        }
        requests.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut holders: Vec<(usize, LaneIndex)> = self
            .vehicles
            .iter()
            .enumerate()
            .filter_map(|(j, v)| v.grant.map(|c| (j, c)))
            .collect();
        let mut waiting: Vec<LaneIndex> = Vec::new();
        for &(_, id, i, c) in &requests {
            let mut yielders = Vec::new();
            let mut blocked = waiting
                .iter()
                .any(|&w| self.network.conflicts[c].iter().any(|z| z.other == w))
                || !self.exit_has_room(i, c);
            for &(j, cj) in &holders {
                if blocked {
                    break;
                }
                if self.zone(c, cj).is_none() || self.has_cleared(j, cj, c) {
                    continue;
                }
                if self.gap_acceptable(i, c, j, cj) {
                    yielders.push((j, cj));
                } else {
                    blocked = true;
                }
            }
            if blocked {
                waiting.push(c);
                self.vehicles[i].request_s.get_or_insert(t);
                continue;
            }
            for (j, cj) in yielders {
                // Conflict zones come in pairs; a holder without one has nothing to yield.
                let Some((enter_m, _)) = self.zone(cj, c) else {
                    continue;
                };
                self.vehicles[j].yield_to.push(Yield {
                    other: id,
                    other_connector: c,
                    enter_m,
                    from_s: t,
                    kind: YieldKind::Assigned,
                    waiting_since: None,
                });
            }
            self.vehicles[i].grant = Some(c);
            holders.push((i, c));
        }
    }

    /// Whether the front of vehicle `o` on connector `co` is short of its zone with
    /// `c`.
    fn short_of(&self, o: usize, co: LaneIndex, c: LaneIndex) -> bool {
        self.zone(co, c)
            .is_some_and(|(enter_m, _)| self.front_on(o, co) < enter_m)
    }

    /// Drivers see a car that has entered the box without the right of way: every
    /// holder of a conflicting connector who can still stop before the shared
    /// zone, braking hard after a reaction time, yields to it then, as it would to a
    /// later grant (so yields still point from earlier grants to later ones). One
    /// closer, or in the zone, goes on, and the car that entered yields to it.
    fn yield_to_unbidden(&mut self) {
        let t = self.time_s();
        for k in 0..self.vehicles.len() {
            if !self.vehicles[k].entered_unbidden {
                continue;
            }
            self.vehicles[k].entered_unbidden = false;
            let (id, Some(c)) = (self.vehicles[k].id, self.vehicles[k].grant) else {
                continue;
            };
            for j in 0..self.vehicles.len() {
                let Some(cj) = self.vehicles[j].grant else {
                    continue;
                };
                if j == k || self.has_cleared(j, cj, c) {
                    continue;
                }
                let Some((enter_m, _)) = self.zone(cj, c) else {
                    continue;
                };
                let vj = &self.vehicles[j];
                let front_j = self.front_on(j, cj);
                let reaction_s = vj.reaction_s(self.ego_command);
                let stop_m = vj.speed_mps * reaction_s
                    + vj.speed_mps * vj.speed_mps / (2.0 * MAX_BRAKING_MPS2);
                if enter_m - front_j >= stop_m {
                    let from_s = t + reaction_s;
                    self.vehicles[j].yield_to.push(Yield {
                        other: id,
                        other_connector: c,
                        enter_m,
                        from_s,
                        kind: YieldKind::ToUnbidden,
                        waiting_since: None,
                    });
                } else if let Some((mine_m, _)) = self.zone(c, cj) {
                    // In the zone or too close to stop for it, it goes on; the
                    // newcomer waits for it (once driven by this logic: a
                    // human who takes over).
                    let other = self.vehicles[j].id;
                    self.vehicles[k].yield_to.push(Yield {
                        other,
                        other_connector: cj,
                        enter_m: mine_m,
                        from_s: t,
                        kind: YieldKind::OfUnbidden,
                        waiting_since: None,
                    });
                }
            }
        }
    }

    /// Whether the exit lane of connector `c` has room for vehicle `i` to leave the box.
    fn exit_has_room(&self, i: usize, c: LaneIndex) -> bool {
        let exit = self.network.lanes[c].successors[0];
        let need = self.vehicles[i].length_m + self.vehicles[i].driver.min_gap_m;
        self.order[exit].first().is_none_or(|&j| {
            let u = &self.vehicles[j];
            u.s_m - u.length_m / 2.0 > need
        })
    }

    /// The ego's way through the intersection ahead: from the road or approach
    /// lane before its stop line until it has left its connector.
    pub(crate) fn ego_junction(&self) -> Option<JunctionAhead> {
        let i = self.index_of(EGO_ID)?;
        let v = &self.vehicles[i];
        let lanes = &self.network.lanes;
        let (connector, to_stop_line_m) = match lanes[v.lane].kind {
            LaneKind::Connector { .. } => (v.lane, -(v.s_m + v.length_m / 2.0)),
            _ => {
                let to_stop = self.to_stop_line(i)?;
                let approach = match lanes[v.lane].kind {
                    LaneKind::Approach { .. } => v.lane,
                    _ => lanes[v.lane].successors[0],
                };
                (self.network.next_lane(approach, v.turn)?, to_stop)
            }
        };
        let lane = &lanes[connector];
        let length = lane.length_m();
        let n = (length / PATH_SPACING_M).ceil().max(1.0) as usize;
        let path = (0..=n)
            .map(|k| lane.path.pose_at(length * k as f64 / n as f64).position)
            .collect();
        Some(JunctionAhead {
            to_stop_line_m,
            path,
            speed_limit_mps: lane.speed_limit_mps,
        })
    }

    /// The stop the yields of vehicle `i` impose: the gap to the nearest zone it
    /// must keep clear of, if any (of the yields its driver acts on already; of a
    /// car that entered unbidden, those it can still stop for).
    pub(crate) fn yield_gap_m(&self, i: usize) -> Option<f64> {
        let v = &self.vehicles[i];
        let mine = v.grant?;
        let front = self.front_on(i, mine);
        let t = self.time_s();
        let braking_m = v.speed_mps * v.speed_mps / (2.0 * MAX_BRAKING_MPS2);
        v.yield_to
            .iter()
            .filter(|y| y.from_s <= t)
            .map(|y| (y.kind, y.enter_m - front))
            .filter(|&(kind, gap)| kind != YieldKind::OfUnbidden || gap >= braking_m)
            .map(|(_, gap)| gap)
            .min_by(f64::total_cmp)
    }
}
