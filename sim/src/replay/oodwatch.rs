//! The `trajectories.csv` that `oodwatch run` writes, read back exactly (see
//! [`crate::trajectories`]): its frame step is the spacing of its frame times, and
//! each frame keeps its own recorded time.

use std::collections::BTreeMap;
use std::path::Path;

use crate::trajectories::Trajectories;

use super::error::ReplayError;
use super::table::{Row, TIME_TOLERANCE_S, Table};

/// An oodwatch `trajectories.csv`: its frame step is the spacing of its frame
/// times, which must be even.
pub(crate) fn read(path: &Path) -> Result<Table, ReplayError> {
    let trajectories = Trajectories::read_file(path)?;
    let file = path.display().to_string();
    let mismatch = |message: String| ReplayError::Mismatch {
        file: file.clone(),
        field: "replay.file",
        message,
    };
    let (Some(first), Some(last)) = (trajectories.frames.first(), trajectories.frames.last())
    else {
        return Err(mismatch("holds no frame".to_owned()));
    };
    if last.index == first.index {
        return Err(mismatch(
            "holds a single frame, so its frame step is unknown".to_owned(),
        ));
    }
    let step_s = (last.time_s - first.time_s) / (last.index - first.index) as f64;
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(mismatch(format!(
            "its frame times do not increase ({} s at frame {}, {} s at frame {})",
            first.time_s, first.index, last.time_s, last.index
        )));
    }
    let mut table = Table {
        file: file.clone(),
        step_s,
        times_s: Some(BTreeMap::new()),
        ..Table::default()
    };
    for f in &trajectories.frames {
        let expected = first.time_s + (f.index - first.index) as f64 * step_s;
        if (f.time_s - expected).abs() > TIME_TOLERANCE_S {
            return Err(mismatch(format!(
                "frame {} is at {} s, not at {expected} s: frames must be evenly spaced ({step_s} s here)",
                f.index, f.time_s
            )));
        }
        let frame = f.index as i64;
        table.saw_frame(frame);
        if let Some(times) = table.times_s.as_mut() {
            times.insert(frame, f.time_s);
        }
        for a in &f.agents {
            let name = trajectories
                .lane_name(a.lane)
                .unwrap_or_default()
                .to_owned();
            let lane = table.lane(&name);
            table.rows.push(Row {
                frame,
                line: 0,
                id: a.id,
                x_m: a.x_m,
                y_m: a.y_m,
                heading_rad: Some(a.heading_rad),
                speed_mps: Some(a.speed_mps),
                lane,
                size: None,
            });
        }
    }
    Ok(table)
}
