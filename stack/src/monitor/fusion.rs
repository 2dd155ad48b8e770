//! How the monitor fuses the error streams of the agents it watches into one
//! handover decision.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// How the watched agents' error streams make one decision. Either way the
/// threshold is calibrated at system level, on whole in-distribution runs, so the
/// rate of false handovers is the target's whatever the number of agents watched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum), value(rename_all = "lower"))]
pub enum Fusion {
    /// Every watched agent has its own detectors; the handover comes at the first
    /// alarm of any of them, i.e. when the largest statistic over the agents
    /// crosses the threshold (which accounts for their number, calibrated at
    /// system level). A change on one agent counts in full, against a threshold
    /// raised for the number of agents.
    Max,
    /// One detector per slot for the scene: on each frame a CUSUM adds the sum of
    /// the log-likelihood ratios of every agent scored on it (the likelihood
    /// ratio of the frame's errors taken as independent); Z-score and Chi-square,
    /// which have no likelihood ratio, take the frame's errors one after another
    /// into one stream. A change on many agents at once adds up; one on a single
    /// agent is diluted by the others' in-distribution ratios. The default: at a
    /// junction the predictor fails on several agents at once, and on the built-in
    /// scenarios it detects more, and sooner, at the same false-alarm rate
    /// (docs/concepts.md).
    #[default]
    Sum,
}

impl Fusion {
    /// Both, the default first.
    pub const ALL: [Self; 2] = [Self::Sum, Self::Max];

    /// The stable name: `max` or `sum`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Max => "max",
            Self::Sum => "sum",
        }
    }
}

impl fmt::Display for Fusion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A fusion rule's name that is neither `max` nor `sum`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown fusion rule `{0}` (expected max or sum)")]
pub struct UnknownFusion(pub String);

impl FromStr for Fusion {
    type Err = UnknownFusion;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| UnknownFusion(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for f in Fusion::ALL {
            assert_eq!(f.name().parse::<Fusion>(), Ok(f));
            assert_eq!(serde_json::to_string(&f).unwrap(), format!("\"{f}\""));
        }
        assert_eq!(Fusion::default(), Fusion::Sum);
        assert_eq!(Fusion::ALL[0], Fusion::default());
        assert_eq!(
            "mean".parse::<Fusion>().unwrap_err().to_string(),
            "unknown fusion rule `mean` (expected max or sum)"
        );
    }
}
