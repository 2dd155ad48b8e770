//! Prediction error metrics, as in the paper's section 3.1, per prediction.
//!
//! - ADE: the mean over the `L_O` future frames of the Euclidean distance between
//!   predicted and true positions.
//! - FDE: the Euclidean distance at the last future frame. The paper's formula
//!   carries a stray `1/L_O` factor; this is the standard final displacement error.
//! - RMSE: the square root of the mean squared distance over the future frames.

use std::fmt;
use std::str::FromStr;

use crate::Point;

/// One of the three error metrics. Serialised (and, with the `clap` feature,
/// parsed as a flag value) by its [`name`](Self::name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum), value(rename_all = "lower"))]
pub enum Metric {
    /// Average displacement error.
    Ade,
    /// Final displacement error.
    Fde,
    /// Root mean squared error.
    Rmse,
}

impl Metric {
    /// All three, in the paper's order.
    pub const ALL: [Self; 3] = [Self::Ade, Self::Fde, Self::Rmse];

    /// Stable lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ade => "ade",
            Self::Fde => "fde",
            Self::Rmse => "rmse",
        }
    }

    /// The error of `predicted` against `truth` (same non-zero length).
    ///
    /// # Panics
    /// When the lengths differ or are zero: a caller bug, not a data condition.
    pub fn error(self, predicted: &[Point], truth: &[Point]) -> f64 {
        assert!(
            !truth.is_empty() && predicted.len() == truth.len(),
            "prediction of {} frames against truth of {}",
            predicted.len(),
            truth.len()
        );
        let n = truth.len() as f64;
        match self {
            Self::Ade => {
                predicted
                    .iter()
                    .zip(truth)
                    .map(|(p, t)| p.distance(*t))
                    .sum::<f64>()
                    / n
            }
            Self::Fde => predicted[predicted.len() - 1].distance(truth[truth.len() - 1]),
            Self::Rmse => {
                let sq: f64 = predicted
                    .iter()
                    .zip(truth)
                    .map(|(p, t)| {
                        let d = p.distance(*t);
                        d * d
                    })
                    .sum();
                (sq / n).sqrt()
            }
        }
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// An unknown metric name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown metric '{0}': expected ade, fde or rmse")]
pub struct UnknownMetric(pub String);

impl FromStr for Metric {
    type Err = UnknownMetric;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMetric(s.to_owned()))
    }
}

/// All three errors at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    /// ADE.
    pub ade_m: f64,
    /// FDE.
    pub fde_m: f64,
    /// RMSE.
    pub rmse_m: f64,
}

impl Errors {
    /// The three errors of `predicted` against `truth`, in one pass.
    pub fn of(predicted: &[Point], truth: &[Point]) -> Self {
        assert!(
            !truth.is_empty() && predicted.len() == truth.len(),
            "length mismatch"
        );
        Self::of_pairs(predicted.iter().copied().zip(truth.iter().copied()))
    }

    /// The three errors over `(predicted, true)` position pairs in horizon order,
    /// as [`of`](Self::of) on the two sequences (without collecting them first).
    ///
    /// # Panics
    /// On no pair at all.
    pub fn of_pairs(pairs: impl IntoIterator<Item = (Point, Point)>) -> Self {
        // Squared distances summed as they are; the square root of each (not
        // `hypot`, several times slower, for coordinates far from overflow) for the
        // ADE and the FDE.
        let (mut n, mut sum, mut sq, mut last) = (0_usize, 0.0, 0.0, 0.0);
        for (p, t) in pairs {
            let (dx, dy) = (p.x_m - t.x_m, p.y_m - t.y_m);
            let d2 = dx * dx + dy * dy;
            last = d2.sqrt();
            sum += last;
            sq += d2;
            n += 1;
        }
        assert!(n > 0, "no positions to score");
        let n = n as f64;
        Self {
            ade_m: sum / n,
            fde_m: last,
            rmse_m: (sq / n).sqrt(),
        }
    }

    /// The value of one metric.
    pub fn get(&self, metric: Metric) -> f64 {
        match metric {
            Metric::Ade => self.ade_m,
            Metric::Fde => self.fde_m,
            Metric::Rmse => self.rmse_m,
        }
    }
}
