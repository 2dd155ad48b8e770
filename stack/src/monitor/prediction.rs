//! Prediction: every track with a full history is predicted, from a history
//! perturbed adversarially while a plan for its agent is active, and the
//! prediction is scheduled for scoring `L_O` frames later.

use predict::{Objective, Point, PredictError, Predictor, perturb};
use sim::frame::AgentId;

use super::config::PerturbationPlan;
use super::output::{AgentPrediction, MonitorStep};
use super::pool::Pool;
use super::track::Track;
use scenarios::time::{past, reached};

/// Predicts `track` on `step`'s frame if it holds `history_len` positions: the
/// prediction is scheduled on the track (for scoring `horizon` frames later) and
/// added to `step`. Buffers come from `pool`.
///
/// # Errors
/// Whatever the predictor returns.
pub(super) fn predict(
    predictor: &dyn Predictor,
    (history_len, horizon): (usize, usize),
    track: &mut Track,
    plans: &[PerturbationPlan],
    pool: &mut Pool,
    step: &mut MonitorStep,
) -> Result<(), PredictError> {
    if track.len() < history_len {
        return Ok(());
    }
    let mut history = pool.take();
    history.clear();
    history.extend(track.last(history_len));
    let perturbed_frame = match active_plan(plans, track.agent, step.time_s) {
        Some(plan) => perturb_history(predictor, &mut history, plan)?,
        None => None,
    };
    let mut predicted = pool.take();
    predictor.predict_into(&history, &mut predicted)?;
    let mut pending = pool.take();
    pending.clear();
    pending.extend_from_slice(&predicted);
    track.schedule(step.frame, pending, horizon);
    step.predictions.push(AgentPrediction {
        agent: track.agent,
        history,
        perturbed_frame,
        predicted,
    });
    Ok(())
}

/// The first plan perturbing `agent` at `time_s`, if any.
fn active_plan(
    plans: &[PerturbationPlan],
    agent: AgentId,
    time_s: f64,
) -> Option<&PerturbationPlan> {
    plans
        .iter()
        .find(|p| p.agent == agent && reached(time_s, p.start_s) && !past(time_s, p.end_s))
}

/// Moves one frame of `history` adversarially as `plan` says, with the clean
/// prediction as the objective; returns the index of the moved frame, if the
/// search moved one.
///
/// # Errors
/// Whatever the predictor returns.
fn perturb_history(
    predictor: &dyn Predictor,
    history: &mut [Point],
    plan: &PerturbationPlan,
) -> Result<Option<usize>, PredictError> {
    let attacked = perturb(
        predictor,
        history,
        Objective::CleanPrediction,
        &plan.options,
    )?;
    if attacked.offset == Point::default() {
        return Ok(None);
    }
    history.copy_from_slice(&attacked.history);
    Ok(Some(attacked.frame))
}
