//! The highway-env backend: a gymnasium environment of the highway family for
//! straight roads and of the intersection family for intersections, configured
//! from the scenario (lanes, vehicle count, duration, simulation and policy
//! frequency from the step), whose road and vehicles are then replaced by the
//! scenario's own (the seeded plan shared with the SUMO backend, in the native
//! simulator's coordinates). Each step runs the environment's dynamics as `env.step`
//! does, without the observation and reward nobody reads here.
//!
//! Behavioural deviations: `braking` overrides the target's acceleration;
//! `lateral-drift` and `late-lane-change` place it sideways along a smoothstep
//! profile while IDM keeps driving it along the lane, and its steering holds the
//! reached offset afterwards (a finished lane change is settled in the new lane).
//! `straight-to-intersection` roads are not supported.

use std::collections::HashMap;
use std::ffi::CString;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyModule};
use scenarios::{Deviation, DeviationKind, EGO_ID, HighwayEnvId, Road, Scenario, Side};
use sim::{AgentState, BackendError, EgoCommand, Frame, LaneId, Size, TrafficBackend};

use crate::error::{BridgeError, PyContext};
use crate::plan::{Segment, plan};
use crate::python;
use crate::world::{Action, Active, LaneTable, Longitudinal, longitudinal, wrap_angle};

pub(crate) const NAME: &str = "highway-env";

/// A lateral move within this of a lane width is one whole lane change.
const LANE_WIDTH_TOLERANCE_M: f64 = 1e-9;
const GLUE: &str = include_str!("glue.py");

/// The error of a call before `reset` started a simulation.
const NOT_STARTED: BridgeError = BridgeError::NotStarted {
    backend: "highway-env",
};

type LaneIndex = (String, String, i64);

struct Session {
    /// The gymnasium environment (wrappers included), held for as long as the
    /// world steps its unwrapped core.
    _env: Py<PyAny>,
    world: Py<PyAny>,
    step_s: f64,
    lane_width_m: f64,
    lanes: u32,
    lane_changes: HashMap<u32, bool>,
    /// Lane index of every vehicle in the last frame.
    lane_index: HashMap<u32, LaneIndex>,
    /// Sideways moves: (start lane, offset from its centre reached so far).
    sideways: HashMap<u32, (LaneIndex, f64)>,
}

/// highway-env through gymnasium, as a [`TrafficBackend`].
#[derive(Default)]
pub struct HighwayEnvBackend {
    session: Option<Session>,
    frame: Frame,
    lanes: LaneTable,
    sizes: HashMap<u32, Size>,
    active: Vec<Active>,
}

impl std::fmt::Debug for HighwayEnvBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HighwayEnvBackend")
            .field("running", &self.session.is_some())
            .field("time_s", &self.frame.time_s)
            .finish_non_exhaustive()
    }
}

fn external(e: BridgeError) -> BackendError {
    e.into_backend(NAME)
}

fn unsupported(reason: String) -> BackendError {
    BackendError::Unsupported {
        backend: NAME,
        reason,
    }
}

impl HighwayEnvBackend {
    /// A backend with no environment yet.
    ///
    /// # Errors
    ///
    /// [`BridgeError::Missing`] when the environment, gymnasium or highway-env is
    /// not installed (naming the command that installs them).
    pub fn new() -> Result<HighwayEnvBackend, BridgeError> {
        python::require(NAME)?;
        Ok(HighwayEnvBackend::default())
    }

    fn start(&mut self, scenario: &Scenario) -> Result<(), BackendError> {
        let world = sim::backend::simulated(NAME, scenario)?;
        let road = &world.road;
        let (layout, length_m, limit) = match road {
            Road::Straight(r) if r.periodic => {
                return Err(unsupported("periodic roads".into()));
            }
            Road::Straight(r) => ("straight", r.length_m, r.speed_limit_mps),
            Road::Intersection(r) => ("intersection", r.arm_length_m, r.speed_limit_mps),
            Road::StraightToIntersection(_) => {
                return Err(unsupported(
                    "straight-to-intersection roads (highway-env has no such environment)".into(),
                ));
            }
        };
        // `[backend.highway_env] env` was validated with the scenario: it is of the
        // road's family.
        let env_id = scenario
            .backends()
            .highway_env
            .env
            .or_else(|| HighwayEnvId::default_for(road))
            .ok_or_else(|| unsupported(format!("layout `{}`", road.layout_name())))?
            .name();
        let hz = 1.0 / scenario.step_s();
        if (hz - hz.round()).abs() > 1e-6 {
            return Err(unsupported(format!(
                "step_s = {} (highway-env needs a whole number of steps per second)",
                scenario.step_s()
            )));
        }
        let hz = hz.round() as i64;
        let half_m = crate::sumo::box_half_m(road.lanes(), road.lane_width_m());
        let planned = plan(scenario, world);
        self.sizes = planned
            .iter()
            .map(|v| {
                let size = Size {
                    length_m: v.length_m,
                    width_m: v.width_m,
                };
                (v.id, size)
            })
            .collect();
        let session = Python::attach(|py| -> Result<Session, BridgeError> {
            let glue = PyModule::from_code(
                py,
                &CString::new(GLUE).map_err(|e| BridgeError::Io {
                    path: "the highway-env glue".to_owned(),
                    message: e.to_string(),
                })?,
                c"oodwatch_highway_glue.py",
                c"oodwatch_highway_glue",
            )
            .py_context(py, "loading the highway-env glue")?;
            let gym = py.import("gymnasium").py_context(py, "import gymnasium")?;
            py.import("highway_env")
                .py_context(py, "import highway_env")?;
            let config = PyDict::new(py);
            let set = |k: &str, v: Bound<'_, PyAny>| config.set_item(k, v);
            (|| -> PyResult<()> {
                set("simulation_frequency", hz.into_pyobject(py)?.into_any())?;
                set("policy_frequency", hz.into_pyobject(py)?.into_any())?;
                set(
                    "duration",
                    scenario.duration_s().into_pyobject(py)?.into_any(),
                )?;
                set(
                    "offroad_terminal",
                    false.into_pyobject(py)?.to_owned().into_any(),
                )?;
                let vehicles = world.traffic.vehicles.into_pyobject(py)?.into_any();
                if layout == "straight" {
                    set("lanes_count", road.lanes().into_pyobject(py)?.into_any())?;
                    set("vehicles_count", vehicles)?;
                } else {
                    set("initial_vehicle_count", vehicles)?;
                    set("spawn_probability", 0.0f64.into_pyobject(py)?.into_any())?;
                }
                Ok(())
            })()
            .py_context(py, "highway-env config")?;
            let kwargs = PyDict::new(py);
            kwargs
                .set_item("config", &config)
                .py_context(py, "config")?;
            let env = gym
                .call_method("make", (env_id,), Some(&kwargs))
                .py_context(py, &format!("gymnasium.make({env_id:?})"))?;
            let reset_kwargs = PyDict::new(py);
            reset_kwargs
                .set_item("seed", scenario.seed() % (1 << 31))
                .py_context(py, "seed")?;
            env.call_method("reset", (), Some(&reset_kwargs))
                .py_context(py, "env.reset")?;
            let d = world.traffic.driver;
            let driver = PyDict::new(py);
            for (k, v) in [
                ("max_accel_mps2", d.max_accel_mps2),
                ("comfort_decel_mps2", d.comfort_decel_mps2),
                ("min_gap_m", d.min_gap_m),
                ("time_headway_s", d.time_headway_s),
                ("politeness", d.politeness),
                ("change_threshold_mps2", d.change_threshold_mps2),
                ("safe_decel_mps2", d.safe_decel_mps2),
            ] {
                driver.set_item(k, v).py_context(py, "driver parameters")?;
            }
            let world = glue
                .getattr("World")
                .and_then(|w| {
                    w.call1((
                        &env,
                        layout,
                        road.lanes(),
                        road.lane_width_m(),
                        length_m,
                        half_m,
                        limit,
                        scenario.step_s(),
                        driver,
                    ))
                })
                .py_context(py, "building the scenario road")?;
            for v in &planned {
                let segment = match v.segment {
                    Segment::Road => "road",
                    Segment::Arm(arm) => arm.name(),
                };
                world
                    .call_method1(
                        "add",
                        (
                            v.id,
                            v.depart_s,
                            segment,
                            v.lane,
                            v.rear_m,
                            v.speed_mps,
                            v.desired_speed_mps,
                            v.length_m,
                            v.width_m,
                            v.turn.name(),
                            v.lane_changes,
                            v.placed,
                        ),
                    )
                    .py_context(py, &format!("adding vehicle {}", v.id))?;
            }
            Ok(Session {
                _env: env.unbind(),
                world: world.unbind(),
                step_s: scenario.step_s(),
                lane_width_m: road.lane_width_m(),
                lanes: road.lanes(),
                lane_changes: planned.iter().map(|v| (v.id, v.lane_changes)).collect(),
                lane_index: HashMap::new(),
                sideways: HashMap::new(),
            })
        })
        .map_err(external)?;
        self.session = Some(session);
        self.read().map_err(external)?;
        self.frame.index = 0;
        self.frame.time_s = 0.0;
        Ok(())
    }

    /// Reads every vehicle into the frame.
    fn read(&mut self) -> Result<(), BridgeError> {
        let s = self.session.as_mut().ok_or(NOT_STARTED)?;
        let rows: Vec<(u32, f64, f64, f64, f64, String, LaneIndex)> = Python::attach(|py| {
            s.world
                .bind(py)
                .call_method0("snapshot")
                .and_then(|r| r.extract())
                .py_context(py, "reading the vehicles")
        })?;
        s.lane_index.clear();
        let mut agents = Vec::with_capacity(rows.len());
        for (id, x_m, y_m, heading, speed, lane, index) in rows {
            agents.push(AgentState {
                id,
                x_m,
                y_m,
                heading_rad: wrap_angle(heading),
                speed_mps: speed.max(0.0),
                lane: self.lanes.id(&lane),
            });
            s.lane_index.insert(id, index);
        }
        agents.sort_by_key(|a| a.id);
        self.frame.agents = agents;
        Ok(())
    }

    /// One step of the environment's dynamics (`World.step`), then the deviations'
    /// sideways placement, arrivals and exits.
    fn advance(&mut self) -> Result<(), BridgeError> {
        let s = self.session.as_mut().ok_or(NOT_STARTED)?;
        let time_s = (self.frame.index + 1) as f64 * s.step_s;
        Python::attach(|py| -> Result<(), BridgeError> {
            let world = s.world.bind(py);
            for a in &self.active {
                let Some(v) = world.call_method1("vehicle", (a.agent,)).ok() else {
                    continue;
                };
                let brake = match a.action {
                    Action::Braking { decel_mps2 } => Some(decel_mps2),
                    Action::Lateral { .. } => None,
                };
                if brake.is_some() {
                    v.setattr("brake_mps2", brake).py_context(py, "braking")?;
                }
            }
            world
                .call_method0("step")
                .py_context(py, "stepping the environment")?;
            for a in &self.active {
                let Action::Lateral { .. } = a.action else {
                    continue;
                };
                let Some((lane, reached)) = s.sideways.get_mut(&a.agent) else {
                    continue;
                };
                let side = a.lateral_step_m(s.step_s);
                *reached += side;
                let speed = self
                    .frame
                    .agent(a.agent)
                    .map_or(1.0, |st| st.speed_mps.max(0.1));
                let tilt = side.atan2(speed * s.step_s);
                world
                    .call_method1("move_sideways", (a.agent, *reached, tilt, lane.clone()))
                    .py_context(py, "moving a vehicle sideways")?;
            }
            world
                .call_method1("spawn_due", (time_s,))
                .py_context(py, "inserting arrivals")?;
            world
                .call_method0("remove_finished")
                .py_context(py, "removing vehicles at the road end")?;
            Ok(())
        })?;
        self.frame.index += 1;
        self.frame.time_s =
            self.frame.index as f64 * self.session.as_ref().ok_or(NOT_STARTED)?.step_s;
        self.read()
    }

    /// Advances the deviations' clocks and ends those that are over.
    fn age_deviations(&mut self) -> Result<(), BridgeError> {
        let s = self.session.as_mut().ok_or(NOT_STARTED)?;
        let mut keep = Vec::with_capacity(self.active.len());
        for mut a in std::mem::take(&mut self.active) {
            a.elapsed_s += s.step_s;
            let present = self.frame.agent(a.agent).is_some();
            if present && !a.finished() {
                keep.push(a);
                continue;
            }
            let sideways = s.sideways.remove(&a.agent);
            if !present {
                continue;
            }
            let lane_changes = s.lane_changes.get(&a.agent).copied().unwrap_or(true);
            Python::attach(|py| -> Result<(), BridgeError> {
                let world = s.world.bind(py);
                match (a.action, sideways) {
                    (Action::Braking { .. }, _) => world
                        .call_method1("vehicle", (a.agent,))
                        .and_then(|v| v.setattr("brake_mps2", py.None()))
                        .py_context(py, "ending braking"),
                    (Action::Lateral { total_m }, Some((lane, reached))) => {
                        let changed =
                            (total_m.abs() - s.lane_width_m).abs() < LANE_WIDTH_TOLERANCE_M;
                        let (lane, offset) = if changed {
                            let next = lane.2 + total_m.signum() as i64;
                            ((lane.0, lane.1, next), reached - total_m)
                        } else {
                            (lane, reached)
                        };
                        world
                            .call_method1("settle", (a.agent, lane, offset, lane_changes))
                            .py_context(py, "ending a sideways move")
                            .map(drop)
                    }
                    (Action::Lateral { .. }, None) => Ok(()),
                }
            })?;
        }
        self.active = keep;
        Ok(())
    }
}

impl TrafficBackend for HighwayEnvBackend {
    fn kind(&self) -> sim::BackendKind {
        sim::BackendKind::HighwayEnv
    }

    fn reset(&mut self, scenario: &Scenario) -> Result<(), BackendError> {
        self.session = None;
        self.active.clear();
        self.frame = Frame::default();
        self.lanes = LaneTable::default();
        let started = self.start(scenario);
        if started.is_err() {
            self.session = None;
        }
        started
    }

    fn step(&mut self) -> Result<(), BackendError> {
        if self.session.is_none() {
            return Err(BackendError::NotReset);
        }
        self.advance().map_err(external)?;
        self.age_deviations().map_err(external)
    }

    fn command_ego(&mut self, command: EgoCommand) -> Result<(), BackendError> {
        let Some(s) = self.session.as_ref() else {
            return Err(BackendError::NotReset);
        };
        let (speed, accel) = match longitudinal(command)? {
            Longitudinal::Driver => (None, None),
            Longitudinal::Speed(v) => (Some(v), None),
            Longitudinal::Accel(a) => (None, Some(a)),
        };
        Python::attach(|py| {
            let ego = s
                .world
                .bind(py)
                .call_method1("vehicle", (EGO_ID,))
                .py_context(py, "the ego")?;
            ego.setattr("speed_command", speed)
                .and_then(|()| ego.setattr("accel_command", accel))
                .py_context(py, "commanding the ego")
        })
        .map_err(external)
    }

    fn inject(&mut self, deviation: &Deviation) -> Result<(), BackendError> {
        let Some(s) = self.session.as_mut() else {
            return Err(BackendError::NotReset);
        };
        let mut active = Active::start(deviation, s.lane_width_m)?;
        let agent = active.agent;
        let state = self
            .frame
            .agent(agent)
            .ok_or(BackendError::UnknownAgent(agent))?;
        active.base_heading_rad = state.heading_rad;
        let lane = s
            .lane_index
            .get(&agent)
            .cloned()
            .ok_or(BackendError::UnknownAgent(agent))?;
        if let DeviationKind::LateLaneChange { direction } = deviation.kind {
            let target = match direction {
                Side::Left => lane.2 + 1,
                Side::Right => lane.2 - 1,
            };
            let straight = lane.0 == "start" || lane.0.starts_with("e:");
            if !straight || !(0..i64::from(s.lanes)).contains(&target) {
                return Err(BackendError::NotApplicable {
                    agent,
                    kind: deviation.kind.name(),
                    reason: format!(
                        "no lane {target} beside lane {}>{}:{}",
                        lane.0, lane.1, lane.2
                    ),
                });
            }
        }
        if let Action::Lateral { .. } = active.action {
            let offset_m = Python::attach(|py| {
                s.world
                    .bind(py)
                    .call_method1("offset", (agent,))
                    .and_then(|o| o.extract::<f64>())
                    .py_context(py, "the lateral offset")
            })
            .map_err(external)?;
            s.sideways.insert(agent, (lane, offset_m));
        }
        self.active.retain(|a| a.agent != agent);
        self.active.push(active);
        Ok(())
    }

    fn frame(&self) -> &Frame {
        &self.frame
    }

    fn lane_name(&self, lane: LaneId) -> Option<&str> {
        self.lanes.name(lane)
    }

    fn agent_size(&self, id: u32) -> Option<Size> {
        self.frame.agent(id)?;
        self.sizes.get(&id).copied()
    }
}
