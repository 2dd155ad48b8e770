//! The trajectory CSV: one row per agent per frame,
//! `frame,time_s,agent_id,x_m,y_m,heading_rad,speed_mps,lane`.
//!
//! Numbers are written in Rust's shortest round-trip form, so reading a file back
//! gives bit-identical values; recorded traffic can be replayed exactly. Files are
//! read and written with the [`csv`] crate: a lane name holding a comma, a quote or
//! a line break is written quoted and read back as it was.
//!
//! Also what the other CSV readers share: [`CsvRecords`], CSV records with the line
//! each starts on.

use std::collections::{HashMap, VecDeque};
use std::fmt::Write as _;
use std::io::{self, BufRead, Read, Write};
use std::path::Path;

use serde::Deserialize;

use crate::frame::{AgentState, Frame, LaneId};

/// The header line.
pub const HEADER: &str = "frame,time_s,agent_id,x_m,y_m,heading_rad,speed_mps,lane";

/// The columns of [`HEADER`], in order.
const COLUMNS: [&str; 8] = [
    "frame",
    "time_s",
    "agent_id",
    "x_m",
    "y_m",
    "heading_rad",
    "speed_mps",
    "lane",
];

/// An error writing or reading trajectories.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// Reading or writing failed.
    #[error("{file}: {source}")]
    Io {
        /// The file or stream.
        file: String,
        /// The cause.
        source: io::Error,
    },
    /// A row does not follow the format.
    #[error("{file}:{line}: {column}: {message}")]
    Format {
        /// The file or stream.
        file: String,
        /// 1-based line.
        line: usize,
        /// The column (or `header` / `row`).
        column: &'static str,
        /// What was wrong.
        message: String,
    },
    /// A frame refers to a lane id the backend cannot name.
    #[error("lane id {0} has no name")]
    UnnamedLane(u32),
}

/// Writes frames as CSV rows.
pub struct TrajectoryWriter<W: Write> {
    out: csv::Writer<W>,
    /// The text of the field being written, kept to spare an allocation per field.
    field: String,
}

impl<W: Write> TrajectoryWriter<W> {
    /// A writer that has written the header.
    ///
    /// # Errors
    ///
    /// When the header cannot be written.
    pub fn new(out: W) -> io::Result<Self> {
        let mut out = csv::Writer::from_writer(out);
        out.write_record(COLUMNS)?;
        Ok(TrajectoryWriter {
            out,
            field: String::new(),
        })
    }

    /// Writes every agent of `frame` as frame number `frame_no`. A lane name holding
    /// a comma, a quote or a line break is quoted.
    ///
    /// # Errors
    ///
    /// I/O errors (as [`TrajectoryError::Io`] on `file` "output") and unnamed lanes.
    pub fn write_frame<'a>(
        &mut self,
        frame_no: u64,
        frame: &Frame,
        lane_name: impl Fn(LaneId) -> Option<&'a str>,
    ) -> Result<(), TrajectoryError> {
        for a in &frame.agents {
            let lane = lane_name(a.lane).ok_or(TrajectoryError::UnnamedLane(a.lane.0))?;
            self.write_row(frame_no, frame.time_s, a, lane)
                .map_err(|e| TrajectoryError::Io {
                    file: "output".to_owned(),
                    source: e.into(),
                })?;
        }
        Ok(())
    }

    /// One row, numbers in their `Display` form.
    fn write_row(
        &mut self,
        frame_no: u64,
        time_s: f64,
        a: &AgentState,
        lane: &str,
    ) -> Result<(), csv::Error> {
        self.number(frame_no)?;
        self.number(time_s)?;
        self.number(a.id)?;
        for v in [a.x_m, a.y_m, a.heading_rad, a.speed_mps] {
            self.number(v)?;
        }
        self.out.write_field(lane)?;
        self.out.write_record(None::<&[u8]>)
    }

    /// One field holding `v` as `{}` formats it.
    fn number(&mut self, v: impl std::fmt::Display) -> Result<(), csv::Error> {
        self.field.clear();
        // Formatting into a `String` cannot fail.
        let _ = write!(self.field, "{v}");
        self.out.write_field(&self.field)
    }

    /// Flushes and returns the underlying writer.
    ///
    /// # Errors
    ///
    /// When flushing fails.
    pub fn finish(self) -> io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

/// One row of the file as read, its fields by column; each is parsed on its own so
/// that the first bad one is named with its column.
#[derive(Deserialize)]
struct Row<'a> {
    frame: &'a str,
    time_s: &'a str,
    agent_id: &'a str,
    x_m: &'a str,
    y_m: &'a str,
    heading_rad: &'a str,
    speed_mps: &'a str,
    lane: &'a str,
}

/// Trajectories read back from CSV.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectories {
    /// Lane names; a [`LaneId`] in the frames indexes this table.
    pub lanes: Vec<String>,
    /// Frames in file order; `Frame::index` is the file's frame number.
    pub frames: Vec<Frame>,
}

impl Trajectories {
    /// The name of a lane id.
    pub fn lane_name(&self, lane: LaneId) -> Option<&str> {
        self.lanes.get(lane.0 as usize).map(String::as_str)
    }

    /// Reads a CSV file.
    ///
    /// # Errors
    ///
    /// As [`Trajectories::read`], with the path in messages.
    pub fn read_file(path: &Path) -> Result<Trajectories, TrajectoryError> {
        let file = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|source| TrajectoryError::Io {
            file: file.clone(),
            source,
        })?;
        Trajectories::read(io::BufReader::new(f), &file)
    }

    /// Reads CSV text; `file` names it in messages. Frames must come in
    /// non-decreasing frame number, agents in increasing id within a frame. Fields
    /// may be quoted; blank lines are skipped.
    ///
    /// # Errors
    ///
    /// [`TrajectoryError::Format`] naming the line and column of the first bad value.
    pub fn read(input: impl BufRead, file: &str) -> Result<Trajectories, TrajectoryError> {
        let mut out = Trajectories::default();
        let mut lane_ids: HashMap<String, LaneId> = HashMap::new();
        let bad = |line: usize, column: &'static str, message: String| TrajectoryError::Format {
            file: file.to_owned(),
            line,
            column,
            message,
        };
        let mut records = CsvRecords::new(input, file);
        let header_ok = match records.next_record()? {
            Some((line, header)) => line == 1 && is_header(header),
            // An empty input holds no frame; one of blank lines lacks the header.
            None => records.bytes_read() == 0,
        };
        if !header_ok {
            return Err(bad(1, "header", format!("expected `{HEADER}`")));
        }
        while let Some((line, record)) = records.next_record()? {
            if record.len() != COLUMNS.len() {
                return Err(bad(
                    line,
                    "row",
                    format!("expected {} fields, found {}", COLUMNS.len(), record.len()),
                ));
            }
            // Eight text fields: fails only on a record of another length.
            let row: Row<'_> = record
                .deserialize(None)
                .map_err(|e| bad(line, "row", e.to_string()))?;
            let frame_no: u64 = parse(row.frame).map_err(|m| bad(line, "frame", m))?;
            let time_s = parse_finite(row.time_s).map_err(|m| bad(line, "time_s", m))?;
            let id: u32 = parse(row.agent_id).map_err(|m| bad(line, "agent_id", m))?;
            let x_m = parse_finite(row.x_m).map_err(|m| bad(line, "x_m", m))?;
            let y_m = parse_finite(row.y_m).map_err(|m| bad(line, "y_m", m))?;
            let heading_rad =
                parse_finite(row.heading_rad).map_err(|m| bad(line, "heading_rad", m))?;
            let speed_mps = parse_finite(row.speed_mps).map_err(|m| bad(line, "speed_mps", m))?;
            let lane = match lane_ids.get(row.lane) {
                Some(&id) => id,
                None => {
                    let id = LaneId(lane_ids.len() as u32);
                    lane_ids.insert(row.lane.to_owned(), id);
                    out.lanes.push(row.lane.to_owned());
                    id
                }
            };
            let frame = match out.frames.last_mut() {
                Some(f) if f.index == frame_no => f,
                last => {
                    if last.is_some_and(|f| f.index > frame_no) {
                        return Err(bad(
                            line,
                            "frame",
                            format!("frame {frame_no} comes after a later frame"),
                        ));
                    }
                    out.frames.push(Frame {
                        index: frame_no,
                        time_s,
                        agents: Vec::new(),
                    });
                    let new_index = out.frames.len() - 1;
                    &mut out.frames[new_index]
                }
            };
            if frame.time_s.to_bits() != time_s.to_bits() {
                return Err(bad(
                    line,
                    "time_s",
                    format!("differs from the frame's time {}", frame.time_s),
                ));
            }
            if frame.agents.last().is_some_and(|a| a.id >= id) {
                return Err(bad(
                    line,
                    "agent_id",
                    format!("agent {id} is not in increasing order in its frame"),
                ));
            }
            frame.agents.push(AgentState {
                id,
                x_m,
                y_m,
                heading_rad,
                speed_mps,
                lane,
            });
        }
        Ok(out)
    }
}

/// Whether `record` is [`HEADER`] (trailing white space allowed).
fn is_header(record: &csv::StringRecord) -> bool {
    let last = record.len().saturating_sub(1);
    record.len() == COLUMNS.len()
        && record
            .iter()
            .zip(COLUMNS)
            .enumerate()
            .all(|(i, (field, name))| {
                if i == last {
                    field.trim_end() == name
                } else {
                    field == name
                }
            })
}

/// CSV records read with the [`csv`] crate (fields may be quoted, blank lines are
/// skipped, rows may differ in length), each with the 1-based line it starts on.
///
/// The `csv` crate's own record positions count the blank lines before a record,
/// and the `\n` of a `\r\n`, as lines of the previous one; the lines here count
/// every `\n` before the record's first byte, as a text editor does.
pub struct CsvRecords<R: Read> {
    reader: csv::Reader<Marked<R>>,
    record: csv::StringRecord,
    file: String,
    comments: bool,
}

impl<R: Read> CsvRecords<R> {
    /// Records of `input`; `file` names it in messages.
    pub fn new(input: R, file: &str) -> Self {
        Self::build(input, file, false)
    }

    /// Records of `input`, skipping the lines that start with `#`; `file` names it
    /// in messages.
    pub fn with_comments(input: R, file: &str) -> Self {
        Self::build(input, file, true)
    }

    fn build(input: R, file: &str, comments: bool) -> Self {
        let reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(comments.then_some(b'#'))
            .from_reader(Marked {
                inner: input,
                read: 0,
                marks: VecDeque::new(),
                bom: 0,
                comments,
            });
        CsvRecords {
            reader,
            record: csv::StringRecord::new(),
            file: file.to_owned(),
            comments,
        }
    }

    /// The next record and the line it starts on; `None` at the end of the input.
    ///
    /// # Errors
    ///
    /// [`TrajectoryError::Io`] when reading fails, [`TrajectoryError::Format`]
    /// (column `row`) naming the line of a record that is not UTF-8.
    pub fn next_record(&mut self) -> Result<Option<(usize, &csv::StringRecord)>, TrajectoryError> {
        let before = self.reader.position().clone();
        let read = self.reader.read_record(&mut self.record);
        let line = self.start_line(&before);
        let after = self.reader.position().byte();
        let marks = &mut self.reader.get_mut().marks;
        while marks.front().is_some_and(|&(at, _)| at < after) {
            marks.pop_front();
        }
        match read {
            Ok(true) => Ok(Some((line, &self.record))),
            Ok(false) => Ok(None),
            Err(e) => Err(match e.kind() {
                csv::ErrorKind::Utf8 { err, .. } => TrajectoryError::Format {
                    file: self.file.clone(),
                    line,
                    column: "row",
                    message: format!("field {} is not valid UTF-8", err.field() + 1),
                },
                _ => TrajectoryError::Io {
                    file: self.file.clone(),
                    source: match e.into_kind() {
                        csv::ErrorKind::Io(source) => source,
                        // Not met with headers off and rows of any length.
                        other => io::Error::other(format!("{other:?}")),
                    },
                },
            }),
        }
    }

    /// How many bytes of the input have been read (records, blank lines and
    /// comments): tells an empty input from one of blank lines.
    pub fn bytes_read(&self) -> u64 {
        self.reader.position().byte()
    }

    /// The line of the first byte of the record read from `before` on: `before`'s
    /// line, plus the line breaks (and comment lines) the reader skipped there.
    fn start_line(&self, before: &csv::Position) -> usize {
        let input = self.reader.get_ref();
        let mut line = before.line();
        let mut at = if before.byte() == 0 {
            input.bom
        } else {
            before.byte()
        };
        let start = at;
        let mut marks = input
            .marks
            .iter()
            .skip_while(|&&(o, _)| o < start)
            .peekable();
        while let Some(&&(o, b)) = marks.peek() {
            if o != at {
                break;
            }
            marks.next();
            match b {
                b'\n' => {
                    line += 1;
                    at += 1;
                }
                b'\r' => at += 1,
                _ if self.comments => match marks.find(|&&(_, b)| b == b'\n') {
                    Some(&(o, _)) => {
                        line += 1;
                        at = o + 1;
                    }
                    None => break,
                },
                _ => break,
            }
        }
        usize::try_from(line).unwrap_or(usize::MAX)
    }
}

/// The input of a [`CsvRecords`], noting where its line breaks are, so that the
/// line a record starts on can be told.
struct Marked<R> {
    inner: R,
    /// Bytes read so far.
    read: u64,
    /// Offset and value of every `\r` and `\n` (and `#` when comments are skipped)
    /// read and not yet passed by the records returned.
    marks: VecDeque<(u64, u8)>,
    /// The length of the UTF-8 byte order mark at the start (which the reader
    /// skips), or 0.
    bom: u64,
    comments: bool,
}

impl<R: Read> Read for Marked<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        let got = &buf[..n];
        if self.read == 0 && got.starts_with(b"\xEF\xBB\xBF") {
            self.bom = 3;
        }
        for (i, &b) in got.iter().enumerate() {
            if b == b'\n' || b == b'\r' || (self.comments && b == b'#') {
                self.marks.push_back((self.read + i as u64, b));
            }
        }
        self.read += n as u64;
        Ok(n)
    }
}

/// A number that must be finite: a table the program writes never holds NaN or an
/// infinity, and one that does would poison every later computation silently.
pub(crate) fn parse_finite(s: &str) -> Result<f64, String> {
    let v: f64 = parse(s)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not a finite number"))
    }
}

pub(crate) fn parse<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.parse()
        .map_err(|_| format!("`{s}` is not a valid {}", std::any::type_name::<T>()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_are_the_header() {
        assert_eq!(COLUMNS.join(","), HEADER);
    }

    /// Each record's text and line.
    fn lines(text: &str, comments: bool) -> Vec<(usize, String)> {
        let mut records = if comments {
            CsvRecords::with_comments(text.as_bytes(), "t.csv")
        } else {
            CsvRecords::new(text.as_bytes(), "t.csv")
        };
        let mut out = Vec::new();
        while let Some((line, r)) = records.next_record().unwrap() {
            out.push((line, r.iter().collect::<Vec<_>>().join("|")));
        }
        out
    }

    #[test]
    fn records_know_the_line_they_start_on() {
        let expected = |v: &[(usize, &str)]| -> Vec<(usize, String)> {
            v.iter().map(|(l, s)| (*l, (*s).to_owned())).collect()
        };
        assert_eq!(
            lines("a,b\nc,d\n", false),
            expected(&[(1, "a|b"), (2, "c|d")])
        );
        assert_eq!(
            lines("a,b\r\nc,d\r\n\r\ne\r\n", false),
            expected(&[(1, "a|b"), (2, "c|d"), (4, "e")])
        );
        assert_eq!(
            lines("\n\na,b\n\n\nc\n", false),
            expected(&[(3, "a|b"), (6, "c")])
        );
        assert_eq!(
            lines("a,\"x\ny\"\nc", false),
            expected(&[(1, "a|x\ny"), (3, "c")])
        );
        assert_eq!(lines("\u{feff}\na\n", false), expected(&[(2, "a")]));
        assert_eq!(
            lines("# note, \"x\n a\n#\n\n# more\r\nb,c\n", true),
            expected(&[(2, " a"), (6, "b|c")])
        );
    }

    #[test]
    fn invalid_utf8_names_the_line() {
        let mut records = CsvRecords::new(&b"a\n\nb,\xff\n"[..], "t.csv");
        records.next_record().unwrap();
        let err = records.next_record().unwrap_err();
        assert_eq!(err.to_string(), "t.csv:3: row: field 2 is not valid UTF-8");
    }
}
