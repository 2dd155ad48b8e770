//! The entity paths of a recording. They are part of the program's interface (the
//! docs/rerun.md lists them, tests read them back): change them only on purpose.
//!
//! Every path sits under an optional prefix (`demo` puts each scenario under its
//! name; `run` and `batch` use none).

use sim::AgentId;

/// Static text: scenario, handover policy, detectors and thresholds.
pub const INFO: &str = "info";
/// Static view coordinates of the scene (x east, y north, z up).
pub const WORLD: &str = "world";
/// Static lane centre lines.
pub const ROAD: &str = "world/road";
/// Every agent each simulation step, as an oriented box labelled with its id.
pub const AGENTS: &str = "world/agents";
/// The observed history of each predicted agent, each monitor frame.
pub const HISTORY: &str = "world/predictions/history";
/// The perturbed frame of a history, while a perturbation is active.
pub const PERTURBED: &str = "world/predictions/perturbed";
/// The trajectories predicted this monitor frame.
pub const FORECAST: &str = "world/predictions/forecast";
/// The predictions scored this monitor frame (made `L_O` frames earlier).
pub const SCORED: &str = "world/predictions/scored";
/// The ground-truth futures of the scored predictions.
pub const TRUTH: &str = "world/predictions/truth";
/// Who drives: 0 automated, 1 takeover transition, 2 human, each step.
pub const CONTROL: &str = "drive/control";
/// 1 from the scenario's OOD onset on, 0 before, each step.
pub const OOD: &str = "drive/ood";
/// The ego acceleration commanded, each step.
pub const ACCEL: &str = "drive/accel_mps2";
/// The ego speed, each step.
pub const SPEED: &str = "drive/speed_mps";
/// Events as a text log with levels.
pub const EVENTS: &str = "events";

/// A marker in the scene where an event happened (`ood_onset`, `alarm`,
/// `human_in_control`, `deviation`, `collision`, `hard_brake`).
pub fn marker(event: &str) -> String {
    format!("world/markers/{event}")
}

/// One error metric of one agent's predictions, at each score.
pub fn error(metric: &str, agent: AgentId) -> String {
    format!("errors/{metric}/agent_{agent}")
}

/// The statistic `W_t` of one detector on one agent, at each update.
pub fn statistic(detector: &str, agent: AgentId) -> String {
    format!("detectors/{detector}/agent_{agent}")
}

/// The statistic of one detector of the scene (every watched agent's errors
/// fused, `--fusion sum`).
pub fn scene_statistic(detector: &str) -> String {
    format!("detectors/{detector}/scene")
}

/// The threshold of one detector, at each frame the detector updates.
pub fn threshold(detector: &str) -> String {
    format!("detectors/{detector}/threshold")
}

/// The warning threshold of the handover detector (tiered alarms), at each frame
/// the detector updates.
pub fn warning_threshold(detector: &str) -> String {
    format!("detectors/{detector}/warning_threshold")
}
