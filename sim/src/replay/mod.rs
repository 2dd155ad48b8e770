//! The replay backend: recorded trajectories (NGSIM, ApolloScape, or the
//! `trajectories.csv` that `oodwatch run` writes) played back through the
//! [`TrafficBackend`] trait, open loop.
//!
//! **What it does.** [`ReplayBackend::reset`] reads the scenario's
//! [`Replay`] file, converts it to SI units and oodwatch
//! coordinates, fills every single missing frame of an agent by linear
//! interpolation (a longer gap stays: the agent leaves and comes back, and the
//! monitor starts its history again), takes every `m`-th recorded frame so that one
//! step is the scenario's `step_s` (by default its frame step), and gives the
//! recorded vehicle `replay.ego` the ego's id [`scenarios::EGO_ID`].
//!
//! **What it does not.** It does not interpolate in time: the scenario's step must
//! be a whole multiple of the recording's (0.1 s for NGSIM, 0.5 s for ApolloScape,
//! the file's own for oodwatch), or reset fails saying so. Recorded traffic cannot
//! react: [`TrafficBackend::command_ego`] and behavioural deviations are refused
//! with [`BackendError::Unsupported`]; observation-level deviations (history
//! perturbations) are the monitor's and work as on any backend.
//!
//! **Times.** `replay.start_s` and `replay.end_s` are recording times (`Frame_ID ×
//! 0.1 s`, `frame_id × 0.5 s`, or the `time_s` column); frames handed out count
//! from 0 at `start_s`. An oodwatch file keeps its own times (`time_s − start_s`),
//! so a run written by `oodwatch run` replays with bit-identical frames.

mod apolloscape;
pub(crate) mod error;
mod ngsim;
mod oodwatch;
mod table;

pub use error::ReplayError;

use std::collections::BTreeMap;

use scenarios::{Deviation, DeviationKind, EGO_ID, Monitor, Replay, ReplayFormat, Scenario};

use crate::backend::{BackendError, EgoCommand, TrafficBackend};
use crate::frame::{AgentId, Frame, LaneId, Size};
use table::{TIME_TOLERANCE_S, Table, Tracks};

/// A recording as read for one [`Replay`]: its frames by number and how to time
/// them.
struct Loaded {
    replay: Replay,
    table: Table,
    tracks: Tracks,
}

/// Plays a recording back; see the [module docs](self).
#[derive(Default)]
pub struct ReplayBackend {
    /// The last recording read, kept for resets to the same replay.
    loaded: Option<Loaded>,
    frames: Vec<Frame>,
    step: usize,
    sizes: BTreeMap<AgentId, Size>,
    empty: Frame,
}

impl ReplayBackend {
    /// A backend that has not been reset.
    pub fn new() -> Self {
        Self::default()
    }
}

/// The recording of `replay`: the one in `slot` if it was read for the same
/// replay, else read now (and kept in `slot`).
fn load<'a>(slot: &'a mut Option<Loaded>, replay: &Replay) -> Result<&'a Loaded, ReplayError> {
    if slot.as_ref().is_some_and(|l| l.replay != *replay) {
        *slot = None;
    }
    let loaded = match slot.take() {
        Some(l) => l,
        None => {
            let table = read(replay)?;
            let tracks = table::tracks(&table)?;
            Loaded {
                replay: replay.clone(),
                table,
                tracks,
            }
        }
    };
    Ok(slot.insert(loaded))
}

/// Reads the rows of `replay`'s file that its span needs (one frame more on each
/// side, for filling gaps and deriving speeds at the edges).
fn read(replay: &Replay) -> Result<Table, ReplayError> {
    let keep = |step_s: f64| {
        let first = (replay.start_s / step_s - TIME_TOLERANCE_S).floor() as i64 - 1;
        let last = (replay.end_s / step_s + TIME_TOLERANCE_S).ceil() as i64 + 1;
        first..=last
    };
    let step_s = match replay.format {
        ReplayFormat::Ngsim => ngsim::STEP_S,
        ReplayFormat::Apolloscape => apolloscape::STEP_S,
        // Read whole: its own times.
        ReplayFormat::Oodwatch => 1.0,
    };
    read_rows(
        &replay.file,
        replay.format,
        &replay.object_types,
        keep(step_s),
    )
}

/// The recording times of the first and last frame of `file` in `format` (for
/// ApolloScape, of the rows of `object_types`), read without keeping its rows.
///
/// # Errors
/// The file cannot be read or parsed, or holds no frame.
pub fn span(
    file: &std::path::Path,
    format: ReplayFormat,
    object_types: &[u8],
) -> Result<(f64, f64), ReplayError> {
    #[allow(clippy::reversed_empty_ranges)]
    let none = 1..=0;
    let table = read_rows(file, format, object_types, none)?;
    first_and_last(&table)
}

/// The rows of `file` in the frames `keep`.
fn read_rows(
    file: &std::path::Path,
    format: ReplayFormat,
    object_types: &[u8],
    keep: std::ops::RangeInclusive<i64>,
) -> Result<Table, ReplayError> {
    match format {
        ReplayFormat::Ngsim => ngsim::read(file, keep),
        ReplayFormat::Apolloscape => apolloscape::read(file, keep, object_types),
        ReplayFormat::Oodwatch => oodwatch::read(file),
    }
}

/// The recording time of frame `n` of `table`.
fn time_of(table: &Table, n: i64) -> f64 {
    match &table.times_s {
        Some(times) => times.get(&n).copied().unwrap_or(n as f64 * table.step_s),
        None => n as f64 * table.step_s,
    }
}

/// The recording times of the first and last frame of `table`.
fn first_and_last(table: &Table) -> Result<(f64, f64), ReplayError> {
    match table.frames {
        Some((lo, hi)) => Ok((time_of(table, lo), time_of(table, hi))),
        None => Err(ReplayError::Mismatch {
            file: table.file.clone(),
            field: "replay.file",
            message: "holds no frame".to_owned(),
        }),
    }
}

/// Reads what a recording set needs of each of its files: the span and the
/// vehicle the ego rule picks (see [`scenarios::RecordingReader`]). Scenarios
/// loaded with it may name recording sets.
pub struct FactsReader;

impl scenarios::RecordingReader for FactsReader {
    fn facts(
        &self,
        file: &std::path::Path,
        format: ReplayFormat,
        object_types: &[u8],
    ) -> Result<scenarios::RecordingFacts, String> {
        let table = read_rows(file, format, object_types, i64::MIN..=i64::MAX)
            .map_err(|e| e.to_string())?;
        let (start_s, end_s) = first_and_last(&table).map_err(|e| e.to_string())?;
        // Frames, first and last frame of each vehicle.
        let mut seen: BTreeMap<AgentId, (usize, i64, i64)> = BTreeMap::new();
        for row in &table.rows {
            let e = seen.entry(row.id).or_insert((0, row.frame, row.frame));
            *e = (e.0 + 1, e.1.min(row.frame), e.2.max(row.frame));
        }
        // The most frames wins; among equals the lowest id (the first in the map).
        let longest = seen
            .iter()
            .fold(
                None::<(AgentId, (usize, i64, i64))>,
                |best, (&id, &v)| match best {
                    Some((_, b)) if b.0 >= v.0 => best,
                    _ => Some((id, v)),
                },
            )
            .map(|(id, (_, first, last))| scenarios::Tracked {
                id,
                first_s: time_of(&table, first),
                last_s: time_of(&table, last),
            });
        Ok(scenarios::RecordingFacts {
            start_s,
            end_s,
            longest,
        })
    }
}

/// The frame number of recording time `time_s`, if a frame is there.
fn frame_at(table: &Table, time_s: f64) -> Option<i64> {
    match &table.times_s {
        Some(times) => times
            .iter()
            .find(|(_, t)| (**t - time_s).abs() <= TIME_TOLERANCE_S)
            .map(|(n, _)| *n),
        None => {
            let n = (time_s / table.step_s).round();
            ((n * table.step_s - time_s).abs() <= TIME_TOLERANCE_S).then_some(n as i64)
        }
    }
}

/// The agents a scenario names: its monitored targets and deviating agents.
fn named_agents(scenario: &Scenario) -> Vec<(&'static str, AgentId)> {
    let mut named = match scenario.monitor() {
        Monitor::Target { agent } => vec![("monitor.target", *agent)],
        Monitor::Agents { agents } => agents.iter().map(|a| ("monitor.agents", *a)).collect(),
        Monitor::Neighbours { .. } | Monitor::All => Vec::new(),
    };
    named.extend(
        scenario
            .deviations()
            .iter()
            .filter_map(|d| d.agent.map(|a| ("deviations", a))),
    );
    named
}

impl TrafficBackend for ReplayBackend {
    fn kind(&self) -> crate::BackendKind {
        crate::BackendKind::Replay
    }

    fn reset(&mut self, scenario: &Scenario) -> Result<(), BackendError> {
        let replay = scenario
            .replay()
            .ok_or_else(|| BackendError::Unsupported {
                backend: "replay",
                reason: format!(
                    "scenario `{}` is simulated (it has no [replay] table): run it on native, sumo or highway-env",
                    scenario.name()
                ),
            })?;
        self.frames.clear();
        self.step = 0;
        let loaded = load(&mut self.loaded, replay)?;
        let (table, tracks) = (&loaded.table, &loaded.tracks);
        let mismatch = |field: &'static str, message: String| ReplayError::Mismatch {
            file: table.file.clone(),
            field,
            message,
        };
        let recorded = |n: i64| time_of(table, n);
        let Some((first, last)) = table.frames else {
            return Err(mismatch("replay.file", "holds no rows".to_owned()).into());
        };
        // Whole recorded frames per step.
        let ratio = scenario.step_s() / table.step_s;
        let per_step = ratio.round();
        if per_step < 1.0 || (ratio - per_step).abs() > 1e-6 * ratio {
            return Err(mismatch(
                "scenario.step_s",
                format!(
                    "{} s is not a whole multiple of the recording's frame step {} s; \
                     the replay does not interpolate in time (choose the frame step or \
                     a multiple of it)",
                    scenario.step_s(),
                    table.step_s
                ),
            )
            .into());
        }
        let per_step = per_step as i64;
        let start = frame_at(table, replay.start_s).ok_or_else(|| {
            mismatch(
                "replay.start_s",
                format!(
                    "{} s is not the time of a frame of the recording (frames every {} s)",
                    replay.start_s, table.step_s
                ),
            )
        })?;
        let end = start + scenario.steps() as i64 * per_step;
        if start < first || end > last {
            return Err(mismatch(
                if start < first {
                    "replay.start_s"
                } else {
                    "replay.end_s"
                },
                format!(
                    "the recording runs from {} s to {} s; the replay needs {} s to {} s",
                    recorded(first),
                    recorded(last),
                    recorded(start),
                    recorded(end)
                ),
            )
            .into());
        }
        let start_time = recorded(start);
        for k in 0..=scenario.steps() {
            let n = start + k as i64 * per_step;
            let time_s = match &table.times_s {
                Some(_) => recorded(n) - start_time,
                None => k as f64 * scenario.step_s(),
            };
            let mut agents = tracks.frames.get(&n).cloned().unwrap_or_default();
            if let Some(zero) = agents.iter().find(|a| a.id == EGO_ID)
                && replay.ego != Some(EGO_ID)
            {
                return Err(mismatch(
                    "replay.ego",
                    format!(
                        "the recording has a vehicle {} (at {} s), the id oodwatch gives the ego; \
                         set `replay.ego = 0` if it is the ego",
                        zero.id,
                        recorded(n)
                    ),
                )
                .into());
            }
            if let Some(ego) = replay.ego {
                for a in agents.iter_mut().filter(|a| a.id == ego) {
                    a.id = EGO_ID;
                }
                agents.sort_by_key(|a| a.id);
            }
            self.frames.push(Frame {
                index: k,
                time_s,
                agents,
            });
        }
        let in_span = |id: AgentId| self.frames.iter().any(|f| f.agent(id).is_some());
        if let Some(ego) = replay.ego
            && self.frames[0].agent(EGO_ID).is_none()
        {
            let first = self.frames.iter().find(|f| f.agent(EGO_ID).is_some());
            let when = match first {
                Some(f) => format!("it first appears at {} s", replay.start_s + f.time_s),
                None => "nor later in the span".to_owned(),
            };
            return Err(mismatch(
                "replay.ego",
                format!(
                    "vehicle {ego} is not in the recording at replay.start_s = {} s ({when})",
                    replay.start_s
                ),
            )
            .into());
        }
        if let Some((field, id)) = named_agents(scenario)
            .into_iter()
            .find(|(_, id)| !in_span(*id))
        {
            return Err(mismatch(
                field,
                format!(
                    "vehicle {id} is not in the recording between {} s and {} s",
                    replay.start_s, replay.end_s
                ),
            )
            .into());
        }
        self.sizes = tracks
            .sizes
            .iter()
            .map(|(&id, &size)| match replay.ego {
                Some(ego) if ego == id => (EGO_ID, size),
                _ => (id, size),
            })
            .collect();
        Ok(())
    }

    fn step(&mut self) -> Result<(), BackendError> {
        if self.frames.is_empty() {
            return Err(BackendError::NotReset);
        }
        if self.step + 1 >= self.frames.len() {
            return Err(BackendError::Unsupported {
                backend: "replay",
                reason: format!("the replay ends at {} s", self.frames[self.step].time_s),
            });
        }
        self.step += 1;
        Ok(())
    }

    fn command_ego(&mut self, command: EgoCommand) -> Result<(), BackendError> {
        match command {
            EgoCommand::Auto => Ok(()),
            other => Err(BackendError::Unsupported {
                backend: "replay",
                reason: format!(
                    "recorded traffic runs open loop: the ego cannot be commanded ({other:?})"
                ),
            }),
        }
    }

    fn inject(&mut self, deviation: &Deviation) -> Result<(), BackendError> {
        match deviation.kind {
            DeviationKind::HistoryPerturbation { .. } => {
                Err(BackendError::NotBehavioural(deviation.kind.name()))
            }
            _ => Err(BackendError::Unsupported {
                backend: "replay",
                reason: format!(
                    "`{}` cannot be injected into recorded traffic",
                    deviation.kind.name(),
                ),
            }),
        }
    }

    fn frame(&self) -> &Frame {
        self.frames.get(self.step).unwrap_or(&self.empty)
    }

    fn lane_name(&self, lane: LaneId) -> Option<&str> {
        let loaded = self.loaded.as_ref()?;
        loaded.table.lanes.get(lane.0 as usize).map(String::as_str)
    }

    fn agent_size(&self, id: AgentId) -> Option<Size> {
        self.sizes.get(&id).copied()
    }
}
