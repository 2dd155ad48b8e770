//! The batch figure of paired outcomes (`outcomes.png` and `.svg` in the batch
//! folder): one point per closed-loop group of runs in each of its panels, with
//! the same numbers and intervals as `summary.md`'s tables.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;

use stack::paired::{Paired, paired_outcomes, wilson95};
use stack::system_calibration::MeasuredRate;

use crate::plots::{self, Interval, OutcomeGroup, OutcomesFigure};

use super::group::{BOOTSTRAP_SEED, GroupKey, point_cell};
use super::row::Row;

/// A share of `k` of `n` runs with Wilson's interval.
fn share(k: u64, n: u64) -> Interval {
    let (lo, hi) = wilson95(k, n);
    Interval {
        value: k as f64 / n.max(1) as f64,
        lo,
        hi,
    }
}

/// The measures of one group, `None` when none of its runs ran closed loop.
fn group(label: String, rows: &[&Row]) -> Option<OutcomeGroup> {
    let closed: Vec<&Row> = rows
        .iter()
        .copied()
        .filter(|r| r.outcomes.is_some())
        .collect();
    let runs: Vec<Paired> = closed
        .iter()
        .filter_map(|r| r.outcomes)
        .map(|o| [o[0].0 > 0, o[1].0 > 0, o[2].0 > 0])
        .collect();
    if runs.is_empty() {
        return None;
    }
    let n = runs.len() as u64;
    let p = paired_outcomes(&runs, BOOTSTRAP_SEED);
    let rear: Vec<Paired> = closed.iter().filter_map(|r| r.rear_conflicts()).collect();
    let rear = paired_outcomes(&rear, BOOTSTRAP_SEED);
    let difference = |d: &stack::paired::PairedDifference| Interval {
        value: d.difference,
        lo: d.ci95.0,
        hi: d.ci95.1,
    };
    let severe = |i: usize| {
        let k = closed
            .iter()
            .filter_map(|r| r.severity)
            .filter(|s| stack::closed_loop::below_severe(s[i].min_ttc_s))
            .count() as u64;
        share(k, n)
    };
    let hours: f64 = rows.iter().map(|r| r.listening_hours()).sum();
    let false_count = rows.iter().filter(|r| r.false_handover).count() as u64;
    let false_per_hour = (hours > 0.0).then(|| {
        let r = MeasuredRate::of(false_count, hours);
        Interval {
            value: r.per_hour,
            lo: r.ci95_per_hour.0,
            hi: r.ci95_per_hour.1,
        }
    });
    Some(OutcomeGroup {
        label,
        collisions: p.with_collision.map(|k| share(k, n)),
        differences: [
            difference(&p.monitor_vs_none),
            difference(&p.oracle_vs_none),
        ],
        false_per_hour,
        severe_ttc: [severe(0), severe(1), severe(2)],
        rear_conflicts: rear.with_collision.map(|k| share(k, n)),
        rear_differences: [
            difference(&rear.monitor_vs_none),
            difference(&rear.oracle_vs_none),
        ],
    })
}

/// Writes the figure of the closed-loop groups among `groups` (nothing when no
/// run ran closed loop); returns the files written.
///
/// # Errors
/// A figure that cannot be drawn or written.
pub(super) fn write(
    out: &Path,
    parameters: &[String],
    groups: &BTreeMap<GroupKey, Vec<&Row>>,
) -> anyhow::Result<Vec<PathBuf>> {
    let groups: Vec<OutcomeGroup> = groups
        .iter()
        .filter_map(|((values, scenario, predictor, handover), rows)| {
            let mut label = format!("{scenario} · {predictor} · {handover}");
            if !parameters.is_empty() {
                label = format!("{} · {label}", point_cell(parameters, values));
            }
            group(label, rows)
        })
        .collect();
    if groups.is_empty() {
        return Ok(Vec::new());
    }
    plots::save(out, "outcomes", &OutcomesFigure { groups })
        .with_context(|| format!("drawing {}", out.join("outcomes.{svg,png}").display()))
}
