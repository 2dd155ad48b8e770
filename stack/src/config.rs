//! One run configuration: what `oodwatch run` flags and batch files both turn
//! into, with every default stated once, here.
//!
//! [`RunOptions`] is the plain, serde-friendly form (every field public, missing
//! fields taking their defaults); [`RunConfig`] is the same after
//! [`validation`](RunConfig::new), the only form the pipeline accepts.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use detector::DetectorKind;
use predict::{Metric, PredictorKind};
use serde::{Deserialize, Serialize};
use sim::BackendKind;

use crate::monitor::Fusion;

/// Which predictor a run watches: constant velocity, or a model of the named kind
/// loaded from a file (`oodwatch train` writes ridge and GRU model files, `oodwatch
/// export` their ONNX form; any ONNX model in the convention of
/// [`predict::OnnxPredictor`] will do).
///
/// Spelt `cv`, `ridge:FILE`, `gru:FILE` or `onnx:FILE` in batch files and result
/// files.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub enum PredictorSpec {
    /// The constant-velocity predictor at the scenario's `L_I` and `L_O`.
    #[default]
    ConstantVelocity,
    /// A model file holding a model of `kind`: an oodwatch model file for ridge and
    /// gru, an ONNX file for onnx.
    Model {
        /// The kind of model the file must hold (ridge, gru or onnx).
        kind: PredictorKind,
        /// The model file.
        file: PathBuf,
    },
}

impl PredictorSpec {
    /// The predictor's kind.
    pub fn kind(&self) -> PredictorKind {
        match self {
            Self::ConstantVelocity => PredictorKind::Cv,
            Self::Model { kind, .. } => *kind,
        }
    }

    /// The model file, for a learned predictor.
    pub fn model(&self) -> Option<&std::path::Path> {
        match self {
            Self::ConstantVelocity => None,
            Self::Model { file, .. } => Some(file),
        }
    }

    /// The spec of `kind` with `model` (the `--predictor` and `--model` flags).
    ///
    /// # Errors
    /// Constant velocity with a model file, or a learned kind without one.
    pub fn from_parts(kind: PredictorKind, model: Option<PathBuf>) -> Result<Self, ConfigError> {
        match (kind, model) {
            (PredictorKind::Cv, None) => Ok(Self::ConstantVelocity),
            (PredictorKind::Cv, Some(_)) => Err(ConfigError::new(
                "predictor",
                "the constant-velocity predictor takes no model file (--model)",
            )),
            (kind, None) => Err(ConfigError::new(
                "predictor",
                if kind == PredictorKind::Onnx {
                    "the onnx predictor needs its file: --predictor onnx:FILE (onnx:FILE in a \
                     batch file)"
                        .to_owned()
                } else {
                    format!(
                        "the {kind} predictor needs --model FILE ({kind}:FILE in a batch file; \
                         make one with `oodwatch train --predictor {kind}`)"
                    )
                },
            )),
            (kind, Some(file)) => Ok(Self::Model { kind, file }),
        }
    }

    /// The same spec with a relative model file resolved against `base` (a batch
    /// file's folder).
    pub fn resolved_against(self, base: &std::path::Path) -> Self {
        match self {
            Self::Model { kind, file } if file.is_relative() => Self::Model {
                kind,
                file: base.join(file),
            },
            other => other,
        }
    }
}

impl fmt::Display for PredictorSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::ConstantVelocity => f.write_str("cv"),
            Self::Model { kind, file } => write!(f, "{kind}:{}", file.display()),
        }
    }
}

impl FromStr for PredictorSpec {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (kind, model) = match s.split_once(':') {
            Some((kind, file)) => (kind, Some(PathBuf::from(file))),
            None => (s, None),
        };
        let kind = kind.parse::<PredictorKind>().map_err(|_| {
            ConfigError::new(
                "predictor",
                format!(
                    "unknown predictor '{s}': expected cv, ridge:MODEL, gru:MODEL or \
                     onnx:FILE"
                ),
            )
        })?;
        if model.as_ref().is_some_and(|m| m.as_os_str().is_empty()) {
            return Err(ConfigError::new(
                "predictor",
                format!("'{s}' names no model file"),
            ));
        }
        Self::from_parts(kind, model)
    }
}

impl Serialize for PredictorSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for PredictorSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// The target mean time to false alarm when none is given: one hour of driving.
pub const DEFAULT_MTFA_HOURS: f64 = 1.0;

/// The settings of one closed-loop run as given: by flags or by a batch file.
/// Missing fields take the defaults of [`RunOptions::default`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunOptions {
    /// Traffic backend (default: replay for a scenario with a `[replay]` table,
    /// native otherwise).
    pub backend: Option<BackendKind>,
    /// In-distribution reference of the calibration (a built-in name or a path).
    pub id_scenario: Option<String>,
    /// OOD reference of the calibration (a built-in name or a path).
    pub ood_scenario: Option<String>,
    /// The predictor under test.
    pub predictor: PredictorSpec,
    /// Detectors watching the errors.
    pub detectors: Vec<DetectorKind>,
    /// The error metric the detectors watch.
    pub metric: Metric,
    /// The detector whose alarm hands control to the human.
    pub handover: DetectorKind,
    /// Target MTFA in hours of driving ([`DEFAULT_MTFA_HOURS`] when neither this
    /// nor `mtfa_frames` is given).
    pub mtfa_hours: Option<f64>,
    /// Target MTFA in monitor frames (instead of `mtfa_hours`).
    pub mtfa_frames: Option<f64>,
    /// Median length of the takeover transition (s), the automated driver still
    /// in control.
    pub takeover_s: f64,
    /// Standard deviation of the log of the takeover time, drawn per run from a
    /// log-normal around `takeover_s` (0: every run takes `takeover_s`).
    pub takeover_log_sd: f64,
    /// Monte Carlo trials of the threshold calibration.
    pub trials: usize,
    /// Simulated runs per error pool of the calibration.
    pub calibration_runs: u64,
    /// Window of the Z-score and Chi-square baselines.
    pub window: usize,
    /// Hours of in-distribution driving the handover thresholds are calibrated on,
    /// at system level (the first alarm over every watched agent).
    pub calibration_hours: f64,
    /// Hours of held-out in-distribution driving the thresholds are checked on.
    pub validation_hours: f64,
    /// Partial-horizon scoring: score each prediction on its first this many
    /// predicted frames, as soon as their truth has arrived (`None`: all `L_O`
    /// frames, a lag of `L_O`). At most the scenario's `future_frames`.
    pub score_frames: Option<usize>,
    /// How the watched agents' error streams make the handover decision: each
    /// agent's own detectors, first alarm of any (`max`), or one detector of the
    /// scene on the sum of the agents' log-likelihood ratios (`sum`).
    pub fusion: Fusion,
    /// Tiered alarms: the MTFA, in hours of driving, of a warning threshold below
    /// the handover's (calibrated at system level like it), whose first crossing
    /// makes the automated driver cautious; the tiered policy then runs beside
    /// the plain one. Shorter than the handover's MTFA. `None`: no warning.
    pub warning_mtfa_hours: Option<f64>,
}

impl RunOptions {
    /// The closed loop of these settings: the takeover time's median and spread
    /// on the defaults of [`LoopConfig`](crate::closed_loop::LoopConfig).
    pub fn loop_config(&self) -> crate::closed_loop::LoopConfig {
        crate::closed_loop::LoopConfig {
            takeover_s: self.takeover_s,
            takeover_log_sd: self.takeover_log_sd,
            ..crate::closed_loop::LoopConfig::default()
        }
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            backend: None,
            id_scenario: None,
            ood_scenario: None,
            predictor: PredictorSpec::ConstantVelocity,
            detectors: DetectorKind::ALL.to_vec(),
            metric: Metric::Ade,
            handover: DetectorKind::Mix,
            mtfa_hours: None,
            mtfa_frames: None,
            takeover_s: crate::closed_loop::LoopConfig::default().takeover_s,
            takeover_log_sd: crate::closed_loop::LoopConfig::default().takeover_log_sd,
            trials: 1000,
            calibration_runs: 3,
            window: 30,
            calibration_hours: 100.0,
            validation_hours: 25.0,
            score_frames: None,
            fusion: Fusion::default(),
            warning_mtfa_hours: None,
        }
    }
}

/// The widest spread of takeover times a run may ask for (a factor of e² per
/// standard deviation).
pub const MAX_TAKEOVER_LOG_SD: f64 = 2.0;

/// The most hours of driving a calibration or validation may ask for (a year).
pub const MAX_CALIBRATION_HOURS: f64 = 8760.0;

/// A setting that does not validate, named by its key (batch files) and its flag
/// (the command line).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{key} (--{flag}): {reason}", flag = self.key.replace('_', "-"))]
pub struct ConfigError {
    /// The field, as spelt in batch files.
    pub key: &'static str,
    /// What is wrong.
    pub reason: String,
}

impl ConfigError {
    /// An error of field `key`.
    pub fn new(key: &'static str, reason: impl Into<String>) -> Self {
        Self {
            key,
            reason: reason.into(),
        }
    }
}

/// Whether a warning at an MTFA of `warning_h` hours comes more often than the
/// handover at `handover_h` hours, as tiered alarms need.
///
/// # Errors
/// A warning MTFA not shorter than the handover's, named by its key.
pub fn check_warning(warning_h: f64, handover_h: f64) -> Result<(), ConfigError> {
    if warning_h < handover_h {
        return Ok(());
    }
    // Four decimals at most: an MTFA given in frames converts to a long fraction.
    let handover_h = (handover_h * 1e4).round() / 1e4;
    Err(ConfigError::new(
        "warning_mtfa_hours",
        format!(
            "a warning must come more often than the handover: its MTFA must be shorter \
             than the handover's {handover_h} h, got {warning_h} h"
        ),
    ))
}

/// Validated [`RunOptions`]: the only form the pipeline takes. Serialises as the
/// options it holds (and validates again when read back).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "RunOptions", into = "RunOptions")]
pub struct RunConfig(RunOptions);

impl RunConfig {
    /// Validates `options`.
    ///
    /// # Errors
    /// The first setting out of range, by name.
    pub fn new(options: RunOptions) -> Result<Self, ConfigError> {
        let o = &options;
        if o.detectors.is_empty() {
            return Err(ConfigError::new("detectors", "needs at least one detector"));
        }
        if !o.detectors.contains(&o.handover) {
            return Err(ConfigError::new(
                "handover",
                format!(
                    "the handover detector {} is not among --detectors",
                    o.handover
                ),
            ));
        }
        if !(o.takeover_s.is_finite() && o.takeover_s >= 0.0) {
            return Err(ConfigError::new(
                "takeover_s",
                format!("must be >= 0, got {}", o.takeover_s),
            ));
        }
        if !(o.takeover_log_sd.is_finite()
            && (0.0..=MAX_TAKEOVER_LOG_SD).contains(&o.takeover_log_sd))
        {
            return Err(ConfigError::new(
                "takeover_log_sd",
                format!(
                    "must be between 0 and {MAX_TAKEOVER_LOG_SD}, got {}",
                    o.takeover_log_sd
                ),
            ));
        }
        match (o.mtfa_hours, o.mtfa_frames) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::new(
                    "mtfa_frames",
                    "give the target MTFA in hours or in frames, not both",
                ));
            }
            (Some(h), None) if !(h.is_finite() && h > 0.0) => {
                return Err(ConfigError::new(
                    "mtfa_hours",
                    format!("must be > 0, got {h}"),
                ));
            }
            (None, Some(f)) if !(f.is_finite() && f > 1.0) => {
                return Err(ConfigError::new(
                    "mtfa_frames",
                    format!("the target MTFA must be more than one frame, got {f}"),
                ));
            }
            _ => {}
        }
        if o.trials == 0 {
            return Err(ConfigError::new("trials", "must be at least 1"));
        }
        if o.calibration_runs == 0 {
            return Err(ConfigError::new("calibration_runs", "must be at least 1"));
        }
        for (key, hours) in [
            ("calibration_hours", o.calibration_hours),
            ("validation_hours", o.validation_hours),
        ] {
            if !(hours.is_finite() && hours > 0.0 && hours <= MAX_CALIBRATION_HOURS) {
                return Err(ConfigError::new(
                    key,
                    format!("must be > 0 and at most {MAX_CALIBRATION_HOURS} h, got {hours}"),
                ));
            }
        }
        if o.window < 2 {
            return Err(ConfigError::new(
                "window",
                format!("must be at least 2, got {}", o.window),
            ));
        }
        if let Some(w) = o.warning_mtfa_hours {
            if !(w.is_finite() && w > 0.0) {
                return Err(ConfigError::new(
                    "warning_mtfa_hours",
                    format!("must be > 0, got {w}"),
                ));
            }
            // A target in frames is checked with the scenario's frame step
            // (`prepare::check_fits`).
            if o.mtfa_frames.is_none() {
                check_warning(w, o.mtfa_hours.unwrap_or(DEFAULT_MTFA_HOURS))?;
            }
        }
        if o.score_frames == Some(0) {
            return Err(ConfigError::new(
                "score_frames",
                "must be at least 1 (leave it out to score the whole horizon)",
            ));
        }
        Ok(Self(options))
    }

    /// The validated settings.
    pub fn options(&self) -> &RunOptions {
        &self.0
    }

    /// The same settings with another handover detector (a batch crosses them).
    ///
    /// # Errors
    /// `handover` is not among the detectors.
    pub fn with_handover(&self, handover: DetectorKind) -> Result<Self, ConfigError> {
        Self::new(RunOptions {
            handover,
            ..self.0.clone()
        })
    }

    /// The same settings with another predictor (a batch crosses them).
    pub fn with_predictor(&self, predictor: PredictorSpec) -> Self {
        Self(RunOptions {
            predictor,
            ..self.0.clone()
        })
    }

    /// The target MTFA in monitor frames of `frame_step_s`.
    pub fn mtfa_frames(&self, frame_step_s: f64) -> f64 {
        match (self.0.mtfa_frames, self.0.mtfa_hours) {
            (Some(frames), _) => frames,
            (None, hours) => hours.unwrap_or(DEFAULT_MTFA_HOURS) * 3600.0 / frame_step_s,
        }
    }

    /// The target MTFA in hours of driving (a target in frames converts at
    /// `frame_step_s`).
    pub fn mtfa_hours(&self, frame_step_s: f64) -> f64 {
        self.mtfa_frames(frame_step_s) * frame_step_s / 3600.0
    }

    /// The target rate of false warnings per hour (tiered alarms), if a warning
    /// is asked for.
    pub fn warning_per_hour(&self) -> Option<f64> {
        self.0.warning_mtfa_hours.map(|h| 1.0 / h)
    }
}

impl TryFrom<RunOptions> for RunConfig {
    type Error = ConfigError;

    fn try_from(options: RunOptions) -> Result<Self, Self::Error> {
        Self::new(options)
    }
}

impl From<RunConfig> for RunOptions {
    fn from(config: RunConfig) -> Self {
        config.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_validate() {
        assert_eq!(
            RunConfig::new(RunOptions::default()),
            Ok(RunConfig::default())
        );
        assert!((RunConfig::default().mtfa_frames(0.5) - 7200.0).abs() < 1e-9);
    }

    #[test]
    fn each_bad_setting_is_named() {
        let bad = |edit: fn(&mut RunOptions)| {
            let mut o = RunOptions::default();
            edit(&mut o);
            RunConfig::new(o).map(|_| ()).unwrap_err().key
        };
        assert_eq!(bad(|o| o.detectors.clear()), "detectors");
        assert_eq!(
            bad(|o| o.detectors = vec![DetectorKind::Single]),
            "handover"
        );
        assert_eq!(bad(|o| o.takeover_s = -1.0), "takeover_s");
        assert_eq!(bad(|o| o.takeover_log_sd = -0.1), "takeover_log_sd");
        assert_eq!(bad(|o| o.takeover_log_sd = f64::NAN), "takeover_log_sd");
        assert_eq!(bad(|o| o.mtfa_hours = Some(0.0)), "mtfa_hours");
        assert_eq!(bad(|o| o.score_frames = Some(0)), "score_frames");
        assert_eq!(
            bad(|o| o.warning_mtfa_hours = Some(0.0)),
            "warning_mtfa_hours"
        );
        // A warning comes more often than the handover: its MTFA is shorter (than
        // 1 h by default, 0.1 h here).
        assert_eq!(
            bad(|o| o.warning_mtfa_hours = Some(1.0)),
            "warning_mtfa_hours"
        );
        assert_eq!(
            bad(|o| {
                o.mtfa_hours = Some(0.1);
                o.warning_mtfa_hours = Some(0.2);
            }),
            "warning_mtfa_hours"
        );
        let tiered = RunOptions {
            warning_mtfa_hours: Some(1.0 / 6.0),
            ..RunOptions::default()
        };
        assert!(RunConfig::new(tiered).is_ok());
        assert_eq!(bad(|o| o.mtfa_frames = Some(1.0)), "mtfa_frames");
        assert_eq!(
            bad(|o| {
                o.mtfa_hours = Some(1.0);
                o.mtfa_frames = Some(100.0);
            }),
            "mtfa_frames"
        );
        assert_eq!(bad(|o| o.trials = 0), "trials");
        assert_eq!(bad(|o| o.calibration_runs = 0), "calibration_runs");
        assert_eq!(bad(|o| o.window = 1), "window");
    }

    #[test]
    fn predictor_specs_read_as_written() {
        for text in ["cv", "ridge:m/ridge.json", "gru:gru.json"] {
            let spec: PredictorSpec = text.parse().unwrap();
            assert_eq!(spec.to_string(), text);
        }
        assert!("ridge".parse::<PredictorSpec>().is_err());
        assert!("cv:x.json".parse::<PredictorSpec>().is_err());
        assert!("ridge:".parse::<PredictorSpec>().is_err());
        assert!("lstm:x.json".parse::<PredictorSpec>().is_err());
    }
}
