//! The `--predictor` flag: a kind (`cv`, `ridge`, `gru`, with `--model FILE` for
//! the learned ones) or a kind with its file (`ridge:FILE`, `gru:FILE`,
//! `onnx:FILE`).

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use predict::PredictorKind;
use stack::config::{ConfigError, PredictorSpec};

/// What `--predictor` names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PredictorArg {
    /// A kind, whose model file (if any) comes from `--model`.
    Kind(PredictorKind),
    /// A kind with its model file.
    Spec(PredictorSpec),
}

impl FromStr for PredictorArg {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.contains(':') {
            return s
                .parse::<PredictorSpec>()
                .map(Self::Spec)
                .map_err(|e| e.to_string());
        }
        s.parse::<PredictorKind>()
            .map(Self::Kind)
            .map_err(|_| format!("unknown predictor '{s}': expected cv, ridge, gru or onnx:FILE"))
    }
}

impl fmt::Display for PredictorArg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Kind(k) => write!(f, "{k}"),
            Self::Spec(s) => write!(f, "{s}"),
        }
    }
}

impl PredictorArg {
    /// The predictor, with the model file of `--model`.
    ///
    /// # Errors
    /// A model file given twice, or missing, or given to constant velocity.
    pub fn spec(&self, model: Option<PathBuf>) -> Result<PredictorSpec, ConfigError> {
        match (self, model) {
            (Self::Kind(kind), model) => PredictorSpec::from_parts(*kind, model),
            (Self::Spec(spec), None) => Ok(spec.clone()),
            (Self::Spec(spec), Some(_)) => Err(ConfigError::new(
                "predictor",
                format!("--predictor {spec} names its model file already; drop --model"),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_and_files_parse() {
        let cv: PredictorArg = "cv".parse().unwrap();
        assert_eq!(cv.spec(None).unwrap(), PredictorSpec::ConstantVelocity);
        let onnx: PredictorArg = "onnx:m.onnx".parse().unwrap();
        assert_eq!(
            onnx.spec(None).unwrap(),
            PredictorSpec::Model {
                kind: PredictorKind::Onnx,
                file: "m.onnx".into()
            }
        );
        assert!(onnx.spec(Some("x".into())).is_err());
        let ridge: PredictorArg = "ridge".parse().unwrap();
        assert!(ridge.spec(None).is_err());
        assert!("lstm".parse::<PredictorArg>().is_err());
        assert!("onnx".parse::<PredictorArg>().unwrap().spec(None).is_err());
    }
}
