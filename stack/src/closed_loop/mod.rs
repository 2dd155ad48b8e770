//! The closed loop: the ego drives with the predictions of the monitored predictor
//! (car following, and right of way at intersections judged from predicted
//! occupancy of its way); an alarm starts a takeover transition (the automated
//! driver keeps control for a takeover time drawn per run), then the human-driver
//! model drives: the simulator's own driver logic on true states, seeing the car
//! ahead one reaction time late, later still right after the takeover. Under the
//! tiered policy a warning before the alarm (a lower threshold) makes the
//! automated driver cautious ([`Caution`]). Outcomes are measured along the way.
//!
//! The run is the skeleton shared with the open loop, with this loop's policy:
//! each step, the control state from the alarm, the acceleration of the driver in
//! control (the automated one or the human), and the outcome measures.

mod automated;
mod config;
mod contact;
pub mod driver;
pub mod encroachment;
mod human;
pub mod junction;
mod measures;
mod outcome;
mod policy;
mod scene;
mod takeover;

use scenarios::Scenario;
use sim::backend::{BackendError, TrafficBackend};

use crate::monitor::Monitor;
use crate::record::Recorder;
use crate::stepping;
use policy::ClosedLoop;

pub use crate::control::{Control, Handover};
pub use crate::stepping::LoopError;
pub use config::{Caution, LoopConfig};
pub use measures::{SEVERE_TTC_S, below_severe};
pub use outcome::{HAZARD_LEAD_S, Outcome, before_onset};

/// Runs `scenario` on `backend` in closed loop with `monitor` and the `handover`
/// policy, reporting to `recorder`.
///
/// # Errors
/// The first backend or predictor error; the run stops there.
pub fn closed_loop<B: TrafficBackend + ?Sized>(
    backend: &mut B,
    scenario: &Scenario,
    monitor: &mut Monitor<'_>,
    handover: Handover,
    config: &LoopConfig,
    recorder: &mut dyn Recorder,
) -> Result<Outcome, LoopError> {
    let simulated = simulated_or_refuse(backend, scenario)?;
    let mut policy = ClosedLoop::new(scenario, simulated, handover, config);
    stepping::run(backend, scenario, monitor, &mut policy, recorder)?;
    Ok(policy.outcome())
}

/// Runs `scenario` as [`closed_loop`] does without a handover, but only until
/// its onset: the in-distribution part of a scenario with a derived onset
/// (all of a scenario without one), for what the monitor reports to `recorder`.
/// It measures no outcome: no contact, time-to-collision or hard brake is
/// counted or reported.
///
/// # Errors
/// As [`closed_loop`].
pub fn closed_loop_in_distribution<B: TrafficBackend + ?Sized>(
    backend: &mut B,
    scenario: &Scenario,
    monitor: &mut Monitor<'_>,
    config: &LoopConfig,
    recorder: &mut dyn Recorder,
) -> Result<(), LoopError> {
    let simulated = simulated_or_refuse(backend, scenario)?;
    let mut policy = ClosedLoop::new(scenario, simulated, Handover::Never, config)
        .until_onset()
        .unmeasured();
    stepping::run(backend, scenario, monitor, &mut policy, recorder)?;
    Ok(())
}

/// The simulated world of `scenario`, or the refusal of a replay.
fn simulated_or_refuse<'a, B: TrafficBackend + ?Sized>(
    backend: &B,
    scenario: &'a Scenario,
) -> Result<&'a scenarios::Simulated, LoopError> {
    scenario.simulated().ok_or_else(|| {
        LoopError::Backend(BackendError::Unsupported {
            backend: backend.name(),
            reason: format!(
                "scenario `{}` replays recorded traffic, which cannot react to a commanded \
                 ego: it runs open loop only",
                scenario.name()
            ),
        })
    })
}
