//! The public NGSIM trajectory CSV: a header line naming the columns, then one row
//! per vehicle per 0.1 s frame, lengths in feet.
//!
//! Columns used (matched by name, case-insensitive, in any order; the others are
//! ignored): `Vehicle_ID`, `Frame_ID`, `Local_X` (lateral, from the left edge of the
//! section), `Local_Y` (longitudinal, in the direction of travel), `v_length`,
//! `v_Width`, `v_Vel` (ft/s), `Lane_ID`. `Local_X`/`Local_Y` locate the *front
//! centre* of the vehicle; oodwatch positions are body centres, with traffic along
//! +x and left at +y, so `x = (Local_Y − v_length/2) · 0.3048` and
//! `y = −Local_X · 0.3048`. Headings are not recorded: they come from the
//! displacement between neighbouring frames.

use std::ops::RangeInclusive;
use std::path::Path;

use crate::frame::Size;
use crate::trajectories::{CsvRecords, TrajectoryError, parse, parse_finite};

use super::error::ReplayError;
use super::table::{Row, Table, open};

/// Metres per foot.
pub(crate) const M_PER_FT: f64 = 0.3048;

/// Time between two NGSIM frames.
pub(crate) const STEP_S: f64 = 0.1;

/// The columns read, as the public files name them.
const COLUMNS: [&str; 8] = [
    "Vehicle_ID",
    "Frame_ID",
    "Local_X",
    "Local_Y",
    "v_length",
    "v_Width",
    "v_Vel",
    "Lane_ID",
];

/// Reads `path`, keeping the rows of the frames in `keep`. Fields may be quoted;
/// blank lines are skipped.
///
/// # Errors
///
/// The first header or row that does not follow the layout, with its line.
pub(crate) fn read(path: &Path, keep: RangeInclusive<i64>) -> Result<Table, ReplayError> {
    let file = path.display().to_string();
    let mut table = Table {
        file: file.clone(),
        step_s: STEP_S,
        ..Table::default()
    };
    let bad = |line: usize, column: &'static str, message: String| TrajectoryError::Format {
        file: file.clone(),
        line,
        column,
        message,
    };
    let mut records = CsvRecords::new(open(path)?, &file);
    // The header is the first line: none when the file starts with a blank line.
    let header = records.next_record()?.map(|(line, header)| {
        let names = header.iter().map(|c| c.trim().to_lowercase());
        if line == 1 {
            names.collect()
        } else {
            Vec::new()
        }
    });
    let names: Vec<String> = match header {
        Some(names) => names,
        None if records.bytes_read() == 0 => {
            return Err(bad(1, "header", "the file is empty".to_owned()).into());
        }
        None => Vec::new(),
    };
    let mut columns = [0usize; COLUMNS.len()];
    for (slot, wanted) in columns.iter_mut().zip(COLUMNS) {
        *slot = names
            .iter()
            .position(|c| *c == wanted.to_lowercase())
            .ok_or_else(|| {
                bad(
                    1,
                    "header",
                    format!(
                        "no column `{wanted}` (an NGSIM trajectory CSV starts with a header naming {})",
                        COLUMNS.join(", ")
                    ),
                )
            })?;
    }
    let width = names.len();
    while let Some((line, record)) = records.next_record()? {
        // A line of white space is blank.
        if record.len() == 1 && record[0].trim().is_empty() {
            continue;
        }
        if record.len() != width {
            return Err(bad(
                line,
                "row",
                format!(
                    "expected {width} fields as in the header, found {}",
                    record.len()
                ),
            )
            .into());
        }
        let get = |i: usize| record[columns[i]].trim();
        let id: u32 = parse(get(0)).map_err(|m| bad(line, COLUMNS[0], m))?;
        let frame: i64 = parse(get(1)).map_err(|m| bad(line, COLUMNS[1], m))?;
        let number = |i: usize| parse_finite(get(i)).map_err(|m| bad(line, COLUMNS[i], m));
        let (local_x, local_y) = (number(2)?, number(3)?);
        let (length_ft, width_ft, speed_ftps) = (number(4)?, number(5)?, number(6)?);
        for (i, v) in [(4, length_ft), (5, width_ft)] {
            if v <= 0.0 {
                return Err(bad(line, COLUMNS[i], format!("must be positive, got {v}")).into());
            }
        }
        if speed_ftps < 0.0 {
            return Err(bad(
                line,
                COLUMNS[6],
                format!("must not be negative, got {speed_ftps}"),
            )
            .into());
        }
        let lane_id: i64 = parse(get(7)).map_err(|m| bad(line, COLUMNS[7], m))?;
        table.saw_frame(frame);
        if !keep.contains(&frame) {
            continue;
        }
        let lane = table.lane(&format!("lane-{lane_id}"));
        table.rows.push(Row {
            frame,
            line,
            id,
            x_m: (local_y - length_ft / 2.0) * M_PER_FT,
            y_m: -local_x * M_PER_FT,
            heading_rad: None,
            speed_mps: Some(speed_ftps * M_PER_FT),
            lane,
            size: Some(Size {
                length_m: length_ft * M_PER_FT,
                width_m: width_ft * M_PER_FT,
            }),
        });
    }
    Ok(table)
}
