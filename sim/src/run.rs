//! Running a scenario from reset to its end on any backend: deviations injected at
//! their declared times, frames handed out at the prediction frame rate.

use std::collections::BTreeSet;

use scenarios::Scenario;

use crate::backend::{BackendError, TrafficBackend};
use crate::frame::{AgentId, Frame};

/// A deviation as it happened in a run.
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedDeviation {
    /// Time it started (the first step at or after the declared time).
    pub time_s: f64,
    /// The agent (none: every watched agent's history).
    pub agent: Option<AgentId>,
    /// Its kind, as named in scenario files.
    pub kind: &'static str,
    /// Whether the world executed it (`false`: left to the monitor).
    pub behavioural: bool,
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Backend name.
    pub backend: &'static str,
    /// Seed used.
    pub seed: u64,
    /// Simulation steps taken.
    pub steps: u64,
    /// Frames handed out (at the prediction frame step, the first at time 0).
    pub frames: u64,
    /// Simulation step.
    pub step_s: f64,
    /// Prediction frame step.
    pub frame_step_s: f64,
    /// Simulated time.
    pub duration_s: f64,
    /// Distinct agents that appeared in the frames handed out.
    pub agents_seen: usize,
    /// Deviations, in order.
    pub deviations: Vec<AppliedDeviation>,
    /// Ground-truth OOD onset: the scenario's fixed time, or the first frame
    /// that reached its derived onset (`None` when none did).
    pub ood_onset_s: Option<f64>,
}

/// An error during a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError<E: std::error::Error + 'static> {
    /// The backend failed.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The frame consumer failed.
    #[error("consuming frame {frame}: {source}")]
    Consumer {
        /// The frame number.
        frame: u64,
        /// The consumer's error.
        source: E,
    },
}

/// The simulation step at which each of `scenario`'s deviations starts: the first
/// at or after its time, in the scenario's order.
pub fn deviation_steps(scenario: &Scenario) -> Vec<u64> {
    let step_s = scenario.step_s();
    scenario
        .deviations()
        .iter()
        .map(|d| scenarios::time::first_step_at(d.time_s, step_s))
        .collect()
}

/// Resets `backend` to `scenario` and steps it to the end. Behavioural deviations
/// are injected before the first step that starts at or after their time;
/// `on_frame(k, frame, backend)` sees frame `k` at time `k × frame_step_s`.
///
/// # Errors
///
/// The first backend or consumer error; the run stops there.
pub fn run<B, E>(
    backend: &mut B,
    scenario: &Scenario,
    mut on_frame: impl FnMut(u64, &Frame, &B) -> Result<(), E>,
) -> Result<RunSummary, RunError<E>>
where
    B: TrafficBackend + ?Sized,
    E: std::error::Error + 'static,
{
    backend.reset(scenario)?;
    let steps = scenario.steps();
    let per_frame = scenario.steps_per_frame();
    let step_s = scenario.step_s();
    let starts = deviation_steps(scenario);
    let mut applied = Vec::new();
    let mut seen = BTreeSet::new();
    let mut onset = crate::onset::OnsetWatch::new(scenario);
    let mut frames = 0;
    for step in 0..=steps {
        if step % per_frame == 0 {
            let frame = backend.frame();
            seen.extend(frame.agents.iter().map(|a| a.id));
            onset.observe(frame);
            on_frame(frames, frame, backend).map_err(|source| RunError::Consumer {
                frame: frames,
                source,
            })?;
            frames += 1;
        }
        if step == steps {
            break;
        }
        for (d, &start) in scenario.deviations().iter().zip(&starts) {
            if start == step {
                let behavioural = d.kind.is_behavioural();
                if behavioural {
                    backend.inject(d)?;
                }
                applied.push(AppliedDeviation {
                    time_s: step as f64 * step_s,
                    agent: d.agent,
                    kind: d.kind.name(),
                    behavioural,
                });
            }
        }
        backend.step()?;
    }
    Ok(RunSummary {
        scenario: scenario.name().to_owned(),
        backend: backend.name(),
        seed: scenario.seed(),
        steps,
        frames,
        step_s,
        frame_step_s: scenario.sampling().frame_step_s,
        duration_s: steps as f64 * step_s,
        agents_seen: seen.len(),
        deviations: applied,
        ood_onset_s: onset.onset_s(),
    })
}
