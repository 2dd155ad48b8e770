//! The error that ends a run, open or closed loop.

use predict::PredictError;
use sim::backend::BackendError;

/// An error that ends a closed-loop (or open-loop) run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// The backend failed.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The predictor failed.
    #[error(transparent)]
    Predict(#[from] PredictError),
    /// The ego left the world.
    #[error("the ego is not in the frame at {0} s")]
    NoEgo(f64),
}
