//! Rerun recordings of oodwatch runs.
//!
//! **For:** [`RerunRecorder`], the stack's `Recorder` that logs a closed-loop run
//! on one timeline — the road, every agent,
//! the predicted agents' histories, forecasts and ground-truth futures, the error
//! streams, each detector's `W_t` with its threshold, who drives, and the events.
//!
//! Everything is logged on two timelines: `sim_time` (seconds) and `frame` (the
//! simulation step). The entity paths are in [`paths`].
//!
//! **Causality.** A prediction's ground-truth future is known only `L_O` monitor
//! frames after it was made; the recorder keeps the predictions and the positions
//! of the last `L_O + 1` monitor frames, and logs the truth when the monitor scores
//! the prediction, at the time of the score. The monitor itself is untouched.
//!
//! **Not for:** deciding what happens in a run (the `stack` crate), finding the
//! viewer of the Python environment (the caller passes it to [`open`]), or
//! anything but Rerun's format.

// Errors are returned, never `unwrap`ped (tests exempt, see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

mod draw;
mod error;
pub mod paths;
pub mod sink;

use std::collections::{HashMap, HashSet, VecDeque};

use rerun::archetypes::{
    Boxes3D, LineStrips3D, Points3D, Scalars, SeriesLines, TextDocument, TextLog, ViewCoordinates,
};
use rerun::components::{FillMode, InterpolationMode};
use rerun::{AsComponents, RecordingStream};
use scenarios::EGO_ID;
use sim::{AgentId, Frame, Size};
use stack::closed_loop::Control;
use stack::monitor::MonitorStep;
use stack::record::{Event, Recorder, RunInfo};

pub use error::RecordingError;
pub use sink::{Destination, Opened, open};

/// Name of the time timeline, in seconds.
pub const TIME: &str = "sim_time";
/// Name of the step sequence.
pub const FRAME: &str = "frame";

/// A polyline in the scene.
type Strip = Vec<[f32; 3]>;

/// The predictions made on one monitor frame, by agent.
struct Forecasts {
    frame: u64,
    strips: Vec<(AgentId, Strip)>,
}

/// Positions of every agent at one monitor frame.
struct Snapshot {
    frame: u64,
    positions: Vec<(AgentId, [f32; 3])>,
}

/// Logs a run to a Rerun recording stream.
pub struct RerunRecorder {
    stream: RecordingStream,
    prefix: String,
    info: Option<RunInfo>,
    sizes: HashMap<AgentId, Size>,
    labels: HashMap<AgentId, String>,
    step: u64,
    time_s: f64,
    /// The current step's agent positions (box centres at ground level).
    current: Vec<(AgentId, [f32; 3])>,
    /// The last `L_O + 1` monitor frames.
    window: VecDeque<Snapshot>,
    /// Predictions of the last `L_O + 1` monitor frames.
    forecasts: VecDeque<Forecasts>,
    series_named: HashSet<String>,
    onset_seen: bool,
    error: Option<RecordingError>,
}

impl RerunRecorder {
    /// A recorder logging to `stream` under `prefix` (empty, or an entity path
    /// without a trailing slash).
    pub fn new(stream: RecordingStream, prefix: &str) -> Self {
        Self {
            stream,
            prefix: prefix.trim_matches('/').to_owned(),
            info: None,
            sizes: HashMap::new(),
            labels: HashMap::new(),
            step: 0,
            time_s: 0.0,
            current: Vec::new(),
            window: VecDeque::new(),
            forecasts: VecDeque::new(),
            series_named: HashSet::new(),
            onset_seen: false,
            error: None,
        }
    }

    /// The first logging error, if any.
    ///
    /// # Errors
    /// The first data that could not be logged.
    pub fn finish(self) -> Result<(), RecordingError> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn path(&self, path: &str) -> String {
        if self.prefix.is_empty() {
            path.to_owned()
        } else {
            format!("{}/{path}", self.prefix)
        }
    }

    fn keep(&mut self, result: rerun::RecordingStreamResult<()>, what: &str) {
        if let Err(e) = result
            && self.error.is_none()
        {
            self.error = Some(RecordingError::rerun(format!("logging {what}"), e));
        }
    }

    fn log(&mut self, path: &str, data: &impl AsComponents) {
        let full = self.path(path);
        let result = self.stream.log(full.as_str(), data);
        self.keep(result, path);
    }

    fn log_static(&mut self, path: &str, data: &impl AsComponents) {
        let full = self.path(path);
        let result = self.stream.log_static(full.as_str(), data);
        self.keep(result, path);
    }

    /// Names a scalar series once (a static `SeriesLines`).
    fn name_series(&mut self, path: &str, style: impl FnOnce() -> SeriesLines) {
        if self.series_named.insert(path.to_owned()) {
            self.log_static(path, &style());
        }
    }

    fn scalar(&mut self, path: &str, value: f64) {
        self.log(path, &Scalars::single(value));
    }

    fn set_time(&self) {
        self.stream.set_duration_secs(TIME, self.time_s);
        self.stream.set_time_sequence(FRAME, self.step as i64);
    }

    fn colour(&self, id: AgentId) -> [u8; 3] {
        if id == EGO_ID {
            draw::EGO
        } else if self.info.as_ref().is_some_and(|i| i.targets.contains(&id)) {
            draw::TARGET
        } else {
            draw::OTHER
        }
    }

    fn position(&self, id: AgentId) -> Option<[f32; 3]> {
        self.current
            .binary_search_by_key(&id, |(a, _)| *a)
            .ok()
            .map(|i| self.current[i].1)
    }

    fn log_setup(&mut self, info: &RunInfo) {
        self.log_static(paths::WORLD, &ViewCoordinates::RIGHT_HAND_Z_UP());
        if !info.road.is_empty() {
            let strips: Vec<Vec<[f32; 3]>> = info
                .road
                .iter()
                .map(|l| l.iter().map(|p| draw::at(p.x, p.y, 0.0)).collect())
                .collect();
            self.log_static(
                paths::ROAD,
                &LineStrips3D::new(strips)
                    .with_colors([draw::ROAD])
                    .with_radii([0.15_f32]),
            );
        }
        let mut text = format!(
            "# {}\n\nhandover: {}; takeover window {} s; OOD onset: {}\n\n| slot | detector | metric | threshold |\n|---|---|---|---|\n",
            info.scenario,
            info.handover.name(),
            info.takeover_s,
            match info.ood_onset {
                Some(scenarios::OodOnset::At(t)) => format!("{t} s"),
                Some(scenarios::OodOnset::Junction) =>
                    "where the junction first shapes a watched agent's motion".to_owned(),
                None => "none".to_owned(),
            },
        );
        for (i, s) in info.slots.iter().enumerate() {
            let mark = match info.warning_threshold {
                Some(w) if Some(i) == info.handover_slot => {
                    format!(" (hands over; warns at {w})")
                }
                _ if Some(i) == info.handover_slot => " (hands over)".to_owned(),
                _ => String::new(),
            };
            text.push_str(&format!(
                "| {i} | {}{mark} | {} | {} |\n",
                s.detector,
                s.metric.name(),
                s.threshold
            ));
        }
        self.log_static(paths::INFO, &TextDocument::from_markdown(text));
        let step = || {
            SeriesLines::new()
                .with_interpolation_mode(InterpolationMode::StepAfter)
                .with_colors([draw::ALARM])
        };
        self.name_series(paths::CONTROL, || {
            step().with_names(["control (0 automated, 1 takeover, 2 human)"])
        });
        self.name_series(paths::OOD, || step().with_names(["OOD (ground truth)"]));
    }

    fn log_agents(&mut self, frame: &Frame) {
        let mut centres = Vec::with_capacity(frame.agents.len());
        let mut halves = Vec::with_capacity(frame.agents.len());
        let mut rotations = Vec::with_capacity(frame.agents.len());
        let mut colours = Vec::with_capacity(frame.agents.len());
        let mut labels = Vec::with_capacity(frame.agents.len());
        for a in &frame.agents {
            let size = self.sizes.get(&a.id).copied().unwrap_or(Size {
                length_m: 4.5,
                width_m: 1.8,
            });
            centres.push(draw::at(a.x_m, a.y_m, draw::BOX_HEIGHT_M / 2.0));
            halves.push([
                (size.length_m / 2.0) as f32,
                (size.width_m / 2.0) as f32,
                draw::BOX_HEIGHT_M / 2.0,
            ]);
            rotations.push(draw::yaw(a.heading_rad));
            colours.push(self.colour(a.id));
            labels.push(
                self.labels
                    .entry(a.id)
                    .or_insert_with(|| {
                        if a.id == EGO_ID {
                            "ego".to_owned()
                        } else {
                            a.id.to_string()
                        }
                    })
                    .clone(),
            );
        }
        let boxes = Boxes3D::from_centers_and_half_sizes(centres, halves)
            .with_quaternions(rotations)
            .with_colors(colours)
            .with_labels(labels)
            .with_fill_mode(FillMode::Solid);
        self.log(paths::AGENTS, &boxes);
    }

    fn log_predictions(&mut self, step: &MonitorStep) {
        let mut histories = Vec::new();
        let mut history_labels = Vec::new();
        let mut perturbed = Vec::new();
        let mut forecasts = Vec::new();
        for p in &step.predictions {
            let history: Vec<[f32; 3]> = p.history.iter().map(draw::point).collect();
            if let Some(k) = p.perturbed_frame
                && let Some(point) = history.get(k)
            {
                perturbed.push(*point);
            }
            let mut forecast: Vec<[f32; 3]> = history.last().copied().into_iter().collect();
            forecast.extend(p.predicted.iter().map(draw::point));
            histories.push(history);
            history_labels.push(p.agent.to_string());
            forecasts.push((p.agent, forecast));
        }
        self.log(
            paths::HISTORY,
            &LineStrips3D::new(histories)
                .with_colors([draw::HISTORY])
                .with_labels(history_labels),
        );
        self.log(
            paths::PERTURBED,
            &Points3D::new(perturbed)
                .with_colors([draw::ALARM])
                .with_radii([0.6_f32]),
        );
        self.log(
            paths::FORECAST,
            &LineStrips3D::new(forecasts.iter().map(|(_, s)| s.clone()))
                .with_colors([draw::FORECAST]),
        );
        let depth = self.info.as_ref().map_or(0, |i| i.future_frames) + 1;
        self.forecasts.push_back(Forecasts {
            frame: step.frame,
            strips: forecasts,
        });
        while self.forecasts.len() > depth {
            self.forecasts.pop_front();
        }
    }

    /// The scored predictions of this monitor frame against their true futures.
    fn log_truth(&mut self, step: &MonitorStep) {
        let mut scored = Vec::new();
        let mut truths = Vec::new();
        for s in &step.scores {
            let forecast = self
                .forecasts
                .iter()
                .find(|f| f.frame == s.made_frame)
                .and_then(|f| f.strips.iter().find(|(a, _)| *a == s.agent));
            let truth: Vec<[f32; 3]> = self
                .window
                .iter()
                .filter(|snap| snap.frame >= s.made_frame)
                .filter_map(|snap| {
                    snap.positions
                        .binary_search_by_key(&s.agent, |(a, _)| *a)
                        .ok()
                        .map(|i| snap.positions[i].1)
                })
                .map(|[x, y, _]| [x, y, draw::LINE_Z_M])
                .collect();
            if let Some((_, f)) = forecast {
                scored.push(f.clone());
            }
            truths.push(truth);
        }
        self.log(
            paths::SCORED,
            &LineStrips3D::new(scored).with_colors([draw::FORECAST]),
        );
        self.log(
            paths::TRUTH,
            &LineStrips3D::new(truths)
                .with_colors([draw::TRUTH])
                .with_radii([0.12_f32]),
        );
    }

    fn log_scores(&mut self, step: &MonitorStep) {
        for s in &step.scores {
            for (metric, value) in [
                ("ade", s.errors.ade_m),
                ("fde", s.errors.fde_m),
                ("rmse", s.errors.rmse_m),
                ("lateral", s.errors.lateral_m),
            ] {
                self.scalar(&paths::error(metric, s.agent), value);
            }
        }
        let Some(info) = self.info.clone() else {
            return;
        };
        let mut thresholds_due = vec![false; info.slots.len()];
        for u in &step.updates {
            let Some(slot) = info.slots.get(u.slot) else {
                continue;
            };
            let (path, name) = match u.agent {
                Some(agent) => (
                    paths::statistic(slot.detector.name(), agent),
                    format!("{} W_t, agent {agent}", slot.detector),
                ),
                None => (
                    paths::scene_statistic(slot.detector.name()),
                    format!("{} W_t, scene", slot.detector),
                ),
            };
            self.name_series(&path, || SeriesLines::new().with_names([name]));
            self.scalar(&path, u.statistic);
            thresholds_due[u.slot] = true;
        }
        for (i, (slot, _)) in info
            .slots
            .iter()
            .zip(thresholds_due)
            .enumerate()
            .filter(|(_, (_, due))| *due)
        {
            let path = paths::threshold(slot.detector.name());
            let name = format!("{} threshold", slot.detector);
            self.name_series(&path, || {
                SeriesLines::new()
                    .with_names([name])
                    .with_colors([draw::ALARM])
            });
            self.scalar(&path, slot.threshold);
            if let Some(w) = info
                .warning_threshold
                .filter(|_| Some(i) == info.handover_slot)
            {
                let path = paths::warning_threshold(slot.detector.name());
                let name = format!("{} warning threshold", slot.detector);
                self.name_series(&path, || {
                    SeriesLines::new()
                        .with_names([name])
                        .with_colors([draw::TARGET])
                });
                self.scalar(&path, w);
            }
        }
    }
}

impl Recorder for RerunRecorder {
    fn start(&mut self, info: &RunInfo) {
        self.info = Some(info.clone());
        self.step = 0;
        self.time_s = 0.0;
        self.set_time();
        self.log_setup(info);
    }

    fn agent(&mut self, id: AgentId, size: Size) {
        self.sizes.insert(id, size);
    }

    fn frame(&mut self, frame: &Frame) {
        self.step = frame.index;
        self.time_s = frame.time_s;
        self.set_time();
        self.current.clear();
        self.current.extend(
            frame
                .agents
                .iter()
                .map(|a| (a.id, draw::at(a.x_m, a.y_m, 0.0))),
        );
        self.log_agents(frame);
        if let Some(ego) = frame.agent(EGO_ID) {
            self.scalar(paths::SPEED, ego.speed_mps);
        }
        if let Some(scenarios::OodOnset::At(onset)) = self.info.as_ref().and_then(|i| i.ood_onset) {
            self.onset_seen |= scenarios::time::reached(frame.time_s, onset);
        }
        self.scalar(paths::OOD, f64::from(u8::from(self.onset_seen)));
    }

    fn monitor(&mut self, _time_s: f64, step: &MonitorStep) {
        let depth = self.info.as_ref().map_or(0, |i| i.future_frames) + 1;
        self.window.push_back(Snapshot {
            frame: step.frame,
            positions: self.current.clone(),
        });
        while self.window.len() > depth {
            self.window.pop_front();
        }
        self.log_predictions(step);
        self.log_truth(step);
        self.log_scores(step);
    }

    fn control(&mut self, _time_s: f64, control: Control, accel_mps2: f64) {
        let mode = match control {
            Control::Automated => 0.0,
            Control::Takeover => 1.0,
            Control::Human => 2.0,
        };
        self.scalar(paths::CONTROL, mode);
        self.scalar(paths::ACCEL, accel_mps2);
    }

    fn event(&mut self, _time_s: f64, event: &Event) {
        // A derived onset is known when the run reaches it.
        self.onset_seen |= *event == Event::OodOnset;
        let (name, level, colour, text) = draw::event(event);
        let at = match event {
            Event::Deviation {
                agent: Some(agent), ..
            }
            | Event::Collision { agent } => *agent,
            _ => EGO_ID,
        };
        if let Some([x, y, _]) = self.position(at) {
            self.log(
                &paths::marker(name),
                &Points3D::new([[x, y, draw::MARKER_Z_M]])
                    .with_colors([colour])
                    .with_radii([1.2_f32])
                    .with_labels([name]),
            );
        }
        self.log(
            paths::EVENTS,
            &TextLog::new(text).with_level(level).with_color(colour),
        );
    }
}
