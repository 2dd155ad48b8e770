//! A preparation as a file: what [`Plan::prepare`](crate::prepare::Plan::prepare)
//! measured and calibrated for one scenario and run configuration (the kinematic
//! limits, the fitted mixtures, the error pools and every detector's thresholds),
//! so that processes sharing a folder (the shards of a batch) calibrate once and
//! read the result back.
//!
//! A [`PreparationFile`] carries a [`key`] of everything the preparation depends
//! on (the program, the scenario, the predictor's model bytes, the settings); a
//! file whose key differs is not used. Numbers go through JSON exactly (serde_json's
//! `float_roundtrip`), so a preparation read back runs exactly like the one written.
//!
//! Not for caching across batches: [`crate::system_cache`] keeps the expensive
//! system-level part for that.

use anyhow::{Context, bail};
use detector::{AnyDetector, DetectorKind, Estimate, Gaussian, Gmm};
use predict::KinematicLimits;
use scenarios::Scenario;
use serde::{Deserialize, Serialize};

use crate::calibration::{Calibrated, Calibration};
use crate::config::RunConfig;
use crate::experiment::ExperimentConfig;
use crate::handover_rate::SystemThreshold;
use crate::monitor::DetectorSlot;
use crate::prepare::{self, Prepared, predictor_identity, run_calibration_spec};
use crate::sources::{backend_for, settle_s};
use crate::system_cache;

/// What a preparation file says it is.
pub const FORMAT: &str = "oodwatch-preparation";

/// The version of [`PreparationFile`]'s layout.
pub const VERSION: u32 = 1;

/// One mixture component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComponentRecord {
    /// Weight.
    pub weight: f64,
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sd: f64,
}

/// One calibrated detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectorRecord {
    /// The detector.
    pub kind: DetectorKind,
    /// The threshold the monitor uses.
    pub threshold: f64,
    /// The per-stream threshold.
    pub per_stream_threshold: f64,
    /// The per-stream MTFA: mean, standard error, censored runs, runs.
    pub mtfa: (f64, f64, usize, usize),
    /// The system-level calibration.
    pub system: Option<SystemThreshold>,
}

/// A preparation, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreparationFile {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// [`key`] of what it was prepared from.
    pub key: String,
    /// Perturbation limits: speed, acceleration, jerk.
    pub limits: (f64, f64, f64),
    /// Scenarios of the pre- and post-change pools.
    pub sources: (String, String),
    /// The pre-change mixture.
    pub pre: Vec<ComponentRecord>,
    /// The post-change mixture.
    pub post: Vec<ComponentRecord>,
    /// Points in each pool.
    pub pool_sizes: (usize, usize),
    /// The detectors, in the configuration's order.
    pub detectors: Vec<DetectorRecord>,
    /// The pre-change pool of the metric watched.
    pub pre_values: Vec<f64>,
    /// The post-change pool.
    pub post_values: Vec<f64>,
}

/// The run settings a preparation does not depend on: the takeover time and its
/// spread (the calibration's closed loops never hand over) and the handover
/// detector (every detector is calibrated). Runs that differ only in these share
/// a preparation.
pub const NOT_PREPARED: [&str; 3] = ["takeover_s", "takeover_log_sd", "handover"];

/// The key of the preparation of `scenario` under `config`: a hash of the
/// program, the scenario (its seed aside), the predictor with its model file's
/// bytes and every setting but those of [`NOT_PREPARED`].
pub fn key(config: &RunConfig, scenario: &Scenario) -> String {
    let defaults = crate::config::RunOptions::default();
    let o = crate::config::RunOptions {
        takeover_s: defaults.takeover_s,
        takeover_log_sd: defaults.takeover_log_sd,
        handover: defaults.handover,
        ..config.options().clone()
    };
    system_cache::key(&[
        "preparation",
        &format!("{:?}", scenario.clone().with_seed(0)),
        &predictor_identity(&o.predictor),
        &format!("{o:?}"),
    ])
}

/// The components of `g`, as written.
pub fn components(g: &Gmm) -> Vec<ComponentRecord> {
    g.components()
        .iter()
        .map(|c| ComponentRecord {
            weight: c.weight,
            mean: c.gaussian.mean(),
            sd: c.gaussian.sd(),
        })
        .collect()
}

fn mixture(side: &str, parts: &[ComponentRecord]) -> anyhow::Result<Gmm> {
    let parts = parts
        .iter()
        .map(|c| Ok((c.weight, Gaussian::new(c.mean, c.sd)?)))
        .collect::<Result<Vec<_>, detector::ModelError>>()
        .with_context(|| format!("the {side}-change mixture"))?;
    Gmm::new(parts).with_context(|| format!("the {side}-change mixture"))
}

impl PreparationFile {
    /// The file of `prepared`, made under `key`.
    pub fn of(prepared: &Prepared, key: String) -> Self {
        let cal = &prepared.calibrated;
        let l = prepared.experiment.perturbation_limits;
        PreparationFile {
            format: FORMAT.to_owned(),
            version: VERSION,
            key,
            limits: (l.speed_mps, l.accel_mps2, l.jerk_mps3),
            sources: cal.sources.clone(),
            pre: components(&cal.calibration.pre),
            post: components(&cal.calibration.post),
            pool_sizes: cal.calibration.pool_sizes,
            detectors: cal
                .calibration
                .detectors
                .iter()
                .map(|d| DetectorRecord {
                    kind: d.kind,
                    threshold: d.threshold,
                    per_stream_threshold: d.per_stream_threshold,
                    mtfa: (d.mtfa.mean, d.mtfa.stderr, d.mtfa.censored, d.mtfa.trials),
                    system: d.system.clone(),
                })
                .collect(),
            pre_values: cal.pre_values.clone(),
            post_values: cal.post_values.clone(),
        }
    }

    /// The preparation this file holds, for `scenario` under `config` (the
    /// predictor is loaded again, the detectors are built at their thresholds).
    ///
    /// # Errors
    /// Another format, version or key than `config` and `scenario` give, detectors
    /// other than the configuration's, a mixture that does not validate, or a
    /// predictor that cannot be loaded.
    pub fn into_prepared(
        self,
        config: &RunConfig,
        scenario: &Scenario,
    ) -> anyhow::Result<Prepared> {
        if self.format != FORMAT || self.version != VERSION {
            bail!(
                "holds `{}` version {}, not {FORMAT} version {VERSION}",
                self.format,
                self.version
            );
        }
        if self.key != key(config, scenario) {
            bail!("was prepared by another program or with other settings");
        }
        let o = config.options();
        let spec = run_calibration_spec(config, scenario);
        let kinds: Vec<DetectorKind> = self.detectors.iter().map(|d| d.kind).collect();
        if kinds != spec.detectors {
            bail!("holds other detectors than the configuration's");
        }
        let (pre, post) = (mixture("pre", &self.pre)?, mixture("post", &self.post)?);
        let detectors = self
            .detectors
            .into_iter()
            .map(|d| {
                let detector = AnyDetector::build(d.kind, &pre, &post, &spec.options, d.threshold)
                    .with_context(|| format!("building {}", d.kind))?;
                let (mean, stderr, censored, trials) = d.mtfa;
                Ok(Calibrated {
                    slot: DetectorSlot {
                        metric: spec.metric,
                        detector,
                    },
                    kind: d.kind,
                    threshold: d.threshold,
                    per_stream_threshold: d.per_stream_threshold,
                    mtfa: Estimate {
                        mean,
                        stderr,
                        censored,
                        trials,
                    },
                    system: d.system,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let (speed_mps, accel_mps2, jerk_mps3) = self.limits;
        let limits = KinematicLimits {
            speed_mps,
            accel_mps2,
            jerk_mps3,
        };
        Ok(Prepared {
            predictor: prepare::predictor(&o.predictor, scenario)?,
            calibrated: prepare::Calibrated {
                calibration: Calibration {
                    pre,
                    post,
                    pool_sizes: self.pool_sizes,
                    detectors,
                },
                sources: self.sources,
                pre_values: self.pre_values,
                post_values: self.post_values,
            },
            experiment: ExperimentConfig::standard(
                o.handover,
                o.loop_config(),
                limits,
                settle_s(scenario),
            )
            .with_score_frames(o.score_frames)
            .with_fusion(o.fusion),
            backend: backend_for(scenario, o.backend)?,
            config: config.clone(),
        })
    }
}
