//! Training samples and error pools from simulated traffic.
//!
//! Samples: every agent's positions at the prediction frame rate, cut into
//! overlapping windows of `L_I + L_O` consecutive frames (the history and its
//! future), for training predictors.

use std::collections::BTreeMap;

use predict::{Point, Sample};
use scenarios::{EGO_ID, Scenario};

use sim::backend::{BackendError, TrafficBackend};
use sim::frame::{AgentId, Frame};
use sim::run::{RunError, run};

/// One agent's positions on consecutive monitor frames, with the frame times.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrackPiece {
    /// The agent.
    pub agent: AgentId,
    /// Time of each position.
    pub times_s: Vec<f64>,
    /// Positions.
    pub positions: Vec<Point>,
}

/// Every agent's track pieces in `frames` (taken at the prediction frame rate),
/// the ego excepted. An agent that leaves and comes back starts a new piece.
pub fn tracks(frames: &[Frame]) -> Vec<TrackPiece> {
    let mut open: BTreeMap<AgentId, (u64, TrackPiece)> = BTreeMap::new();
    let mut done = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let k = k as u64;
        for a in f.agents.iter().filter(|a| a.id != EGO_ID) {
            let entry = open.entry(a.id).or_insert_with(|| {
                (
                    k,
                    TrackPiece {
                        agent: a.id,
                        ..Default::default()
                    },
                )
            });
            if entry.0 + 1 < k {
                done.push(std::mem::replace(
                    &mut entry.1,
                    TrackPiece {
                        agent: a.id,
                        ..Default::default()
                    },
                ));
            }
            entry.0 = k;
            entry.1.times_s.push(f.time_s);
            entry.1.positions.push(Point::new(a.x_m, a.y_m));
        }
    }
    done.extend(open.into_values().map(|(_, p)| p));
    done.retain(|p| !p.positions.is_empty());
    done
}

/// A window of a track: its samples and the time of its last observed frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// The sample.
    pub sample: Sample,
    /// Time of the last history frame (when the prediction would be made).
    pub made_s: f64,
}

/// All windows of `L_I + L_O` frames of `pieces`, every `stride` frames.
pub fn windows(
    pieces: &[TrackPiece],
    history_len: usize,
    horizon: usize,
    stride: usize,
) -> Vec<Window> {
    let n = history_len + horizon;
    let stride = stride.max(1);
    let mut out = Vec::new();
    for p in pieces {
        if p.positions.len() < n {
            continue;
        }
        for start in (0..=p.positions.len() - n).step_by(stride) {
            out.push(Window {
                sample: Sample {
                    history: p.positions[start..start + history_len].to_vec(),
                    future: p.positions[start + history_len..start + n].to_vec(),
                },
                made_s: p.times_s[start + history_len - 1],
            });
        }
    }
    out
}

/// Runs `scenario` on `backend` (open loop: the backend drives the ego) and returns
/// the frames at the prediction frame rate.
///
/// # Errors
/// The backend's.
pub fn record_frames<B: TrafficBackend + ?Sized>(
    backend: &mut B,
    scenario: &Scenario,
) -> Result<Vec<Frame>, BackendError> {
    let mut frames = Vec::new();
    let result = run(backend, scenario, |_, f: &Frame, _: &B| {
        frames.push(f.clone());
        Ok::<(), std::convert::Infallible>(())
    });
    match result {
        Ok(_) => Ok(frames),
        Err(RunError::Backend(e)) => Err(e),
        Err(RunError::Consumer { source, .. }) => match source {},
    }
}
