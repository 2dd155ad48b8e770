//! What a recorder is told before the first frame of a run.

use detector::Detector as _;
use scenarios::Scenario;
use sim::backend::TrafficBackend;
use sim::frame::AgentId;

use crate::control::Handover;
use crate::monitor::Monitor;
use crate::record::{RunInfo, SlotInfo};

/// The set-up of a run of `scenario` on `backend` with `monitor`, under the
/// `handover` policy with a takeover window of `takeover_s`.
pub(super) fn run_info<B: TrafficBackend + ?Sized>(
    scenario: &Scenario,
    monitor: &Monitor<'_>,
    handover: Handover,
    takeover_s: f64,
    backend: &B,
) -> RunInfo {
    let mut targets: Vec<AgentId> = scenario
        .deviations()
        .iter()
        .filter_map(|d| d.agent)
        .collect();
    match scenario.monitor() {
        scenarios::Monitor::Target { agent } => targets.push(*agent),
        scenarios::Monitor::Agents { agents } => targets.extend(agents),
        scenarios::Monitor::Neighbours { .. } | scenarios::Monitor::All => {}
    }
    targets.sort_unstable();
    targets.dedup();
    let watched = monitor.config();
    RunInfo {
        scenario: scenario.name().to_owned(),
        handover,
        step_s: scenario.step_s(),
        frame_step_s: scenario.sampling().frame_step_s,
        steps_per_frame: scenario.steps_per_frame(),
        future_frames: scenario.sampling().future_frames,
        ood_onset: scenario.ood_onset(),
        takeover_s,
        targets,
        slots: watched
            .slots
            .iter()
            .map(|s| SlotInfo {
                detector: s.detector.kind(),
                metric: s.metric,
                threshold: s.detector.threshold(),
            })
            .collect(),
        handover_slot: watched.handover_slot,
        warning_threshold: watched.warning_threshold,
        road: {
            let lines = backend.lane_lines();
            if lines.is_empty() {
                sim::scenario_lane_lines(scenario)
            } else {
                lines
            }
        },
    }
}
