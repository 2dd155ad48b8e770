//! The reproduction's figures, each as SVG and PNG under `figures/`: Fig. 5, 6, 8, 9
//! and 10 per backend and predictor (and metric, where the paper has one per metric).

use std::path::Path;

use detector::Gmm;

use super::delays::RobustStudy;
use super::results::MetricReport;
use crate::plots::{self, DelayBarsFigure, HistogramFigure, StreamFigure, TradeOffFigure};
use crate::run_output::stream_figure;
use stack::reproduction::LoopRuns;

/// What the figures of one metric need beyond its report.
pub struct Extras {
    /// Pre-change errors.
    pub pre: Vec<f64>,
    /// Post-change errors.
    pub post: Vec<f64>,
    /// Fitted f.
    pub f: Gmm,
    /// Fitted g.
    pub g: Gmm,
    /// Fig. 6's study.
    pub robust: RobustStudy,
    /// Frame step that turns sample indices into seconds.
    pub frame_step_s: f64,
}

/// Fig. 5, 6, 8 (OOD and ID run) and 10 of one backend × predictor × metric.
pub fn per_metric(
    dir: &Path,
    label: &str,
    m: &MetricReport,
    extras: &Extras,
    loops: &LoopRuns,
) -> anyhow::Result<()> {
    let stem = |fig: &str| format!("{fig}-{label}-{}", m.metric);
    plots::save(
        dir,
        &stem("fig5"),
        &HistogramFigure {
            title: format!(
                "Fig. 5 ({label}): {} errors with fitted mixtures ({} and {} components)",
                m.metric,
                m.f.len(),
                m.g.len()
            ),
            metric: m.metric.to_owned(),
            pre: (extras.pre.clone(), extras.f.clone()),
            post: (extras.post.clone(), extras.g.clone()),
        },
    )?;
    plots::save(
        dir,
        &stem("fig10"),
        &TradeOffFigure {
            title: format!(
                "Fig. 10 ({label}, {}): delay against MTFA, fitted models",
                m.metric
            ),
            series: m
                .curves
                .iter()
                .map(|c| {
                    (
                        c.detector.to_string(),
                        c.points
                            .iter()
                            .map(|p| (p.mtfa.mean, p.wadd.mean))
                            .collect(),
                    )
                })
                .collect(),
        },
    )?;
    let r = &extras.robust;
    let dt = extras.frame_step_s;
    plots::save(
        dir,
        &stem("fig6"),
        &StreamFigure {
            title: format!(
                "Fig. 6 ({label}, {}): robust CUSUM, true shift 2.5 after sample {}",
                m.metric, r.change_at
            ),
            metric: m.metric.to_owned(),
            errors: r
                .stream
                .iter()
                .enumerate()
                .map(|(i, &e)| (i as f64 * dt, e))
                .collect(),
            statistics: r
                .traces
                .iter()
                .map(|(name, v)| {
                    (
                        name.clone(),
                        v.iter()
                            .enumerate()
                            .map(|(i, &s)| (i as f64 * dt, s))
                            .collect(),
                    )
                })
                .collect(),
            onset_s: Some(r.change_at as f64 * dt),
            alarm_s: None,
        },
    )?;
    if let Some(first) = loops.ood.first() {
        let title = format!(
            "Fig. 8a ({label}, {}): OOD run `{}`",
            m.metric, first.scenario
        );
        plots::save(dir, &stem("fig8-ood"), &stream_figure(first, title)?)?;
    }
    let title = format!(
        "Fig. 8b ({label}, {}): ID run `{}`",
        m.metric, loops.id.scenario
    );
    plots::save(dir, &stem("fig8-id"), &stream_figure(&loops.id, title)?)?;
    Ok(())
}

/// Fig. 9 of one backend × predictor: WADD of every detector at `mtfa`, per metric.
pub fn fig9(dir: &Path, label: &str, metrics: &[MetricReport], mtfa: f64) -> anyhow::Result<()> {
    let Some(first) = metrics.first() else {
        return Ok(());
    };
    let series = first
        .curves
        .iter()
        .map(|c| {
            let values = metrics
                .iter()
                .map(|m| {
                    m.curves
                        .iter()
                        .find(|d| d.detector == c.detector)
                        .and_then(|d| d.at(mtfa))
                        .map_or(f64::NAN, |p| p.wadd.mean)
                })
                .collect();
            (c.detector.to_string(), values)
        })
        .collect();
    plots::save(
        dir,
        &format!("fig9-{label}"),
        &DelayBarsFigure {
            title: format!("Fig. 9 ({label}): WADD at MTFA {mtfa:.0}, fitted models"),
            groups: metrics.iter().map(|m| m.metric.to_uppercase()).collect(),
            series,
        },
    )?;
    Ok(())
}
