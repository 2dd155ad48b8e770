//! Options shared by the detector subcommands: models, detector choice, Monte Carlo.

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use detector::{AnyDetector, DetectorKind, DetectorOptions, Gmm, Law, McOptions};

use crate::model_arg::{KappaArg, LawArg, ModelArg};

/// The models and the detector built from them.
#[derive(Debug, Args)]
#[command(next_help_heading = "Detector and models")]
pub struct DetectorArgs {
    /// Pre-change model f: `normal:MEAN,SD` or `gmm:W,MEAN,SD;W,MEAN,SD[;...]`.
    #[arg(long, value_name = "MODEL", allow_hyphen_values = true)]
    pub pre: ModelArg,
    /// Assumed post-change model g (same syntax). Sinmix and Single use only its mean
    /// and variance; Robust and Z-score ignore it; Chi-square ignores it.
    #[arg(long, value_name = "MODEL", allow_hyphen_values = true)]
    pub post: Option<ModelArg>,
    /// Law that really generates pre-change data: a MODEL or `empirical:FILE` (values
    /// resampled from a file, one per line). Default: --pre.
    #[arg(long, value_name = "LAW", allow_hyphen_values = true)]
    pub actual_pre: Option<LawArg>,
    /// Law that really generates post-change data: a MODEL or `empirical:FILE`.
    /// Default: --post.
    #[arg(long, value_name = "LAW", allow_hyphen_values = true)]
    pub actual_post: Option<LawArg>,
    /// Detector: mix, sinmix, single, robust, zscore or chisquare.
    #[arg(long, value_name = "NAME")]
    pub detector: DetectorKind,
    /// Robust CUSUM's minimum shift: a number, or `Nsd` for N pre-change standard
    /// deviations.
    #[arg(long, value_name = "K", default_value = "1sd")]
    pub kappa: KappaArg,
    /// Window length of the Z-score and Chi-square baselines.
    #[arg(long, value_name = "W", default_value_t = DetectorOptions::default().window)]
    pub window: usize,
    /// Chi-square bins, equiprobable under --pre (default: window / 5, clamped to 2..=10).
    #[arg(long, value_name = "N")]
    pub bins: Option<usize>,
}

impl DetectorArgs {
    fn assumed_post(&self) -> anyhow::Result<Gmm> {
        match (&self.post, self.detector) {
            (Some(g), _) => Ok(g.0.clone()),
            (None, DetectorKind::Mix | DetectorKind::Sinmix | DetectorKind::Single) => {
                bail!("--post is required by the {} detector", self.detector)
            }
            // Unused by the remaining detectors; any valid model will do.
            (None, _) => Ok(self.pre.0.clone()),
        }
    }

    /// Builds the detector at `threshold`.
    pub fn build(&self, threshold: f64) -> anyhow::Result<AnyDetector> {
        let options = DetectorOptions {
            kappa: self.kappa.0,
            window: self.window,
            bins: self.bins,
        };
        AnyDetector::build(
            self.detector,
            &self.pre.0,
            &self.assumed_post()?,
            &options,
            threshold,
        )
        .with_context(|| format!("cannot build the {} detector", self.detector))
    }

    /// The law of pre-change data.
    pub fn pre_law(&self) -> anyhow::Result<Law> {
        match &self.actual_pre {
            Some(l) => l.load(),
            None => Ok(Law::Mixture(self.pre.0.clone())),
        }
    }

    /// The law of post-change data.
    pub fn post_law(&self) -> anyhow::Result<Law> {
        match (&self.actual_post, &self.post) {
            (Some(l), _) => l.load(),
            (None, Some(g)) => Ok(Law::Mixture(g.0.clone())),
            (None, None) => bail!("the post-change law is needed: give --post or --actual-post"),
        }
    }
}

/// Monte Carlo settings.
#[derive(Debug, Args)]
#[command(next_help_heading = "Monte Carlo")]
pub struct McArgs {
    /// Independent runs per estimate.
    #[arg(long, value_name = "N", default_value_t = McOptions::default().trials)]
    pub trials: usize,
    /// Seed of the runs (results are identical for a given seed on any thread count).
    #[arg(long, value_name = "S", default_value_t = McOptions::default().seed)]
    pub seed: u64,
    /// Runs with no alarm after this many samples are censored (counted at this length).
    #[arg(long, value_name = "L", default_value_t = McOptions::default().max_len)]
    pub max_len: u64,
}

impl McArgs {
    /// The library's options.
    pub fn options(&self) -> McOptions {
        McOptions {
            trials: self.trials,
            seed: self.seed,
            max_len: self.max_len,
        }
    }
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    Text,
    /// One JSON document.
    Json,
}
