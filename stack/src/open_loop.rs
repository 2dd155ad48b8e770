//! The open loop: the world moves by itself (recorded traffic, or a simulator's
//! own drivers), the monitor and its detectors watch, and nothing is commanded.
//! This is how a replay runs: a recording cannot react to what the ego would do.

use scenarios::Scenario;
use sim::backend::{EgoCommand, TrafficBackend};
use sim::frame::Frame;

use crate::control::Handover;
use crate::monitor::{Monitor, MonitorStep};
use crate::record::{Event, Recorder};
use crate::stepping::{self, LoopError, Policy};

/// Runs `scenario` on `backend` open loop with `monitor`, reporting every step to
/// `recorder`: frames, monitor steps, the onset, deviations and the monitor's
/// alarm (the first alarm of its handover slot). The ego is never commanded;
/// behavioural deviations are injected as in [`sim::run::run`].
///
/// # Errors
/// The first backend or predictor error; the run stops there.
pub fn open_loop<B: TrafficBackend + ?Sized>(
    backend: &mut B,
    scenario: &Scenario,
    monitor: &mut Monitor<'_>,
    recorder: &mut dyn Recorder,
) -> Result<(), LoopError> {
    stepping::run(backend, scenario, monitor, &mut ReportAlarms, recorder)
}

/// The open loop's policy: it only reports the monitor's alarm.
struct ReportAlarms;

impl Policy for ReportAlarms {
    fn handover(&self) -> Handover {
        Handover::Never
    }

    fn takeover_s(&self) -> f64 {
        0.0
    }

    fn observed(&mut self, time_s: f64, step: &MonitorStep, recorder: &mut dyn Recorder) {
        if step.handover_alarm {
            recorder.event(time_s, &Event::Alarm);
        }
    }

    fn act<B: TrafficBackend + ?Sized>(
        &mut self,
        _backend: &B,
        _frame: &Frame,
        _onset_s: Option<f64>,
        _recorder: &mut dyn Recorder,
    ) -> Result<Option<EgoCommand>, LoopError> {
        Ok(None)
    }
}
