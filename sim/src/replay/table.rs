//! The rows every reader produces, and what is made of them: per-agent tracks with
//! single missing frames filled in, heading and speed derived where the layout has
//! none, and frames by number. Also what every reader shares: opening a file and
//! the tolerance of recording times.

use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::Path;

use crate::frame::{AgentId, AgentState, LaneId, Size};
use crate::geometry::wrap_angle;
use crate::trajectories::TrajectoryError;

use super::error::ReplayError;

/// Recording times closer than this are the same instant.
pub(crate) const TIME_TOLERANCE_S: f64 = 1e-6;

/// Opens a data file for reading.
pub(crate) fn open(path: &Path) -> Result<BufReader<std::fs::File>, ReplayError> {
    std::fs::File::open(path)
        .map(BufReader::new)
        .map_err(|source| {
            TrajectoryError::Io {
                file: path.display().to_string(),
                source,
            }
            .into()
        })
}

/// Below this displacement between two frames a heading is not derived from the
/// positions (measurement noise of a standing vehicle would make it up).
const MIN_MOVE_M: f64 = 0.05;

/// One agent in one recorded frame, in SI units and oodwatch coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Row {
    /// Frame number in the file.
    pub(crate) frame: i64,
    /// 1-based line of the file (0 for a filled-in frame).
    pub(crate) line: usize,
    /// Recorded id.
    pub(crate) id: AgentId,
    /// Centre of the vehicle, east.
    pub(crate) x_m: f64,
    /// Centre of the vehicle, north.
    pub(crate) y_m: f64,
    /// Heading, when the layout records it.
    pub(crate) heading_rad: Option<f64>,
    /// Speed, when the layout records it.
    pub(crate) speed_mps: Option<f64>,
    /// Lane.
    pub(crate) lane: LaneId,
    /// Body size, when the layout records it.
    pub(crate) size: Option<Size>,
}

/// Everything a reader found in a file.
#[derive(Clone, Debug, Default)]
pub(crate) struct Table {
    /// The file, as named in messages.
    pub(crate) file: String,
    /// Rows kept (the frames asked for), in file order.
    pub(crate) rows: Vec<Row>,
    /// Lane names; a row's [`LaneId`] indexes this table.
    pub(crate) lanes: Vec<String>,
    /// Time between two consecutive frame numbers.
    pub(crate) step_s: f64,
    /// Recorded time of each frame number, when the layout records times.
    pub(crate) times_s: Option<BTreeMap<i64, f64>>,
    /// Smallest and largest frame number in the whole file (kept or not).
    pub(crate) frames: Option<(i64, i64)>,
}

impl Table {
    /// Notes that the file has frame `n`.
    pub(crate) fn saw_frame(&mut self, n: i64) {
        self.frames = Some(match self.frames {
            None => (n, n),
            Some((lo, hi)) => (lo.min(n), hi.max(n)),
        });
    }

    /// The lane id of `name`, added to the table if new.
    pub(crate) fn lane(&mut self, name: &str) -> LaneId {
        match self.lanes.iter().position(|l| l == name) {
            Some(i) => LaneId(i as u32),
            None => {
                self.lanes.push(name.to_owned());
                LaneId(self.lanes.len() as u32 - 1)
            }
        }
    }
}

/// The recording as frames: agents sorted by id in each frame number that has any.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tracks {
    /// Agents by frame number.
    pub(crate) frames: BTreeMap<i64, Vec<AgentState>>,
    /// Body size of each agent whose layout records one (its first row's).
    pub(crate) sizes: BTreeMap<AgentId, Size>,
}

/// Groups `table`'s rows by agent, fills every single missing frame of a track by
/// linear interpolation (a longer gap is left as it is: the agent leaves and comes
/// back), derives missing headings and speeds from the positions, and lays the
/// agents out by frame.
///
/// # Errors
///
/// [`ReplayError::Duplicate`] when an agent appears twice in one frame.
pub(crate) fn tracks(table: &Table) -> Result<Tracks, ReplayError> {
    let mut by_agent: BTreeMap<AgentId, Vec<Row>> = BTreeMap::new();
    for row in &table.rows {
        by_agent.entry(row.id).or_default().push(*row);
    }
    let mut out = Tracks::default();
    for (id, mut rows) in by_agent {
        rows.sort_by_key(|r| (r.frame, r.line));
        if let Some(w) = rows.windows(2).find(|w| w[0].frame == w[1].frame) {
            return Err(ReplayError::Duplicate {
                file: table.file.clone(),
                line: w[1].line,
                first_line: w[0].line,
                agent: id,
                frame: w[1].frame,
            });
        }
        if let Some(size) = rows.iter().find_map(|r| r.size) {
            out.sizes.insert(id, size);
        }
        let rows = fill_single_gaps(&rows);
        for state in kinematics(&rows, table.step_s) {
            out.frames.entry(state.0).or_default().push(state.1);
        }
    }
    for agents in out.frames.values_mut() {
        agents.sort_by_key(|a| a.id);
    }
    Ok(out)
}

/// `rows` (one agent, sorted by frame) with a row added in the middle of every gap
/// of exactly one frame.
fn fill_single_gaps(rows: &[Row]) -> Vec<Row> {
    let mut out = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        if let Some(next) = rows.get(i + 1)
            && next.frame == r.frame + 2
        {
            out.push(*r);
            out.push(Row {
                frame: r.frame + 1,
                line: 0,
                x_m: (r.x_m + next.x_m) / 2.0,
                y_m: (r.y_m + next.y_m) / 2.0,
                heading_rad: r
                    .heading_rad
                    .zip(next.heading_rad)
                    .map(|(a, b)| wrap_angle(a + wrap_angle(b - a) / 2.0)),
                speed_mps: r.speed_mps.zip(next.speed_mps).map(|(a, b)| (a + b) / 2.0),
                ..*r
            });
        } else {
            out.push(*r);
        }
    }
    out
}

/// Each row of one agent's track as a state: headings and speeds the layout lacks
/// come from the displacement between the neighbouring frames of the track
/// (central where both exist, one-sided at its ends); a standing vehicle keeps its
/// last heading (0, along +x, before it first moves).
fn kinematics(rows: &[Row], step_s: f64) -> Vec<(i64, AgentState)> {
    let mut out = Vec::with_capacity(rows.len());
    let mut last_heading = None;
    for (i, r) in rows.iter().enumerate() {
        let before = i
            .checked_sub(1)
            .map(|j| &rows[j])
            .filter(|p| p.frame + 1 == r.frame);
        let after = rows.get(i + 1).filter(|n| n.frame == r.frame + 1);
        let (from, to) = (before.unwrap_or(r), after.unwrap_or(r));
        let frames = (to.frame - from.frame) as f64;
        let (dx, dy) = (to.x_m - from.x_m, to.y_m - from.y_m);
        let moved = dx.hypot(dy);
        let heading_rad = r.heading_rad.map(wrap_angle).unwrap_or_else(|| {
            if frames > 0.0 && moved >= MIN_MOVE_M {
                dy.atan2(dx)
            } else {
                last_heading.unwrap_or(0.0)
            }
        });
        last_heading = Some(heading_rad);
        let speed_mps = r.speed_mps.unwrap_or(if frames > 0.0 {
            moved / (frames * step_s)
        } else {
            0.0
        });
        out.push((
            r.frame,
            AgentState {
                id: r.id,
                x_m: r.x_m,
                y_m: r.y_m,
                heading_rad,
                speed_mps: speed_mps.max(0.0),
                lane: r.lane,
            },
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(frame: i64, x_m: f64) -> Row {
        Row {
            frame,
            line: frame as usize + 2,
            id: 4,
            x_m,
            y_m: 0.0,
            heading_rad: None,
            speed_mps: None,
            lane: LaneId(0),
            size: None,
        }
    }

    #[test]
    fn one_missing_frame_is_filled_and_two_are_not() {
        let rows = [row(0, 0.0), row(2, 2.0), row(5, 5.0)];
        let filled = fill_single_gaps(&rows);
        let frames: Vec<i64> = filled.iter().map(|r| r.frame).collect();
        assert_eq!(frames, [0, 1, 2, 5]);
        assert_eq!(filled[1].x_m, 1.0);
    }

    #[test]
    fn speed_and_heading_come_from_the_neighbouring_frames() {
        let rows = [row(0, 0.0), row(1, 1.0), row(2, 3.0)];
        let states = kinematics(&rows, 0.5);
        // Central difference at frame 1: 3 m over 2 frames of 0.5 s.
        assert_eq!(states[1].1.speed_mps, 3.0);
        // One-sided at the ends.
        assert_eq!(states[0].1.speed_mps, 2.0);
        assert_eq!(states[2].1.speed_mps, 4.0);
        assert!(states.iter().all(|(_, s)| s.heading_rad == 0.0));
    }
}
