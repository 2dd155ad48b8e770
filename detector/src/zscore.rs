//! The moving-window Z-score baseline (the paper's section 5.3.1).
//!
//! **Reading chosen.** The paper defines `z_t = (e_t − ē_t) / σ_t` with the mean and
//! the standard deviation over the window `r = t−w+1..t`, which *includes* `e_t`.
//! Taken literally the statistic is bounded, `|z_t| ≤ (w−1)/√w`, so any threshold
//! above that bound can never alarm and calibration to a long mean time to false
//! alarm is impossible. We therefore compare `e_t` with the `w` observations that
//! *precede* it: `ē_t` and `σ_t` (population form, `1/w`) over `r = t−w..t−1`. The
//! statistic is `|z_t|`, the alarm `|z_t| > b`, as in the paper. Until `w`
//! observations have been seen the statistic is 0. A window with zero spread gives
//! 0 when `e_t` equals its mean and `f64::MAX` otherwise.
//!
//! Memory is O(w) (the window); updates are O(1), with the running sums refreshed
//! exactly every `w` updates so that rounding cannot drift.

use crate::cusum::check_threshold;
use crate::window::Ring;
use crate::{AlarmRule, Detector, DetectorError, Step};

/// The Z-score detector.
#[derive(Debug, Clone, PartialEq)]
pub struct ZScore {
    window: Ring<f64>,
    w: usize,
    /// `1 / w`, computed once.
    inv_w: f64,
    threshold: f64,
    statistic: f64,
    skipped: u64,
    /// Sums of `x − origin` and `(x − origin)²` over the window.
    sum: f64,
    sum_sq: f64,
    origin: f64,
    since_refresh: usize,
}

impl ZScore {
    /// A Z-score detector over a window of `w ≥ 2` observations.
    ///
    /// # Errors
    /// [`DetectorError::WindowTooShort`] or [`DetectorError::BadThreshold`].
    pub fn new(w: usize, threshold: f64) -> Result<Self, DetectorError> {
        if w < 2 {
            return Err(DetectorError::WindowTooShort { min: 2, got: w });
        }
        check_threshold(threshold)?;
        Ok(Self {
            window: Ring::new(w),
            w,
            inv_w: 1.0 / w as f64,
            threshold,
            statistic: 0.0,
            skipped: 0,
            sum: 0.0,
            sum_sq: 0.0,
            origin: 0.0,
            since_refresh: 0,
        })
    }

    /// The window length w.
    pub fn window(&self) -> usize {
        self.w
    }

    fn score(&self, e: f64) -> f64 {
        // Products with 1/w, not quotients by w: the two divisions would stand in
        // line before the square root.
        let inv_n = self.inv_w;
        let mean = self.sum * inv_n;
        let var = (self.sum_sq * inv_n - mean * mean).max(0.0);
        let d = (e - self.origin - mean).abs();
        if var > 0.0 {
            (d / var.sqrt()).min(f64::MAX)
        } else if d == 0.0 {
            0.0
        } else {
            f64::MAX
        }
    }

    fn refresh(&mut self) {
        let n = self.w as f64;
        let mean = self.window.iter().sum::<f64>() / n;
        self.origin = mean;
        (self.sum, self.sum_sq) = self.window.iter().fold((0.0, 0.0), |(s, q), x| {
            let d = x - mean;
            (s + d, q + d * d)
        });
        self.since_refresh = 0;
    }
}

impl Detector for ZScore {
    #[inline]
    fn update(&mut self, e: f64) -> Step {
        if !e.is_finite() {
            self.skipped += 1;
        } else {
            self.statistic = if self.window.is_full() {
                self.score(e)
            } else {
                0.0
            };
            let d = e - self.origin;
            self.sum += d;
            self.sum_sq += d * d;
            if let Some(old) = self.window.push(e) {
                let d = old - self.origin;
                self.sum -= d;
                self.sum_sq -= d * d;
            }
            self.since_refresh += 1;
            if self.window.is_full() && self.since_refresh >= self.w {
                self.refresh();
            }
        }
        Step {
            statistic: self.statistic,
            alarm: self.statistic > self.threshold,
        }
    }

    fn reset(&mut self) {
        self.window.clear();
        self.statistic = 0.0;
        self.skipped = 0;
        self.sum = 0.0;
        self.sum_sq = 0.0;
        self.origin = 0.0;
        self.since_refresh = 0;
    }

    fn kind(&self) -> crate::DetectorKind {
        crate::DetectorKind::ZScore
    }

    fn statistic(&self) -> f64 {
        self.statistic
    }

    fn threshold(&self) -> f64 {
        self.threshold
    }

    fn alarm_rule(&self) -> AlarmRule {
        AlarmRule::Above
    }

    fn skipped(&self) -> u64 {
        self.skipped
    }

    fn warm_up(&self) -> usize {
        self.w
    }
}
