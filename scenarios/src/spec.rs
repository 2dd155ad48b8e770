//! The raw, unvalidated form of a scenario file, exactly as serde reads it.
//!
//! Every table denies unknown fields. Optional fields are `Option` so that validation
//! can tell "absent" from "given" and report fields that do not apply to the chosen
//! layout or deviation kind. Nothing here is checked beyond its type; see
//! [`Scenario::from_spec`](crate::Scenario::from_spec) for the rules.

use serde::Deserialize;

use crate::spread::Spread;

/// A whole scenario file.
///
/// A scenario is either simulated (`[road]` and `[ego]` given, `[traffic]` and
/// `[[agents]]` optional) or a replay of recorded traffic (`[replay]` given, none of
/// those four).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// `[scenario]`: identity and timing.
    pub scenario: HeaderSpec,
    /// `[sampling]`: how frames are sampled for prediction.
    #[serde(default)]
    pub sampling: SamplingSpec,
    /// `[replay]`: recorded traffic to replay instead of simulating.
    pub replay: Option<ReplaySpec>,
    /// `[road]`: the road layout (simulated scenarios).
    pub road: Option<RoadSpec>,
    /// `[traffic]`: background traffic (simulated scenarios).
    pub traffic: Option<TrafficSpec>,
    /// `[ego]`: the ego vehicle (simulated scenarios).
    pub ego: Option<EgoSpec>,
    /// `[[agents]]`: explicitly placed background agents.
    #[serde(default)]
    pub agents: Vec<AgentSpec>,
    /// `[monitor]`: which agents the monitor predicts.
    pub monitor: MonitorSpec,
    /// `[[deviations]]`: injected deviations.
    #[serde(default)]
    pub deviations: Vec<DeviationSpec>,
    /// `[ood]`: the ground-truth onset of out-of-distribution driving.
    #[serde(default)]
    pub ood: OodSpec,
    /// `[backend.*]`: options for specific backends.
    #[serde(default)]
    pub backend: BackendSpec,
    /// `[perception]`: how the monitor observes the other agents (exact when absent).
    pub perception: Option<PerceptionSpec>,
}

/// `[perception]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionSpec {
    /// Stationary standard deviation of the position error per axis (a number, or a
    /// spread drawn per agent).
    pub position_noise_m: Option<Spread>,
    /// Correlation time of the position error.
    pub correlation_s: Option<f64>,
    /// Probability that an agent is missing from one monitor frame.
    pub dropout_prob: Option<f64>,
    /// `observed` (default) or `truth`.
    pub score_against: Option<String>,
}

/// `[scenario]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeaderSpec {
    /// Short name, used on the command line.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Seed of every random source in the run (a replay's traffic is the same for
    /// every seed).
    pub seed: u64,
    /// Simulated time in seconds (simulated scenarios; a replay lasts from
    /// `replay.start_s` to `replay.end_s`).
    pub duration_s: Option<f64>,
    /// Simulation step in seconds (default 0.1; for a replay, the frame step).
    pub step_s: Option<f64>,
}

/// `[replay]`: recorded trajectories, one file (`file`, a span of it) or a set of
/// files (`files`, each replayed whole).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplaySpec {
    /// The data file, relative to the scenario file.
    pub file: Option<String>,
    /// A recording set: file names or glob patterns, relative to the scenario file.
    pub files: Option<Vec<String>>,
    /// `ngsim`, `apolloscape` or `oodwatch`.
    pub format: String,
    /// Recording time at which the run starts (default 0; one file only).
    pub start_s: Option<f64>,
    /// Recording time at which the run ends (one file only, required there).
    pub end_s: Option<f64>,
    /// The recorded vehicle that plays the ego (its neighbours are predicted): an
    /// id (one file only), or the rule `"longest"`.
    pub ego: Option<ReplayEgoSpec>,
    /// `apolloscape`: object types kept (default 1 and 2, the vehicles).
    pub object_types: Option<Vec<i64>>,
    /// A recording set's split by file.
    pub split: Option<SplitSpec>,
    /// A recording set: recordings whose replayed span is shorter are left out.
    pub min_duration_s: Option<f64>,
}

/// `replay.ego`: a recorded id or the name of a rule.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ReplayEgoSpec {
    /// A recorded id.
    Id(i64),
    /// A rule: `"longest"`.
    Rule(String),
}

/// `replay.split = { part = .., validation = .., test = .., seed = .. }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplitSpec {
    /// `train`, `validation` or `test`.
    pub part: String,
    /// Share of the files in the validation part (default 0.2).
    pub validation: Option<f64>,
    /// Share of the files in the test part (default 0.2).
    pub test: Option<f64>,
    /// Seed of the shuffle (default 1).
    pub seed: Option<u64>,
}

/// `[sampling]`: a preset, explicit values, or a preset with overrides.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingSpec {
    /// `apolloscape`, `ngsim` or `nuscenes`.
    pub preset: Option<String>,
    /// Time between two prediction frames, a multiple of the simulation step.
    pub frame_step_s: Option<f64>,
    /// History length L_I in frames.
    pub history_frames: Option<i64>,
    /// Prediction horizon L_O in frames.
    pub future_frames: Option<i64>,
}

/// `[road]`; which fields apply depends on `layout`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// `straight`, `intersection` or `straight-to-intersection`.
    pub layout: String,
    /// Lanes per direction.
    pub lanes: i64,
    /// Lane width (default 3.5 m).
    pub lane_width_m: Option<f64>,
    /// Speed limit (default 30 m/s on straight roads, 14 m/s at intersections).
    pub speed_limit_mps: Option<f64>,
    /// `straight`: road length.
    pub length_m: Option<f64>,
    /// `straight`: vehicles leaving the end re-enter at the start.
    pub periodic: Option<bool>,
    /// Intersection layouts: length of each arm from the intersection box.
    pub arm_length_m: Option<f64>,
    /// `straight-to-intersection`: length of the straight road before the west arm.
    pub approach_length_m: Option<f64>,
}

/// `{ mean = .., std = .. }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
}

/// `{ min = .., max = .. }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// `{ left = .., straight = .., right = .. }`, relative weights.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurnsSpec {
    /// Weight of left turns.
    pub left: f64,
    /// Weight of going straight.
    pub straight: f64,
    /// Weight of right turns.
    pub right: f64,
}

/// `[traffic]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrafficSpec {
    /// Vehicles on the road at the start.
    pub vehicles: Option<i64>,
    /// Vehicles per hour entering at each entry (straight road: over all lanes).
    pub inflow_vph: Option<f64>,
    /// Desired-speed distribution (truncated at two standard deviations).
    pub desired_speed_mps: Option<NormalSpec>,
    /// Vehicle length, uniform.
    pub length_m: Option<RangeSpec>,
    /// Vehicle width, uniform.
    pub width_m: Option<RangeSpec>,
    /// Turning weights at intersections.
    pub turns: Option<TurnsSpec>,
    /// `[traffic.driver]`.
    pub driver: Option<DriverSpec>,
}

/// `[traffic.driver]`: IDM and MOBIL parameters, each a number or a spread drawn
/// per driver (the lane-change duration per manoeuvre), and the random acceleration.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverSpec {
    /// IDM desired time headway T.
    pub time_headway_s: Option<Spread>,
    /// IDM jam distance s0.
    pub min_gap_m: Option<Spread>,
    /// IDM maximum acceleration a.
    pub max_accel_mps2: Option<Spread>,
    /// IDM comfortable deceleration b.
    pub comfort_decel_mps2: Option<Spread>,
    /// MOBIL politeness p.
    pub politeness: Option<Spread>,
    /// MOBIL switching threshold.
    pub change_threshold_mps2: Option<Spread>,
    /// MOBIL safe deceleration limit of the new follower.
    pub safe_decel_mps2: Option<Spread>,
    /// Duration of a normal lane change.
    pub lane_change_s: Option<Spread>,
    /// Reaction time.
    pub reaction_s: Option<Spread>,
    /// What the reaction time delays: `speed` or `gap-and-speed`.
    pub reaction_lag: Option<String>,
    /// Mean time between glances away from the road.
    pub glance_interval_s: Option<f64>,
    /// Duration of a glance away, drawn per glance.
    pub glance_s: Option<Spread>,
    /// Standard deviation of the random acceleration.
    pub accel_noise_mps2: Option<f64>,
    /// Correlation time of the random acceleration.
    pub accel_noise_s: Option<f64>,
}

/// `[ego]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EgoSpec {
    /// Intersection layouts: arm the ego enters from (default `west`).
    pub arm: Option<String>,
    /// Lane index, 0 = rightmost.
    pub lane: i64,
    /// Distance from the start of the road or approach.
    pub position_m: f64,
    /// Initial speed.
    pub speed_mps: f64,
    /// Desired speed (default: the initial speed).
    pub desired_speed_mps: Option<f64>,
    /// Movement at the intersection (default `straight`).
    pub turn: Option<String>,
    /// Vehicle length (default 4.6 m).
    pub length_m: Option<f64>,
    /// Vehicle width (default 1.8 m).
    pub width_m: Option<f64>,
}

/// `[[agents]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// Agent id, at least 1 (0 is the ego).
    pub id: i64,
    /// Intersection layouts: arm the agent enters from (default `west`).
    pub arm: Option<String>,
    /// Lane index, 0 = rightmost.
    pub lane: i64,
    /// Distance from the start of the road or approach.
    pub position_m: f64,
    /// Initial speed.
    pub speed_mps: f64,
    /// Desired speed (default: the initial speed).
    pub desired_speed_mps: Option<f64>,
    /// Movement at the intersection (default `straight`).
    pub turn: Option<String>,
    /// Whether MOBIL may change the agent's lane (default false).
    pub lane_changes: Option<bool>,
    /// Vehicle length (default 4.6 m).
    pub length_m: Option<f64>,
    /// Vehicle width (default 1.8 m).
    pub width_m: Option<f64>,
}

/// `[monitor]`: `target = ID`, `agents = [ID, ...]` or `radius_m = R`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorSpec {
    /// Monitor this one agent.
    pub target: Option<i64>,
    /// Monitor these agents.
    pub agents: Option<Vec<i64>>,
    /// Monitor every agent within this distance of the ego.
    pub radius_m: Option<f64>,
    /// Monitor every agent (the ego excepted), wherever it is.
    pub all: Option<bool>,
}

/// `[[deviations]]`; the magnitude field depends on `kind`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviationSpec {
    /// Start time.
    pub time_s: f64,
    /// Agent id (a history perturbation without one perturbs every watched agent).
    pub agent: Option<i64>,
    /// `lateral-drift`, `braking`, `late-lane-change` or `history-perturbation`.
    pub kind: String,
    /// Duration.
    pub duration_s: f64,
    /// `lateral-drift`: final offset from the lane centre, positive to the left.
    pub offset_m: Option<f64>,
    /// `braking`: deceleration.
    pub decel_mps2: Option<f64>,
    /// `late-lane-change`: `left` or `right`.
    pub direction: Option<String>,
    /// `history-perturbation`: size of the position perturbation.
    pub magnitude_m: Option<f64>,
}

/// `[ood]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OodSpec {
    /// Ground-truth onset at a fixed time; absent for an in-distribution scenario.
    pub onset_s: Option<f64>,
    /// Ground-truth onset derived from the world as it runs, instead of
    /// `onset_s`: `"junction"`.
    pub onset: Option<String>,
}

/// `[backend.*]`: options for specific backends, one table per backend. A backend
/// ignores the tables of the others; every table is checked whichever backend runs.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackendSpec {
    /// `[backend.native]`.
    pub native: Option<NativeSpec>,
    /// `[backend.sumo]`.
    pub sumo: Option<SumoSpec>,
    /// `[backend.highway_env]`.
    pub highway_env: Option<HighwayEnvSpec>,
}

/// `[backend.native]`: the native simulator takes no options yet; the table may be
/// given, empty.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NativeSpec {}

/// `[backend.sumo]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumoSpec {
    /// SUMO's `--step-length`; SUMO always steps by `scenario.step_s`, so when given
    /// it must equal that.
    pub step_length_s: Option<f64>,
    /// Junction control at the intersection centre: `priority` (default),
    /// `traffic_light`, `right_before_left` or `allway_stop`.
    pub junction: Option<String>,
}

/// `[backend.highway_env]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HighwayEnvSpec {
    /// The gymnasium environment id: `highway-v0` (default) or `highway-fast-v0`
    /// on straight roads, `intersection-v2` (default), `intersection-v1` or
    /// `intersection-v0` at intersections.
    pub env: Option<String>,
}
