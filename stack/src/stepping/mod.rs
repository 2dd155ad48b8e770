//! The skeleton both loops share: reset the world, then on every step report the
//! world's frame, let the monitor observe monitor frames, let the loop's
//! [`Policy`] act, and (but after the last step) start the deviations due, command
//! the ego and step the world.

mod error;
mod info;

use scenarios::Scenario;
use sim::backend::{EgoCommand, TrafficBackend};
use sim::frame::Frame;

use crate::control::Handover;
use crate::monitor::{Monitor, MonitorStep};
use crate::record::Recorder;
use crate::world_report::{WorldReport, start_deviations};

pub use error::LoopError;

/// What a loop does on top of the shared skeleton.
pub(crate) trait Policy {
    /// The handover policy the recorder is told of.
    fn handover(&self) -> Handover;

    /// The takeover window the recorder is told of.
    fn takeover_s(&self) -> f64;

    /// Whether the run ends once it has reached the onset (`false`: it runs to
    /// the end of the scenario).
    fn ends_at_onset(&self) -> bool {
        false
    }

    /// Takes what the monitor produced on the monitor frame at `time_s` (the
    /// recorder has been told already).
    fn observed(&mut self, time_s: f64, step: &MonitorStep, recorder: &mut dyn Recorder);

    /// Acts on `frame` of `backend`, every step after the monitor; `onset_s` is
    /// the ground-truth onset once a frame has reached it. Returns the ego
    /// command, if any, for the step to come.
    ///
    /// # Errors
    /// Whatever ends the run.
    fn act<B: TrafficBackend + ?Sized>(
        &mut self,
        backend: &B,
        frame: &Frame,
        onset_s: Option<f64>,
        recorder: &mut dyn Recorder,
    ) -> Result<Option<EgoCommand>, LoopError>;
}

/// Runs `scenario` on `backend` from its reset to its last step with `monitor`
/// and `policy`, reporting to `recorder`.
///
/// # Errors
/// The first backend, predictor or policy error; the run stops there.
pub(crate) fn run<B: TrafficBackend + ?Sized, P: Policy>(
    backend: &mut B,
    scenario: &Scenario,
    monitor: &mut Monitor<'_>,
    policy: &mut P,
    recorder: &mut dyn Recorder,
) -> Result<(), LoopError> {
    backend.reset(scenario)?;
    let steps = scenario.steps();
    let per_frame = scenario.steps_per_frame();
    let starts = sim::run::deviation_steps(scenario);
    let (handover, takeover_s) = (policy.handover(), policy.takeover_s());
    let set_up = info::run_info(scenario, monitor, handover, takeover_s, &*backend);
    recorder.start(&set_up);
    let mut report = WorldReport::new(scenario);
    for step in 0..=steps {
        let frame = backend.frame();
        let t = frame.time_s;
        let monitor_frame = step % per_frame == 0;
        report.frame(&*backend, frame, monitor_frame, recorder);
        if monitor_frame {
            let out = monitor.observe(frame)?;
            recorder.monitor(t, out);
            policy.observed(t, out, recorder);
        }
        let command = policy.act(&*backend, frame, report.onset_s(), recorder)?;
        if step == steps || (policy.ends_at_onset() && report.onset_s().is_some()) {
            break;
        }
        start_deviations(backend, scenario, &starts, step, t, recorder)?;
        if let Some(command) = command {
            backend.command_ego(command)?;
        }
        backend.step()?;
    }
    Ok(())
}
