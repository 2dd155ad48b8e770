//! CUSUM on a log-likelihood ratio: `W_t = max(0, W_{t−1} + log g(e_t)/f(e_t))`,
//! alarm when `W_t ≥ b`, in the paper's four variants.
//!
//! | variant | f (pre-change) | g (post-change) |
//! |---|---|---|
//! | Mix | the pre-change mixture | the post-change mixture |
//! | Sinmix | the pre-change mixture | one Gaussian with the post-change mean and variance |
//! | Single | one Gaussian with the pre-change mean and variance | same for post-change |
//! | Robust | the pre-change mixture | the pre-change mixture shifted by κ: `f(e − κ)` |
//!
//! Each update is O(1) and allocates nothing: Gaussian ratios reduce to a quadratic
//! in `e`, mixture ratios to one `exp` per extra component and one `ln`.

use crate::gmm::LogTerms;
use crate::{AlarmRule, Detector, DetectorError, Gaussian, Gmm, Step};

/// Which of the paper's CUSUM variants a [`Cusum`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Mixture f, mixture g (complete knowledge).
    Mix,
    /// Mixture f, moment-matched Gaussian g (partial knowledge of the post-change law).
    Sinmix,
    /// Moment-matched Gaussians for both (partial knowledge of both).
    Single,
    /// Mixture f, `f(e − κ)` as g (no knowledge of the post-change law).
    Robust,
}

impl Variant {
    /// The detector kind of this variant.
    pub fn kind(self) -> crate::DetectorKind {
        match self {
            Self::Mix => crate::DetectorKind::Mix,
            Self::Sinmix => crate::DetectorKind::Sinmix,
            Self::Single => crate::DetectorKind::Single,
            Self::Robust => crate::DetectorKind::Robust,
        }
    }

    /// The variant's stable name.
    pub fn name(self) -> &'static str {
        self.kind().name()
    }
}

/// The robust CUSUM's minimum shift κ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kappa {
    /// κ in the units of the observations.
    Absolute(f64),
    /// κ as this many standard deviations of the pre-change mixture.
    PreSd(f64),
}

/// A log-likelihood ratio `log g(e) / f(e)`, precomputed for fast evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum LogLikelihoodRatio {
    /// Two Gaussians: `a e² + b e + c`.
    Quadratic {
        /// Coefficient of `e²`.
        a: f64,
        /// Coefficient of `e`.
        b: f64,
        /// Constant.
        c: f64,
    },
    /// A mixture (or Gaussian) over a mixture, through log-sum-exp.
    Mixture {
        /// Post-change terms.
        g: MixtureTerms,
        /// Pre-change terms.
        f: MixtureTerms,
    },
}

/// Precomputed log-density terms of a mixture (opaque).
#[derive(Debug, Clone, PartialEq)]
pub struct MixtureTerms(LogTerms);

impl LogLikelihoodRatio {
    /// The ratio of two Gaussians.
    pub fn gaussians(f: &Gaussian, g: &Gaussian) -> Self {
        let (vf, vg) = (f.variance(), g.variance());
        let (mf, mg) = (f.mean(), g.mean());
        Self::Quadratic {
            a: 0.5 / vf - 0.5 / vg,
            b: mg / vg - mf / vf,
            c: 0.5 * mf * mf / vf - 0.5 * mg * mg / vg + (f.sd() / g.sd()).ln(),
        }
    }

    /// The ratio of two mixtures.
    pub fn mixtures(f: &Gmm, g: &Gmm) -> Self {
        Self::Mixture {
            g: MixtureTerms(g.terms().clone()),
            f: MixtureTerms(f.terms().clone()),
        }
    }

    /// `log g(e) / f(e)`. Finite for finite `e` within about 1e150 of the means; may
    /// be NaN beyond, where both densities underflow in log space.
    #[inline]
    pub fn at(&self, e: f64) -> f64 {
        match self {
            Self::Quadratic { a, b, c } => (a * e + b) * e + c,
            Self::Mixture { g, f } => {
                let (mg, sg) = g.0.max_and_sum(e);
                let (mf, sf) = f.0.max_and_sum(e);
                let ratio = sg / sf;
                if ratio == 1.0 {
                    mg - mf
                } else {
                    (mg - mf) + ratio.ln()
                }
            }
        }
    }
}

/// A CUSUM detector.
#[derive(Debug, Clone, PartialEq)]
pub struct Cusum {
    variant: Variant,
    llr: LogLikelihoodRatio,
    threshold: f64,
    statistic: f64,
    /// `S_t`, the running sum of log-likelihood ratios since the last rebase.
    sum: f64,
    /// `min(0, S_1, …, S_t)`, so that `W_t = S_t − low`.
    low: f64,
    skipped: u64,
}

/// The walk `S_t` is rebased (to `S = W`, `low = 0`) once it leaves
/// `[−REBASE, REBASE]`, so that `W = S − low` keeps an absolute rounding error near
/// `ulp(REBASE)` ≈ 2e-13.
const REBASE: f64 = 1024.0;

/// Observations per block of [`Cusum::run_into`](Detector::run_into): a block's
/// ratios and statistics (2 KiB each) stay in the L1 cache between the passes.
const RUN_BLOCK: usize = 256;

impl Cusum {
    /// CUSUM Mix: the mixtures themselves.
    ///
    /// # Errors
    /// [`DetectorError::BadThreshold`] for a threshold that is not finite and ≥ 0.
    pub fn mix(f: &Gmm, g: &Gmm, threshold: f64) -> Result<Self, DetectorError> {
        Self::with_llr(Variant::Mix, LogLikelihoodRatio::mixtures(f, g), threshold)
    }

    /// CUSUM Sinmix: mixture f, `N(μ_g, σ_g²)` from the post-change model's moments.
    ///
    /// # Errors
    /// As [`Cusum::mix`].
    pub fn sinmix(f: &Gmm, g: &Gmm, threshold: f64) -> Result<Self, DetectorError> {
        let g_hat = Gmm::single(g.moment_matched());
        Self::with_llr(
            Variant::Sinmix,
            LogLikelihoodRatio::mixtures(f, &g_hat),
            threshold,
        )
    }

    /// CUSUM Single: `N(μ_f, σ_f²)` and `N(μ_g, σ_g²)` from the models' moments.
    ///
    /// # Errors
    /// As [`Cusum::mix`].
    pub fn single(f: &Gmm, g: &Gmm, threshold: f64) -> Result<Self, DetectorError> {
        Self::gaussian(&f.moment_matched(), &g.moment_matched(), threshold)
    }

    /// A CUSUM between two Gaussians (the Single variant). With `f = N(0, 1)` and
    /// `g = N(2k, 1)` this is the tabular CUSUM with reference value k.
    ///
    /// # Errors
    /// As [`Cusum::mix`].
    pub fn gaussian(f: &Gaussian, g: &Gaussian, threshold: f64) -> Result<Self, DetectorError> {
        Self::with_llr(
            Variant::Single,
            LogLikelihoodRatio::gaussians(f, g),
            threshold,
        )
    }

    /// The robust minimum-shift CUSUM: `log f(e − κ) / f(e)`.
    ///
    /// # Errors
    /// [`DetectorError::BadKappa`] for κ not finite and > 0, or as [`Cusum::mix`].
    pub fn robust(f: &Gmm, kappa: Kappa, threshold: f64) -> Result<Self, DetectorError> {
        let shift = match kappa {
            Kappa::Absolute(k) => k,
            Kappa::PreSd(m) => m * f.variance().sqrt(),
        };
        if !(shift.is_finite() && shift > 0.0) {
            return Err(DetectorError::BadKappa(shift));
        }
        let g = f.shifted(shift)?;
        Self::with_llr(
            Variant::Robust,
            LogLikelihoodRatio::mixtures(f, &g),
            threshold,
        )
    }

    fn with_llr(
        variant: Variant,
        llr: LogLikelihoodRatio,
        threshold: f64,
    ) -> Result<Self, DetectorError> {
        check_threshold(threshold)?;
        Ok(Self {
            variant,
            llr,
            threshold,
            statistic: 0.0,
            sum: 0.0,
            low: 0.0,
            skipped: 0,
        })
    }

    /// The variant.
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// The log-likelihood ratio this CUSUM sums.
    pub fn log_likelihood_ratio(&self) -> &LogLikelihoodRatio {
        &self.llr
    }

    /// The same detector with another threshold, statistic reset.
    ///
    /// # Errors
    /// As [`Cusum::mix`].
    pub fn with_threshold(&self, threshold: f64) -> Result<Self, DetectorError> {
        Self::with_llr(self.variant, self.llr.clone(), threshold)
    }
}

/// One step of the walk: `W_t = max(0, W_{t−1} + llr)`, kept as `S_t − min(0, S_1,
/// …, S_t)` for the running sum `S`: the same statistic to float rounding, but one
/// update waits on the last only through an addition (and, beside it, a minimum),
/// not through an addition, a maximum and a minimum in a row. That chain is what
/// bounds a Single update.
#[inline(always)]
fn accumulate(sum: &mut f64, low: &mut f64, statistic: &mut f64, llr: f64) {
    let s = *sum + llr;
    let l = if s < *low { s } else { *low };
    // |S| ≤ REBASE at every step kept implies low ≥ −REBASE.
    if s.abs() <= REBASE {
        *sum = s;
        *low = l;
        *statistic = s - l;
    } else {
        // Rarely (a long walk, or an extreme error): restart the walk at the
        // statistic, saturated so that a finite error cannot make W infinite.
        let w = (*statistic + llr).clamp(0.0, f64::MAX);
        *sum = w;
        *low = 0.0;
        *statistic = w;
    }
}

/// The walk over a block of ratios, `walked[i]` the statistic after `ratios[i]`
/// (NaN: skipped); returns how many were skipped. Kept out of line so that the
/// walk's state stays in registers, away from the pressure of the ratios' loops.
#[inline(never)]
fn walk(state: (&mut f64, &mut f64, &mut f64), ratios: &[f64], walked: &mut [f64]) -> u64 {
    let (sum, low, statistic) = state;
    let (mut s, mut l, mut w) = (*sum, *low, *statistic);
    let mut skipped = 0;
    for (out, &r) in walked.iter_mut().zip(ratios) {
        if r.is_nan() {
            skipped += 1;
        } else {
            accumulate(&mut s, &mut l, &mut w, r);
        }
        *out = w;
    }
    (*sum, *low, *statistic) = (s, l, w);
    skipped
}

impl Detector for Cusum {
    /// Block by block: the block's log-likelihood ratios first (the Gaussian
    /// quadratic's loop vectorises), then the walk over them with its state in
    /// registers. The same arithmetic as [`update`](Detector::update), so the
    /// same statistics bit for bit.
    fn run_into(&mut self, xs: &[f64], out: &mut Vec<f64>) -> bool {
        let (mut sum, mut low, mut statistic) = (self.sum, self.low, self.statistic);
        let mut skipped = 0;
        let mut ratios = [0.0; RUN_BLOCK];
        let mut walked = [0.0; RUN_BLOCK];
        out.reserve(xs.len());
        for block in xs.chunks(RUN_BLOCK) {
            let ratios = &mut ratios[..block.len()];
            let walked = &mut walked[..block.len()];
            match &self.llr {
                // `at`'s operations, spelled out so that the loop vectorises.
                &LogLikelihoodRatio::Quadratic { a, b, c } => {
                    for (r, &e) in ratios.iter_mut().zip(block) {
                        let q = (a * e + b) * e + c;
                        *r = if e.is_finite() { q } else { f64::NAN };
                    }
                }
                llr @ LogLikelihoodRatio::Mixture { .. } => {
                    for (r, &e) in ratios.iter_mut().zip(block) {
                        *r = if e.is_finite() { llr.at(e) } else { f64::NAN };
                    }
                }
            }
            skipped += walk((&mut sum, &mut low, &mut statistic), ratios, walked);
            out.extend_from_slice(walked);
        }
        (self.sum, self.low, self.statistic) = (sum, low, statistic);
        self.skipped += skipped;
        !xs.is_empty() && self.alarmed()
    }

    #[inline]
    fn update(&mut self, e: f64) -> Step {
        let llr = if e.is_finite() {
            self.llr.at(e)
        } else {
            f64::NAN
        };
        if llr.is_nan() {
            self.skipped += 1;
        } else {
            accumulate(&mut self.sum, &mut self.low, &mut self.statistic, llr);
        }
        Step {
            statistic: self.statistic,
            alarm: self.statistic >= self.threshold,
        }
    }

    fn reset(&mut self) {
        self.statistic = 0.0;
        self.sum = 0.0;
        self.low = 0.0;
        self.skipped = 0;
    }

    fn kind(&self) -> crate::DetectorKind {
        self.variant.kind()
    }

    fn statistic(&self) -> f64 {
        self.statistic
    }

    fn threshold(&self) -> f64 {
        self.threshold
    }

    fn alarm_rule(&self) -> AlarmRule {
        AlarmRule::AtLeast
    }

    fn skipped(&self) -> u64 {
        self.skipped
    }
}

pub(crate) fn check_threshold(threshold: f64) -> Result<(), DetectorError> {
    if threshold.is_finite() && threshold >= 0.0 {
        Ok(())
    } else {
        Err(DetectorError::BadThreshold(threshold))
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    use super::*;

    /// The running-sum form against the textbook recursion, over walks long enough
    /// to be rebased many times at both ends: 20,000 pre-change samples (the walk
    /// falls far below −REBASE), then 20,000 post-change ones (W climbs past it).
    #[test]
    fn the_running_sum_form_is_the_recursion_to_rounding() {
        let f = Gaussian::new(0.0, 1.0).unwrap();
        let g = Gaussian::new(1.0, 1.5).unwrap();
        let mut d = Cusum::gaussian(&f, &g, 5.0).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        let mut w: f64 = 0.0;
        let (mut rebased_low, mut above) = (false, false);
        for t in 0..40_000 {
            let e = if t < 20_000 {
                f.sample(&mut rng)
            } else {
                g.sample(&mut rng)
            };
            w = (w + d.log_likelihood_ratio().at(e)).max(0.0);
            let s = d.update(e);
            assert!(
                (s.statistic - w).abs() <= 1e-12 * (1.0 + w),
                "t={t}: {} vs {w}",
                s.statistic
            );
            assert_eq!(s.alarm, s.statistic >= 5.0);
            rebased_low |= t < 20_000 && d.low == 0.0 && d.sum == d.statistic && t > 1000;
            above |= w > 2.0 * REBASE;
        }
        assert!(rebased_low && above);
    }
}
