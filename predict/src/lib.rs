//! Trajectory predictors under test, their error metrics, and single-frame
//! adversarial perturbations of their inputs.
//!
//! **For:** turning the `L_I` observed positions of an agent into `L_O` predicted
//! ones (constant velocity, ridge regression, a GRU trained with candle, any ONNX
//! model run by tract, a frame's agents in one batch), scoring a prediction against
//! the truth (ADE, FDE, RMSE, and the error across the path), training and saving
//! the learned models (and exporting them to ONNX), and perturbing one observed
//! frame to hurt a prediction as much as physically plausible.
//!
//! **Not for:** traffic or time. A predictor sees positions sampled at a fixed frame
//! step and nothing else; the `stack` crate's monitor decides what is observed
//! when, keeps the scoring causal and feeds the errors to `detector`.
//!
//! Learned predictors work in the agent-centred [`LocalFrame`] (origin at the last
//! observed position, x along the direction of travel), so a model trained on one
//! direction of a road serves every direction; a turning car is what they have not
//! seen.
//!
//! ```
//! use predict::{ConstantVelocity, Metric, Point, Predictor};
//!
//! let cv = ConstantVelocity::new(3, 2)?;
//! let history = [Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(2.0, 0.0)];
//! let predicted = cv.predict(&history)?;
//! assert_eq!(predicted, [Point::new(3.0, 0.0), Point::new(4.0, 0.0)]);
//! let truth = [Point::new(3.0, 0.0), Point::new(4.0, 1.0)];
//! assert_eq!(Metric::Fde.error(&predicted, &truth), 1.0);
//! # Ok::<(), predict::PredictError>(())
//! ```

// User input reaches this library: errors are returned, never `unwrap`ped (tests exempt,
// see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

mod cv;
mod dataset;
mod error;
mod gru;
mod kind;
mod metrics;
mod model_file;
mod onnx;
mod perturb;
mod point;
mod predictor;
mod ridge;

pub use cv::ConstantVelocity;
pub use dataset::{Dataset, Sample};
pub use error::PredictError;
pub use gru::{Gru, GruOptions, GruTraining};
pub use kind::{PredictorKind, UnknownPredictor};
pub use metrics::{Errors, Metric, UnknownMetric};
pub use model_file::{MODEL_FORMAT, MODEL_VERSION, SavedModel};
pub use onnx::{OPSET as ONNX_OPSET, OnnxPredictor, export as export_onnx};
pub use perturb::{
    KinematicLimits, Objective, PerturbOptions, Perturbation, Search, error_increase, kinematics,
    perturb,
};
pub use point::{LocalFrame, Point};
pub use predictor::Predictor;
pub use ridge::Ridge;
