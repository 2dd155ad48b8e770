//! What a closed-loop run leaves on disk: trajectories, error stream, results,
//! summary and figures, each written atomically (a temporary file, then a rename).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use scenarios::{EGO_ID, Scenario};
use sim::trajectories::TrajectoryWriter;
use sim::{Frame, TrafficBackend};
use stack::experiment::ExperimentResult;
use stack::record::{Event, Recorder};

use crate::plots::{self, HistogramFigure, StreamFigure, TrajectoryFigure};
use crate::result_file::{RESULT_FILE, ResultFile, SummaryFile, to_json};
use stack::prepare::Prepared;

/// Keeps the frames of the monitored run at the prediction frame rate, and its
/// events.
#[derive(Default)]
pub struct FrameKeeper {
    /// Simulation steps per monitor frame.
    pub per_frame: u64,
    /// Frames kept.
    pub frames: Vec<Frame>,
    /// Events, with their times.
    pub events: Vec<(f64, Event)>,
}

impl Recorder for FrameKeeper {
    fn frame(&mut self, frame: &Frame) {
        if frame.index.is_multiple_of(self.per_frame.max(1)) {
            self.frames.push(frame.clone());
        }
    }
    fn event(&mut self, time_s: f64, event: &Event) {
        self.events.push((time_s, event.clone()));
    }
}

pub use crate::batch::write_atomic;

/// The error stream as CSV: one row per scored prediction, every number as Rust
/// prints it (shortest round trip).
///
/// # Errors
/// None in practice: the CSV is written to memory.
pub fn stream_csv(result: &ExperimentResult) -> anyhow::Result<Vec<u8>> {
    let mut out = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "frame",
        "time_s",
        "agent_id",
        "made_frame",
        "ade_m",
        "fde_m",
        "rmse_m",
        "lateral_m",
    ]
    .map(str::to_owned)
    .to_vec();
    header.extend(
        result
            .detectors
            .iter()
            .map(|d| format!("{}_statistic", d.detector)),
    );
    out.write_record(&header)?;
    for r in &result.stream {
        let mut row = vec![
            r.frame.to_string(),
            r.time_s.to_string(),
            r.agent.to_string(),
            r.made_frame.to_string(),
            r.ade_m.to_string(),
            r.fde_m.to_string(),
            r.rmse_m.to_string(),
            r.lateral_m.to_string(),
        ];
        row.extend(r.statistics.iter().map(f64::to_string));
        out.write_record(&row)?;
    }
    out.into_inner()
        .map_err(|e| anyhow::anyhow!("writing the error stream: {}", e.error()))
}

/// Writes everything of one run into `dir`; returns the files written.
pub fn write_run(
    dir: &Path,
    scenario: &Scenario,
    result: &ExperimentResult,
    prepared: &Prepared,
    kept: &FrameKeeper,
    backend: &dyn TrafficBackend,
    with_plots: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut files = Vec::new();

    let csv_path = dir.join("trajectories.csv");
    let mut buffer = Vec::new();
    {
        let mut writer = TrajectoryWriter::new(BufWriter::new(&mut buffer))?;
        for (k, frame) in kept.frames.iter().enumerate() {
            writer.write_frame(k as u64, frame, |lane| backend.lane_name(lane))?;
        }
        writer.finish()?.flush()?;
    }
    write_atomic(&csv_path, &buffer)?;
    files.push(csv_path);

    let stream_path = dir.join("stream.csv");
    write_atomic(&stream_path, &stream_csv(result)?)?;
    files.push(stream_path);

    let results_path = dir.join(RESULT_FILE);
    write_atomic(
        &results_path,
        to_json(&ResultFile::new(result, prepared, &prepared.config))?.as_bytes(),
    )?;
    files.push(results_path);

    let agents_seen = kept
        .frames
        .iter()
        .flat_map(|f| f.agents.iter().map(|a| a.id))
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let summary = SummaryFile {
        ood_onset_s: result.onset_s,
        ..SummaryFile::new(scenario, result.backend, kept.frames.len(), agents_seen)
    };
    let summary_path = dir.join("summary.json");
    write_atomic(&summary_path, to_json(&summary)?.as_bytes())?;
    files.push(summary_path);

    if with_plots {
        files.extend(write_plots(dir, scenario, result, prepared, kept)?);
    }
    Ok(files)
}

fn write_plots(
    dir: &Path,
    scenario: &Scenario,
    result: &ExperimentResult,
    prepared: &Prepared,
    kept: &FrameKeeper,
) -> anyhow::Result<Vec<PathBuf>> {
    let watched: std::collections::BTreeSet<u32> = result.stream.iter().map(|r| r.agent).collect();
    let path_of = |id: u32| -> Vec<(f64, f64)> {
        kept.frames
            .iter()
            .filter_map(|f| f.agent(id))
            .map(|a| (a.x_m, a.y_m))
            .collect()
    };
    // A replay without an ego has no ego path to draw.
    let mut paths: Vec<_> = Some(path_of(EGO_ID))
        .filter(|p| !p.is_empty())
        .map(|p| ("ego".to_owned(), p))
        .into_iter()
        .collect();
    paths.extend(
        watched
            .iter()
            .take(5)
            .map(|&id| (format!("agent {id}"), path_of(id))),
    );
    let ego_at = |t: f64| {
        kept.frames
            .iter()
            .min_by(|a, b| (a.time_s - t).abs().total_cmp(&(b.time_s - t).abs()))
            .and_then(|f| f.agent(EGO_ID))
            .map(|a| (a.x_m, a.y_m))
    };
    let alarm_s = result.handover().and_then(|d| d.alarm_s);
    let mut markers = Vec::new();
    if let Some(p) = result.onset_s.and_then(ego_at) {
        markers.push(("ego at the OOD onset".to_owned(), p));
    }
    if let Some(p) = alarm_s.and_then(ego_at) {
        markers.push(("ego at the alarm".to_owned(), p));
    }
    let mut files = plots::save(
        dir,
        "trajectories",
        &TrajectoryFigure {
            title: format!("{}: trajectories", scenario.name()),
            paths,
            markers,
        },
    )?;

    files.extend(plots::save(
        dir,
        "stream",
        &stream_figure(
            result,
            format!(
                "{}: {} errors and detector statistics ({} predictor)",
                scenario.name(),
                result.metric,
                result.predictor
            ),
        )?,
    )?);

    let cal = &prepared.calibrated.calibration;
    let pools = &prepared.calibrated;
    files.extend(plots::save(
        dir,
        "histograms",
        &HistogramFigure {
            title: format!(
                "{} errors: `{}` (ID) and `{}` after onset (OOD)",
                result.metric, pools.sources.0, pools.sources.1
            ),
            metric: result.metric.to_string(),
            pre: (pools.pre_values.clone(), cal.pre.clone()),
            post: (pools.post_values.clone(), cal.post.clone()),
        },
    )?);
    Ok(files)
}

/// The paper's Fig. 8 for `result`: the watched errors, and each detector's statistic
/// over its threshold, with the onset and the handover alarm.
pub fn stream_figure(result: &ExperimentResult, title: String) -> anyhow::Result<StreamFigure> {
    let alarm_s = result.handover().and_then(|d| d.alarm_s);
    let metric = result.metric;
    let errors = result
        .stream
        .iter()
        .map(|r| {
            (
                r.time_s,
                match metric {
                    predict::Metric::Ade => r.ade_m,
                    predict::Metric::Fde => r.fde_m,
                    predict::Metric::Rmse => r.rmse_m,
                    predict::Metric::Lateral => r.lateral_m,
                },
            )
        })
        .collect();
    let statistics = result
        .detectors
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let b = d.threshold.max(1e-12);
            (
                d.detector.to_string(),
                result
                    .stream
                    .iter()
                    .filter_map(|r| r.statistics.get(i).map(|s| (r.time_s, s / b)))
                    .collect(),
            )
        })
        .collect();
    Ok(StreamFigure {
        title,
        metric: result.metric.to_string(),
        errors,
        statistics,
        onset_s: result.onset_s,
        alarm_s,
    })
}
