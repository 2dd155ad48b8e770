//! What the closed and the open loop both report about the world as it steps: each
//! agent when it first appears, every frame, the ground-truth onset, and the
//! deviations as they start (behavioural ones injected into the world).

use std::collections::HashSet;

use scenarios::Scenario;
use sim::backend::{BackendError, TrafficBackend};
use sim::frame::{AgentId, Frame};
use sim::onset::OnsetWatch;

use crate::record::{Event, Recorder};

/// The agents announced so far and the watch for the onset.
#[derive(Debug)]
pub(crate) struct WorldReport {
    seen: HashSet<AgentId>,
    onset: OnsetWatch,
}

impl WorldReport {
    /// Nothing reported yet of a run of `scenario`.
    pub(crate) fn new(scenario: &Scenario) -> Self {
        Self {
            seen: HashSet::new(),
            onset: OnsetWatch::new(scenario),
        }
    }

    /// Reports `frame` of `backend` (`monitor_frame` when the monitor observes it
    /// too): new agents with their sizes, the frame, and the onset the first time
    /// a frame reaches it.
    pub(crate) fn frame<B: TrafficBackend + ?Sized>(
        &mut self,
        backend: &B,
        frame: &Frame,
        monitor_frame: bool,
        recorder: &mut dyn Recorder,
    ) {
        for a in &frame.agents {
            if self.seen.insert(a.id)
                && let Some(size) = backend.agent_size(a.id)
            {
                recorder.agent(a.id, size);
            }
        }
        recorder.frame(frame);
        let before = self.onset.onset_s();
        if before.is_none() && self.onset.observe_step(frame, monitor_frame).is_some() {
            recorder.event(frame.time_s, &Event::OodOnset);
        }
    }

    /// The ground-truth onset, once a reported frame has reached it.
    pub(crate) fn onset_s(&self) -> Option<f64> {
        self.onset.onset_s()
    }
}

/// Starts the deviations of `scenario` whose first step (`starts`, from
/// [`sim::run::deviation_steps`]) is `step`, at time `time_s`: the world executes
/// behavioural ones, the monitor the others; each is reported.
///
/// # Errors
/// The backend's, when it cannot execute one.
pub(crate) fn start_deviations<B: TrafficBackend + ?Sized>(
    backend: &mut B,
    scenario: &Scenario,
    starts: &[u64],
    step: u64,
    time_s: f64,
    recorder: &mut dyn Recorder,
) -> Result<(), BackendError> {
    for (d, &start) in scenario.deviations().iter().zip(starts) {
        if start == step {
            if d.kind.is_behavioural() {
                backend.inject(d)?;
            }
            recorder.event(
                time_s,
                &Event::Deviation {
                    agent: d.agent,
                    kind: d.kind.name(),
                },
            );
        }
    }
    Ok(())
}
