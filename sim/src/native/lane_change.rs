//! Discretionary lane changes (MOBIL) between neighbouring road lanes, and the
//! forced late lane change of a deviation.

use rand::Rng;
use rand_distr::StandardNormal;
use scenarios::{EGO_ID, Side, Turn};

use super::vehicle::Ramp;
use super::world::World;
use crate::idm::{Leader, MobilInputs, idm_accel_with, mobil_accepts};
use crate::network::{LaneIndex, LaneKind};

/// Keep-right rule: changing left needs this much more advantage, right this much less.
const KEEP_RIGHT_BIAS_MPS2: f64 = 0.1;

/// Drivers wait this long after a lane change before considering another.
const CALM_AFTER_CHANGE_S: f64 = 4.0;

/// How often each driver reconsiders its lane.
pub(crate) const MOBIL_INTERVAL_S: f64 = 0.5;

/// Extra room, beyond the jam distance, required behind and ahead in the new lane.
const CHANGE_MARGIN_M: f64 = 2.0;

/// No discretionary lane changes below this speed.
const MIN_CHANGE_SPEED_MPS: f64 = 3.0;

/// Gaps in the new lane must also cover this many seconds of closing speed.
const CLOSING_TIME_S: f64 = 2.0;

fn gap_between(back_s: f64, back_len: f64, front_s: f64, front_len: f64) -> f64 {
    front_s - back_s - (front_len + back_len) / 2.0
}

struct Candidate {
    target: LaneIndex,
    slot: usize,
    incentive: f64,
    own_after: f64,
}

impl World {
    /// Where vehicle `i` stands in the ordered list of `lane` (`None` if it is not
    /// in it, which the lane bookkeeping rules out).
    fn slot_of(&self, lane: LaneIndex, i: usize) -> Option<usize> {
        let list = &self.order[lane];
        let s = self.vehicles[i].s_m;
        let start = self.behind_count(list, s);
        list[start..]
            .iter()
            .position(|&j| j == i)
            .map(|offset| start + offset)
    }

    /// Notes where each vehicle of `lane`'s list stands in it, for
    /// [`slot`](Self::slot).
    fn note_slots(&mut self, lane: LaneIndex) {
        for (k, &j) in self.order[lane].iter().enumerate() {
            self.slots[j] = k;
        }
    }

    /// What [`slot_of`](Self::slot_of) finds for vehicle `i` in its own lane,
    /// from the positions [`note_slots`](Self::note_slots) noted.
    fn slot(&self, i: usize) -> Option<usize> {
        let lane = self.vehicles[i].lane;
        let slot = self
            .slots
            .get(i)
            .filter(|&&k| self.order[lane].get(k) == Some(&i))
            .copied();
        debug_assert_eq!(slot, self.slot_of(lane, i), "noted slots out of date");
        slot
    }

    fn idm_of(&self, i: usize, leader: Option<Leader>) -> f64 {
        let v = &self.vehicles[i];
        let desired = v
            .desired_mps
            .min(self.network.lanes[v.lane].speed_limit_mps);
        idm_accel_with(&v.driver, v.braking_scale, v.speed_mps, desired, leader)
    }

    /// `lead` as the leader of `follower` in the same lane (across the wrap of a
    /// periodic road when `lead` is behind).
    fn leader_of_at(&self, follower: usize, lead: usize) -> Leader {
        let (f, l) = (&self.vehicles[follower], &self.vehicles[lead]);
        let mut gap_m = gap_between(f.s_m, f.length_m, l.s_m, l.length_m);
        if self.network.periodic && l.s_m < f.s_m {
            gap_m += self.network.lanes[l.lane].length_m();
        }
        self.seen(lead, follower, gap_m)
    }

    /// The vehicle behind position `p` of `lane`'s list (wrapping on a periodic road).
    fn behind(&self, lane: LaneIndex, p: usize, skip: usize) -> Option<usize> {
        let list = &self.order[lane];
        let j = match p.checked_sub(1) {
            Some(q) => list[q],
            None if self.network.periodic => *list.last()?,
            None => return None,
        };
        (j != skip).then_some(j)
    }

    /// Evaluates one side for vehicle `i` at `slot` of its lane.
    fn consider(&self, i: usize, slot: usize, target: LaneIndex, bias: f64) -> Option<Candidate> {
        let v = &self.vehicles[i];
        let list = &self.order[v.lane];
        let tl = &self.order[target];
        let p = self.behind_count(tl, v.s_m);
        let new_leader_idx = tl.get(p).copied();
        let new_follower = self.behind(target, p, i);
        let own = &v.driver;
        let min_gap = own.min_gap_m + CHANGE_MARGIN_M;
        if let Some(l) = new_leader_idx {
            let closing = (v.speed_mps - self.vehicles[l].speed_mps).max(0.0);
            if self.leader_of_at(i, l).gap_m < min_gap + CLOSING_TIME_S * closing {
                return None;
            }
        }
        if let Some(f) = new_follower {
            let closing = (self.vehicles[f].speed_mps - v.speed_mps).max(0.0);
            if self.leader_of_at(f, i).gap_m < min_gap + CLOSING_TIME_S * closing {
                return None;
            }
        }
        let window = v.length_m + own.min_gap_m + CHANGE_MARGIN_M + 3.0;
        if self.ghosts[target]
            .iter()
            .any(|&g| (self.vehicles[g].s_m - v.s_m).abs() < window)
        {
            return None;
        }
        if let Some(o) = self.behind(v.lane, slot, i) {
            let behind = self.leader_of_at(o, i).gap_m;
            let closing = (self.vehicles[o].speed_mps - v.speed_mps).max(0.0);
            if behind < min_gap + CLOSING_TIME_S * closing {
                return None;
            }
        }
        let new_leader = match new_leader_idx {
            Some(l) => Some(self.leader_of_at(i, l)),
            None => self.leader_beyond(target, v.s_m, v.length_m, i),
        };
        let own_now = self.idm_of(i, self.leader_at(v.lane, slot));
        let own_after = self.idm_of(i, new_leader);
        let (nf_now, nf_after) = match new_follower {
            Some(f) => {
                let now = match new_leader_idx {
                    Some(l) => Some(self.leader_of_at(f, l)),
                    None => self.leader_beyond(
                        target,
                        self.vehicles[f].s_m,
                        self.vehicles[f].length_m,
                        f,
                    ),
                };
                (
                    self.idm_of(f, now),
                    self.idm_of(f, Some(self.leader_of_at(f, i))),
                )
            }
            None => (0.0, 0.0),
        };
        let (of_now, of_after) = match self.behind(v.lane, slot, i) {
            Some(o) => {
                let after = match list.get(slot + 1) {
                    Some(&l) => Some(self.leader_of_at(o, l)),
                    None => self.leader_beyond(
                        v.lane,
                        self.vehicles[o].s_m,
                        self.vehicles[o].length_m,
                        o,
                    ),
                };
                (
                    self.idm_of(o, Some(self.leader_of_at(o, i))),
                    self.idm_of(o, after),
                )
            }
            None => (0.0, 0.0),
        };
        let m = MobilInputs {
            own_now_mps2: own_now,
            own_after_mps2: own_after,
            new_follower_now_mps2: nf_now,
            new_follower_after_mps2: nf_after,
            old_follower_now_mps2: of_now,
            old_follower_after_mps2: of_after,
        };
        let d = &self.vehicles[i].driver;
        if own_after < -d.safe_decel_mps2 || !mobil_accepts(d, &m, bias) {
            return None;
        }
        let incentive =
            own_after - own_now + d.politeness * (nf_after - nf_now + of_after - of_now);
        Some(Candidate {
            target,
            slot: p,
            incentive,
            own_after,
        })
    }

    /// Moves vehicle `i` to `target` (its list position there is `slot`), with the
    /// lateral motion taking `duration_s`.
    pub(crate) fn change_lane(
        &mut self,
        i: usize,
        target: LaneIndex,
        slot: usize,
        duration_s: f64,
    ) {
        let t = self.time_s();
        let from = self.vehicles[i].lane;
        if let Some(k) = self.slot_of(from, i) {
            self.order[from].remove(k);
        }
        self.order[target].insert(slot, i);
        let width = self.network.lanes[from]
            .path
            .pose_at(0.0)
            .position
            .minus(self.network.lanes[target].path.pose_at(0.0).position)
            .norm();
        let toward_left = self.network.lanes[from].left == Some(target);
        let v = &mut self.vehicles[i];
        let (current, _) = v.lane_change.map_or((0.0, 0.0), |r| r.at(t));
        let from_m = current + if toward_left { -width } else { width };
        v.lane = target;
        v.change_from = Some(from);
        v.lane_change = Some(Ramp {
            start_s: t,
            duration_s,
            from_m,
            to_m: 0.0,
        });
        self.ghosts[from].push(i);
        v.calm_until_s = t + duration_s + CALM_AFTER_CHANGE_S;
        self.stats.lane_changes += 1;
    }

    /// One MOBIL pass: each driver due to reconsider its lane may change it.
    pub(crate) fn lane_changes(&mut self) {
        let t = self.time_s();
        let every = (MOBIL_INTERVAL_S / self.step_s).round().max(1.0) as u64;
        // Where each vehicle stands in its lane, noted once for the pass (and
        // again for the two lanes a change alters) instead of searched for.
        self.slots.clear();
        self.slots.resize(self.vehicles.len(), usize::MAX);
        for lane in 0..self.order.len() {
            self.note_slots(lane);
        }
        for i in 0..self.vehicles.len() {
            let v = &self.vehicles[i];
            let due = (self.step + u64::from(v.id)).is_multiple_of(every);
            let lane = &self.network.lanes[v.lane];
            let eligible = due
                && v.mobil
                && v.speed_mps >= MIN_CHANGE_SPEED_MPS
                && !v.scripted
                && v.id != EGO_ID
                && t >= v.calm_until_s
                && v.lane_change.is_none_or(|r| r.done(t))
                && (v.turn == Turn::Straight || !self.junction)
                && lane.kind == LaneKind::Road;
            if !eligible {
                continue;
            }
            let Some(slot) = self.slot(i) else {
                continue;
            };
            let left = lane
                .left
                .and_then(|l| self.consider(i, slot, l, KEEP_RIGHT_BIAS_MPS2));
            let right = lane
                .right
                .and_then(|r| self.consider(i, slot, r, -KEEP_RIGHT_BIAS_MPS2));
            let best = match (left, right) {
                (Some(a), Some(b)) => Some(if b.incentive >= a.incentive { b } else { a }),
                (a, b) => a.or(b),
            };
            if let Some(o) = best {
                let duration = self.draw_lane_change_s();
                let from = self.vehicles[i].lane;
                self.change_lane(i, o.target, o.slot, duration);
                self.note_slots(from);
                self.note_slots(o.target);
                self.vehicles[i].accel_mps2 = self.vehicles[i].accel_mps2.min(o.own_after);
            }
        }
    }

    /// The duration of a new discretionary lane change, drawn per manoeuvre.
    fn draw_lane_change_s(&mut self) -> f64 {
        let spread = self.traffic.drivers.lane_change_s;
        if spread.is_fixed() {
            return spread.central();
        }
        let (u, z): (f64, f64) = (self.rng.random(), self.rng.sample(StandardNormal));
        spread.value(u, z)
    }

    /// The neighbour lane of vehicle `i` on `side`, if lane changes are possible there.
    pub(crate) fn neighbour(&self, i: usize, side: Side) -> Option<LaneIndex> {
        let lane = &self.network.lanes[self.vehicles[i].lane];
        match side {
            Side::Left => lane.left,
            Side::Right => lane.right,
        }
    }

    /// The list position vehicle `i` would take in `lane`.
    pub(crate) fn slot_in(&self, lane: LaneIndex, i: usize) -> usize {
        let s = self.vehicles[i].s_m;
        self.behind_count(&self.order[lane], s)
    }
}
