//! The validated scenario: every value here has passed [`Scenario::from_spec`].
//!
//! Fields of [`Scenario`] are private and exposed through accessors, so a
//! `Scenario` can only come out of validation. The parts it hands out (`Road`,
//! `Traffic`, …) are plain data with public fields, read through shared references.

use std::fmt;
use std::path::PathBuf;

use crate::drivers::{DriverModel, DriverParams};
use crate::perception::Perception;
use crate::recordings::{EgoRule, RecordingSet};

/// Agent id of the ego vehicle. Placed agents have ids from 1; background vehicles
/// get the ids after the largest placed id, in the order they appear.
pub const EGO_ID: u32 = 0;

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub(crate) name: String,
    pub(crate) description: String,
    pub(crate) seed: u64,
    pub(crate) duration_s: f64,
    pub(crate) step_s: f64,
    pub(crate) sampling: Sampling,
    pub(crate) source: Source,
    pub(crate) monitor: Monitor,
    pub(crate) deviations: Vec<Deviation>,
    pub(crate) ood_onset: Option<OodOnset>,
    pub(crate) backends: BackendOptions,
    pub(crate) perception: Perception,
    pub(crate) recordings: Option<RecordingSet>,
}

impl Scenario {
    /// Short name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// One-line description.
    pub fn description(&self) -> &str {
        &self.description
    }
    /// Seed of every random source in the run.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// The same scenario with another seed (any seed is valid). For a recording
    /// set, the seed also picks the recording replayed
    /// ([`RecordingSet::of_seed`]).
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        if let (Some(r), Source::Replay(replay)) = (
            self.recordings.as_ref().and_then(|set| set.of_seed(seed)),
            &mut self.source,
        ) {
            replay.file.clone_from(&r.file);
            replay.start_s = r.start_s;
            replay.end_s = r.end_s;
            replay.ego = r.ego;
            self.duration_s = r.duration_s();
        }
        self
    }
    /// The recording set, when the scenario replays one (`replay.files`); its
    /// [`replay`](Self::replay) is then the recording of the current seed.
    pub fn recording_set(&self) -> Option<&RecordingSet> {
        self.recordings.as_ref()
    }
    /// Length of the run in seconds (simulated, or replayed from the recording).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }
    /// Simulation step in seconds.
    pub fn step_s(&self) -> f64 {
        self.step_s
    }
    /// Number of simulation steps in the run (the duration rounded down to steps).
    pub fn steps(&self) -> u64 {
        crate::time::whole_steps(self.duration_s, self.step_s)
    }
    /// Prediction sampling.
    pub fn sampling(&self) -> &Sampling {
        &self.sampling
    }
    /// Simulation steps per prediction frame (at least 1).
    pub fn steps_per_frame(&self) -> u64 {
        (self.sampling.frame_step_s / self.step_s).round() as u64
    }
    /// Where the traffic comes from.
    pub fn source(&self) -> &Source {
        &self.source
    }
    /// Road, traffic, ego and placed agents, when the traffic is simulated.
    pub fn simulated(&self) -> Option<&Simulated> {
        match &self.source {
            Source::Simulated(s) => Some(s.as_ref()),
            Source::Replay(_) => None,
        }
    }
    /// The recording, when the traffic is replayed.
    pub fn replay(&self) -> Option<&Replay> {
        match &self.source {
            Source::Replay(r) => Some(r),
            Source::Simulated(_) => None,
        }
    }
    /// Which agents the monitor predicts.
    pub fn monitor(&self) -> &Monitor {
        &self.monitor
    }
    /// The same scenario with the monitor watching as `monitor` says. The ids a
    /// [`Monitor::Target`] or [`Monitor::Agents`] names are not checked here.
    #[must_use]
    pub fn with_monitor(mut self, monitor: Monitor) -> Self {
        self.monitor = monitor;
        self
    }
    /// Injected deviations, sorted by start time.
    pub fn deviations(&self) -> &[Deviation] {
        &self.deviations
    }
    /// Ground-truth onset of out-of-distribution driving at a fixed time, if the
    /// scenario has one (`None` too for an onset derived from the world: see
    /// [`Scenario::ood_onset`]).
    pub fn ood_onset_s(&self) -> Option<f64> {
        match self.ood_onset {
            Some(OodOnset::At(t)) => Some(t),
            _ => None,
        }
    }
    /// Ground-truth onset of out-of-distribution driving, fixed or derived.
    pub fn ood_onset(&self) -> Option<OodOnset> {
        self.ood_onset
    }
    /// Whether the scenario has out-of-distribution driving (an onset of either kind).
    pub fn is_ood(&self) -> bool {
        self.ood_onset.is_some()
    }
    /// Options for specific backends (`[backend.native]`, `[backend.sumo]`,
    /// `[backend.highway_env]`), validated.
    pub fn backends(&self) -> &BackendOptions {
        &self.backends
    }
    /// How the monitor observes the other agents (`[perception]`).
    pub fn perception(&self) -> &Perception {
        &self.perception
    }
    /// The same scenario observed through another tracker model.
    #[must_use]
    pub fn with_perception(mut self, perception: Perception) -> Self {
        self.perception = perception;
        self
    }
}

/// A sampling preset named after a dataset of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// 0.5 s frames, 6 history, 6 future.
    Apolloscape,
    /// 0.2 s frames, 15 history, 25 future.
    Ngsim,
    /// 0.5 s frames, 4 history, 12 future.
    Nuscenes,
}

impl Preset {
    /// All presets.
    pub const ALL: [Preset; 3] = [Preset::Apolloscape, Preset::Ngsim, Preset::Nuscenes];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Apolloscape => "apolloscape",
            Preset::Ngsim => "ngsim",
            Preset::Nuscenes => "nuscenes",
        }
    }

    /// `(frame_step_s, history_frames, future_frames)`.
    pub fn values(self) -> (f64, usize, usize) {
        match self {
            Preset::Apolloscape => (0.5, 6, 6),
            Preset::Ngsim => (0.2, 15, 25),
            Preset::Nuscenes => (0.5, 4, 12),
        }
    }
}

/// Prediction sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// The preset the values came from, if any.
    pub preset: Option<Preset>,
    /// Time between two prediction frames; a multiple of the simulation step.
    pub frame_step_s: f64,
    /// History length L_I in frames, at least 1.
    pub history_frames: usize,
    /// Prediction horizon L_O in frames, at least 1.
    pub future_frames: usize,
}

/// One of the four intersection arms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Arm {
    /// Vehicles coming from the west travel east (+x).
    West,
    /// Vehicles coming from the south travel north (+y).
    South,
    /// Vehicles coming from the east travel west.
    East,
    /// Vehicles coming from the north travel south.
    North,
}

impl Arm {
    /// All arms, counter-clockwise from the west.
    pub const ALL: [Arm; 4] = [Arm::West, Arm::South, Arm::East, Arm::North];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Arm::West => "west",
            Arm::South => "south",
            Arm::East => "east",
            Arm::North => "north",
        }
    }
}

/// A movement through an intersection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Turn {
    /// Left turn (from the leftmost lane).
    Left,
    /// Straight on (from any lane).
    Straight,
    /// Right turn (from the rightmost lane).
    Right,
}

impl Turn {
    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Turn::Left => "left",
            Turn::Straight => "straight",
            Turn::Right => "right",
        }
    }
}

/// When out-of-distribution driving begins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OodOnset {
    /// At this time.
    At(f64),
    /// When the intersection first shapes the motion of a watched agent: the
    /// first frame in which an agent the monitor watches is in the box, or on its
    /// approach within its decision distance of the stop line (where a driver
    /// slows for a turn or stops without the right of way). Derived from the world
    /// as it runs (`sim::onset`), so it differs from seed to seed.
    Junction,
}

/// The road layout. Lane 0 is the rightmost lane; traffic drives on the right.
#[derive(Clone, Debug, PartialEq)]
pub enum Road {
    /// A straight multi-lane one-way road along +x.
    Straight(StraightRoad),
    /// A four-way intersection centred at the origin.
    Intersection(IntersectionRoad),
    /// A straight multi-lane road along +x that becomes the west arm of an
    /// intersection.
    StraightToIntersection(StraightToIntersection),
}

impl Road {
    /// Lanes per direction.
    pub fn lanes(&self) -> u32 {
        match self {
            Road::Straight(r) => r.lanes,
            Road::Intersection(r) => r.lanes,
            Road::StraightToIntersection(r) => r.lanes,
        }
    }
    /// Lane width.
    pub fn lane_width_m(&self) -> f64 {
        match self {
            Road::Straight(r) => r.lane_width_m,
            Road::Intersection(r) => r.lane_width_m,
            Road::StraightToIntersection(r) => r.lane_width_m,
        }
    }
    /// Layout name as written in scenario files.
    pub fn layout_name(&self) -> &'static str {
        match self {
            Road::Straight(_) => "straight",
            Road::Intersection(_) => "intersection",
            Road::StraightToIntersection(_) => "straight-to-intersection",
        }
    }
}

/// A straight multi-lane road.
#[derive(Clone, Debug, PartialEq)]
pub struct StraightRoad {
    /// Lanes, at least 1.
    pub lanes: u32,
    /// Lane width.
    pub lane_width_m: f64,
    /// Length.
    pub length_m: f64,
    /// Whether vehicles leaving the end re-enter at the start.
    pub periodic: bool,
    /// Speed limit.
    pub speed_limit_mps: f64,
}

/// A four-way intersection.
#[derive(Clone, Debug, PartialEq)]
pub struct IntersectionRoad {
    /// Lanes per direction on every arm, at least 1.
    pub lanes: u32,
    /// Lane width.
    pub lane_width_m: f64,
    /// Length of each arm from the intersection box.
    pub arm_length_m: f64,
    /// Speed limit.
    pub speed_limit_mps: f64,
}

/// A straight road that reaches an intersection.
#[derive(Clone, Debug, PartialEq)]
pub struct StraightToIntersection {
    /// Lanes per direction, at least 1.
    pub lanes: u32,
    /// Lane width.
    pub lane_width_m: f64,
    /// Length of the straight road before the west arm (lane changes allowed).
    pub approach_length_m: f64,
    /// Length of each arm from the intersection box (no lane changes).
    pub arm_length_m: f64,
    /// Speed limit.
    pub speed_limit_mps: f64,
}

/// A normal distribution truncated at two standard deviations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normal {
    /// Mean.
    pub mean: f64,
    /// Standard deviation, non-negative.
    pub std: f64,
}

/// A closed interval `[min, max]` sampled uniformly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub min: f64,
    /// Upper bound, at least `min`.
    pub max: f64,
}

/// Turning weights at intersections; non-negative and summing to one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnRatios {
    /// Share of left turns.
    pub left: f64,
    /// Share going straight.
    pub straight: f64,
    /// Share of right turns.
    pub right: f64,
}

/// Background traffic.
#[derive(Clone, Debug, PartialEq)]
pub struct Traffic {
    /// Vehicles on the road at the start.
    pub vehicles: u32,
    /// Vehicles per hour entering at each entry (straight road: over all lanes).
    pub inflow_vph: f64,
    /// Desired-speed distribution; its truncated support is positive.
    pub desired_speed_mps: Normal,
    /// Vehicle length.
    pub length_m: Range,
    /// Vehicle width.
    pub width_m: Range,
    /// Turning shares at intersections.
    pub turns: TurnRatios,
    /// The central driver parameters ([`DriverModel::central`]); what the SUMO and
    /// highway-env backends give every driver.
    pub driver: DriverParams,
    /// The driver population the native simulator draws each driver from.
    pub drivers: DriverModel,
}

/// Where a vehicle starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Intersection layouts: the arm it enters from; `None` on a straight road.
    pub arm: Option<Arm>,
    /// Lane index, 0 = rightmost.
    pub lane: u32,
    /// Distance from the start of the road or approach.
    pub position_m: f64,
}

/// The ego vehicle (agent id [`EGO_ID`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Ego {
    /// Start.
    pub placement: Placement,
    /// Initial speed.
    pub speed_mps: f64,
    /// Desired speed.
    pub desired_speed_mps: f64,
    /// Movement at the intersection.
    pub turn: Turn,
    /// Length.
    pub length_m: f64,
    /// Width.
    pub width_m: f64,
}

/// An explicitly placed background agent.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedAgent {
    /// Agent id, at least 1.
    pub id: u32,
    /// Start.
    pub placement: Placement,
    /// Initial speed.
    pub speed_mps: f64,
    /// Desired speed.
    pub desired_speed_mps: f64,
    /// Movement at the intersection.
    pub turn: Turn,
    /// Whether MOBIL may change its lane.
    pub lane_changes: bool,
    /// Length.
    pub length_m: f64,
    /// Width.
    pub width_m: f64,
}

/// Which agents the monitor predicts.
#[derive(Clone, Debug, PartialEq)]
pub enum Monitor {
    /// One agent (a placed agent, or a recorded one in a replay).
    Target {
        /// Its id.
        agent: u32,
    },
    /// Several agents, sorted, without repeats.
    Agents {
        /// Their ids.
        agents: Vec<u32>,
    },
    /// Every agent within a radius of the ego.
    Neighbours {
        /// The radius.
        radius_m: f64,
    },
    /// Every agent but the ego, wherever it is (`all = true`).
    All,
}

/// Where a scenario's traffic comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A traffic simulator builds it from the road, the traffic and the agents.
    Simulated(Box<Simulated>),
    /// It is read from a file of recorded trajectories.
    Replay(Replay),
}

/// What a simulator needs: the road, the background traffic, the ego and the
/// placed agents.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulated {
    /// The road layout.
    pub road: Road,
    /// Background traffic.
    pub traffic: Traffic,
    /// The ego vehicle.
    pub ego: Ego,
    /// Explicitly placed agents, sorted by id.
    pub agents: Vec<PlacedAgent>,
}

impl Simulated {
    /// The first id given to background vehicles.
    pub fn first_background_id(&self) -> u32 {
        self.agents.last().map_or(EGO_ID, |a| a.id) + 1
    }
}

/// The layout of a trajectory file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayFormat {
    /// The public NGSIM trajectory CSV (feet, 0.1 s frames, a header line).
    Ngsim,
    /// The ApolloScape trajectory text (metres, 0.5 s frames, whitespace-separated).
    Apolloscape,
    /// The `trajectories.csv` that `oodwatch run` writes.
    Oodwatch,
}

impl ReplayFormat {
    /// All formats.
    pub const ALL: [ReplayFormat; 3] = [
        ReplayFormat::Ngsim,
        ReplayFormat::Apolloscape,
        ReplayFormat::Oodwatch,
    ];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            ReplayFormat::Ngsim => "ngsim",
            ReplayFormat::Apolloscape => "apolloscape",
            ReplayFormat::Oodwatch => "oodwatch",
        }
    }
}

/// A file of recorded trajectories and the part of it a run replays. Times are
/// recording times: `Frame_ID × 0.1 s` (NGSIM), `frame_id × 0.5 s` (ApolloScape),
/// the `time_s` column (oodwatch).
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    /// The data file (resolved against the scenario file's folder).
    pub file: PathBuf,
    /// Its layout.
    pub format: ReplayFormat,
    /// Recording time of the run's first frame (run time 0).
    pub start_s: f64,
    /// Recording time of its last frame; after `start_s`.
    pub end_s: f64,
    /// The recorded id of the vehicle that plays the ego (it appears as
    /// [`EGO_ID`] in frames), if any.
    pub ego: Option<u32>,
    /// ApolloScape object types kept (1 small vehicle, 2 big vehicle, 3
    /// pedestrian, 4 motorcyclist or bicyclist, 5 other); empty for other formats.
    pub object_types: Vec<u8>,
}

/// Left or right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Towards higher lane indices.
    Left,
    /// Towards lower lane indices.
    Right,
}

/// What a deviation does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DeviationKind {
    /// The agent drifts smoothly sideways inside its lane and stays there.
    LateralDrift {
        /// Final offset from the lane centre, positive to the left.
        offset_m: f64,
    },
    /// The agent brakes gently without a reason in traffic.
    Braking {
        /// Deceleration, positive.
        decel_mps2: f64,
    },
    /// The agent changes lane abruptly, over the deviation's duration.
    LateLaneChange {
        /// Towards which side.
        direction: Side,
    },
    /// Observation level: the monitor perturbs one frame of each history window.
    /// The world does not execute it.
    HistoryPerturbation {
        /// Size of the position perturbation.
        magnitude_m: f64,
    },
}

impl DeviationKind {
    /// Name as written in scenario files.
    pub fn name(&self) -> &'static str {
        match self {
            DeviationKind::LateralDrift { .. } => "lateral-drift",
            DeviationKind::Braking { .. } => "braking",
            DeviationKind::LateLaneChange { .. } => "late-lane-change",
            DeviationKind::HistoryPerturbation { .. } => "history-perturbation",
        }
    }

    /// Whether the traffic world executes it (as opposed to the monitor).
    pub fn is_behavioural(&self) -> bool {
        !matches!(self, DeviationKind::HistoryPerturbation { .. })
    }

    /// The magnitude in the kind's own unit (m, m/s², or ±1 lane).
    pub fn magnitude(&self) -> f64 {
        match *self {
            DeviationKind::LateralDrift { offset_m } => offset_m,
            DeviationKind::Braking { decel_mps2 } => decel_mps2,
            DeviationKind::LateLaneChange {
                direction: Side::Left,
            } => 1.0,
            DeviationKind::LateLaneChange {
                direction: Side::Right,
            } => -1.0,
            DeviationKind::HistoryPerturbation { magnitude_m } => magnitude_m,
        }
    }
}

/// An injected deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deviation {
    /// Start time, inside the run.
    pub time_s: f64,
    /// The deviating agent (a placed or recorded one); `None` only for a history
    /// perturbation of every watched agent.
    pub agent: Option<u32>,
    /// Duration, positive.
    pub duration_s: f64,
    /// What happens.
    pub kind: DeviationKind,
}

/// Options for specific backends, from the `[backend.*]` tables; an absent table
/// gives its backend's defaults. Every table is validated whichever backend runs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BackendOptions {
    /// `[backend.native]`.
    pub native: NativeOptions,
    /// `[backend.sumo]`.
    pub sumo: SumoOptions,
    /// `[backend.highway_env]`.
    pub highway_env: HighwayEnvOptions,
}

/// `[backend.native]`: the native simulator takes no options yet.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct NativeOptions {}

/// `[backend.sumo]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SumoOptions {
    /// `step_length_s` as written, if given; validation checked that it equals
    /// [`Scenario::step_s`], the step SUMO runs at (`--step-length`).
    pub step_length_s: Option<f64>,
    /// Junction control at the intersection centre.
    pub junction: SumoJunction,
}

/// Junction control at the intersection centre of a SUMO network (netconvert's
/// node `type`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SumoJunction {
    /// Priority roads: the west–east road has right of way (the default).
    #[default]
    Priority,
    /// A traffic light.
    TrafficLight,
    /// Right before left.
    RightBeforeLeft,
    /// An all-way stop.
    AllwayStop,
}

impl SumoJunction {
    /// All junction types.
    pub const ALL: [SumoJunction; 4] = [
        SumoJunction::Priority,
        SumoJunction::TrafficLight,
        SumoJunction::RightBeforeLeft,
        SumoJunction::AllwayStop,
    ];

    /// Name as written in scenario files, which is SUMO's node type.
    pub fn name(self) -> &'static str {
        match self {
            SumoJunction::Priority => "priority",
            SumoJunction::TrafficLight => "traffic_light",
            SumoJunction::RightBeforeLeft => "right_before_left",
            SumoJunction::AllwayStop => "allway_stop",
        }
    }
}

/// `[backend.highway_env]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HighwayEnvOptions {
    /// The gymnasium environment; `None` for the layout's default
    /// ([`HighwayEnvId::default_for`]). Validation checked that it is of the road's
    /// family ([`HighwayEnvId::family_for`]) when the road has one.
    pub env: Option<HighwayEnvId>,
}

/// A highway-env environment the backend can configure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HighwayEnvId {
    /// `highway-v0`, for straight roads (their default).
    HighwayV0,
    /// `highway-fast-v0`, for straight roads.
    HighwayFastV0,
    /// `intersection-v2`, for intersections (their default).
    IntersectionV2,
    /// `intersection-v1`, for intersections.
    IntersectionV1,
    /// `intersection-v0`, for intersections.
    IntersectionV0,
}

impl HighwayEnvId {
    /// All environments, the straight-road family first, each family's default first.
    pub const ALL: [HighwayEnvId; 5] = [
        HighwayEnvId::HighwayV0,
        HighwayEnvId::HighwayFastV0,
        HighwayEnvId::IntersectionV2,
        HighwayEnvId::IntersectionV1,
        HighwayEnvId::IntersectionV0,
    ];

    /// The gymnasium id, as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            HighwayEnvId::HighwayV0 => "highway-v0",
            HighwayEnvId::HighwayFastV0 => "highway-fast-v0",
            HighwayEnvId::IntersectionV2 => "intersection-v2",
            HighwayEnvId::IntersectionV1 => "intersection-v1",
            HighwayEnvId::IntersectionV0 => "intersection-v0",
        }
    }

    /// The environments that can run `road`: the highway family on a straight road,
    /// the intersection family at an intersection, none on a straight road into an
    /// intersection (highway-env has no such environment).
    pub fn family_for(road: &Road) -> &'static [HighwayEnvId] {
        match road {
            Road::Straight(_) => &Self::ALL[..2],
            Road::Intersection(_) => &Self::ALL[2..],
            Road::StraightToIntersection(_) => &[],
        }
    }

    /// The environment used for `road` when `env` is not given: the first of its
    /// family.
    pub fn default_for(road: &Road) -> Option<HighwayEnvId> {
        Self::family_for(road).first().copied()
    }
}

impl fmt::Display for Scenario {
    /// The one-line summary printed by `oodwatch scenarios validate`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.sampling;
        match &self.source {
            Source::Simulated(w) => write!(
                f,
                "{}: {} road, {} lane(s), ",
                self.name,
                w.road.layout_name(),
                w.road.lanes()
            )?,
            Source::Replay(r) => match &self.recordings {
                None => write!(
                    f,
                    "{}: replay of {} ({}) from {} s to {} s, ",
                    self.name,
                    r.file.display(),
                    r.format.name(),
                    r.start_s,
                    r.end_s
                )?,
                Some(set) => write!(
                    f,
                    "{}: replay of {} recording(s) ({}{}{}), seed {} replays {}: ",
                    self.name,
                    set.recordings.len(),
                    r.format.name(),
                    match &set.split {
                        Some(s) => format!(
                            ", the {} part of {} file(s) split by seed {}",
                            s.part.name(),
                            set.matched,
                            s.seed
                        ),
                        None => String::new(),
                    },
                    match set.too_short {
                        0 => String::new(),
                        n => format!(", {n} shorter than {} s left out", set.min_duration_s),
                    },
                    self.seed,
                    r.file.display()
                )?,
            },
        }
        write!(
            f,
            "{} s at {} s steps, frames every {} s (L_I={}, L_O={}), ",
            self.duration_s, self.step_s, s.frame_step_s, s.history_frames, s.future_frames,
        )?;
        match &self.source {
            Source::Simulated(w) => write!(f, "{} placed agent(s), ", w.agents.len())?,
            Source::Replay(r) => match (r.ego, self.recordings.as_ref().and_then(|s| s.ego)) {
                (Some(id), Some(EgoRule::Longest)) => {
                    write!(f, "ego vehicle {id} (the longest recorded), ")?;
                }
                (Some(id), _) => write!(f, "ego vehicle {id}, ")?,
                (None, _) => write!(f, "no ego, ")?,
            },
        }
        write!(
            f,
            "{} deviation(s), OOD onset {}",
            self.deviations.len(),
            match self.ood_onset {
                Some(OodOnset::At(t)) => format!("{t} s"),
                Some(OodOnset::Junction) =>
                    "when the junction shapes a watched agent's motion".to_owned(),
                None => "none".to_owned(),
            }
        )?;
        if !self.perception.is_exact() {
            write!(
                f,
                ", observed with position noise {} m",
                self.perception.position_noise_m
            )?;
        }
        Ok(())
    }
}
