//! Versioned model files: a JSON document naming its format, version and kind.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Gru, PredictError, Predictor, Ridge};

/// The `format` field of every model file.
pub const MODEL_FORMAT: &str = "oodwatch-predictor";

/// The version this build writes and reads.
pub const MODEL_VERSION: u32 = 1;

/// A learned predictor as stored on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum SavedModel {
    /// Ridge regression.
    Ridge(Ridge),
    /// GRU.
    Gru(Gru),
}

#[derive(Serialize, Deserialize)]
struct Envelope {
    format: String,
    version: u32,
    /// Free text: what the model was trained on.
    trained_on: String,
    model: SavedModel,
}

impl SavedModel {
    /// The predictor.
    pub fn into_predictor(self) -> Box<dyn Predictor> {
        match self {
            Self::Ridge(r) => Box::new(r),
            Self::Gru(g) => Box::new(g),
        }
    }

    /// Writes the model to `path` (creating its folder if missing), with a note
    /// of what it was trained on.
    ///
    /// # Errors
    /// [`PredictError::ModelFile`] when the file cannot be written.
    pub fn save(&self, path: &Path, trained_on: &str) -> Result<(), PredictError> {
        let err = |message: String| PredictError::ModelFile {
            path: path.display().to_string(),
            message,
        };
        let env = Envelope {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            trained_on: trained_on.into(),
            model: self.clone(),
        };
        let text = serde_json::to_string(&env).map_err(|e| err(e.to_string()))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| err(format!("creating its folder: {e}")))?;
        }
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, text).map_err(|e| err(e.to_string()))?;
        std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
    }

    /// Reads a model file, checking its format, version and shapes.
    ///
    /// # Errors
    /// [`PredictError::ModelFile`] naming what is wrong.
    pub fn load(path: &Path) -> Result<(Self, String), PredictError> {
        let err = |message: String| PredictError::ModelFile {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| err(format!("not JSON: {e}")))?;
        if value.get("format").and_then(|f| f.as_str()) != Some(MODEL_FORMAT) {
            return Err(err(format!("not an {MODEL_FORMAT} file")));
        }
        let version = value.get("version").and_then(serde_json::Value::as_u64);
        if version != Some(u64::from(MODEL_VERSION)) {
            return Err(err(format!(
                "version {} is not supported (this build reads version {MODEL_VERSION})",
                version.map_or("missing".to_owned(), |v| v.to_string())
            )));
        }
        let env: Envelope =
            serde_json::from_value(value).map_err(|e| err(format!("malformed: {e}")))?;
        match &env.model {
            Self::Ridge(r) => r.validate(),
            Self::Gru(g) => g.validate(),
        }
        .map_err(err)?;
        Ok((env.model, env.trained_on))
    }
}
