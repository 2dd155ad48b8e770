//! One enum over every detector, and a builder from the paper's inputs.

use crate::kind::DetectorKind;
use crate::{AlarmRule, ChiSquare, Cusum, Detector, DetectorError, Gmm, Kappa, Step, ZScore};

/// Settings that only some detectors use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorOptions {
    /// The robust CUSUM's minimum shift (default: one pre-change standard deviation).
    pub kappa: Kappa,
    /// Window of the Z-score and Chi-square baselines.
    pub window: usize,
    /// Chi-square bins (`None`: [`ChiSquare::default_bins`]).
    pub bins: Option<usize>,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        Self {
            kappa: Kappa::PreSd(1.0),
            window: 30,
            bins: None,
        }
    }
}

/// Any detector of this crate, dispatched by `match` (cheap, `Clone`, `Send`).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyDetector {
    /// A CUSUM variant.
    Cusum(Cusum),
    /// The Z-score baseline.
    ZScore(ZScore),
    /// The Chi-square baseline.
    ChiSquare(ChiSquare),
}

impl AnyDetector {
    /// Builds the detector `kind` from the pre-change model `f` and the assumed
    /// post-change model `g` (Robust and Z-score ignore `g`; Z-score ignores `f` too).
    ///
    /// # Errors
    /// Whatever the chosen detector's constructor refuses.
    pub fn build(
        kind: DetectorKind,
        f: &Gmm,
        g: &Gmm,
        options: &DetectorOptions,
        threshold: f64,
    ) -> Result<Self, DetectorError> {
        Ok(match kind {
            DetectorKind::Mix => Self::Cusum(Cusum::mix(f, g, threshold)?),
            DetectorKind::Sinmix => Self::Cusum(Cusum::sinmix(f, g, threshold)?),
            DetectorKind::Single => Self::Cusum(Cusum::single(f, g, threshold)?),
            DetectorKind::Robust => Self::Cusum(Cusum::robust(f, options.kappa, threshold)?),
            DetectorKind::ZScore => Self::ZScore(ZScore::new(options.window, threshold)?),
            DetectorKind::ChiSquare => {
                Self::ChiSquare(ChiSquare::new(f, options.window, options.bins, threshold)?)
            }
        })
    }

    /// What [`update_prepared`](Self::update_prepared) takes for each of `xs`,
    /// into `out` (as many as the shorter holds): a CUSUM's log-likelihood
    /// ratios ([`LogLikelihoodRatio::ratios_into`](crate::LogLikelihoodRatio::ratios_into),
    /// many at a time), the observations themselves for the other detectors. It
    /// depends on the detector's parameters only, never on its state, so one
    /// detector prepares the observations of all its clones.
    pub fn prepare_into(&self, xs: &[f64], out: &mut [f64]) {
        match self {
            Self::Cusum(d) => d.log_likelihood_ratio().ratios_into(xs, out),
            Self::ZScore(_) | Self::ChiSquare(_) => {
                for (o, &x) in out.iter_mut().zip(xs) {
                    *o = x;
                }
            }
        }
    }

    /// [`update`](Detector::update) on an observation prepared by
    /// [`prepare_into`](Self::prepare_into) of this detector or of one with the
    /// same parameters: the same step, bit for bit.
    #[inline]
    pub fn update_prepared(&mut self, prepared: f64) -> Step {
        match self {
            Self::Cusum(d) => d.update_ratio(prepared),
            Self::ZScore(d) => d.update(prepared),
            Self::ChiSquare(d) => d.update(prepared),
        }
    }

    fn inner(&self) -> &dyn Detector {
        match self {
            Self::Cusum(d) => d,
            Self::ZScore(d) => d,
            Self::ChiSquare(d) => d,
        }
    }
}

impl Detector for AnyDetector {
    #[inline]
    fn update(&mut self, observation: f64) -> Step {
        match self {
            Self::Cusum(d) => d.update(observation),
            Self::ZScore(d) => d.update(observation),
            Self::ChiSquare(d) => d.update(observation),
        }
    }

    fn run_into(&mut self, xs: &[f64], out: &mut Vec<f64>) -> bool {
        match self {
            Self::Cusum(d) => d.run_into(xs, out),
            Self::ZScore(d) => d.run_into(xs, out),
            Self::ChiSquare(d) => d.run_into(xs, out),
        }
    }

    fn reset(&mut self) {
        match self {
            Self::Cusum(d) => d.reset(),
            Self::ZScore(d) => d.reset(),
            Self::ChiSquare(d) => d.reset(),
        }
    }

    fn kind(&self) -> DetectorKind {
        self.inner().kind()
    }

    fn statistic(&self) -> f64 {
        self.inner().statistic()
    }

    fn threshold(&self) -> f64 {
        self.inner().threshold()
    }

    fn alarm_rule(&self) -> AlarmRule {
        self.inner().alarm_rule()
    }

    fn skipped(&self) -> u64 {
        self.inner().skipped()
    }

    fn warm_up(&self) -> usize {
        self.inner().warm_up()
    }
}
