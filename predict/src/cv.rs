//! The constant-velocity predictor.

use crate::predictor::check_history;
use crate::{Point, PredictError, Predictor};

/// Extrapolates the mean velocity over the history (`L_I ≥ 2`): position `k` of the
/// future is `last + k × (last − first) / (L_I − 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConstantVelocity {
    history_len: usize,
    horizon: usize,
}

impl ConstantVelocity {
    /// A predictor over `history_len ≥ 2` observed and `horizon ≥ 1` future frames.
    ///
    /// # Errors
    /// [`PredictError::BadSettings`] otherwise.
    pub fn new(history_len: usize, horizon: usize) -> Result<Self, PredictError> {
        if history_len < 2 || horizon == 0 {
            return Err(PredictError::BadSettings(format!(
                "constant velocity needs L_I >= 2 and L_O >= 1, got {history_len} and {horizon}"
            )));
        }
        Ok(Self {
            history_len,
            horizon,
        })
    }
}

impl Predictor for ConstantVelocity {
    fn kind(&self) -> crate::PredictorKind {
        crate::PredictorKind::Cv
    }

    fn history_len(&self) -> usize {
        self.history_len
    }

    fn horizon(&self) -> usize {
        self.horizon
    }

    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError> {
        check_history(history, self.history_len)?;
        let last = history[history.len() - 1];
        let step = last
            .minus(history[0])
            .scaled(1.0 / (history.len() - 1) as f64);
        out.clear();
        out.extend((1..self.horizon + 1).map(|k| last.plus(step.scaled(k as f64))));
        Ok(())
    }
}
