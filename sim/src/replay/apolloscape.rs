//! The ApolloScape trajectory text: one object per line, whitespace-separated,
//! `frame_id object_id object_type position_x position_y position_z object_length
//! object_width object_height heading`, metres and radians, frames every 0.5 s
//! (2 fps). Object types: 1 small vehicle, 2 big vehicle, 3 pedestrian, 4
//! motorcyclist or bicyclist, 5 other; the replay keeps the scenario's
//! `replay.object_types` (by default 1 and 2, the vehicles). Speeds are not
//! recorded: they come from the displacement between neighbouring frames.

use std::io::BufRead;
use std::ops::RangeInclusive;
use std::path::Path;

use crate::frame::Size;
use crate::trajectories::{TrajectoryError, parse_finite};

use super::error::ReplayError;
use super::table::{Row, Table, open};

/// Time between two ApolloScape frames.
pub(crate) const STEP_S: f64 = 0.5;

const COLUMNS: [&str; 10] = [
    "frame_id",
    "object_id",
    "object_type",
    "position_x",
    "position_y",
    "position_z",
    "object_length",
    "object_width",
    "object_height",
    "heading",
];

/// An integer, also when written as a float with no fraction (`12.0`).
fn integer(s: &str) -> Result<i64, String> {
    if let Ok(i) = s.parse::<i64>() {
        return Ok(i);
    }
    match s.parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && v.abs() < 9e15 => Ok(v as i64),
        _ => Err(format!("`{s}` is not an integer")),
    }
}

/// Reads `path`, keeping the rows of the frames in `keep` whose object type is in
/// `types`.
///
/// # Errors
///
/// The first row that does not follow the layout, with its line.
pub(crate) fn read(
    path: &Path,
    keep: RangeInclusive<i64>,
    types: &[u8],
) -> Result<Table, ReplayError> {
    let file = path.display().to_string();
    let mut table = Table {
        file: file.clone(),
        step_s: STEP_S,
        ..Table::default()
    };
    let lane = table.lane("none");
    let bad = |line: usize, column: &'static str, message: String| TrajectoryError::Format {
        file: file.clone(),
        line,
        column,
        message,
    };
    for (n, text) in open(path)?.lines().enumerate() {
        let line = n + 1;
        let text = text.map_err(|source| TrajectoryError::Io {
            file: file.clone(),
            source,
        })?;
        let fields: Vec<&str> = text.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        if fields.len() != COLUMNS.len() {
            return Err(bad(
                line,
                "row",
                format!(
                    "expected {} fields ({}), found {}",
                    COLUMNS.len(),
                    COLUMNS.join(" "),
                    fields.len()
                ),
            )
            .into());
        }
        let frame = integer(fields[0]).map_err(|m| bad(line, COLUMNS[0], m))?;
        let id = integer(fields[1]).map_err(|m| bad(line, COLUMNS[1], m))?;
        let id = u32::try_from(id)
            .map_err(|_| bad(line, COLUMNS[1], format!("{id} is not a valid id")))?;
        let kind = integer(fields[2]).map_err(|m| bad(line, COLUMNS[2], m))?;
        if !(1..=5).contains(&kind) {
            return Err(bad(
                line,
                COLUMNS[2],
                format!("{kind} is not a type (1 small vehicle, 2 big vehicle, 3 pedestrian, 4 motorcyclist or bicyclist, 5 other)"),
            )
            .into());
        }
        let mut values = [0.0; 10];
        for i in 3..10 {
            values[i] = parse_finite(fields[i]).map_err(|m| bad(line, COLUMNS[i], m))?;
        }
        for i in [6, 7] {
            if values[i] < 0.0 {
                return Err(bad(
                    line,
                    COLUMNS[i],
                    format!("must not be negative, got {}", values[i]),
                )
                .into());
            }
        }
        table.saw_frame(frame);
        if !keep.contains(&frame) || !types.contains(&(kind as u8)) {
            continue;
        }
        table.rows.push(Row {
            frame,
            line,
            id,
            x_m: values[3],
            y_m: values[4],
            heading_rad: Some(values[9]),
            speed_mps: None,
            lane,
            size: (values[6] > 0.0 && values[7] > 0.0).then_some(Size {
                length_m: values[6],
                width_m: values[7],
            }),
        });
    }
    Ok(table)
}
