//! Putting vehicles into the world: the ego and placed agents where the scenario
//! says, the initial background vehicles spread over the lanes, and inflow at the
//! entries (Poisson arrivals, queued while the entry is blocked).

use std::collections::VecDeque;

use rand::Rng;
use rand_distr::{Exp1, StandardNormal};
use scenarios::{Arm, Placement, Simulated, Turn};

use super::follow::{STOP_MARGIN_M, reaction_steps};
use super::glance::Glance;
use super::inflow::{Arrival, Inflow};
use super::vehicle::{History, Vehicle};
use super::world::World;
use crate::backend::BackendError;
use crate::frame::AgentId;
use crate::idm::braking_scale;
use crate::network::{LaneIndex, LaneKind, Network};

/// Arrivals waiting beyond this many are turned away (and counted).
const MAX_QUEUE: usize = 50;

/// Where a placement lies in the network: lane and centre arc length.
///
/// # Errors
/// [`BackendError::Unsupported`] when the network has no such lane (validation of
/// the scenario rules this out; the error keeps a mismatch from panicking).
pub(crate) fn locate(
    net: &Network,
    p: &Placement,
    length_m: f64,
) -> Result<(LaneIndex, f64), BackendError> {
    let find = |pred: &dyn Fn(LaneKind) -> bool| {
        (0..net.lanes.len())
            .find(|&l| net.lanes[l].index == p.lane && pred(net.lanes[l].kind))
            .ok_or_else(|| BackendError::Unsupported {
                backend: "native",
                reason: format!("the road has no lane {} for a placement", p.lane),
            })
    };
    let centre = p.position_m + length_m / 2.0;
    Ok(match p.arm {
        None => (
            find(&|k| k == LaneKind::Road)?,
            centre.min(net.lanes[0].length_m() - length_m / 2.0),
        ),
        Some(arm) => {
            let approach = find(&|k| k == LaneKind::Approach { arm })?;
            match net.lanes[approach].predecessor {
                Some(road) if arm == Arm::West && net.lanes[road].kind == LaneKind::Road => {
                    let road_len = net.lanes[road].length_m();
                    if centre < road_len {
                        (road, centre)
                    } else {
                        (approach, centre - road_len)
                    }
                }
                _ => (
                    approach,
                    centre.min(net.lanes[approach].length_m() - length_m / 2.0),
                ),
            }
        }
    })
}

impl World {
    fn draw_arrival(&mut self, allow_turns: bool) -> Arrival {
        let t = &self.traffic;
        // `mean + std·z` is what `rand_distr::Normal` draws; written out, it needs no
        // fallible constructor.
        let (mean, std) = (t.desired_speed_mps.mean, t.desired_speed_mps.std);
        let (lo, hi) = (
            t.desired_speed_mps.mean - 2.0 * t.desired_speed_mps.std,
            t.desired_speed_mps.mean + 2.0 * t.desired_speed_mps.std,
        );
        let mut desired = t.desired_speed_mps.mean;
        for _ in 0..100 {
            let z: f64 = self.rng.sample(StandardNormal);
            let x = mean + std * z;
            if (lo..=hi).contains(&x) {
                desired = x;
                break;
            }
        }
        let length_m =
            t.length_m.min + (t.length_m.max - t.length_m.min) * self.rng.random::<f64>();
        let width_m = t.width_m.min + (t.width_m.max - t.width_m.min) * self.rng.random::<f64>();
        let u: f64 = self.rng.random();
        let turn = if !allow_turns {
            Turn::Straight
        } else if u < t.turns.left {
            Turn::Left
        } else if u < t.turns.left + t.turns.right {
            Turn::Right
        } else {
            Turn::Straight
        };
        let model = self.traffic.drivers;
        let driver = model.draw(|spread| {
            let (u, z): (f64, f64) = (self.rng.random(), self.rng.sample(StandardNormal));
            spread.value(u, z)
        });
        Arrival {
            desired_mps: desired.max(0.5),
            length_m,
            width_m,
            turn,
            driver,
        }
    }

    fn new_vehicle(
        &mut self,
        id: AgentId,
        lane: LaneIndex,
        s_m: f64,
        speed_mps: f64,
        a: &Arrival,
    ) -> Vehicle {
        let now_s = self.time_s();
        Vehicle {
            id,
            lane,
            s_m,
            speed_mps,
            accel_mps2: 0.0,
            length_m: a.length_m,
            width_m: a.width_m,
            desired_mps: a.desired_mps,
            turn: a.turn,
            mobil: true,
            driver: a.driver,
            braking_scale: braking_scale(&a.driver),
            reaction_steps: reaction_steps(a.driver.reaction_s, self.step_s),
            noise_mps2: 0.0,
            glance: match self.glances.as_mut() {
                Some(schedule) => schedule.first(id, now_s),
                None => Glance::NEVER,
            },
            history: History::default(),
            travelled_m: 0.0,
            lane_change: None,
            change_from: None,
            drift: None,
            braking: None,
            scripted: false,
            calm_until_s: 0.0,
            grant: None,
            yield_to: Vec::new(),
            entered_unbidden: false,
            request_s: None,
            gone: false,
        }
    }

    /// Whether `turn` can start from lane index `index` of `n` lanes.
    fn turn_fits(turn: Turn, index: u32, n: u32) -> bool {
        match turn {
            Turn::Straight => true,
            Turn::Left => index + 1 == n,
            Turn::Right => index == 0,
        }
    }

    /// The ego, the placed agents and the initial background vehicles.
    pub(crate) fn populate(&mut self, scenario: &Simulated) -> Result<(), BackendError> {
        let ego = &scenario.ego;
        let (lane, s) = locate(&self.network, &ego.placement, ego.length_m)?;
        let arrival = Arrival {
            desired_mps: ego.desired_speed_mps,
            length_m: ego.length_m,
            width_m: ego.width_m,
            turn: ego.turn,
            driver: self.params,
        };
        let mut v = self.new_vehicle(scenarios::EGO_ID, lane, s, ego.speed_mps, &arrival);
        v.mobil = false;
        self.vehicles.push(v);
        for a in &scenario.agents {
            let (lane, s) = locate(&self.network, &a.placement, a.length_m)?;
            let arrival = Arrival {
                desired_mps: a.desired_speed_mps,
                length_m: a.length_m,
                width_m: a.width_m,
                turn: a.turn,
                driver: self.params,
            };
            let mut v = self.new_vehicle(a.id, lane, s, a.speed_mps, &arrival);
            v.mobil = a.lane_changes;
            self.vehicles.push(v);
        }
        let placed = self.vehicles.len();
        let lanes = self.network.initial_lanes.clone();
        let n_lanes = scenario.road.lanes();
        let wanted = scenario.traffic.vehicles as usize;
        if wanted > 0 {
            let per_lane = wanted.div_ceil(lanes.len());
            let need = self.traffic.length_m.max + self.params.min_gap_m + 1.0;
            let junction = self.junction;
            let mut count = 0;
            'slots: for j in 0..per_lane {
                for &lane in &lanes {
                    if count == wanted {
                        break 'slots;
                    }
                    let len = self.network.lanes[lane].length_m();
                    let spacing = len / per_lane as f64;
                    let jitter = (self.rng.random::<f64>() - 0.5) * 0.8 * (spacing - need).max(0.0);
                    let s = (j as f64 + 0.5) * spacing + jitter;
                    let mut arrival = self.draw_arrival(junction);
                    if !Self::turn_fits(arrival.turn, self.network.lanes[lane].index, n_lanes) {
                        arrival.turn = Turn::Straight;
                    }
                    let p = &self.params;
                    let clear = self.vehicles[..placed].iter().all(|v| {
                        let room = (v.length_m + arrival.length_m) / 2.0
                            + p.min_gap_m
                            + p.time_headway_s * v.speed_mps
                            + 5.0;
                        v.lane != lane || (v.s_m - s).abs() >= room
                    });
                    if clear {
                        let id = self.next_id;
                        self.next_id += 1;
                        let v = self.new_vehicle(id, lane, s, 0.0, &arrival);
                        self.vehicles.push(v);
                        count += 1;
                    }
                }
            }
        }
        self.rebuild_order();
        // Background vehicles start at a speed that suits the gap ahead.
        for lane in 0..self.order.len() {
            for k in 0..self.order[lane].len() {
                let i = self.order[lane][k];
                if i < placed {
                    continue;
                }
                let limit = self.network.lanes[lane].speed_limit_mps;
                let gap = self.leader_at(lane, k).map_or(f64::INFINITY, |l| l.gap_m);
                // Able to stop comfortably before a stop line ahead.
                let stoppable = self.to_stop_line(i).map_or(f64::INFINITY, |d| {
                    (2.0 * self.params.comfort_decel_mps2 * (d - STOP_MARGIN_M).max(0.0)).sqrt()
                });
                let v = &mut self.vehicles[i];
                let p = &v.driver;
                let safe = ((gap - p.min_gap_m) / p.time_headway_s).max(0.0);
                v.speed_mps = v.desired_mps.min(limit).min(safe).min(stoppable);
            }
        }
        self.stats.spawned = self.vehicles.len() as u64;
        let rate_per_s = scenario.traffic.inflow_vph / 3600.0;
        let groups = self.network.entry_groups.clone();
        self.inflow = Vec::new();
        if rate_per_s > 0.0 {
            for lanes in groups {
                let first = self.exponential_s(rate_per_s);
                self.inflow.push(Inflow {
                    lanes,
                    next_arrival_s: first,
                    queue: VecDeque::new(),
                });
            }
        }
        self.inflow_rate_per_s = rate_per_s;
        Ok(())
    }

    /// An exponential waiting time at `rate_per_s`, drawn as `rand_distr::Exp` does
    /// (a standard exponential times `1 / rate`).
    fn exponential_s(&mut self, rate_per_s: f64) -> f64 {
        let e: f64 = self.rng.sample(Exp1);
        e * (1.0 / rate_per_s)
    }

    /// New arrivals and spawns at the entries for the current time.
    pub(crate) fn spawn(&mut self) {
        if self.inflow.is_empty() {
            return;
        }
        let t = self.time_s();
        let n_lanes = self.lanes_per_direction;
        for g in 0..self.inflow.len() {
            while self.inflow[g].next_arrival_s <= t {
                let a = self.draw_arrival(self.junction);
                let gap = self.exponential_s(self.inflow_rate_per_s);
                let inflow = &mut self.inflow[g];
                inflow.next_arrival_s += gap;
                if inflow.queue.len() < MAX_QUEUE {
                    inflow.queue.push_back(a);
                } else {
                    self.stats.turned_away += 1;
                }
            }
            let Some(a) = self.inflow[g].queue.front().cloned() else {
                continue;
            };
            let mut candidates: Vec<(LaneIndex, f64)> = Vec::new();
            for &lane in &self.inflow[g].lanes {
                if !Self::turn_fits(a.turn, self.network.lanes[lane].index, n_lanes) {
                    continue;
                }
                // The rearmost body in the lane, counting vehicles still changing
                // out of it.
                let rearmost = self.order[lane]
                    .first()
                    .into_iter()
                    .chain(&self.ghosts[lane])
                    .map(|&j| &self.vehicles[j])
                    .min_by(|u, w| {
                        (u.s_m - u.length_m / 2.0).total_cmp(&(w.s_m - w.length_m / 2.0))
                    });
                let (gap, leader_speed) = match rearmost {
                    Some(u) => (u.s_m - u.length_m / 2.0 - a.length_m, u.speed_mps),
                    None => (f64::INFINITY, f64::INFINITY),
                };
                let p = &a.driver;
                let wanted =
                    p.min_gap_m + 0.5 * p.time_headway_s * a.desired_mps.min(leader_speed + 2.0);
                if gap >= wanted.max(p.min_gap_m + 2.0) {
                    let limit = self.network.lanes[lane].speed_limit_mps;
                    let speed = a
                        .desired_mps
                        .min(limit)
                        .min((gap - p.min_gap_m) / p.time_headway_s);
                    candidates.push((lane, speed));
                }
            }
            if candidates.is_empty() {
                continue;
            }
            let (lane, speed) = candidates[self.rng.random_range(0..candidates.len())];
            self.inflow[g].queue.pop_front();
            let id = self.next_id;
            self.next_id += 1;
            let v = self.new_vehicle(id, lane, a.length_m / 2.0, speed, &a);
            self.vehicles.push(v);
            let i = self.vehicles.len() - 1;
            self.order[lane].insert(0, i);
            self.stats.spawned += 1;
        }
    }
}
