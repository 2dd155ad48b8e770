//! The `Recorder` trait: what a closed-loop run reports as it goes, for viewers and
//! tests. The Rerun implementation lives in the binary; this crate has a null
//! recorder and an in-memory one.

use predict::Metric;
use sim::frame::{AgentId, Frame, Size};
use sim::geometry::Vec2;

use crate::control::{Control, Handover};
use crate::monitor::MonitorStep;

/// One detector slot of the monitor, as a recorder shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotInfo {
    /// The detector.
    pub detector: detector::DetectorKind,
    /// The error metric it watches.
    pub metric: Metric,
    /// Its calibrated threshold.
    pub threshold: f64,
}

/// What a recorder learns before the first frame of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Scenario name.
    pub scenario: String,
    /// The handover policy of this run.
    pub handover: Handover,
    /// Simulation step.
    pub step_s: f64,
    /// Monitor frame step.
    pub frame_step_s: f64,
    /// Simulation steps per monitor frame.
    pub steps_per_frame: u64,
    /// Frames between a prediction and its score (`L_O`).
    pub future_frames: usize,
    /// The scenario's ground-truth OOD onset (a derived one is reported as an
    /// [`Event::OodOnset`] when the run reaches it).
    pub ood_onset: Option<scenarios::OodOnset>,
    /// Length of the takeover transition (this run's draw).
    pub takeover_s: f64,
    /// The agents the scenario singles out: its monitored target and the agents
    /// of its deviations, sorted, without repeats.
    pub targets: Vec<AgentId>,
    /// The monitor's detector slots, in slot order.
    pub slots: Vec<SlotInfo>,
    /// Index of the slot whose alarm hands control over.
    pub handover_slot: Option<usize>,
    /// The warning threshold of that slot (tiered alarms), if any.
    pub warning_threshold: Option<f64>,
    /// Lane centre lines of the road, if the backend knows them.
    pub road: Vec<Vec<Vec2>>,
}

/// Something that happened in a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The scenario's ground-truth OOD onset was reached.
    OodOnset,
    /// A deviation started.
    Deviation {
        /// The agent (none: every watched agent's history is perturbed).
        agent: Option<AgentId>,
        /// Its kind.
        kind: &'static str,
    },
    /// The handover detector reached its warning threshold (tiered alarms):
    /// under the tiered policy the automated driver turns cautious.
    Warning,
    /// The handover detector raised its alarm (or the oracle fired at the onset).
    Alarm,
    /// The human-driver model took control at the end of the takeover window.
    HumanInControl,
    /// The ego's body overlaps another's (first step of each contact).
    Collision {
        /// The other agent.
        agent: AgentId,
    },
    /// The ego started braking harder than the hard-brake limit.
    HardBrake {
        /// Deceleration, positive.
        decel_mps2: f64,
    },
}

/// Receives a run as it happens. Every method has a do-nothing default.
pub trait Recorder {
    /// The run's set-up, once, after the backend's reset and before the first frame.
    fn start(&mut self, info: &RunInfo) {
        let _ = info;
    }
    /// An agent appears for the first time, just before the frame that shows it.
    fn agent(&mut self, id: AgentId, size: Size) {
        let _ = (id, size);
    }
    /// A simulation step's frame (every step, not only monitor frames).
    fn frame(&mut self, frame: &Frame) {
        let _ = frame;
    }
    /// What the monitor produced on a monitor frame.
    fn monitor(&mut self, time_s: f64, step: &MonitorStep) {
        let _ = (time_s, step);
    }
    /// Who drives and the ego's acceleration, every step: the automated driver's
    /// command, or, while the human drives, the acceleration of the last step.
    fn control(&mut self, time_s: f64, control: Control, accel_mps2: f64) {
        let _ = (time_s, control, accel_mps2);
    }
    /// An event.
    fn event(&mut self, time_s: f64, event: &Event) {
        let _ = (time_s, event);
    }
}

/// Records nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NullRecorder;

impl Recorder for NullRecorder {}

/// Keeps everything in memory (for tests).
#[derive(Debug, Clone, Default)]
pub struct MemoryRecorder {
    /// The set-up, once started.
    pub info: Option<RunInfo>,
    /// Every agent with its size, in order of appearance.
    pub agents: Vec<(AgentId, Size)>,
    /// Every frame.
    pub frames: Vec<Frame>,
    /// Every monitor step, with its time.
    pub monitor: Vec<(f64, MonitorStep)>,
    /// Control per step.
    pub control: Vec<(f64, Control, f64)>,
    /// Events.
    pub events: Vec<(f64, Event)>,
}

impl Recorder for MemoryRecorder {
    fn start(&mut self, info: &RunInfo) {
        self.info = Some(info.clone());
    }
    fn agent(&mut self, id: AgentId, size: Size) {
        self.agents.push((id, size));
    }
    fn frame(&mut self, frame: &Frame) {
        self.frames.push(frame.clone());
    }
    fn monitor(&mut self, time_s: f64, step: &MonitorStep) {
        self.monitor.push((time_s, step.clone()));
    }
    fn control(&mut self, time_s: f64, control: Control, accel_mps2: f64) {
        self.control.push((time_s, control, accel_mps2));
    }
    fn event(&mut self, time_s: f64, event: &Event) {
        self.events.push((time_s, event.clone()));
    }
}
