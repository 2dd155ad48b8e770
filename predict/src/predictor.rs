//! The `Predictor` trait.

use crate::{Point, PredictError, PredictorKind};

/// A trajectory predictor: the `L_I` observed positions of one agent (oldest first,
/// one per frame step) in, its `L_O` next positions out.
pub trait Predictor: Send + Sync {
    /// The predictor's kind: its identity.
    fn kind(&self) -> PredictorKind;

    /// Short stable name: `cv`, `ridge`, `gru` (the kind's name).
    fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// `L_I`, the number of observed frames the predictor takes.
    fn history_len(&self) -> usize;

    /// `L_O`, the number of future frames it predicts.
    fn horizon(&self) -> usize;

    /// Writes the `L_O` predicted positions of the agent with `history` into `out`
    /// (cleared first), reusing its allocation.
    ///
    /// # Errors
    /// [`PredictError::HistoryLength`] for a history of the wrong length,
    /// [`PredictError::NonFinite`] for a non-finite position, or a model failure.
    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError>;

    /// As [`predict_into`](Predictor::predict_into), given the histories of the
    /// agent's neighbours too. The predictors of this crate ignore neighbours.
    ///
    /// # Errors
    /// As [`predict_into`](Predictor::predict_into).
    fn predict_with_neighbours_into(
        &self,
        history: &[Point],
        neighbours: &[&[Point]],
        out: &mut Vec<Point>,
    ) -> Result<(), PredictError> {
        let _ = neighbours;
        self.predict_into(history, out)
    }

    /// Predicts every history of `histories` into the matching element of `out`
    /// (which has as many), as [`predict_into`](Predictor::predict_into) one by
    /// one would. Predictors that run faster on a batch (ONNX models) override it.
    ///
    /// # Errors
    /// As [`predict_into`](Predictor::predict_into), for the first history that fails.
    fn predict_batch_into(
        &self,
        histories: &[&[Point]],
        out: &mut [Vec<Point>],
    ) -> Result<(), PredictError> {
        for (h, o) in histories.iter().zip(out.iter_mut()) {
            self.predict_into(h, o)?;
        }
        Ok(())
    }

    /// The prediction as a new vector.
    ///
    /// # Errors
    /// As [`predict_into`](Predictor::predict_into).
    fn predict(&self, history: &[Point]) -> Result<Vec<Point>, PredictError> {
        let mut out = Vec::with_capacity(self.horizon());
        self.predict_into(history, &mut out)?;
        Ok(out)
    }
}

/// Checks a history against a predictor's `L_I`.
pub(crate) fn check_history(history: &[Point], expected: usize) -> Result<(), PredictError> {
    if history.len() != expected {
        return Err(PredictError::HistoryLength {
            expected,
            got: history.len(),
        });
    }
    if let Some(i) = history.iter().position(|p| !p.is_finite()) {
        return Err(PredictError::NonFinite(i));
    }
    Ok(())
}
