//! What the summaries and the batch figure share about a group of runs: its key,
//! whether any run has what a table shows, its sweep point as a cell, the head
//! and the first cells of a table with a row per group, the cells of rates and
//! paired comparisons, and the seed of its bootstrap intervals.

use std::collections::BTreeMap;

use stack::paired::{PairedDifference, PairedOutcomes};
use stack::system_calibration::MeasuredRate;

use super::row::Row;

/// Seed of the bootstrap intervals of the paired outcomes.
pub(super) const BOOTSTRAP_SEED: u64 = 20_241_215;

/// Runs summarised together: the same point of the sweep, scenario, predictor
/// and handover detector.
pub(super) type GroupKey = (Vec<String>, String, String, String);

/// Whether any run of any group is `such`: a table shows only what some run has.
pub(super) fn any_run(groups: &BTreeMap<GroupKey, Vec<&Row>>, such: impl Fn(&Row) -> bool) -> bool {
    groups.values().any(|rs| rs.iter().any(|r| such(r)))
}

/// The sweep point of a group as a table cell (`takeover_s=1, …`).
pub(super) fn point_cell(parameters: &[String], values: &[String]) -> String {
    parameters
        .iter()
        .zip(values)
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The head of a markdown table with a row per group: a `point` column in a sweep
/// (when `parameters` is not empty), the group's scenario, predictor and handover
/// detector, then `columns`; with its separator line.
pub(super) fn table_head(parameters: &[String], columns: &[&str]) -> String {
    let point = (!parameters.is_empty()).then_some("point");
    let cells: Vec<&str> = point
        .into_iter()
        .chain(["scenario", "predictor", "handover"])
        .chain(columns.iter().copied())
        .collect();
    format!(
        "| {} |\n{}|\n",
        cells.join(" | "),
        "|---".repeat(cells.len())
    )
}

/// The first cells of the row of the group `key`, as [`table_head`] heads them
/// (`| point | scenario | predictor | handover `): the row's own cells follow,
/// each starting with `| `.
pub(super) fn row_start(parameters: &[String], key: &GroupKey) -> String {
    let (values, scenario, predictor, handover) = key;
    let point = if parameters.is_empty() {
        String::new()
    } else {
        format!("| {} ", point_cell(parameters, values))
    };
    format!("{point}| {scenario} | {predictor} | {handover} ")
}

/// A false-alarm rate as a cell: `count` alarms over `hours` of listening per
/// hour, with the exact Poisson 95 % interval, the count and the hours (– without
/// listening).
pub(super) fn rate_cell(count: u64, hours: f64) -> String {
    if hours <= 0.0 {
        return "–".to_owned();
    }
    let r = MeasuredRate::of(count, hours);
    format!(
        "{:.2} ({:.2}–{:.2}; {count} in {hours:.2} h)",
        r.per_hour, r.ci95_per_hour.0, r.ci95_per_hour.1
    )
}

/// A paired difference as a cell: the change in the share of runs with a
/// collision, its bootstrap 95 % interval, the exact McNemar p-value and the
/// discordant runs (only the first policy / only the second).
pub(super) fn difference_cell(d: &PairedDifference) -> String {
    let p = if d.p_value < 1e-3 {
        format!("{:.1e}", d.p_value)
    } else {
        format!("{:.3}", d.p_value)
    };
    format!(
        "{:+.3} ({:+.3} to {:+.3}), p = {p} ({} / {})",
        d.difference, d.ci95.0, d.ci95.1, d.only_a, d.only_b
    )
}

/// The share of the oracle's benefit the monitor recovers as a cell, with its
/// bootstrap 95 % interval when it has one (– when the oracle has no benefit).
pub(super) fn share_cell(p: &PairedOutcomes) -> String {
    match (p.share_of_oracle_benefit, p.share_ci95) {
        (None, _) => "–".to_owned(),
        (Some(s), None) => format!("{:.0} %", 100.0 * s),
        (Some(s), Some((lo, hi))) => {
            format!(
                "{:.0} % ({:.0} to {:.0} %)",
                100.0 * s,
                100.0 * lo,
                100.0 * hi
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heads_and_rows_line_up_with_and_without_a_sweep() {
        let key: GroupKey = (vec!["2.5".into()], "s".into(), "cv".into(), "mix".into());
        assert_eq!(
            table_head(&[], &["runs"]),
            "| scenario | predictor | handover | runs |\n|---|---|---|---|\n"
        );
        assert_eq!(row_start(&[], &key), "| s | cv | mix ");
        let swept = ["takeover_s".to_owned()];
        assert_eq!(
            table_head(&swept, &["runs"]),
            "| point | scenario | predictor | handover | runs |\n|---|---|---|---|---|\n"
        );
        assert_eq!(row_start(&swept, &key), "| takeover_s=2.5 | s | cv | mix ");
    }
}
