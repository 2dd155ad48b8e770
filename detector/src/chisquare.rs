//! The moving-window Chi-square baseline (the paper's section 5.3.2).
//!
//! **Reading chosen.** The paper writes `χ²_t = Σ_{r=t−w+1}^{t} (g(e_t) − f(e_t))² / f(e_t)`
//! and calls it Pearson's test of observed against expected frequencies; as printed
//! the summand does not depend on `r`, and densities stand where frequencies should.
//! We implement the test the text describes: the support is cut into `k` bins that
//! are equally likely under the pre-change model f (edges at its quantiles), the last
//! `w` observations are counted per bin (`O_i`), and
//! `χ²_t = Σ_i (O_i − E)² / E` with `E = w / k` expected per bin under f. Only f is
//! needed. The alarm is `χ²_t > b`, as in the paper; until `w` observations have been
//! seen the statistic is 0. By default `k = clamp(w / 5, 2, 10)`, so every bin
//! expects at least five observations, the usual condition for Pearson's test.
//!
//! Memory is O(w + k); an update is O(k) with `k ≤ w / 2`.

use crate::cusum::check_threshold;
use crate::window::Ring;
use crate::{AlarmRule, Detector, DetectorError, Gmm, Step};

/// The Chi-square detector.
#[derive(Debug, Clone, PartialEq)]
pub struct ChiSquare {
    edges: Vec<f64>,
    counts: Vec<u32>,
    /// Σ counts², kept as the counts change (exact in integers).
    squares: u64,
    /// The bins of the window's observations (k ≤ 65,535).
    window: Ring<u16>,
    w: usize,
    threshold: f64,
    statistic: f64,
    skipped: u64,
}

impl ChiSquare {
    /// The default number of bins for a window of `w`.
    pub fn default_bins(w: usize) -> usize {
        (w / 5).clamp(2, 10)
    }

    /// A Chi-square detector against the pre-change model `f`, over a window of `w`
    /// observations and `bins` equiprobable bins (`None`: [`ChiSquare::default_bins`]).
    ///
    /// # Errors
    /// [`DetectorError::WindowTooShort`] when `w < 2 × bins` or `bins < 2`, or
    /// [`DetectorError::BadThreshold`].
    pub fn new(
        f: &Gmm,
        w: usize,
        bins: Option<usize>,
        threshold: f64,
    ) -> Result<Self, DetectorError> {
        let k = bins
            .unwrap_or_else(|| Self::default_bins(w))
            .clamp(2, usize::from(u16::MAX));
        if w < 2 * k || bins.is_some_and(|b| b < 2) {
            return Err(DetectorError::WindowTooShort {
                min: 2 * k.max(2),
                got: w,
            });
        }
        check_threshold(threshold)?;
        let edges = (1..k).map(|i| f.quantile(i as f64 / k as f64)).collect();
        Ok(Self {
            edges,
            counts: vec![0; k],
            squares: 0,
            window: Ring::new(w),
            w,
            threshold,
            statistic: 0.0,
            skipped: 0,
        })
    }

    /// The window length w.
    pub fn window(&self) -> usize {
        self.w
    }

    /// The number of bins k.
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Pearson's statistic of a full window: Σ (o − e)² / e with e = w / k, which
    /// is k Σ o² / w − w since Σ o = w.
    fn pearson(&self) -> f64 {
        let (k, w) = (self.counts.len() as f64, self.w as f64);
        k * self.squares as f64 / w - w
    }
}

impl Detector for ChiSquare {
    #[inline]
    fn update(&mut self, e: f64) -> Step {
        if !e.is_finite() {
            self.skipped += 1;
        } else {
            // The edges are sorted, so the bin is the number of edges at or below
            // `e`: counted without a branch (k − 1 comparisons, a handful by
            // default), not found by bisection, whose branches a stream of errors
            // makes unpredictable.
            let bin = self.edges.iter().filter(|&&edge| edge <= e).count();
            // (o + 1)² − o² = 2o + 1, and (o − 1)² − o² = 1 − 2o.
            self.squares += 2 * u64::from(self.counts[bin]) + 1;
            self.counts[bin] += 1;
            // `bin < k ≤ u16::MAX`, as `new` clamps k.
            if let Some(old) = self.window.push(bin as u16).map(usize::from) {
                self.squares -= 2 * u64::from(self.counts[old]) - 1;
                self.counts[old] -= 1;
            }
            self.statistic = if self.window.is_full() {
                self.pearson()
            } else {
                0.0
            };
        }
        Step {
            statistic: self.statistic,
            alarm: self.statistic > self.threshold,
        }
    }

    fn reset(&mut self) {
        self.window.clear();
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.squares = 0;
        self.statistic = 0.0;
        self.skipped = 0;
    }

    fn kind(&self) -> crate::DetectorKind {
        crate::DetectorKind::ChiSquare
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Gaussian;

    /// Pearson's statistic summed bin by bin, as its definition reads.
    fn direct(c: &ChiSquare) -> f64 {
        let e = c.w as f64 / c.counts.len() as f64;
        c.counts
            .iter()
            .map(|&o| (f64::from(o) - e).powi(2) / e)
            .sum()
    }

    #[test]
    fn the_running_statistic_is_pearsons_sum_over_the_bins() {
        let f = Gmm::new([(1.0, Gaussian::new(0.0, 1.0).unwrap())]).unwrap();
        let mut c = ChiSquare::new(&f, 30, Some(6), 1e9).unwrap();
        let (mut x, mut largest): (f64, f64) = (0.3, 0.0);
        for i in 0..2_000 {
            // A deterministic stream that wanders over every bin and sometimes
            // stays in one.
            x = if i % 97 < 40 {
                2.5
            } else {
                (x * 7.3 + 1.1).sin() * 2.0
            };
            let s = c.update(x).statistic;
            largest = largest.max(s);
            if c.window.is_full() {
                assert!(
                    (s - direct(&c)).abs() <= 1e-9 * direct(&c).max(1.0),
                    "{s} at {i}"
                );
            }
        }
        // A window all in one bin reaches the bound w (k − 1) exactly.
        assert_eq!(largest, 150.0);
    }
}
