//! What the summaries and the batch figure share about a group of runs: its key,
//! its sweep point as a cell, and the seed of its bootstrap intervals.

/// Seed of the bootstrap intervals of the paired outcomes.
pub(super) const BOOTSTRAP_SEED: u64 = 20_241_215;

/// Runs summarised together: the same point of the sweep, scenario, predictor
/// and handover detector.
pub(super) type GroupKey = (Vec<String>, String, String, String);

/// The sweep point of a group as a table cell (`takeover_s=1, …`).
pub(super) fn point_cell(parameters: &[String], values: &[String]) -> String {
    parameters
        .iter()
        .zip(values)
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
