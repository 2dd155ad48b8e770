//! The kinds of detector: a detector's identity, as a type rather than a name.

use std::fmt;
use std::str::FromStr;

/// The detectors by name: a detector's identity. Serialised (and, with the `clap`
/// feature, parsed as a flag value) by its [`name`](Self::name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum), value(rename_all = "lower"))]
pub enum DetectorKind {
    /// CUSUM Mix.
    Mix,
    /// CUSUM Sinmix.
    Sinmix,
    /// CUSUM Single.
    Single,
    /// Robust minimum-shift CUSUM.
    Robust,
    /// Moving-window Z-score.
    ZScore,
    /// Moving-window Chi-square.
    ChiSquare,
}

impl DetectorKind {
    /// Every kind, in the paper's order.
    pub const ALL: [Self; 6] = [
        Self::Mix,
        Self::Sinmix,
        Self::Single,
        Self::Robust,
        Self::ZScore,
        Self::ChiSquare,
    ];

    /// The stable name (also what [`FromStr`] accepts).
    pub fn name(self) -> &'static str {
        match self {
            Self::Mix => "mix",
            Self::Sinmix => "sinmix",
            Self::Single => "single",
            Self::Robust => "robust",
            Self::ZScore => "zscore",
            Self::ChiSquare => "chisquare",
        }
    }

    /// Whether this is one of the CUSUM variants (a log-likelihood-ratio detector).
    pub fn is_cusum(self) -> bool {
        !matches!(self, Self::ZScore | Self::ChiSquare)
    }
}

impl fmt::Display for DetectorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// An unknown detector name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown detector '{0}': expected one of mix, sinmix, single, robust, zscore, chisquare")]
pub struct UnknownDetector(pub String);

impl FromStr for DetectorKind {
    type Err = UnknownDetector;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownDetector(s.to_owned()))
    }
}
