//! Training and evaluation samples: observed histories with their true futures.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64Mcg;

use crate::{Errors, Point, PredictError, Predictor};

/// One agent's `L_I` observed positions and the `L_O` that followed.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Observed positions, oldest first.
    pub history: Vec<Point>,
    /// The true next positions.
    pub future: Vec<Point>,
}

/// Samples that all share one `L_I` and one `L_O`, with finite positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    samples: Vec<Sample>,
    history_len: usize,
    horizon: usize,
}

impl Dataset {
    /// Validates `samples` against `history_len` and `horizon`.
    ///
    /// # Errors
    /// [`PredictError::BadData`] for no samples, a shape mismatch or a non-finite
    /// position.
    pub fn new(
        samples: Vec<Sample>,
        history_len: usize,
        horizon: usize,
    ) -> Result<Self, PredictError> {
        if samples.is_empty() {
            return Err(PredictError::BadData("no samples".into()));
        }
        for (i, s) in samples.iter().enumerate() {
            if s.history.len() != history_len || s.future.len() != horizon {
                return Err(PredictError::BadData(format!(
                    "sample {i} has {}/{} frames, expected {history_len}/{horizon}",
                    s.history.len(),
                    s.future.len()
                )));
            }
            if s.history.iter().chain(&s.future).any(|p| !p.is_finite()) {
                return Err(PredictError::BadData(format!(
                    "sample {i} has a non-finite position"
                )));
            }
        }
        Ok(Self {
            samples,
            history_len,
            horizon,
        })
    }

    /// The samples.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// `L_I`.
    pub fn history_len(&self) -> usize {
        self.history_len
    }

    /// `L_O`.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether there are no samples (never true for a built dataset).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// A seeded shuffle split into `(train, validation)`, the validation part holding
    /// `fraction` of the samples (at least one of each when there are two or more).
    ///
    /// # Errors
    /// [`PredictError::BadData`] when fewer than two samples exist or `fraction` is
    /// not in `(0, 1)`.
    pub fn split(&self, fraction: f64, seed: u64) -> Result<(Self, Self), PredictError> {
        if self.samples.len() < 2 || !(fraction > 0.0 && fraction < 1.0) {
            return Err(PredictError::BadData(format!(
                "cannot split {} samples with validation fraction {fraction}",
                self.samples.len()
            )));
        }
        let mut order: Vec<usize> = (0..self.samples.len()).collect();
        order.shuffle(&mut Pcg64Mcg::seed_from_u64(seed));
        let n_val = ((self.samples.len() as f64 * fraction).round() as usize)
            .clamp(1, self.samples.len() - 1);
        let pick = |ids: &[usize]| Self {
            samples: ids.iter().map(|&i| self.samples[i].clone()).collect(),
            history_len: self.history_len,
            horizon: self.horizon,
        };
        Ok((pick(&order[n_val..]), pick(&order[..n_val])))
    }

    /// Mean errors of `predictor` over the samples.
    ///
    /// # Errors
    /// Whatever the predictor returns.
    pub fn mean_errors(&self, predictor: &dyn Predictor) -> Result<Errors, PredictError> {
        let mut sum = Errors::ZERO;
        let mut out = Vec::with_capacity(self.horizon);
        for s in &self.samples {
            predictor.predict_into(&s.history, &mut out)?;
            sum.add(&Errors::of(&out, &s.future));
        }
        Ok(sum.divided(self.samples.len() as f64))
    }
}
