//! Gaussian mixtures with K components.

use rand::Rng;

use crate::gaussian::HALF_LN_2PI;
use crate::{Gaussian, ModelError};

/// How far from one the weights may sum before [`Gmm::new`] refuses them.
pub const WEIGHT_SUM_TOLERANCE: f64 = 1e-6;

/// One weighted component of a [`Gmm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    /// Mixture weight in `[0, 1]`.
    pub weight: f64,
    /// The component's law.
    pub gaussian: Gaussian,
}

/// A Gaussian mixture `p(x) = Σ w_k N(x | μ_k, σ_k²)`, validated at construction.
///
/// Log-densities go through log-sum-exp, so they stay finite far in the tails
/// (50 standard deviations out and well beyond), where the plain density underflows.
#[derive(Debug, Clone, PartialEq)]
pub struct Gmm {
    components: Vec<Component>,
    terms: LogTerms,
    /// The single Gaussian with the mixture's mean and variance, built (and so
    /// checked) at construction.
    moments: Gaussian,
}

impl Gmm {
    /// Builds a mixture from `(weight, component)` pairs. Weights must be finite,
    /// non-negative and sum to one within [`WEIGHT_SUM_TOLERANCE`]; they are then
    /// renormalised to sum to one exactly.
    ///
    /// # Errors
    /// [`ModelError::NoComponents`], [`ModelError::BadWeight`],
    /// [`ModelError::WeightsDoNotSumToOne`], or [`ModelError::MomentsOutOfRange`] when
    /// the mixture's mean or variance is not representable (the components lie so far
    /// apart that the variance overflows).
    pub fn new(components: impl IntoIterator<Item = (f64, Gaussian)>) -> Result<Self, ModelError> {
        let mut parts: Vec<Component> = components
            .into_iter()
            .map(|(weight, gaussian)| Component { weight, gaussian })
            .collect();
        if parts.is_empty() {
            return Err(ModelError::NoComponents);
        }
        for (index, c) in parts.iter().enumerate() {
            if !(c.weight.is_finite() && c.weight >= 0.0) {
                return Err(ModelError::BadWeight {
                    index,
                    weight: c.weight,
                });
            }
        }
        let total: f64 = parts.iter().map(|c| c.weight).sum();
        if (total - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
            return Err(ModelError::WeightsDoNotSumToOne(total));
        }
        for c in &mut parts {
            c.weight /= total;
        }
        let mean = mixture_mean(&parts);
        let variance = mixture_variance(&parts, mean);
        let moments = Gaussian::new(mean, variance.sqrt())
            .map_err(|_| ModelError::MomentsOutOfRange { mean, variance })?;
        let terms = LogTerms::new(&parts);
        Ok(Self {
            components: parts,
            terms,
            moments,
        })
    }

    /// A one-component mixture.
    pub fn single(gaussian: Gaussian) -> Self {
        let components = vec![Component {
            weight: 1.0,
            gaussian,
        }];
        let terms = LogTerms::new(&components);
        Self {
            components,
            terms,
            // A single Gaussian is its own moment match (`sqrt(σ·σ) = σ` exactly).
            moments: gaussian,
        }
    }

    /// The components, in the order given.
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// Number of components K.
    pub fn k(&self) -> usize {
        self.components.len()
    }

    /// The mixture's mean `Σ w_k μ_k`.
    pub fn mean(&self) -> f64 {
        self.moments.mean()
    }

    /// The mixture's variance `Σ w_k (σ_k² + μ_k²) − mean²`.
    pub fn variance(&self) -> f64 {
        mixture_variance(&self.components, self.moments.mean())
    }

    /// The single Gaussian with this mixture's mean and variance (what the paper's
    /// Sinmix and Single variants use in place of a mixture).
    pub fn moment_matched(&self) -> Gaussian {
        self.moments
    }

    /// The log-density at `x`, through log-sum-exp.
    pub fn ln_pdf(&self, x: f64) -> f64 {
        self.terms.ln_pdf(x)
    }

    /// The density at `x`.
    pub fn pdf(&self, x: f64) -> f64 {
        self.ln_pdf(x).exp()
    }

    /// The cumulative distribution function at `x`.
    pub fn cdf(&self, x: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.weight * c.gaussian.cdf(x))
            .sum()
    }

    /// The `p`-quantile, `p` in `(0, 1)`, found by bisection on the CDF.
    pub fn quantile(&self, p: f64) -> f64 {
        let spread = self
            .components
            .iter()
            .map(|c| c.gaussian.sd())
            .fold(0.0, f64::max);
        let (mut lo, mut hi) = self
            .components
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), c| {
                (lo.min(c.gaussian.mean()), hi.max(c.gaussian.mean()))
            });
        lo -= 40.0 * spread;
        hi += 40.0 * spread;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.cdf(mid) < p {
                lo = mid
            } else {
                hi = mid
            }
            if hi - lo <= 1e-12 * (1.0 + mid.abs()) {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// Draws one value: a component by weight, then a value from it.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let u: f64 = rng.random();
        let mut acc = 0.0;
        for c in &self.components {
            acc += c.weight;
            if u < acc {
                return c.gaussian.sample(rng);
            }
        }
        self.components[self.components.len() - 1]
            .gaussian
            .sample(rng)
    }

    /// The same mixture moved by `shift`: the density of `x − shift`.
    ///
    /// # Errors
    /// [`ModelError::NonFiniteMean`] when a shifted mean is not finite.
    pub fn shifted(&self, shift: f64) -> Result<Self, ModelError> {
        let parts = self
            .components
            .iter()
            .map(|c| Ok((c.weight, c.gaussian.shifted(shift)?)))
            .collect::<Result<Vec<_>, ModelError>>()?;
        Self::new(parts)
    }

    pub(crate) fn terms(&self) -> &LogTerms {
        &self.terms
    }
}

fn mixture_mean(parts: &[Component]) -> f64 {
    parts.iter().map(|c| c.weight * c.gaussian.mean()).sum()
}

fn mixture_variance(parts: &[Component], mean: f64) -> f64 {
    parts
        .iter()
        .map(|c| c.weight * (c.gaussian.variance() + (c.gaussian.mean() - mean).powi(2)))
        .sum()
}

/// One precomputed component: `ln w − ln σ − ln(2π)/2`, the mean and `1/(2σ²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Term {
    offset: f64,
    mean: f64,
    half_precision: f64,
}

/// A mixture's log-density in a form that costs one `exp` per extra component.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LogTerms {
    pub(crate) terms: Vec<Term>,
}

impl LogTerms {
    fn new(parts: &[Component]) -> Self {
        let terms = parts
            .iter()
            .map(|c| Term {
                offset: c.weight.ln() - c.gaussian.sd().ln() - HALF_LN_2PI,
                mean: c.gaussian.mean(),
                half_precision: 0.5 / c.gaussian.variance(),
            })
            .collect();
        Self { terms }
    }

    /// `(m, s)` with `ln p(x) = m + ln s`: `m` the largest component term, `s ≥ 1`.
    /// Streaming log-sum-exp: the first term costs no `exp`.
    #[inline]
    pub(crate) fn max_and_sum(&self, x: f64) -> (f64, f64) {
        let (first, rest) = match self.terms.split_first() {
            Some(split) => split,
            None => return (f64::NEG_INFINITY, 1.0),
        };
        let mut m = first.at(x);
        let mut s = 1.0;
        for t in rest {
            let v = t.at(x);
            if v > m {
                s = s * (m - v).exp() + 1.0;
                m = v;
            } else if v > f64::NEG_INFINITY {
                // A term of zero weight, or one whose square overflowed, is −∞ and
                // adds nothing; with `m` also −∞, `v − m` would be NaN.
                s += (v - m).exp();
            }
        }
        (m, s)
    }

    #[inline]
    pub(crate) fn ln_pdf(&self, x: f64) -> f64 {
        let (m, s) = self.max_and_sum(x);
        if s == 1.0 { m } else { m + s.ln() }
    }
}

impl Term {
    #[inline(always)]
    pub(crate) fn at(&self, x: f64) -> f64 {
        let d = x - self.mean;
        self.offset - self.half_precision * d * d
    }
}
