//! Scoring: a prediction is scored once its last true frame has arrived, against
//! the positions observed up to then (or the true ones, when the scenario scores
//! against the truth), and never earlier.

use predict::{Errors, Point};

use super::output::{MonitorStep, Score};
use super::pool::Pool;
use super::track::Track;

/// Scores the prediction of `track` whose last true frame is `step`'s frame, if
/// one is due, against its last `horizon` positions (copied into the recycled
/// `truth`), and gives the prediction's buffer back to `pool`. For a scored track
/// the score is added to `step` and its errors are returned, for the detectors.
pub(super) fn score_due(
    track: &mut Track,
    horizon: usize,
    truth: &mut Vec<Point>,
    pool: &mut Pool,
    step: &mut MonitorStep,
) -> Option<Errors> {
    let k = step.frame;
    let predicted = track.take_due(k, horizon)?;
    truth.clear();
    truth.extend(track.last_scored(horizon));
    let errors = Errors::of(&predicted, truth);
    pool.give(predicted);
    if !track.scored {
        return None;
    }
    step.scores.push(Score {
        agent: track.agent,
        made_frame: k - horizon as u64,
        errors,
    });
    Some(errors)
}
