//! One figure per swept parameter (`sweep-<parameter>.png` and `.svg` in the batch
//! folder): each group of runs (scenario, predictor, handover detector) pooled
//! over the other parameters at each of this parameter's values.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::plots::{self, SweepFigure, SweepSeries};

use super::row::{Row, quantile, sorted_delays};

/// The figure of parameter `j` (of `parameters`) from `rows`, whose values of
/// it are taken in order of first appearance.
fn figure(parameters: &[String], j: usize, rows: &[Row]) -> SweepFigure {
    let mut values: Vec<String> = Vec::new();
    for r in rows {
        if let Some(v) = r.parameters.get(j)
            && !values.contains(v)
        {
            values.push(v.clone());
        }
    }
    let mut groups: BTreeMap<(String, String, String), Vec<&Row>> = BTreeMap::new();
    for r in rows {
        groups
            .entry((r.scenario.clone(), r.predictor.clone(), r.handover.clone()))
            .or_default()
            .push(r);
    }
    let series = groups
        .into_iter()
        .map(|((scenario, predictor, handover), rs)| {
            let at: Vec<Vec<&Row>> = values
                .iter()
                .map(|v| {
                    rs.iter()
                        .copied()
                        .filter(|r| r.parameters.get(j) == Some(v))
                        .collect()
                })
                .collect();
            let share = |n: usize, of: usize| (of > 0).then(|| n as f64 / of as f64);
            let detection = at
                .iter()
                .map(|rs| {
                    let with_onset = rs.iter().filter(|r| r.onset_s.is_some()).count();
                    let detected = rs
                        .iter()
                        .filter(|r| r.onset_s.is_some() && !r.false_handover && r.delay_s.is_some())
                        .count();
                    share(detected, with_onset)
                })
                .collect();
            let delay = at
                .iter()
                .map(|rs| {
                    let d = sorted_delays(rs.iter().copied());
                    Some((quantile(&d, 0.1)?, quantile(&d, 0.5)?, quantile(&d, 0.9)?))
                })
                .collect();
            let false_per_hour = at
                .iter()
                .map(|rs| {
                    let hours: f64 = rs.iter().map(|r| r.listening_hours()).sum();
                    let n = rs.iter().filter(|r| r.false_handover).count();
                    (hours > 0.0).then(|| n as f64 / hours)
                })
                .collect();
            let collisions = [0, 1, 2].map(|policy| {
                at.iter()
                    .map(|rs| {
                        let closed: Vec<_> = rs.iter().filter_map(|r| r.outcomes).collect();
                        let hit = closed.iter().filter(|o| o[policy].0 > 0).count();
                        share(hit, closed.len())
                    })
                    .collect()
            });
            SweepSeries {
                label: format!("{scenario} · {predictor} · {handover}"),
                detection,
                delay,
                false_per_hour,
                collisions,
            }
        })
        .collect();
    SweepFigure {
        parameter: parameters[j].clone(),
        values,
        series,
    }
}

/// Writes the figure of every swept parameter into `out`; returns the files.
///
/// # Errors
/// A figure that cannot be drawn or written.
pub fn write(out: &Path, parameters: &[String], rows: &[Row]) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for j in 0..parameters.len() {
        let stem = format!("sweep-{}", parameters[j].replace(['/', '\\'], "_"));
        files.extend(plots::save(out, &stem, &figure(parameters, j, rows))?);
    }
    Ok(files)
}
