//! Quickest-change detection of a scalar stream, as in the paper this project builds
//! on: Gaussian-mixture models of the pre- and post-change laws, the CUSUM variants
//! (Mix, Sinmix, Single, robust minimum-shift), the Z-score and Chi-square
//! baselines, and the tools to trust them: Monte Carlo MTFA and WADD, threshold
//! calibration, an independent Markov-chain method, and the expectations and KL
//! divergences behind the paper's correctness criterion.
//!
//! **For:** anything that turns a stream of `f64` into "has it changed yet?", with
//! numbers you can defend.
//!
//! **Not for:** traffic, predictors or prediction errors; the `stack` crate's monitor
//! produces the error streams and feeds them here. This crate never sees a vehicle.
//!
//! A key design decision: a detector's statistic never depends on its threshold
//! (the alarm is a comparison made after the update). Calibration exploits this: one
//! set of seeded paths, simulated until the statistic reaches a cap, gives the exact
//! Monte Carlo first-alarm time for every threshold below the cap, so the MTFA is a
//! monotone step function of the threshold and the search over it is exact.
//!
//! ```
//! use detector::{Cusum, Detector, Gaussian, Gmm, McOptions, evaluate, Law};
//!
//! let f = Gmm::new([(0.6, Gaussian::new(1.0, 0.3)?), (0.4, Gaussian::new(2.0, 0.5)?)])?;
//! let g = f.shifted(1.5)?;
//! let mut cusum = Cusum::mix(&f, &g, 5.0)?;
//! let step = cusum.update(4.0); // a large error pushes W_t up
//! assert!(step.statistic > 0.0);
//!
//! let options = McOptions { trials: 500, ..McOptions::default() };
//! let eval = evaluate(&cusum, &Law::from(f), &Law::from(g), &options)?;
//! assert!(eval.mtfa.mean > eval.wadd.mean);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// User input reaches this library: errors are returned, never `unwrap`ped (tests exempt,
// see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

mod any;
mod blocks;
mod chisquare;
mod cusum;
mod detector;
mod elementary;
mod error;
mod evaluate;
mod fit;
mod gaussian;
mod gmm;
mod kind;
mod law;
mod markov;
mod moments;
mod passage;
mod ratios;
mod walk;
mod window;
mod zscore;

pub mod invariants;
pub mod spec;

pub use any::{AnyDetector, DetectorOptions};
pub use blocks::{BlockCursor, BlockPool};
pub use chisquare::ChiSquare;
pub use cusum::{Cusum, Kappa, LogLikelihoodRatio, MixtureTerms, Variant};
pub use detector::{AlarmRule, Detector, Step};
pub use error::{DetectorError, EvalError, FitError, ModelError};
pub use evaluate::{
    Calibration, Evaluation, McOptions, calibrate, calibrate_many, delay_curve, delays, evaluate,
};
pub use fit::{Fit, FitOptions, Selection, fit_gmm, parameter_count, select_k};
pub use gaussian::{Gaussian, MIN_RELATIVE_SD};
pub use gmm::{Component, Gmm, WEIGHT_SUM_TOLERANCE};
pub use kind::{DetectorKind, UnknownDetector};
pub use law::{Law, Pool};
pub use markov::{cusum_arl, gaussian_llr_increment};
pub use moments::{
    Correctness, LlrMoments, Quadrature, correctness, expectation, kl_divergence, llr_moments,
};
pub use passage::Estimate;
pub use zscore::ZScore;
