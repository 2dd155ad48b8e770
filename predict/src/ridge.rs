//! Ridge regression from history displacements to future positions.
//!
//! In the agent-centred [`LocalFrame`], the features are the `L_I − 1` displacements
//! between consecutive observed positions (plus a constant), the targets the `L_O`
//! future positions relative to the last observed one. The weights solve
//! `(XᵀX + λ D) W = XᵀY` with `D` the identity except for the constant's entry (the
//! intercept is not shrunk).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::predictor::check_history;
use crate::{Dataset, LocalFrame, Point, PredictError, Predictor};

/// A fitted ridge-regression predictor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ridge {
    pub(crate) history_len: usize,
    pub(crate) horizon: usize,
    pub(crate) lambda: f64,
    /// `(features + 1) × (2 L_O)`, row-major.
    pub(crate) weights: Vec<f64>,
}

impl Ridge {
    /// Fits the model to `data` with regularisation `lambda ≥ 0`.
    ///
    /// # Errors
    /// [`PredictError::BadSettings`] for `L_I < 2` or a bad `lambda`;
    /// [`PredictError::Singular`] when the system cannot be solved.
    pub fn fit(data: &Dataset, lambda: f64) -> Result<Self, PredictError> {
        let (l_i, l_o) = (data.history_len(), data.horizon());
        if l_i < 2 {
            return Err(PredictError::BadSettings("ridge needs L_I >= 2".into()));
        }
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(PredictError::BadSettings(format!(
                "lambda must be >= 0, got {lambda}"
            )));
        }
        let p = 2 * (l_i - 1) + 1;
        let q = 2 * l_o;
        let mut xtx = DMatrix::<f64>::zeros(p, p);
        let mut xty = DMatrix::<f64>::zeros(p, q);
        let mut x = vec![0.0; p];
        let mut y = vec![0.0; q];
        for s in data.samples() {
            let frame = LocalFrame::of(&s.history);
            features(&frame, &s.history, &mut x);
            for (k, f) in s.future.iter().enumerate() {
                let l = frame.to_local(*f);
                y[2 * k] = l.x_m;
                y[2 * k + 1] = l.y_m;
            }
            for i in 0..p {
                for j in 0..p {
                    xtx[(i, j)] += x[i] * x[j];
                }
                for j in 0..q {
                    xty[(i, j)] += x[i] * y[j];
                }
            }
        }
        for i in 0..p - 1 {
            xtx[(i, i)] += lambda;
        }
        let w = xtx.cholesky().ok_or(PredictError::Singular)?.solve(&xty);
        let weights = (0..p)
            .flat_map(|i| (0..q).map(move |j| (i, j)))
            .map(|(i, j)| w[(i, j)])
            .collect();
        Ok(Self {
            history_len: l_i,
            horizon: l_o,
            lambda,
            weights,
        })
    }

    /// The regularisation used.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Checks a deserialised model's shape.
    pub(crate) fn validate(&self) -> Result<(), String> {
        let want = (2 * (self.history_len.max(2) - 1) + 1) * 2 * self.horizon;
        if self.history_len < 2 || self.horizon == 0 || self.weights.len() != want {
            return Err(format!(
                "ridge weights hold {} values, L_I = {} and L_O = {} need {want}",
                self.weights.len(),
                self.history_len,
                self.horizon
            ));
        }
        if self.weights.iter().any(|w| !w.is_finite()) {
            return Err("ridge weights are not all finite".into());
        }
        Ok(())
    }
}

fn features(frame: &LocalFrame, history: &[Point], x: &mut [f64]) {
    for (k, d) in frame.displacements(history).enumerate() {
        x[2 * k] = d.x_m;
        x[2 * k + 1] = d.y_m;
    }
    let last = x.len() - 1;
    x[last] = 1.0;
}

impl Predictor for Ridge {
    fn kind(&self) -> crate::PredictorKind {
        crate::PredictorKind::Ridge
    }

    fn history_len(&self) -> usize {
        self.history_len
    }

    fn horizon(&self) -> usize {
        self.horizon
    }

    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError> {
        check_history(history, self.history_len)?;
        let frame = LocalFrame::of(history);
        let q = 2 * self.horizon;
        let mut x = [0.0; 64];
        let p = 2 * (self.history_len - 1) + 1;
        let mut heap;
        let x: &mut [f64] = if p <= x.len() {
            &mut x[..p]
        } else {
            heap = vec![0.0; p];
            &mut heap
        };
        features(&frame, history, x);
        out.clear();
        for k in 0..self.horizon {
            let (mut lx, mut ly) = (0.0, 0.0);
            for (i, xi) in x.iter().enumerate() {
                lx += xi * self.weights[i * q + 2 * k];
                ly += xi * self.weights[i * q + 2 * k + 1];
            }
            out.push(frame.to_world(Point::new(lx, ly)));
        }
        Ok(())
    }
}
