//! What the summaries read of a run's `result.json`: the fields they need, typed
//! with the stack's own result types (the rest of the file is skipped), read in
//! parallel.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use detector::DetectorKind;
use rayon::prelude::*;
use serde::Deserialize;
use stack::closed_loop::Outcome;
use stack::experiment::DetectorResult;

/// A run's `result.json`, as far as the summaries read it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RunRecord {
    /// Scenario name.
    pub scenario: String,
    /// The predictor's label in the batch.
    #[serde(default)]
    pub predictor_label: String,
    /// The handover detector.
    pub handover_detector: DetectorKind,
    /// Seed.
    pub seed: u64,
    /// OOD onset.
    pub onset_s: Option<f64>,
    /// Scenario length.
    #[serde(default)]
    pub duration_s: f64,
    /// When the detectors started listening.
    #[serde(default)]
    pub listen_from_s: f64,
    /// Whether it ran open loop (a replay).
    #[serde(default)]
    pub open_loop: bool,
    /// The file a replay played.
    #[serde(default)]
    pub recording: Option<String>,
    /// The swept parameters of its point, by key (empty without a sweep).
    #[serde(default)]
    pub parameters: BTreeMap<String, serde_json::Value>,
    /// Each detector's verdict.
    pub detectors: Vec<DetectorResult>,
    /// Per policy, in the order monitor, never, oracle (empty open loop).
    pub outcomes: Vec<Outcome>,
    /// The layout's version ([`SCHEMA_VERSION`](crate::result_file::SCHEMA_VERSION)
    /// when written by this build).
    #[serde(default)]
    pub schema_version: u32,
}

/// The finished runs among `dirs`, in their order (a folder without a
/// `result.json` is skipped).
///
/// # Errors
/// A `result.json` that cannot be read or parsed, naming it.
pub fn read_all(dirs: &[PathBuf]) -> anyhow::Result<Vec<RunRecord>> {
    let found: Vec<Option<RunRecord>> = dirs
        .par_iter()
        .map(|d| read(d))
        .collect::<anyhow::Result<_>>()?;
    Ok(found.into_iter().flatten().collect())
}

fn read(dir: &Path) -> anyhow::Result<Option<RunRecord>> {
    let path = dir.join(crate::result_file::RESULT_FILE);
    let text = match std::fs::read(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    serde_json::from_slice(&text)
        .map(Some)
        .with_context(|| format!("parsing {}", path.display()))
}

/// A parameter's value as a table cell: numbers and booleans as JSON writes
/// them, strings bare.
pub fn cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// An optional number as a CSV cell: empty when missing.
pub fn optional_cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x}"))
}
