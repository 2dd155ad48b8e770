//! How the monitor is set up: whom it watches, its detector slots and the
//! perturbations it executes.

use predict::PerturbOptions;
use sim::frame::AgentId;

use super::fusion::Fusion;
use super::slot::DetectorSlot;

/// Which agents have their errors scored and watched.
#[derive(Debug, Clone, PartialEq)]
pub enum Watch {
    /// One agent.
    Agent(AgentId),
    /// These agents, sorted.
    Agents(Vec<AgentId>),
    /// Every agent (the ego excepted) within this distance of the ego.
    Neighbours {
        /// The radius.
        radius_m: f64,
    },
    /// Every agent but the ego.
    All,
}

impl From<&scenarios::Monitor> for Watch {
    fn from(m: &scenarios::Monitor) -> Self {
        match m {
            scenarios::Monitor::Target { agent } => Self::Agent(*agent),
            scenarios::Monitor::Agents { agents } => Self::Agents(agents.clone()),
            scenarios::Monitor::Neighbours { radius_m } => Self::Neighbours {
                radius_m: *radius_m,
            },
            scenarios::Monitor::All => Self::All,
        }
    }
}

/// An adversarial history perturbation the monitor executes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerturbationPlan {
    /// The agent whose observed history is perturbed (none: every watched agent).
    pub agent: Option<AgentId>,
    /// First frame time at which it applies.
    pub start_s: f64,
    /// Last frame time at which it applies.
    pub end_s: f64,
    /// Bound, limits and search.
    pub options: PerturbOptions,
}

/// How the monitor is set up.
#[derive(Debug, Clone)]
pub struct MonitorConfig {
    /// The scored agents.
    pub watch: Watch,
    /// Agents within this distance of the ego are predicted too (for the planner),
    /// without being scored.
    pub predict_radius_m: f64,
    /// The detectors run on each watched agent's error streams.
    pub slots: Vec<DetectorSlot>,
    /// Index of the slot whose alarm counts as the monitor's alarm (the handover).
    pub handover_slot: Option<usize>,
    /// A warning threshold of the handover slot (below its alarm threshold): the
    /// first frame on which a statistic of that slot fires at it is the
    /// monitor's warning (tiered alarms; `None`: no warning).
    pub warning_threshold: Option<f64>,
    /// Perturbations to execute.
    pub perturbations: Vec<PerturbationPlan>,
    /// Scores before this time are reported but not fed to the detectors: traffic
    /// placed at time 0 needs a while to settle into its own rhythm.
    pub settle_s: f64,
    /// Score each prediction on its first this many frames, as soon as their truth
    /// has arrived (partial-horizon scoring: a shorter scoring lag, errors over a
    /// shorter horizon); `None` scores the whole horizon `L_O`.
    pub score_frames: Option<usize>,
    /// How the watched agents' error streams make one decision.
    pub fusion: Fusion,
}

impl MonitorConfig {
    /// A monitor that scores the agents of `watch` from `settle_s` on, and does
    /// nothing else: no detectors, no perturbations, no predictions for a planner.
    pub fn scoring(watch: Watch, settle_s: f64) -> Self {
        Self {
            watch,
            predict_radius_m: 0.0,
            slots: Vec::new(),
            handover_slot: None,
            warning_threshold: None,
            perturbations: Vec::new(),
            settle_s,
            score_frames: None,
            fusion: Fusion::Max,
        }
    }

    /// How many predicted frames are scored, of a predictor's `horizon`: the
    /// whole horizon, or [`score_frames`](Self::score_frames) (at most the horizon).
    pub fn scored_frames(&self, horizon: usize) -> usize {
        self.score_frames.map_or(horizon, |k| k.clamp(1, horizon))
    }
}
