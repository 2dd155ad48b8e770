//! The batch file: which scenarios, seeds, predictors and handover detectors to
//! cross, and the run settings every run shares.
//!
//! Besides `scenarios`, `seeds`, `predictors` and `handover`, the `[batch]` table
//! takes every field of the stack's run configuration ([`RunOptions`]) under the
//! same name, with the same defaults: what a run can set, a batch can. A
//! `[sweep]` table varies run settings and scenario fields over lists or ranges
//! ([`crate::sweep`]); [`BatchSpec::config`] and [`BatchSpec::scenarios_at`] give
//! each point's.

use std::path::Path;

use crate::config::{PredictorSpec, RunConfig, RunOptions};
use crate::sweep::{self, Parameter, Point};
use anyhow::Context;
use detector::DetectorKind;
use scenarios::Scenario;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BatchFile {
    batch: RawBatch,
    #[serde(default)]
    sweep: toml::Table,
}

#[derive(Debug, Deserialize)]
struct RawBatch {
    scenarios: Vec<String>,
    seeds: RawSeeds,
    #[serde(default = "default_predictors")]
    predictors: Vec<PredictorSpec>,
    #[serde(default = "default_handover")]
    handover: Vec<DetectorKind>,
    /// Every other key: the shared run settings.
    #[serde(flatten)]
    settings: toml::Table,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawSeeds {
    List(Vec<u64>),
    Range { first: u64, count: u64 },
}

fn default_predictors() -> Vec<PredictorSpec> {
    vec![RunOptions::default().predictor]
}

fn default_handover() -> Vec<DetectorKind> {
    vec![RunOptions::default().handover]
}

/// A validated batch.
#[derive(Debug, Clone)]
pub struct BatchSpec {
    /// Scenarios (built-in names or paths resolved against the batch file).
    pub scenarios: Vec<String>,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Predictors (model files resolved against the batch file).
    pub predictors: Vec<PredictorSpec>,
    /// Handover detectors: one run per entry.
    pub handover: Vec<DetectorKind>,
    /// The settings every run shares (its predictor and handover are the first
    /// entries above; [`BatchSpec::config`] gives each run's own), before a sweep
    /// changes them.
    pub settings: RunConfig,
    /// The swept parameters, by name (none without a `[sweep]`).
    pub sweep: Vec<Parameter>,
    /// Their combinations: one empty point without a sweep.
    pub points: Vec<Point>,
    /// The settings of each point.
    point_settings: Vec<RunConfig>,
}

/// The label of a predictor in run keys: `cv`, or the kind with the model's file
/// stem (`ridge-m1`).
pub fn predictor_label(spec: &PredictorSpec) -> String {
    match spec.model() {
        None => spec.kind().to_string(),
        Some(m) => format!(
            "{}-{}",
            spec.kind(),
            m.file_stem().and_then(|s| s.to_str()).unwrap_or("model")
        ),
    }
}

impl BatchSpec {
    /// Reads and validates a batch file.
    ///
    /// # Errors
    /// One message naming the file and, where it can, the line and field.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let raw: BatchFile = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| line_at(&text, s.start));
            let at = line.map_or_else(String::new, |l| format!(":{l}"));
            let field = line
                .and_then(|l| key_on_line(&text, l))
                .map_or_else(String::new, |k| format!("batch.{k}: "));
            anyhow::anyhow!("{}{at}: {field}{}", path.display(), e.message())
        })?;
        let b = raw.batch;
        // Files named in the batch are relative to its folder, made absolute so that
        // the batch reads the same from any working folder (its record too).
        let folder = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let absolute = folder.canonicalize().ok();
        let base = absolute.as_deref().unwrap_or(folder);
        let fail = |field: &str, what: String| {
            let at = key_line(&text, field).map_or_else(String::new, |l| format!(":{l}"));
            anyhow::anyhow!("{}{at}: batch.{field}: {what}", path.display())
        };
        for single in ["predictor", "model"] {
            if b.settings.contains_key(single) {
                return Err(fail(
                    single,
                    "a batch names its predictors in `predictors` (cv, ridge:MODEL, gru:MODEL)"
                        .into(),
                ));
            }
        }
        if b.scenarios.is_empty() {
            return Err(fail("scenarios", "needs at least one scenario".into()));
        }
        let seeds: Vec<u64> = match b.seeds {
            RawSeeds::List(v) => v,
            RawSeeds::Range { first, count } => (first..first + count).collect(),
        };
        if seeds.is_empty() {
            return Err(fail("seeds", "needs at least one seed".into()));
        }
        let mut unique = seeds.clone();
        unique.sort_unstable();
        unique.dedup();
        if unique.len() != seeds.len() {
            return Err(fail("seeds", "lists a seed twice".into()));
        }
        if b.predictors.is_empty() {
            return Err(fail("predictors", "needs at least one predictor".into()));
        }
        let Some(&first_handover) = b.handover.first() else {
            return Err(fail("handover", "needs at least one detector".into()));
        };
        let run_keys: Vec<String> = match serde_json::to_value(RunOptions::default()) {
            Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
            _ => Vec::new(),
        };
        let run_keys: Vec<&str> = run_keys
            .iter()
            .map(String::as_str)
            .filter(|k| !["predictor", "handover"].contains(k))
            .collect();
        let params = sweep::parameters(&raw.sweep, &run_keys).map_err(|e| {
            let at = text
                .lines()
                .position(|l| l.trim_start().starts_with("[sweep"))
                .map_or_else(String::new, |l| format!(":{}", l + 1));
            anyhow::anyhow!("{}{at}: sweep: {e}", path.display())
        })?;
        let points = sweep::points(&params);
        let resolve = |s: &String| {
            if s.ends_with(".toml") {
                base.join(s).display().to_string()
            } else {
                s.clone()
            }
        };
        let predictors: Vec<PredictorSpec> = b
            .predictors
            .into_iter()
            .map(|p| p.resolved_against(base))
            .collect();
        for (i, p) in predictors.iter().enumerate() {
            if let Some(q) = predictors[..i]
                .iter()
                .find(|q| predictor_label(q) == predictor_label(p))
            {
                return Err(fail(
                    "predictors",
                    format!(
                        "`{q}` and `{p}` would both be labelled `{}` (kind and model file \
                         stem), so their runs would share one folder: give the model files \
                         different names",
                        predictor_label(p)
                    ),
                ));
            }
        }
        // The settings of a point (the base ones for the empty point), validated.
        let settings_of = |point: &Point| -> anyhow::Result<RunConfig> {
            let mut table = b.settings.clone();
            point.apply_settings(&params, &mut table);
            let within = if point.values.is_empty() {
                String::new()
            } else {
                format!(" (at the sweep point {})", point.folder())
            };
            let mut options = RunOptions::deserialize(toml::Value::Table(table)).map_err(|e| {
                let message = e.message().to_owned();
                let field = message.split('`').nth(1).unwrap_or("").to_owned();
                let at = key_line(&text, &field).map_or_else(String::new, |l| format!(":{l}"));
                anyhow::anyhow!("{}{at}: batch: {message}{within}", path.display())
            })?;
            options.id_scenario = options.id_scenario.as_ref().map(resolve);
            options.ood_scenario = options.ood_scenario.as_ref().map(resolve);
            options.predictor = predictors[0].clone();
            options.handover = first_handover;
            let settings = RunConfig::new(options).map_err(|e| {
                let e = fail(e.key, e.reason);
                anyhow::anyhow!("{e}{within}")
            })?;
            for &h in &b.handover {
                settings.with_handover(h).map_err(|e| {
                    let e = fail("handover", e.reason);
                    anyhow::anyhow!("{e}{within}")
                })?;
            }
            Ok(settings)
        };
        let settings = settings_of(&Point { values: Vec::new() })?;
        let point_settings = if params.iter().any(|p| !p.scenario) {
            points
                .iter()
                .map(settings_of)
                .collect::<anyhow::Result<Vec<_>>>()?
        } else {
            vec![settings.clone(); points.len()]
        };
        Ok(Self {
            scenarios: b.scenarios.iter().map(resolve).collect(),
            seeds,
            predictors,
            handover: b.handover,
            settings,
            sweep: params,
            points,
            point_settings,
        })
    }

    /// The configuration of the runs at sweep point `point` with predictor
    /// `predictor` and handover detector `handover` (indices into the lists).
    ///
    /// # Errors
    /// Never for a spec that [`load`](Self::load) returned; an index out of
    /// range otherwise.
    pub fn config(
        &self,
        point: usize,
        predictor: usize,
        handover: usize,
    ) -> anyhow::Result<RunConfig> {
        let (Some(s), Some(p), Some(&h)) = (
            self.point_settings.get(point),
            self.predictors.get(predictor),
            self.handover.get(handover),
        ) else {
            anyhow::bail!(
                "no point {point}, predictor {predictor} or handover detector {handover} in the batch"
            );
        };
        Ok(s.with_predictor(p.clone()).with_handover(h)?)
    }

    /// The scenarios of the batch at sweep point `point`, with its scenario
    /// fields in place, validated.
    ///
    /// # Errors
    /// A scenario that cannot be read or is invalid with the point's values,
    /// naming the scenario and the point.
    pub fn scenarios_at(&self, point: usize) -> anyhow::Result<Vec<Scenario>> {
        let Some(pt) = self.points.get(point) else {
            anyhow::bail!("no point {point} in the batch");
        };
        let sweeps_scenarios = self.sweep.iter().any(|p| p.scenario);
        self.scenarios
            .iter()
            .map(|s| {
                if !sweeps_scenarios {
                    return crate::sources::resolve(s)
                        .with_context(|| format!("batch scenario `{s}`"));
                }
                let text = scenarios::text_of(s)?;
                let within = || format!("batch scenario `{s}` at the sweep point {}", pt.folder());
                let toml = pt
                    .apply_scenario(&self.sweep, &text.toml)
                    .with_context(within)?;
                scenarios::ScenarioText { toml, ..text }
                    .load_with(&sim::replay::FactsReader)
                    .with_context(within)
            })
            .collect()
    }
}

/// The 1-based line of byte offset `at` in `text`.
fn line_at(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].lines().count().max(1)
}

/// The key set on 1-based line `line` (`key = …`), if one is.
fn key_on_line(text: &str, line: usize) -> Option<&str> {
    let (key, _) = text.lines().nth(line.checked_sub(1)?)?.split_once('=')?;
    let key = key.trim();
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    bare.then_some(key)
}

/// The 1-based line on which `key = …` is set, if it is.
fn key_line(text: &str, key: &str) -> Option<usize> {
    if key.is_empty() {
        return None;
    }
    text.lines()
        .position(|l| {
            l.trim_start()
                .strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

/// What a batch's runs must share to be summarised together: everything but the
/// scenarios and seeds (which a resumed batch may extend). Written to the batch
/// folder as `batch.json`; `--resume` compares it with the batch file's.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BatchIdentity {
    /// The layout of this record.
    pub schema_version: u32,
    /// The predictors, in order.
    pub predictors: Vec<PredictorSpec>,
    /// The handover detectors, in order.
    pub handover: Vec<DetectorKind>,
    /// The settings every run shares.
    pub settings: RunOptions,
    /// The swept parameters' names (their values may grow, as seeds may).
    #[serde(default)]
    pub sweep: Vec<String>,
}

/// The version of [`BatchIdentity`]'s layout.
pub const IDENTITY_VERSION: u32 = 1;

impl BatchSpec {
    /// The identity of this batch's runs.
    pub fn identity(&self) -> BatchIdentity {
        BatchIdentity {
            schema_version: IDENTITY_VERSION,
            predictors: self.predictors.clone(),
            handover: self.handover.clone(),
            settings: self.settings.options().clone(),
            sweep: self.sweep.iter().map(|p| p.name.clone()).collect(),
        }
    }
}

impl BatchIdentity {
    /// The run settings that are not at their defaults, as `key = value` (the
    /// predictor and the handover detector left out: every group names its own);
    /// `None` if the settings cannot be written as TOML to compare them.
    pub fn settings_apart_from_defaults(&self) -> Option<Vec<String>> {
        let (Ok(toml::Value::Table(set)), Ok(toml::Value::Table(defaults))) = (
            toml::Value::try_from(&self.settings),
            toml::Value::try_from(RunOptions::default()),
        ) else {
            return None;
        };
        let keys: std::collections::BTreeSet<&String> = set.keys().chain(defaults.keys()).collect();
        keys.into_iter()
            .filter(|k| !matches!(k.as_str(), "predictor" | "handover"))
            .filter_map(|k| match (set.get(k), defaults.get(k)) {
                (a, b) if a == b => None,
                (Some(v), _) => Some(format!("{k} = {v}")),
                // Set to nothing where the default is something.
                (None, _) => Some(format!("{k} unset")),
            })
            .collect::<Vec<_>>()
            .into()
    }

    /// The names of the fields in which `self` and `other` differ (settings by
    /// their own key), in a stable order.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let mut out = Vec::new();
        if self.predictors != other.predictors {
            out.push("predictors".to_owned());
        }
        if self.handover != other.handover {
            out.push("handover".to_owned());
        }
        if self.sweep != other.sweep {
            out.push("the swept parameters".to_owned());
        }
        let (a, b) = (
            toml::Value::try_from(&self.settings).ok(),
            toml::Value::try_from(&other.settings).ok(),
        );
        match (a, b) {
            (Some(toml::Value::Table(a)), Some(toml::Value::Table(b))) => {
                let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
                out.extend(
                    keys.into_iter()
                        .filter(|k| a.get(*k) != b.get(*k))
                        .map(|k| (*k).clone()),
                );
            }
            _ if self.settings != other.settings => out.push("settings".to_owned()),
            _ => {}
        }
        out
    }
}
