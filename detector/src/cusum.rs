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
//! in `e`, mixture ratios to one `exp` per component beyond the largest and one
//! `ln`, in the crate's own arithmetic, batched when many are asked at once
//! ([`LogLikelihoodRatio::ratios_into`], [`Detector::run_into`]).

use pulp::{Arch, Simd, WithSimd};

use crate::gmm::LogTerms;
use crate::ratios::{mixture_ratio, mixture_ratios};
use crate::walk::Walk;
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
            Self::Mixture { g, f } => mixture_ratio(&g.0, &f.0, e),
        }
    }

    /// [`at`](Self::at) of each `xs[i]` into `out[i]` (as many as the shorter of
    /// the two holds), NaN for a non-finite `xs[i]`: the same values as `at` one
    /// by one, bit for bit, many at a time in SIMD lanes.
    #[inline(always)]
    pub fn ratios_into(&self, xs: &[f64], out: &mut [f64]) {
        match self {
            // `at`'s operations, spelled out so that the loop vectorises.
            &Self::Quadratic { a, b, c } => {
                for (r, &e) in out.iter_mut().zip(xs) {
                    let q = (a * e + b) * e + c;
                    *r = if e.is_finite() { q } else { f64::NAN };
                }
            }
            Self::Mixture { g, f } => mixture_ratios(&g.0, &f.0, xs, out),
        }
    }
}

/// A CUSUM detector.
#[derive(Debug, Clone, PartialEq)]
pub struct Cusum {
    variant: Variant,
    llr: LogLikelihoodRatio,
    threshold: f64,
    walk: Walk,
    skipped: u64,
}

/// Observations per block of [`Cusum::run_into`](Detector::run_into): a block's
/// ratios (2 KiB) stay in the L1 cache between computing and walking them.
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
            walk: Walk::default(),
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

    /// Adds one log-likelihood ratio, as [`update`](Detector::update) does with
    /// the ratio of its observation (NaN: skipped). With ratios from
    /// [`LogLikelihoodRatio::ratios_into`], many observations' ratios can be
    /// computed at once for many clones of one CUSUM.
    #[inline]
    pub fn update_ratio(&mut self, llr: f64) -> Step {
        if llr.is_nan() {
            self.skipped += 1;
        } else {
            self.walk.step(llr);
        }
        let statistic = self.walk.statistic();
        Step {
            statistic,
            alarm: statistic >= self.threshold,
        }
    }

    /// The same detector with another threshold, statistic reset.
    ///
    /// # Errors
    /// As [`Cusum::mix`].
    pub fn with_threshold(&self, threshold: f64) -> Result<Self, DetectorError> {
        Self::with_llr(self.variant, self.llr.clone(), threshold)
    }
}

/// [`Cusum::run_into`]'s work, for [`Arch::dispatch`]: compiled for the best
/// instruction set the processor has, chosen at run time.
struct Run<'a> {
    llr: &'a LogLikelihoodRatio,
    walk: &'a mut Walk,
    xs: &'a [f64],
    out: &'a mut Vec<f64>,
    /// The processor's AVX2, when it has it, for the walk's blocks.
    #[cfg(target_arch = "x86_64")]
    avx: Option<pulp::x86::V3>,
}

impl WithSimd for Run<'_> {
    /// Observations skipped.
    type Output = u64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> u64 {
        let mut ratios = [0.0; RUN_BLOCK];
        let mut skipped = 0;
        for xs in self.xs.chunks(RUN_BLOCK) {
            let ratios = &mut ratios[..xs.len()];
            self.llr.ratios_into(xs, ratios);
            #[cfg(target_arch = "x86_64")]
            if let Some(simd) = self.avx {
                skipped += self.walk.run_avx(simd, ratios, self.out);
                continue;
            }
            skipped += self.walk.run(ratios, self.out);
        }
        skipped
    }
}

impl Detector for Cusum {
    /// Block by block: the block's log-likelihood ratios first
    /// ([`LogLikelihoodRatio::ratios_into`], in SIMD lanes), then the walk over
    /// them, whole blocks of its running sum at a time. The same arithmetic as
    /// [`update`](Detector::update), so the same statistics bit for bit.
    fn run_into(&mut self, xs: &[f64], out: &mut Vec<f64>) -> bool {
        let run = Run {
            llr: &self.llr,
            walk: &mut self.walk,
            xs,
            out,
            #[cfg(target_arch = "x86_64")]
            avx: pulp::x86::V3::try_new(),
        };
        self.skipped += Arch::new().dispatch(run);
        !xs.is_empty() && self.alarmed()
    }

    #[inline]
    fn update(&mut self, e: f64) -> Step {
        let llr = if e.is_finite() {
            self.llr.at(e)
        } else {
            f64::NAN
        };
        self.update_ratio(llr)
    }

    fn reset(&mut self) {
        self.walk = Walk::default();
        self.skipped = 0;
    }

    fn kind(&self) -> crate::DetectorKind {
        self.variant.kind()
    }

    fn statistic(&self) -> f64 {
        self.walk.statistic()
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
        let g = Gaussian::new(2.0, 1.5).unwrap();
        let mut d = Cusum::gaussian(&f, &g, 5.0).unwrap();
        // A few units in the last place of the largest sum kept.
        let tolerance = 4.0 * crate::walk::REBASE * f64::EPSILON;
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
                (s.statistic - w).abs() <= tolerance * (1.0 + w),
                "t={t}: {} vs {w}",
                s.statistic
            );
            assert_eq!(s.alarm, s.statistic >= 5.0);
            rebased_low |= t < 20_000 && t > 1000 && d.walk.just_rebased();
            above |= w > 2.0 * crate::walk::REBASE;
        }
        assert!(rebased_low && above);
    }
}
