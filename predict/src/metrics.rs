//! Prediction error metrics, as in the paper's section 3.1, per prediction.
//!
//! - ADE: the mean over the `L_O` future frames of the Euclidean distance between
//!   predicted and true positions.
//! - FDE: the Euclidean distance at the last future frame. The paper's formula
//!   carries a stray `1/L_O` factor; this is the standard final displacement error.
//! - RMSE: the square root of the mean squared distance over the future frames.
//!
//! Beside them, not in the paper, the lateral error: the mean over the future
//! frames of the error's component across the observed path, the direction from
//! the previous observed position to the next (one-sided at the ends). Where the
//! path moves less than [`MIN_PATH_STEP_M`] over that span (a car standing, or a
//! window of one frame), it is the whole distance: no direction is known to
//! measure across. A predictor that misjudges where a car is heading shows in it
//! undiluted by how far along the car gets.

use std::fmt;
use std::str::FromStr;

use crate::Point;

/// Below this path movement (m) between the observed positions either side of a
/// frame, the lateral error of that frame is the whole distance.
pub const MIN_PATH_STEP_M: f64 = 1.0;

/// One of the error metrics. Serialised (and, with the `clap` feature,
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
    /// Mean error across the observed path (not in the paper).
    Lateral,
}

impl Metric {
    /// The paper's three, in its order.
    pub const PAPER: [Self; 3] = [Self::Ade, Self::Fde, Self::Rmse];

    /// Every metric: the paper's three, then the lateral error.
    pub const ALL: [Self; 4] = [Self::Ade, Self::Fde, Self::Rmse, Self::Lateral];

    /// Stable lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ade => "ade",
            Self::Fde => "fde",
            Self::Rmse => "rmse",
            Self::Lateral => "lateral",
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
        let pairs = predicted.iter().zip(truth);
        match self {
            Self::Ade => pairs.map(|(p, t)| p.distance(*t)).sum::<f64>() / n,
            Self::Fde => predicted[predicted.len() - 1].distance(truth[truth.len() - 1]),
            Self::Rmse => {
                let sq: f64 = pairs
                    .map(|(p, t)| {
                        let d = p.distance(*t);
                        d * d
                    })
                    .sum();
                (sq / n).sqrt()
            }
            Self::Lateral => Errors::of(predicted, truth).lateral_m,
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
#[error("unknown metric '{0}': expected ade, fde, rmse or lateral")]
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

/// Every error at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    /// ADE.
    pub ade_m: f64,
    /// FDE.
    pub fde_m: f64,
    /// RMSE.
    pub rmse_m: f64,
    /// Lateral error.
    pub lateral_m: f64,
}

impl Errors {
    /// No error at all: the start of a sum.
    pub const ZERO: Self = Self {
        ade_m: 0.0,
        fde_m: 0.0,
        rmse_m: 0.0,
        lateral_m: 0.0,
    };

    /// Each error plus `other`'s (for means over many predictions).
    pub fn add(&mut self, other: &Self) {
        self.ade_m += other.ade_m;
        self.fde_m += other.fde_m;
        self.rmse_m += other.rmse_m;
        self.lateral_m += other.lateral_m;
    }

    /// Each error divided by `n`.
    pub fn divided(self, n: f64) -> Self {
        Self {
            ade_m: self.ade_m / n,
            fde_m: self.fde_m / n,
            rmse_m: self.rmse_m / n,
            lateral_m: self.lateral_m / n,
        }
    }

    /// The errors of `predicted` against `truth`, in one pass.
    pub fn of(predicted: &[Point], truth: &[Point]) -> Self {
        assert!(
            !truth.is_empty() && predicted.len() == truth.len(),
            "length mismatch"
        );
        Self::of_pairs(predicted.iter().copied().zip(truth.iter().copied()))
    }

    /// The errors over `(predicted, true)` position pairs in horizon order,
    /// as [`of`](Self::of) on the two sequences (without collecting them first).
    ///
    /// # Panics
    /// On no pair at all.
    pub fn of_pairs(pairs: impl IntoIterator<Item = (Point, Point)>) -> Self {
        // Squared distances summed as they are; the square root of each (not
        // `hypot`, several times slower, for coordinates far from overflow) for the
        // ADE and the FDE. A frame's lateral error needs the next true position, so
        // it is taken one pair late.
        let (mut n, mut sum, mut sq, mut last) = (0_usize, 0.0, 0.0, 0.0);
        let mut lateral = 0.0;
        let mut before: Option<Point> = None;
        let mut pending: Option<(Point, Point)> = None;
        for (p, t) in pairs {
            let (dx, dy) = (p.x_m - t.x_m, p.y_m - t.y_m);
            let d2 = dx * dx + dy * dy;
            last = d2.sqrt();
            sum += last;
            sq += d2;
            n += 1;
            if let Some((pp, pt)) = pending {
                lateral += across(pp, pt, before.unwrap_or(pt), t);
                before = Some(pt);
            }
            pending = Some((p, t));
        }
        assert!(n > 0, "no positions to score");
        if let Some((pp, pt)) = pending {
            lateral += across(pp, pt, before.unwrap_or(pt), pt);
        }
        let n = n as f64;
        Self {
            ade_m: sum / n,
            fde_m: last,
            rmse_m: (sq / n).sqrt(),
            lateral_m: lateral / n,
        }
    }

    /// The value of one metric.
    pub fn get(&self, metric: Metric) -> f64 {
        match metric {
            Metric::Ade => self.ade_m,
            Metric::Fde => self.fde_m,
            Metric::Rmse => self.rmse_m,
            Metric::Lateral => self.lateral_m,
        }
    }
}

/// The distance of `predicted` from `truth` across the path from `from` to `to`,
/// or the whole distance where that path is shorter than [`MIN_PATH_STEP_M`].
fn across(predicted: Point, truth: Point, from: Point, to: Point) -> f64 {
    let (ex, ey) = (predicted.x_m - truth.x_m, predicted.y_m - truth.y_m);
    let (ux, uy) = (to.x_m - from.x_m, to.y_m - from.y_m);
    let step = (ux * ux + uy * uy).sqrt();
    if step < MIN_PATH_STEP_M {
        return (ex * ex + ey * ey).sqrt();
    }
    (ex * uy - ey * ux).abs() / step
}
