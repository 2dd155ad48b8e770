//! The native traffic simulator: IDM car following, MOBIL lane changes, and
//! first-come-first-served right of way with conflict-zone gap acceptance at
//! intersections, on the lane network of the scenario's road.
//!
//! Everything is sequential and seeded from the scenario, so the same scenario and
//! seed give bit-identical frames.

mod follow;
mod glance;
mod inflow;
mod lane_change;
mod populate;
mod reorder;
mod right_of_way;
mod vehicle;
mod world;

use std::cell::{Cell, OnceCell};

use rand::SeedableRng;
use rand_pcg::Pcg64;
use scenarios::{Deviation, Scenario, Spread};

use crate::backend::{BackendError, EgoCommand, JunctionAhead, TrafficBackend};
use crate::frame::{AgentId, Frame, LaneId, Size};
use crate::geometry::Vec2;
use crate::network::Network;
use glance::GlanceSchedule;
use reorder::Reorder;
pub use world::NativeStats;
use world::World;

/// Centre lines of two connectors closer than this conflict: the widest vehicle
/// plus a margin.
const CONFLICT_MARGIN_M: f64 = 0.8;

/// The native traffic simulator behind the [`TrafficBackend`] trait.
#[derive(Default)]
pub struct NativeBackend {
    world: Option<World>,
    empty: Frame,
    /// Where the vehicle after the last one [`TrafficBackend::agent_size`] found
    /// would be: callers ask for the agents of a frame in its order, which is
    /// the vehicles' order, so the next answer is usually there.
    size_hint: Cell<usize>,
}

impl NativeBackend {
    /// A backend with no world yet; call [`TrafficBackend::reset`].
    pub fn new() -> Self {
        NativeBackend::default()
    }

    /// A backend already reset to `scenario`.
    ///
    /// # Errors
    ///
    /// As [`TrafficBackend::reset`] (the native backend runs every simulated
    /// scenario, and refuses replays).
    pub fn from_scenario(scenario: &Scenario) -> Result<Self, BackendError> {
        let mut b = NativeBackend::new();
        b.reset(scenario)?;
        Ok(b)
    }

    /// The lane network of the current world.
    pub fn network(&self) -> Option<&Network> {
        self.world.as_ref().map(|w| &w.network)
    }

    /// Counters since the last reset.
    pub fn stats(&self) -> NativeStats {
        self.world
            .as_ref()
            .map(|w| w.stats.clone())
            .unwrap_or_default()
    }

    /// Lateral offset of an agent from its lane's centre line (positive left).
    pub fn lateral_offset_m(&self, id: AgentId) -> Option<f64> {
        let w = self.world.as_ref()?;
        let i = w.index_of(id)?;
        Some(w.vehicles[i].lateral(w.time_s()).0)
    }

    fn world_mut(&mut self) -> Result<&mut World, BackendError> {
        self.world.as_mut().ok_or(BackendError::NotReset)
    }
}

impl TrafficBackend for NativeBackend {
    fn kind(&self) -> crate::BackendKind {
        crate::BackendKind::Native
    }

    fn reset(&mut self, scenario: &Scenario) -> Result<(), BackendError> {
        let simulated = crate::backend::simulated(self.name(), scenario)?;
        let traffic = simulated.traffic.clone();
        let widest = traffic.width_m.max.max(simulated.ego.width_m);
        let widest = simulated
            .agents
            .iter()
            .fold(widest, |w, a| w.max(a.width_m));
        let network = Network::build(&simulated.road, widest + CONFLICT_MARGIN_M);
        let lanes = network.lanes.len();
        let mut world = World {
            junction: network.has_junction(),
            network,
            lanes_per_direction: simulated.road.lanes(),
            params: traffic.driver,
            traffic,
            vehicles: Vec::new(),
            order: vec![Vec::new(); lanes],
            reorder: Reorder::default(),
            ghosts: vec![Vec::new(); lanes],
            slots: Vec::new(),
            step: 0,
            step_s: scenario.step_s(),
            rng: Pcg64::seed_from_u64(scenario.seed()),
            inflow: Vec::new(),
            inflow_rate_per_s: 0.0,
            next_id: simulated.first_background_id(),
            ego_command: EgoCommand::Auto,
            reaction: simulated.traffic.drivers.reaction_s != Spread::Fixed(0.0)
                || simulated.traffic.drivers.glances.is_some(),
            glances: GlanceSchedule::new(simulated.traffic.drivers.glances, scenario.seed()),
            frame: OnceCell::new(),
            spare_agents: Cell::default(),
            stats: NativeStats::default(),
        };
        world.populate(simulated)?;
        self.world = Some(world);
        Ok(())
    }

    fn step(&mut self) -> Result<(), BackendError> {
        self.world_mut()?.advance();
        Ok(())
    }

    fn command_ego(&mut self, command: EgoCommand) -> Result<(), BackendError> {
        let ok = match command {
            EgoCommand::Auto => true,
            EgoCommand::Driver { reaction_s } => reaction_s.is_finite() && reaction_s >= 0.0,
            EgoCommand::Acceleration { accel_mps2 } => accel_mps2.is_finite(),
            EgoCommand::Speed { speed_mps } => speed_mps.is_finite() && speed_mps >= 0.0,
        };
        if !ok {
            return Err(BackendError::InvalidCommand(format!("{command:?}")));
        }
        let world = self.world_mut()?;
        if let EgoCommand::Driver { reaction_s } = command {
            world.reaction |= reaction_s > 0.0;
        }
        world.ego_command = command;
        Ok(())
    }

    fn inject(&mut self, deviation: &Deviation) -> Result<(), BackendError> {
        self.world_mut()?.inject(deviation)
    }

    fn frame(&self) -> &Frame {
        self.world.as_ref().map_or(&self.empty, World::frame)
    }

    fn lane_name(&self, lane: LaneId) -> Option<&str> {
        let w = self.world.as_ref()?;
        w.network
            .lanes
            .get(lane.0 as usize)
            .map(|l| l.name.as_str())
    }

    fn agent_size(&self, id: AgentId) -> Option<Size> {
        let w = self.world.as_ref()?;
        let hint = self.size_hint.get();
        let i = match w.vehicles.get(hint) {
            Some(v) if v.id == id => hint,
            _ => w.index_of(id)?,
        };
        self.size_hint.set(i + 1);
        let v = &w.vehicles[i];
        Some(Size {
            length_m: v.length_m,
            width_m: v.width_m,
        })
    }

    fn ego_junction(&self) -> Option<JunctionAhead> {
        self.world.as_ref()?.ego_junction()
    }

    fn lane_lines(&self) -> Vec<Vec<Vec2>> {
        self.network().map_or_else(Vec::new, |n| {
            n.lanes
                .iter()
                .map(|l| l.path.polyline(LANE_LINE_SPACING_M))
                .collect()
        })
    }
}

/// Arcs of drawn lane lines are cut into pieces this long at most.
const LANE_LINE_SPACING_M: f64 = 2.0;

/// The lane centre lines of `scenario`'s road as the native simulator lays it out
/// (none for a replay, whose road the recording does not describe). The SUMO and
/// highway-env backends build the same road in the same coordinates, so viewers
/// draw it for them from here.
pub fn scenario_lane_lines(scenario: &Scenario) -> Vec<Vec<Vec2>> {
    scenario.simulated().map_or_else(Vec::new, |s| {
        Network::build(&s.road, 0.0)
            .lanes
            .iter()
            .map(|l| l.path.polyline(LANE_LINE_SPACING_M))
            .collect()
    })
}
