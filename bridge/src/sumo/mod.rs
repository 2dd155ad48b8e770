//! The SUMO backend: the scenario's road built with `netconvert`, its traffic
//! written as a routes file, stepped through libsumo, every vehicle read through
//! subscriptions.
//!
//! libsumo holds one simulation per process, so a [`SumoBackend`] owns it from
//! `reset` until it is closed or dropped; another backend resetting meanwhile waits
//! when the owner runs in another thread, and takes the simulation over when it runs
//! in the same thread (see `lock.rs`).
//!
//! Behavioural deviations: `braking` lowers the target speed each step;
//! `lateral-drift` and `late-lane-change` move the vehicle sideways with
//! `moveToXY` along a smoothstep profile while it keeps its speed, and SUMO keeps
//! the lateral offset afterwards. Lane changes of the driver model take
//! `traffic.driver.lane_change_s` (SUMO's `--lanechange.duration`), so no vehicle
//! jumps between lanes.

mod files;
mod libsumo;
mod lock;

use std::collections::HashMap;
use std::path::PathBuf;

use scenarios::{Deviation, EGO_ID, Scenario};
use sim::{AgentState, BackendError, EgoCommand, Frame, LaneId, Size, TrafficBackend};

use crate::error::BridgeError;
use crate::world::{Action, Active, LaneTable, Longitudinal, longitudinal, wrap_angle};
use crate::{doctor, python};
use libsumo::{Libsumo, Raw};
use lock::{Claim, SumoLock};

pub(crate) use files::box_half_m;

pub(crate) const NAME: &str = "sumo";

/// The error of a call before `reset` started a simulation.
const NOT_STARTED: BridgeError = BridgeError::NotStarted { backend: NAME };
/// SUMO speed mode with every check on (its default).
const SPEED_MODE_DEFAULT: i64 = 31;
/// Speed mode that follows commanded speeds exactly.
const SPEED_MODE_OBEY: i64 = 0;
/// Speed mode of a braking deviation: checks on, except the deceleration limit.
const SPEED_MODE_BRAKING: i64 = 27;
/// Lane-change mode without discretionary changes (strategic ones only).
const LANE_CHANGE_MODE_KEEP: i64 = 257;

struct Session {
    sumo: Libsumo,
    dir: PathBuf,
    step_s: f64,
    lane_width_m: f64,
    raw: HashMap<u32, Raw>,
    lock: SumoLock,
}

/// SUMO through libsumo, as a [`TrafficBackend`].
#[derive(Default)]
pub struct SumoBackend {
    session: Option<Session>,
    frame: Frame,
    lanes: LaneTable,
    sizes: HashMap<u32, Size>,
    ego_command: Option<Longitudinal>,
    active: Vec<Active>,
}

impl std::fmt::Debug for SumoBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SumoBackend")
            .field("running", &self.session.is_some())
            .field("time_s", &self.frame.time_s)
            .finish_non_exhaustive()
    }
}

fn external(e: BridgeError) -> BackendError {
    e.into_backend(NAME)
}

impl SumoBackend {
    /// A backend with no simulation yet.
    ///
    /// # Errors
    ///
    /// [`BridgeError::Missing`] when the environment, libsumo or netconvert is not
    /// installed (naming the command that installs them).
    pub fn new() -> Result<SumoBackend, BridgeError> {
        python::require(NAME)?;
        doctor::sumo_tool("netconvert")?;
        Ok(SumoBackend::default())
    }

    /// Stops the simulation and removes its files; `reset` starts a new one.
    ///
    /// # Errors
    ///
    /// A Python error from `libsumo.close`.
    pub fn close(&mut self) -> Result<(), BridgeError> {
        self.frame = Frame::default();
        self.active.clear();
        match self.session.take() {
            None => Ok(()),
            Some(s) => {
                let closed = if s.lock.is_current() {
                    s.sumo.close()
                } else {
                    Ok(())
                };
                let _ = std::fs::remove_dir_all(&s.dir);
                closed
            }
        }
    }

    fn start(&mut self, scenario: &Scenario) -> Result<(), BackendError> {
        let world = sim::backend::simulated(NAME, scenario)?;
        // `[backend.sumo]` was validated with the scenario: `step_length_s`, when
        // given, equals `scenario.step_s`, the step SUMO runs at.
        let junction = scenario.backends().sumo.junction;
        if let scenarios::Road::Straight(r) = &world.road
            && r.periodic
        {
            return Err(BackendError::Unsupported {
                backend: NAME,
                reason: "periodic roads (SUMO vehicles leave at the end of the road)".into(),
            });
        }
        self.close().map_err(external)?;
        let (lock, claim) = SumoLock::acquire();
        if claim == Claim::TakenOver {
            // The previous owner in this thread is left with a closed simulation.
            Libsumo::close_any().map_err(external)?;
        }
        let home = doctor::sumo_home().map_err(external)?;
        let netconvert = doctor::sumo_tool("netconvert").map_err(external)?;
        let dir = unique_dir().map_err(external)?;
        let net = files::build_network(scenario, world, junction, &dir, &netconvert, &home)
            .map_err(external)?;
        let plan = crate::plan::plan(scenario, world);
        let routes = files::write(&dir, "routes.rou.xml", &files::routes_xml(world, &plan))
            .map_err(external)?;
        self.sizes = plan
            .iter()
            .map(|v| {
                let size = Size {
                    length_m: v.length_m,
                    width_m: v.width_m,
                };
                (v.id, size)
            })
            .collect();
        let driver = world.traffic.driver;
        let args: Vec<String> = [
            "sumo".to_owned(),
            "--net-file".into(),
            net.display().to_string(),
            "--route-files".into(),
            routes.display().to_string(),
            "--step-length".into(),
            scenario.step_s().to_string(),
            "--seed".into(),
            (scenario.seed() % 2_147_483_647).to_string(),
            "--lanechange.duration".into(),
            driver.lane_change_s.to_string(),
            "--collision.action".into(),
            "warn".into(),
            "--time-to-teleport".into(),
            "-1".into(),
            "--default.speeddev".into(),
            "0".into(),
            "--no-step-log".into(),
            "true".into(),
            "--no-warnings".into(),
            "true".into(),
        ]
        .into();
        let sumo = Libsumo::start(&args).map_err(external)?;
        self.session = Some(Session {
            sumo,
            dir,
            step_s: scenario.step_s(),
            lane_width_m: world.road.lane_width_m(),
            raw: HashMap::new(),
            lock,
        });
        // SUMO inserts the vehicles departing at 0 during its first step: that state
        // is frame 0.
        self.advance().map_err(external)?;
        self.frame.index = 0;
        self.frame.time_s = 0.0;
        let placed: Vec<u32> = plan.iter().filter(|v| v.placed).map(|v| v.id).collect();
        let session = self.session.as_ref().ok_or(NOT_STARTED).map_err(external)?;
        for v in plan.iter().filter(|v| v.placed && !v.lane_changes) {
            session
                .sumo
                .call(
                    "vehicle",
                    "setLaneChangeMode",
                    (v.id.to_string(), LANE_CHANGE_MODE_KEEP),
                )
                .map_err(external)?;
        }
        if let Some(&missing) = placed.iter().find(|id| self.frame.agent(**id).is_none()) {
            return Err(external(BridgeError::NotInserted { agent: missing }));
        }
        Ok(())
    }

    /// One SUMO step and the frame it leaves.
    fn advance(&mut self) -> Result<(), BridgeError> {
        let s = self.session.as_mut().ok_or(NOT_STARTED)?;
        s.sumo.step()?;
        let raw = s.sumo.vehicles()?;
        let mut agents = Vec::with_capacity(raw.len());
        s.raw.clear();
        for r in raw {
            if r.speed_mps < 0.0 {
                // Reported as INVALID_DOUBLE_VALUE: the vehicle is not on the network.
                continue;
            }
            let heading_rad = sumo_heading(r.angle_deg);
            let half = self.sizes.get(&r.id).map_or(2.3, |s| s.length_m / 2.0);
            agents.push(AgentState {
                id: r.id,
                x_m: r.front.0 - half * heading_rad.cos(),
                y_m: r.front.1 - half * heading_rad.sin(),
                heading_rad,
                speed_mps: r.speed_mps.max(0.0),
                lane: self.lanes.id(&r.lane_id),
            });
            s.raw.insert(r.id, r);
        }
        agents.sort_by_key(|a| a.id);
        self.frame.agents = agents;
        self.frame.index += 1;
        self.frame.time_s = self.frame.index as f64 * s.step_s;
        Ok(())
    }

    /// Sends the ego command and the active deviations for the coming step.
    fn apply(&mut self) -> Result<(), BridgeError> {
        let s = self.session.as_ref().ok_or(NOT_STARTED)?;
        let ego = EGO_ID.to_string();
        if let (Some(cmd), Some(state)) = (self.ego_command, s.raw.get(&EGO_ID)) {
            let target = match cmd {
                Longitudinal::Driver => None,
                Longitudinal::Speed(v) => Some(v),
                Longitudinal::Accel(a) => Some((state.speed_mps + a * s.step_s).max(0.0)),
            };
            match target {
                Some(v) => s.sumo.call("vehicle", "setSpeed", (ego.as_str(), v))?,
                None => {
                    s.sumo.call(
                        "vehicle",
                        "setSpeedMode",
                        (ego.as_str(), SPEED_MODE_DEFAULT),
                    )?;
                    s.sumo.call("vehicle", "setSpeed", (ego.as_str(), -1.0))?;
                    self.ego_command = None;
                }
            }
        }
        for a in &self.active {
            let Some(r) = s.raw.get(&a.agent) else {
                continue;
            };
            let id = a.agent.to_string();
            match a.action {
                Action::Braking { decel_mps2 } => {
                    let v = (r.speed_mps - decel_mps2 * s.step_s).max(0.0);
                    s.sumo.call("vehicle", "setSpeed", (id.as_str(), v))?;
                }
                Action::Lateral { .. } => {
                    let heading = a.base_heading_rad;
                    let forward = r.speed_mps * s.step_s;
                    let side = a.lateral_step_m(s.step_s);
                    let (c, sn) = (heading.cos(), heading.sin());
                    let x = r.front.0 + forward * c - side * sn;
                    let y = r.front.1 + forward * sn + side * c;
                    let tilt = side.atan2(forward.max(1e-3));
                    let angle = 90.0 - (heading + tilt).to_degrees();
                    s.sumo.call(
                        "vehicle",
                        "moveToXY",
                        (
                            id.as_str(),
                            r.road_id.as_str(),
                            r.lane_index,
                            x,
                            y,
                            angle,
                            2,
                        ),
                    )?;
                }
            }
        }
        Ok(())
    }

    /// Advances the deviations' clocks and ends those that are over.
    fn age_deviations(&mut self) -> Result<(), BridgeError> {
        let s = self.session.as_ref().ok_or(NOT_STARTED)?;
        let mut keep = Vec::with_capacity(self.active.len());
        for mut a in std::mem::take(&mut self.active) {
            a.elapsed_s += s.step_s;
            let present = s.raw.contains_key(&a.agent);
            if a.finished() || !present {
                if present && matches!(a.action, Action::Braking { .. }) {
                    let id = a.agent.to_string();
                    s.sumo
                        .call("vehicle", "setSpeedMode", (id.as_str(), SPEED_MODE_DEFAULT))?;
                    s.sumo.call("vehicle", "setSpeed", (id.as_str(), -1.0))?;
                }
            } else {
                keep.push(a);
            }
        }
        self.active = keep;
        Ok(())
    }
}

/// Heading (radians counter-clockwise from +x) of a SUMO angle (degrees clockwise
/// from north).
fn sumo_heading(angle_deg: f64) -> f64 {
    wrap_angle(std::f64::consts::FRAC_PI_2 - angle_deg.to_radians())
}

fn unique_dir() -> Result<PathBuf, BridgeError> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!(
        "oodwatch-sumo-{}-{}",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).map_err(|e| BridgeError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(dir)
}

impl Drop for SumoBackend {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

impl TrafficBackend for SumoBackend {
    fn kind(&self) -> sim::BackendKind {
        sim::BackendKind::Sumo
    }

    fn reset(&mut self, scenario: &Scenario) -> Result<(), BackendError> {
        self.ego_command = None;
        self.active.clear();
        self.frame = Frame::default();
        self.lanes = LaneTable::default();
        let started = self.start(scenario);
        if started.is_err() {
            let _ = self.close();
        }
        started
    }

    fn step(&mut self) -> Result<(), BackendError> {
        let Some(s) = self.session.as_ref() else {
            return Err(BackendError::NotReset);
        };
        if !s.lock.is_current() {
            return Err(external(BridgeError::SimulationTakenOver));
        }
        self.apply().map_err(external)?;
        self.advance().map_err(external)?;
        self.age_deviations().map_err(external)
    }

    fn command_ego(&mut self, command: EgoCommand) -> Result<(), BackendError> {
        let Some(s) = self.session.as_ref() else {
            return Err(BackendError::NotReset);
        };
        let ego = EGO_ID.to_string();
        let command = longitudinal(command)?;
        if command != Longitudinal::Driver {
            s.sumo
                .call("vehicle", "setSpeedMode", (ego.as_str(), SPEED_MODE_OBEY))
                .map_err(external)?;
        }
        if !s.raw.contains_key(&EGO_ID) {
            return Err(BackendError::UnknownAgent(EGO_ID));
        }
        self.ego_command = Some(command);
        Ok(())
    }

    fn inject(&mut self, deviation: &Deviation) -> Result<(), BackendError> {
        let Some(s) = self.session.as_ref() else {
            return Err(BackendError::NotReset);
        };
        let active = Active::start(deviation, s.lane_width_m)?;
        let agent = active.agent;
        let r = s.raw.get(&agent).ok_or(BackendError::UnknownAgent(agent))?;
        let kind = deviation.kind.name();
        if let scenarios::DeviationKind::LateLaneChange { direction } = deviation.kind {
            let not_applicable = |reason: String| BackendError::NotApplicable {
                agent,
                kind,
                reason,
            };
            if r.road_id.starts_with(':') {
                return Err(not_applicable("it is inside the intersection".into()));
            }
            let lanes = s.sumo.lane_count(&r.road_id).map_err(external)?;
            let target = match direction {
                scenarios::Side::Left => r.lane_index + 1,
                scenarios::Side::Right => r.lane_index - 1,
            };
            if !(0..lanes).contains(&target) {
                return Err(not_applicable(format!(
                    "no lane {target} on `{}` ({lanes} lanes)",
                    r.road_id
                )));
            }
        }
        if let Action::Braking { .. } = active.action {
            s.sumo
                .call(
                    "vehicle",
                    "setSpeedMode",
                    (agent.to_string(), SPEED_MODE_BRAKING),
                )
                .map_err(external)?;
        }
        let mut active = active;
        active.base_heading_rad = sumo_heading(r.angle_deg);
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
