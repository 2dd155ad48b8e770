//! The `TrafficBackend` trait: the one interface between a traffic world and the
//! driving stack under test. The native simulator implements it; the SUMO and
//! highway-env bridges do too, so nothing here assumes how traffic is computed.

use scenarios::{Deviation, Scenario, Simulated};

use crate::frame::{AgentId, Frame, LaneId, Size};
use crate::geometry::Vec2;
use crate::replay::error::ReplayError;

/// The error of an external simulator, kept whole as the source of
/// [`BackendError::External`].
pub type ExternalError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// What the ego vehicle is told to do; it holds until replaced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EgoCommand {
    /// The backend's own driver model drives the ego (the default after a reset).
    Auto,
    /// The backend's own driver model drives the ego, seeing how fast the
    /// vehicle ahead goes `reaction_s` late (as a driver with that reaction time
    /// in `[traffic.driver]`). The SUMO and highway-env bridges drive as under
    /// [`Auto`](EgoCommand::Auto), without the delay.
    Driver {
        /// Reaction time, non-negative.
        reaction_s: f64,
    },
    /// Apply this longitudinal acceleration (speed stays non-negative).
    Acceleration {
        /// Commanded acceleration.
        accel_mps2: f64,
    },
    /// Reach this speed by the end of the next step.
    Speed {
        /// Commanded speed, non-negative.
        speed_mps: f64,
    },
}

/// The intersection the ego is about to cross (or crossing): where it must stop
/// without the right of way, and the path it will take through the box.
#[derive(Clone, Debug, PartialEq)]
pub struct JunctionAhead {
    /// Distance from the ego's front bumper to the stop line; negative once the
    /// front is past it.
    pub to_stop_line_m: f64,
    /// Centre line of the ego's way through the box, from the stop line to where
    /// it leaves the box, sampled about every metre.
    pub path: Vec<Vec2>,
    /// Speed limit through the box (turns are slower).
    pub speed_limit_mps: f64,
}

/// An error of a traffic backend.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BackendError {
    /// `step` or another call came before `reset`.
    #[error("the backend has not been reset with a scenario")]
    NotReset,
    /// The agent is not in the world (never was, or has left).
    #[error("agent {0} is not in the world")]
    UnknownAgent(AgentId),
    /// Observation-level deviations are executed by the monitor, not the world.
    #[error("deviation `{0}` is observation-level; the monitor executes it, not the world")]
    NotBehavioural(&'static str),
    /// The deviation cannot be executed in the agent's current situation.
    #[error("agent {agent}: cannot execute `{kind}`: {reason}")]
    NotApplicable {
        /// The agent.
        agent: AgentId,
        /// The deviation kind.
        kind: &'static str,
        /// Why.
        reason: String,
    },
    /// A command value is out of range.
    #[error("invalid ego command: {0}")]
    InvalidCommand(String),
    /// The scenario asks for something this backend cannot do.
    #[error("{backend} cannot run this scenario: {reason}")]
    Unsupported {
        /// The backend.
        backend: &'static str,
        /// Why.
        reason: String,
    },
    /// An error inside an external simulator, or of starting one. The message
    /// names the backend; the simulator's error is kept whole as the
    /// [`source`](std::error::Error::source) (for the Python backends a
    /// `bridge::BridgeError`, whose Python exception keeps its traceback), so an
    /// error chain reads `the sumo backend failed: Python error in …`.
    #[error("the {backend} backend failed")]
    External {
        /// The backend (`sumo`, `highway-env`; `bridge` when no backend was chosen).
        backend: &'static str,
        /// The simulator's error.
        source: ExternalError,
    },
    /// A recording to replay could not be read or does not fit the scenario.
    #[error(transparent)]
    Recording(Box<ReplayError>),
}

impl BackendError {
    /// An [`External`](BackendError::External) error of `backend`, from any error
    /// (or a message: `String` and `&str` convert too).
    pub fn external(backend: &'static str, source: impl Into<ExternalError>) -> Self {
        BackendError::External {
            backend,
            source: source.into(),
        }
    }
}

impl From<ReplayError> for BackendError {
    fn from(e: ReplayError) -> Self {
        BackendError::Recording(Box::new(e))
    }
}

/// The road, traffic and agents of a simulated `scenario`, or the error a simulator
/// named `backend` gives for a replay.
///
/// # Errors
///
/// [`BackendError::Unsupported`] when `scenario` replays recorded traffic.
pub fn simulated<'a>(
    backend: &'static str,
    scenario: &'a Scenario,
) -> Result<&'a Simulated, BackendError> {
    scenario
        .simulated()
        .ok_or_else(|| BackendError::Unsupported {
            backend,
            reason: format!(
                "scenario `{}` replays recorded traffic (its [replay] table); run it on the \
             `replay` backend (the default for such scenarios), which a simulator does not replace",
                scenario.name()
            ),
        })
}

/// A traffic world that can be reset from a scenario and stepped.
///
/// The contract, for every implementation:
/// - after `reset`, [`frame`](TrafficBackend::frame) shows the world at time 0;
/// - each `step` advances by [`Scenario::step_s`] and updates the frame;
/// - the same scenario and seed give the same frames;
/// - the ego has id [`scenarios::EGO_ID`] and is present from the reset on (a
///   replay without `replay.ego` has no ego, and a recorded ego may leave).
pub trait TrafficBackend {
    /// Which backend this is: its identity.
    fn kind(&self) -> crate::BackendKind;

    /// Short name: `native`, `sumo`, `highway-env`, `replay` (the kind's name).
    fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Builds the world of `scenario` at time 0.
    ///
    /// # Errors
    ///
    /// [`BackendError::Unsupported`] when the backend cannot represent the scenario;
    /// [`BackendError::External`] when an external simulator fails.
    fn reset(&mut self, scenario: &Scenario) -> Result<(), BackendError>;

    /// Advances the world by one simulation step.
    ///
    /// # Errors
    ///
    /// [`BackendError::NotReset`] before a reset; external failures.
    fn step(&mut self) -> Result<(), BackendError>;

    /// Sets what the ego does from the next step on.
    ///
    /// # Errors
    ///
    /// [`BackendError::InvalidCommand`] for non-finite or negative-speed commands.
    fn command_ego(&mut self, command: EgoCommand) -> Result<(), BackendError>;

    /// Starts a behavioural deviation now (its `time_s` is for the caller to honour).
    ///
    /// # Errors
    ///
    /// [`BackendError::NotBehavioural`] for observation-level kinds,
    /// [`BackendError::UnknownAgent`], [`BackendError::NotApplicable`].
    fn inject(&mut self, deviation: &Deviation) -> Result<(), BackendError>;

    /// The current frame.
    fn frame(&self) -> &Frame;

    /// Name of a lane or path id used in frames.
    fn lane_name(&self, lane: LaneId) -> Option<&str>;

    /// Body size of an agent currently in the world.
    fn agent_size(&self, id: AgentId) -> Option<Size>;

    /// Centre lines of the lanes as polylines, for viewers (after a reset); empty
    /// when the backend cannot tell, which is the default.
    fn lane_lines(&self) -> Vec<Vec<Vec2>> {
        Vec::new()
    }

    /// The intersection ahead of the ego, from its stop-line approach until it
    /// has left the box; `None` elsewhere and when the backend cannot tell (the
    /// default; the SUMO and highway-env bridges).
    fn ego_junction(&self) -> Option<JunctionAhead> {
        None
    }
}
