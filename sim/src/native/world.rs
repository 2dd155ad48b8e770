//! The state of a running native world and the steps that are not car
//! following, lane changing, right of way or populating (those are in their own
//! files, each an `impl World` block).

use std::cell::{Cell, OnceCell};

use rand_pcg::Pcg64;
use scenarios::{Deviation, DeviationKind, DriverParams, EGO_ID, Side, Traffic};

use super::glance::GlanceSchedule;
use super::inflow::Inflow;
use super::reorder::Reorder;
use super::vehicle::{Ramp, Vehicle};
use crate::backend::{BackendError, EgoCommand};
use crate::frame::{AgentId, AgentState, Frame, LaneId};
use crate::geometry::{Vec2, wrap_angle};
use crate::network::{LaneKind, Network};

/// Counters of one run of the native simulator.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NativeStats {
    /// Vehicles put into the world, including the ego and placed agents.
    pub spawned: u64,
    /// Vehicles that left at the end of the road.
    pub exited: u64,
    /// Arrivals turned away because their entry stayed blocked.
    pub turned_away: u64,
    /// Lane changes (discretionary and forced).
    pub lane_changes: u64,
    /// Behavioural deviations executed.
    pub deviations: u64,
    /// Vehicle-steps simulated (vehicles present summed over steps).
    pub vehicle_steps: u64,
    /// When the ego's centre first entered an intersection connector.
    pub ego_entered_intersection_s: Option<f64>,
}

/// The state of a running world.
pub(crate) struct World {
    pub(super) network: Network,
    pub(super) junction: bool,
    pub(super) lanes_per_direction: u32,
    pub(super) params: DriverParams,
    pub(super) traffic: Traffic,
    pub(super) vehicles: Vec<Vehicle>,
    pub(super) order: Vec<Vec<usize>>,
    /// What [`World::reorder`] keeps of the step before.
    pub(super) reorder: Reorder,
    /// Per lane: vehicles changing away from it whose bodies are still partly in it.
    pub(super) ghosts: Vec<Vec<usize>>,
    /// Each vehicle's position in its lane's list, kept during a MOBIL pass
    /// (see [`World::lane_changes`]).
    pub(super) slots: Vec<usize>,
    pub(super) step: u64,
    pub(super) step_s: f64,
    pub(super) rng: Pcg64,
    pub(super) inflow: Vec<Inflow>,
    pub(super) inflow_rate_per_s: f64,
    pub(super) next_id: AgentId,
    pub(super) ego_command: EgoCommand,
    /// Whether any driver sees its leader late or looks away (vehicles then
    /// keep past speeds).
    pub(super) reaction: bool,
    /// When drivers look away from the road (`None`: never).
    pub(super) glances: Option<GlanceSchedule>,
    /// The frame of the current step, built when first asked for
    /// ([`World::frame`]): stepping without looking skips it.
    pub(super) frame: OnceCell<Frame>,
    /// The agents buffer of the last frame built, for the next one to reuse.
    pub(super) spare_agents: Cell<Vec<AgentState>>,
    pub(super) stats: NativeStats,
}

impl World {
    pub(super) fn time_s(&self) -> f64 {
        self.step as f64 * self.step_s
    }

    pub(super) fn index_of(&self, id: AgentId) -> Option<usize> {
        self.vehicles.binary_search_by_key(&id, |v| v.id).ok()
    }

    /// Moves vehicles past their lane ends onto the next lane, or out of the world.
    pub(super) fn transitions(&mut self) {
        let t = self.time_s();
        let net = &self.network;
        for v in &mut self.vehicles {
            while v.s_m > net.lanes[v.lane].length_m() {
                let Some(next) = net.next_lane(v.lane, v.turn) else {
                    // The ego never leaves: it drives on along the last heading.
                    v.gone = v.id != EGO_ID;
                    break;
                };
                v.s_m -= net.lanes[v.lane].length_m();
                if let LaneKind::Connector { .. } = net.lanes[next].kind {
                    v.entered_unbidden = v.grant.is_none();
                    v.grant.get_or_insert(next);
                    if v.id == EGO_ID && self.stats.ego_entered_intersection_s.is_none() {
                        self.stats.ego_entered_intersection_s = Some(t);
                    }
                }
                v.lane = next;
            }
        }
        let before = self.vehicles.len();
        self.reorder.note_removals(&self.vehicles);
        self.vehicles.retain(|v| !v.gone);
        self.stats.exited += (before - self.vehicles.len()) as u64;
        for v in &mut self.vehicles {
            if v.lane_change.is_some_and(|r| r.done(t)) {
                v.lane_change = None;
                v.change_from = None;
            }
            if v.braking.is_some_and(|(until, _)| t >= until) {
                v.braking = None;
            }
        }
    }

    /// The frame of the current step: every vehicle's pose, as the frame's
    /// consumers see it. Built on the first call after a step.
    pub(super) fn frame(&self) -> &Frame {
        self.frame.get_or_init(|| self.build_frame())
    }

    /// Lets the next [`frame`](Self::frame) describe the state after a step,
    /// keeping the old frame's buffer for it.
    fn invalidate_frame(&mut self) {
        if let Some(old) = self.frame.take() {
            self.spare_agents.set(old.agents);
        }
    }

    fn build_frame(&self) -> Frame {
        let t = self.time_s();
        let mut agents = self.spare_agents.take();
        agents.clear();
        for v in &self.vehicles {
            let pose = self.network.lanes[v.lane].path.pose_extended(v.s_m);
            let (offset, rate) = v.lateral(t);
            let mut position = pose.position;
            let mut heading = pose.heading_rad;
            let mut speed = v.speed_mps;
            if offset != 0.0 || rate != 0.0 {
                position = position.plus(Vec2::from_heading(heading).left().scale(offset));
                heading = wrap_angle(heading + rate.atan2(v.speed_mps));
                // Along the heading: the lateral motion counts too.
                speed = v.speed_mps.hypot(rate);
            }
            agents.push(AgentState {
                id: v.id,
                x_m: position.x,
                y_m: position.y,
                heading_rad: heading,
                speed_mps: speed,
                lane: LaneId(v.lane as u32),
            });
        }
        Frame {
            index: self.step,
            time_s: t,
            agents,
        }
    }

    pub(super) fn advance(&mut self) {
        if self.junction {
            self.right_of_way();
        }
        self.update_glances();
        self.accelerations();
        self.lane_changes();
        self.integrate();
        self.step += 1;
        self.transitions();
        self.reorder();
        self.spawn();
        self.stats.vehicle_steps += self.vehicles.len() as u64;
        self.invalidate_frame();
    }

    pub(super) fn inject(&mut self, d: &Deviation) -> Result<(), BackendError> {
        // The frame of this step shows the state before the deviation, as it
        // did when every step built its frame at once.
        self.frame();
        let t = self.time_s();
        let Some(agent) = d.agent else {
            return Err(BackendError::NotBehavioural(d.kind.name()));
        };
        let i = self
            .index_of(agent)
            .ok_or(BackendError::UnknownAgent(agent))?;
        match d.kind {
            DeviationKind::LateralDrift { offset_m } => {
                let v = &mut self.vehicles[i];
                let (from_m, _) = v.drift.map_or((0.0, 0.0), |r| r.at(t));
                v.drift = Some(Ramp {
                    start_s: t,
                    duration_s: d.duration_s,
                    from_m,
                    to_m: offset_m,
                });
            }
            DeviationKind::Braking { decel_mps2 } => {
                self.vehicles[i].braking = Some((t + d.duration_s, decel_mps2));
            }
            DeviationKind::LateLaneChange { direction } => {
                let target =
                    self.neighbour(i, direction)
                        .ok_or_else(|| BackendError::NotApplicable {
                            agent,
                            kind: d.kind.name(),
                            reason: format!(
                                "no lane to the {} of `{}`",
                                if direction == Side::Left {
                                    "left"
                                } else {
                                    "right"
                                },
                                self.network.lanes[self.vehicles[i].lane].name
                            ),
                        })?;
                let slot = self.slot_in(target, i);
                self.change_lane(i, target, slot, d.duration_s);
            }
            DeviationKind::HistoryPerturbation { .. } => {
                return Err(BackendError::NotBehavioural(d.kind.name()));
            }
        }
        self.vehicles[i].scripted = true;
        self.stats.deviations += 1;
        Ok(())
    }
}
