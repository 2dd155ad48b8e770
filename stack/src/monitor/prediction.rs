//! Prediction: every track with a full history is predicted, from a history
//! perturbed adversarially while a plan for its agent is active, all of a frame's
//! tracks in one batch, and each prediction is scheduled for scoring `L_O` frames
//! later.

use predict::{Objective, Point, PredictError, Predictor, perturb};
use sim::frame::AgentId;

use super::config::PerturbationPlan;
use super::output::{AgentPrediction, MonitorStep};
use super::pool::Pool;
use super::track::Track;
use scenarios::time::{past, reached};

/// Prepares the prediction of `track` on `step`'s frame if it holds `history_len`
/// positions: its history (perturbed while a plan for its agent is active) is
/// added to `step` with an empty prediction, for [`predict_prepared`]. Returns
/// whether it was. Buffers come from `pool`.
///
/// # Errors
/// Whatever the predictor returns during a perturbation search.
pub(super) fn prepare(
    predictor: &dyn Predictor,
    history_len: usize,
    track: &Track,
    plans: &[PerturbationPlan],
    pool: &mut Pool,
    step: &mut MonitorStep,
) -> Result<bool, PredictError> {
    if track.len() < history_len {
        return Ok(false);
    }
    let mut history = pool.take();
    history.clear();
    history.extend(track.last(history_len));
    let perturbed_frame = match active_plan(plans, track.agent, step.time_s) {
        Some(plan) => perturb_history(predictor, &mut history, plan)?,
        None => None,
    };
    let mut predicted = pool.take();
    predicted.clear();
    step.predictions.push(AgentPrediction {
        agent: track.agent,
        history,
        perturbed_frame,
        predicted,
    });
    Ok(true)
}

/// Predicts every prepared history of `step` in one call of the predictor (one
/// batch for the predictors that run batches).
///
/// # Errors
/// Whatever the predictor returns.
pub(super) fn predict_prepared(
    predictor: &dyn Predictor,
    step: &mut MonitorStep,
) -> Result<(), PredictError> {
    let mut outs: Vec<Vec<Point>> = step
        .predictions
        .iter_mut()
        .map(|p| std::mem::take(&mut p.predicted))
        .collect();
    let histories: Vec<&[Point]> = step
        .predictions
        .iter()
        .map(|p| p.history.as_slice())
        .collect();
    let result = predictor.predict_batch_into(&histories, &mut outs);
    for (p, o) in step.predictions.iter_mut().zip(outs) {
        p.predicted = o;
    }
    result
}

/// Schedules `prediction`, made on `track`, for scoring `horizon` frames later.
pub(super) fn schedule(
    track: &mut Track,
    prediction: &AgentPrediction,
    frame: u64,
    horizon: usize,
    pool: &mut Pool,
) {
    let mut pending = pool.take();
    pending.clear();
    // Point by point: a prediction is a handful of points, for which a call of
    // `memcpy` costs more than the copy.
    pending.extend(prediction.predicted.iter().copied());
    track.schedule(frame, pending, horizon);
}

/// The first plan perturbing `agent` at `time_s`, if any.
fn active_plan(
    plans: &[PerturbationPlan],
    agent: AgentId,
    time_s: f64,
) -> Option<&PerturbationPlan> {
    plans.iter().find(|p| {
        p.agent.is_none_or(|a| a == agent) && reached(time_s, p.start_s) && !past(time_s, p.end_s)
    })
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
