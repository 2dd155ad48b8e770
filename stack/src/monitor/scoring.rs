//! Scoring: a prediction is scored once the last of its scored frames (all of
//! them, or the first few under partial-horizon scoring) has arrived, against the
//! positions observed up to then (or the true ones, when the scenario scores
//! against the truth), and never earlier.

use predict::Errors;

use super::output::{MonitorStep, Score};
use super::pool::Pool;
use super::track::Track;

/// Scores the first `scored` frames of the prediction of `track` whose last
/// scored frame is `step`'s frame, if one is due, against the track's last
/// `scored` positions, and gives the
/// prediction's buffer back to `pool`. For a scored track the score is added to
/// `step` and its errors are returned, for the detectors.
pub(super) fn score_due(
    track: &mut Track,
    scored: usize,
    pool: &mut Pool,
    step: &mut MonitorStep,
) -> Option<Errors> {
    let k = step.frame;
    let predicted = track.take_due(k, scored)?;
    debug_assert!(predicted.len() >= scored && track.len() >= scored);
    let pairs = predicted[..scored]
        .iter()
        .copied()
        .zip(track.last_scored(scored));
    let errors = Errors::of_pairs(pairs);
    pool.give(predicted);
    if !track.scored {
        return None;
    }
    step.scores.push(Score {
        agent: track.agent,
        made_frame: k - scored as u64,
        errors,
    });
    Some(errors)
}
