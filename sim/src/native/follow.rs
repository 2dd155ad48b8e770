//! Longitudinal driving: who is ahead of whom (per-lane sorted lists, so the search
//! is linear in the number of vehicles), and each vehicle's acceleration.

use rand::Rng;
use rand_distr::StandardNormal;
use scenarios::{DriverParams, EGO_ID, ReactionLag};

use super::vehicle::history_len;
use super::world::World;
use crate::backend::EgoCommand;
use crate::idm::{Leader, MAX_BRAKING_MPS2, idm_accel_with};
use crate::network::{LaneIndex, LaneKind};

/// How far ahead, across lane ends, a driver looks for a leader.
pub(crate) const LOOKAHEAD_M: f64 = 250.0;

/// Vehicles on other connectors of the same approach count as leaders until their
/// rear is this far along (the paths have not separated yet).
const DIVERGE_M: f64 = 8.0;

/// A vehicle changing lanes keeps blocking its old lane while its offset from the
/// new lane's centre is larger than this.
pub(crate) const GHOST_OFFSET_M: f64 = 0.5;

/// Lists up to this long are searched by [`World::behind_count`] with a count.
const LINEAR_SEARCH_MAX: usize = 48;

/// Below this speed a driver ignores the random acceleration.
const NOISE_MIN_SPEED_MPS: f64 = 2.0;

/// Where drivers stop before the stop line.
pub(crate) const STOP_MARGIN_M: f64 = 1.0;

impl World {
    /// The per-lane lists after a step, the same as
    /// [`rebuild_order`](Self::rebuild_order) gives, from the lists of the step
    /// before (see [`Reorder`](super::reorder::Reorder)); rebuilt from scratch
    /// when those do not hold every vehicle once.
    pub(crate) fn reorder(&mut self) {
        if self.reorder.update(&mut self.order, &self.vehicles) {
            self.rebuild_ghosts();
        } else {
            self.reorder.rebuilt += 1;
            self.rebuild_order();
        }
    }

    /// Rebuilds the per-lane lists, sorted by arc length (ties by id).
    pub(crate) fn rebuild_order(&mut self) {
        for list in &mut self.order {
            list.clear();
        }
        for (i, v) in self.vehicles.iter().enumerate() {
            self.order[v.lane].push(i);
        }
        let vehicles = &self.vehicles;
        for list in &mut self.order {
            list.sort_by(|&a, &b| vehicles[a].s_m.total_cmp(&vehicles[b].s_m).then(a.cmp(&b)));
        }
        self.rebuild_ghosts();
    }

    /// Rebuilds the ghost lists: a vehicle changing lanes still blocks the lane it
    /// left while its lateral offset exceeds [`GHOST_OFFSET_M`].
    pub(crate) fn rebuild_ghosts(&mut self) {
        let t = self.time_s();
        for g in &mut self.ghosts {
            g.clear();
        }
        for (i, v) in self.vehicles.iter().enumerate() {
            if let (Some(from), Some(r)) = (v.change_from, v.lane_change)
                && r.at(t).0.abs() > GHOST_OFFSET_M
            {
                self.ghosts[from].push(i);
            }
        }
    }

    /// Where a vehicle at arc length `s` stands in `list` (sorted by arc
    /// length): how many of its vehicles are behind `s`, as `partition_point`
    /// finds. A road lane holds a few dozen vehicles, for which a count that
    /// does not branch on each comparison is quicker than a binary search
    /// (whose every step waits for the load before).
    pub(crate) fn behind_count(&self, list: &[usize], s: f64) -> usize {
        count_behind(list, s, |j| self.vehicles[j].s_m)
    }

    /// Vehicle `j`, `gap_m` ahead of vehicle `by` now, as the driver of `by`
    /// sees it, one reaction time of that driver late: its speed then, and the
    /// gap now ([`ReactionLag::Speed`]) or the gap then carried forward by the
    /// approach rate seen then ([`ReactionLag::GapAndSpeed`]). While the driver
    /// looks away ([`scenarios::Glances`]), as it saw it when it looked away (or
    /// one reaction time ago, if that is longer), the gap carried forward.
    pub(crate) fn seen(&self, j: usize, by: usize, gap_m: f64) -> Leader {
        let (leader, observer) = (&self.vehicles[j], &self.vehicles[by]);
        let reaction = if observer.id == EGO_ID {
            reaction_steps(observer.reaction_s(self.ego_command), self.step_s)
        } else {
            observer.reaction_steps
        };
        let glance = observer.glance.steps_away(self.step);
        let (steps, lag) = match (reaction, glance) {
            (None, None) => {
                return Leader {
                    gap_m,
                    speed_mps: leader.speed_mps,
                };
            }
            (Some(r), None) => (r, self.traffic.drivers.reaction_lag),
            (r, Some(g)) => (r.map_or(g, |r| r.max(g)), ReactionLag::GapAndSpeed),
        };
        match lag {
            ReactionLag::Speed => Leader {
                gap_m,
                speed_mps: leader.speed_steps_ago(steps),
            },
            ReactionLag::GapAndSpeed => {
                // As far back as both histories reach.
                let back = match (leader.history.reach(), observer.history.reach()) {
                    (Some(a), Some(b)) => steps.min(a).min(b),
                    _ => 0,
                };
                let then = |v: &super::vehicle::Vehicle| {
                    v.history.steps_ago(back).unwrap_or_else(|| v.now())
                };
                let (lead, own) = (then(leader), then(observer));
                // The gap then: what each has driven since, taken back.
                let gap_then_m = gap_m - (leader.travelled_m - lead.travelled_m)
                    + (observer.travelled_m - own.travelled_m);
                let closing_mps = own.speed_mps - lead.speed_mps;
                Leader {
                    gap_m: gap_then_m - back as f64 * self.step_s * closing_mps,
                    speed_mps: lead.speed_mps,
                }
            }
        }
    }

    /// The nearest ghost ahead of vehicle `i` on `lane`, as a leader.
    pub(crate) fn ghost_leader(&self, lane: LaneIndex, i: usize) -> Option<Leader> {
        let v = &self.vehicles[i];
        // The nearest first (the first of equals), then how fast it is seen.
        let (k, gap_m) = self.ghosts[lane]
            .iter()
            .map(|&g| (g, &self.vehicles[g]))
            .filter(|(_, g)| g.id != v.id && g.s_m > v.s_m)
            .map(|(k, g)| (k, g.s_m - v.s_m - (g.length_m + v.length_m) / 2.0))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        Some(self.seen(k, i, gap_m))
    }

    /// While vehicle `i` changes lanes and its body is still partly in the lane it
    /// left, the nearest vehicle ahead of it in that lane, as a leader (it must not
    /// run into a slower vehicle it is pulling out from behind).
    fn old_lane_leader(&self, i: usize, t: f64) -> Option<Leader> {
        let v = &self.vehicles[i];
        let (from, ramp) = (v.change_from?, v.lane_change?);
        if ramp.at(t).0.abs() <= GHOST_OFFSET_M {
            return None;
        }
        let list = &self.order[from];
        let start = self.behind_count(list, v.s_m);
        match list[start..].iter().find(|&&j| j != i) {
            Some(&j) => {
                let u = &self.vehicles[j];
                Some(self.seen(j, i, u.s_m - v.s_m - (u.length_m + v.length_m) / 2.0))
            }
            None => self.leader_beyond(from, v.s_m, v.length_m, i),
        }
    }

    /// The leader of a vehicle of length `length_m` at `s` on `lane`, looking past the
    /// lane end along its route; `skip` is the vehicle itself.
    pub(crate) fn leader_beyond(
        &self,
        lane: LaneIndex,
        s: f64,
        length_m: f64,
        skip: usize,
    ) -> Option<Leader> {
        let net = &self.network;
        let turn = self.vehicles[skip].turn;
        let mut lane = lane;
        let mut dist = net.lanes[lane].length_m() - s;
        for _ in 0..4 {
            if dist > LOOKAHEAD_M {
                return None;
            }
            let next = net.next_lane(lane, turn)?;
            // The nearest (the first of equals), then how it is seen.
            let mut best: Option<(f64, usize)> = None;
            for &succ in &net.lanes[lane].successors {
                let Some(&j) = self.order[succ].first() else {
                    continue;
                };
                let u = &self.vehicles[j];
                if j == skip || (succ != next && u.s_m - u.length_m / 2.0 > DIVERGE_M) {
                    continue;
                }
                let gap_m = dist + u.s_m - (u.length_m + length_m) / 2.0;
                if best.is_none_or(|(g, _)| gap_m < g) {
                    best = Some((gap_m, j));
                }
            }
            if let Some((gap_m, j)) = best {
                return Some(self.seen(j, skip, gap_m));
            }
            dist += net.lanes[next].length_m();
            lane = next;
        }
        None
    }

    /// The leader of the vehicle at position `k` of `lane`'s list.
    pub(crate) fn leader_at(&self, lane: LaneIndex, k: usize) -> Option<Leader> {
        let list = &self.order[lane];
        let v = &self.vehicles[list[k]];
        match list.get(k + 1) {
            Some(&j) => {
                let u = &self.vehicles[j];
                Some(self.seen(j, list[k], u.s_m - v.s_m - (u.length_m + v.length_m) / 2.0))
            }
            None => self.leader_beyond(lane, v.s_m, v.length_m, list[k]),
        }
    }

    /// Distance from the vehicle's front to the stop line of the intersection ahead,
    /// when it is on an approach or on the lane feeding one.
    pub(crate) fn to_stop_line(&self, i: usize) -> Option<f64> {
        let v = &self.vehicles[i];
        let lanes = &self.network.lanes;
        let lane = &lanes[v.lane];
        let front = v.s_m + v.length_m / 2.0;
        match lane.kind {
            LaneKind::Approach { .. } => Some(lane.length_m() - front),
            LaneKind::Road => lane
                .successors
                .first()
                .filter(|&&n| matches!(lanes[n].kind, LaneKind::Approach { .. }))
                .map(|&n| lane.length_m() + lanes[n].length_m() - front),
            _ => None,
        }
    }

    /// The distance within which the driver of vehicle `i` decides at a stop line.
    pub(crate) fn decision_distance_m(&self, i: usize) -> f64 {
        let v = &self.vehicles[i];
        v.speed_mps * v.speed_mps / (2.0 * v.driver.comfort_decel_mps2) + v.speed_mps + 5.0
    }

    /// Starts and ends the drivers' glances away from the road at this step
    /// ([`GlanceSchedule::update`](super::glance::GlanceSchedule::update)).
    pub(crate) fn update_glances(&mut self) {
        let (t, step) = (self.time_s(), self.step);
        let Some(schedule) = self.glances.as_mut() else {
            return;
        };
        for v in &mut self.vehicles {
            schedule.update(&mut v.glance, v.accel_mps2, t, step);
        }
    }

    /// Computes every vehicle's acceleration for this step from the current state.
    pub(crate) fn accelerations(&mut self) {
        let t = self.time_s();
        let noise = self.traffic.drivers.accel_noise_mps2;
        // AR(1) with the configured correlation time, stationary deviation `noise`.
        let rho = (-self.step_s / self.traffic.drivers.accel_noise_s).exp();
        let innovation = noise * (1.0 - rho * rho).sqrt();
        for lane in 0..self.order.len() {
            for k in 0..self.order[lane].len() {
                let i = self.order[lane][k];
                let mut leader = self.leader_at(lane, k);
                if !self.ghosts[lane].is_empty()
                    && let Some(g) = self.ghost_leader(lane, i)
                    && leader.is_none_or(|l| g.gap_m < l.gap_m)
                {
                    leader = Some(g);
                }
                if let Some(o) = self.old_lane_leader(i, t)
                    && leader.is_none_or(|l| o.gap_m < l.gap_m)
                {
                    leader = Some(o);
                }
                let mut a = self.acceleration(i, leader);
                let braking = self.vehicles[i].braking.filter(|&(until_s, _)| t < until_s);
                if let Some((_, decel)) = braking {
                    a = a.min(-decel);
                }
                // A braking deviation brakes as scripted; any other deviation leaves
                // the driver's own variability in place, so that what follows it is
                // not driving that is easier to predict than before.
                if noise > 0.0 && braking.is_none() {
                    a = self.add_noise(i, a, rho, innovation);
                }
                self.vehicles[i].accel_mps2 = a;
            }
        }
    }

    /// Advances the random acceleration of vehicle `i` and adds it to `a`. The
    /// ego drives without it; a driver braking harder than
    /// comfortably, or crawling, ignores it, so that it does not push a vehicle
    /// that is stopping or queuing on towards a stop line or its leader.
    fn add_noise(&mut self, i: usize, a: f64, rho: f64, innovation: f64) -> f64 {
        let v = &self.vehicles[i];
        if v.id == EGO_ID {
            return a;
        }
        let z: f64 = self.rng.sample(StandardNormal);
        let n = rho * v.noise_mps2 + innovation * z;
        let v = &mut self.vehicles[i];
        v.noise_mps2 = n;
        if a < -v.driver.comfort_decel_mps2 || v.speed_mps < NOISE_MIN_SPEED_MPS {
            a
        } else {
            (a + n).max(-MAX_BRAKING_MPS2)
        }
    }

    /// The acceleration vehicle `i` decides on, behind `leader`.
    fn acceleration(&self, i: usize, leader: Option<Leader>) -> f64 {
        let v = &self.vehicles[i];
        if v.id == EGO_ID {
            match self.ego_command {
                EgoCommand::Auto | EgoCommand::Driver { .. } => {}
                EgoCommand::Acceleration { accel_mps2 } => return accel_mps2,
                EgoCommand::Speed { speed_mps } => return (speed_mps - v.speed_mps) / self.step_s,
            }
        }
        let net = &self.network;
        let lane = &net.lanes[v.lane];
        let desired = v.desired_mps.min(lane.speed_limit_mps);
        let p = &v.driver;
        let mut a = idm_accel_with(p, v.braking_scale, v.speed_mps, desired, leader);
        // Slow down in time for a lower limit on the next lane (turns).
        if let Some(next) = net.next_lane(v.lane, v.turn) {
            let limit = net.lanes[next].speed_limit_mps;
            let dist = lane.length_m() - v.s_m - v.length_m / 2.0;
            if v.speed_mps > limit && dist > 0.0 {
                let brake_m =
                    (v.speed_mps * v.speed_mps - limit * limit) / (2.0 * p.comfort_decel_mps2);
                if dist < brake_m + v.speed_mps {
                    a = a.min((limit * limit - v.speed_mps * v.speed_mps) / (2.0 * dist.max(1.0)));
                }
            } else if dist <= 0.0 && v.speed_mps > limit {
                a = a.min(-p.comfort_decel_mps2);
            }
        }
        // Stop at the stop line without the right of way.
        if v.grant.is_none()
            && self.junction
            && let Some(d) = self.to_stop_line(i)
            && d < self.decision_distance_m(i)
        {
            a = a.min(stop_within(p, v.braking_scale, v.speed_mps, desired, d));
        }
        if let Some(gap) = self.yield_gap_m(i) {
            a = a.min(stop_within(p, v.braking_scale, v.speed_mps, desired, gap));
        }
        a.max(-MAX_BRAKING_MPS2)
    }

    /// Moves every vehicle by one step (ballistic update, speed kept non-negative)
    /// and, when some driver sees its leader late, keeps its state.
    pub(crate) fn integrate(&mut self) {
        let dt = self.step_s;
        let keep = self.reaction.then(|| history_len(dt));
        for v in &mut self.vehicles {
            let a = v.accel_mps2;
            let v1 = v.speed_mps + a * dt;
            let ds = if v1 < 0.0 {
                let ds = v.speed_mps * v.speed_mps / (-2.0 * a);
                v.speed_mps = 0.0;
                ds
            } else {
                let ds = 0.5 * (v.speed_mps + v1) * dt;
                v.speed_mps = v1;
                ds
            };
            v.s_m += ds;
            v.travelled_m += ds;
            if let Some(n) = keep {
                v.history.push(v.now(), n);
            }
        }
    }
}

/// How many entries of `list`, sorted by `arc_m`, are at an arc length below
/// `s` ([`World::behind_count`]).
fn count_behind(list: &[usize], s: f64, arc_m: impl Fn(usize) -> f64) -> usize {
    if list.len() > LINEAR_SEARCH_MAX {
        return list.partition_point(|&j| arc_m(j) < s);
    }
    list.iter().map(|&j| usize::from(arc_m(j) < s)).sum()
}

/// A reaction time in whole steps of `step_s` (`None` for no reaction time).
pub(crate) fn reaction_steps(reaction_s: f64, step_s: f64) -> Option<usize> {
    // Rounded half up by truncation (the ratio is positive): `round` is a
    // libm call.
    (reaction_s > 0.0).then(|| (reaction_s / step_s + 0.5) as usize)
}

/// IDM of a driver with parameters `p` towards a line `distance_m` ahead of the
/// front bumper, stopping [`STOP_MARGIN_M`] before it (the obstacle sits beyond the
/// line by the jam distance IDM keeps).
fn stop_within(
    p: &DriverParams,
    braking_scale: f64,
    speed_mps: f64,
    desired_mps: f64,
    distance_m: f64,
) -> f64 {
    let stop = Leader {
        gap_m: distance_m - STOP_MARGIN_M + p.min_gap_m,
        speed_mps: 0.0,
    };
    idm_accel_with(p, braking_scale, speed_mps, desired_mps, Some(stop))
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// The count finds where a binary search does, in short lists and in
        /// long ones, with ties and with `s` on an entry.
        #[test]
        fn the_count_is_the_partition_point(
            mut arcs in prop::collection::vec(0u8..40, 0..120),
            probe in 0u8..42,
            on_entry in any::<bool>(),
        ) {
            arcs.sort_unstable();
            let arc_m = |j: usize| f64::from(arcs[j]);
            let list: Vec<usize> = (0..arcs.len()).collect();
            let s = if on_entry && !arcs.is_empty() {
                arc_m(usize::from(probe) % arcs.len())
            } else {
                f64::from(probe) - 0.5
            };
            prop_assert_eq!(
                count_behind(&list, s, arc_m),
                list.partition_point(|&j| arc_m(j) < s)
            );
        }
    }
}
