//! The kinds of predictor, as a type rather than a name.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A kind of predictor. Serialised (and, with the `clap` feature, parsed as a
/// flag value) by its [`name`](Self::name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum), value(rename_all = "lower"))]
pub enum PredictorKind {
    /// Constant velocity.
    Cv,
    /// Ridge regression on agent-centred features (a model file).
    Ridge,
    /// A gated recurrent unit network (a model file).
    Gru,
    /// Any model in an ONNX file (input `[batch, L_I, 2]`, output `[batch, L_O, 2]`,
    /// relative to the last observed position).
    Onnx,
}

impl PredictorKind {
    /// Every kind.
    pub const ALL: [Self; 4] = [Self::Cv, Self::Ridge, Self::Gru, Self::Onnx];

    /// The stable name: `cv`, `ridge`, `gru` or `onnx`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cv => "cv",
            Self::Ridge => "ridge",
            Self::Gru => "gru",
            Self::Onnx => "onnx",
        }
    }

    /// Whether predictors of this kind are loaded from model files (trained by
    /// oodwatch, or ONNX): everything but constant velocity.
    pub fn is_learned(self) -> bool {
        self != Self::Cv
    }
}

impl fmt::Display for PredictorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// A predictor name that is none of [`PredictorKind::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown predictor '{0}': expected cv, ridge, gru or onnx")]
pub struct UnknownPredictor(pub String);

impl FromStr for PredictorKind {
    type Err = UnknownPredictor;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownPredictor(s.to_owned()))
    }
}
