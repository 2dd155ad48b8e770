//! Numbers read from a stream line by line, as they arrive: one number per line,
//! or one column of a CSV file with a header line. What `oodwatch watch` reads.
//!
//! Blank lines and lines starting with `#` are skipped. A line that holds no
//! number where one is expected is returned as a [`BadLine`] naming its line (and
//! column), so the caller decides whether to stop or to count it and go on.

use std::borrow::Cow;
use std::io::{self, BufRead};

/// A line that holds no number where one was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadLine {
    /// 1-based line number in the stream.
    pub line: usize,
    /// What is wrong, naming the column and the text.
    pub reason: String,
}

/// One item of the stream: a number, or a line without one.
pub type Item = Result<f64, BadLine>;

/// The numbers of a stream.
pub struct Numbers<R> {
    reader: R,
    buffer: Vec<u8>,
    line: usize,
    column: Option<Column>,
}

/// The CSV column read, once its header line has been seen.
struct Column {
    name: String,
    /// Position in the header (`None` until the header line is read).
    index: Option<usize>,
}

impl<R: BufRead> Numbers<R> {
    /// The numbers of `reader`: one per line, or, with `column`, that column of a
    /// CSV stream whose first line (blank lines and comments aside) is its header.
    pub fn new(reader: R, column: Option<&str>) -> Self {
        Self {
            reader,
            buffer: Vec::with_capacity(128),
            line: 0,
            column: column.map(|name| Column {
                name: name.to_owned(),
                index: None,
            }),
        }
    }

    /// 1-based number of the last line read.
    pub fn line(&self) -> usize {
        self.line
    }

    /// The next number (or bad line); `None` at the end of the stream. Blocks until
    /// a whole line has arrived (or the stream ends).
    ///
    /// # Errors
    /// Reading fails, or the header line lacks the column (naming the columns it has).
    pub fn next_item(&mut self) -> io::Result<Option<Item>> {
        loop {
            self.buffer.clear();
            if self.reader.read_until(b'\n', &mut self.buffer)? == 0 {
                return Ok(None);
            }
            self.line += 1;
            let text = trim(&self.buffer);
            if text.is_empty() || text[0] == b'#' {
                continue;
            }
            let line = self.line;
            let Some(column) = &mut self.column else {
                return Ok(Some(
                    number(text).map_err(|reason| BadLine { line, reason }),
                ));
            };
            let Some(index) = column.index else {
                column.index = Some(header_index(text, &column.name, line)?);
                continue;
            };
            let item = field(text, index)
                .ok_or_else(|| format!("fewer than {} fields", index + 1))
                .and_then(|f| number(&f))
                .map_err(|reason| BadLine {
                    line,
                    reason: format!("column '{}': {reason}", column.name),
                });
            return Ok(Some(item));
        }
    }

    /// Whether a column was asked for and its header has not been seen (an empty
    /// stream, or one of comments only).
    pub fn header_missing(&self) -> bool {
        self.column.as_ref().is_some_and(|c| c.index.is_none())
    }
}

/// `bytes` without surrounding ASCII whitespace (the line break included).
fn trim(bytes: &[u8]) -> &[u8] {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace());
    let Some(start) = start else { return &[] };
    let end = bytes
        .iter()
        .rposition(|b| !b.is_ascii_whitespace())
        .unwrap_or(start);
    &bytes[start..=end]
}

/// The number `text` spells (surrounding whitespace allowed).
fn number(text: &[u8]) -> Result<f64, String> {
    let trimmed = trim(text);
    std::str::from_utf8(trimmed)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("'{}' is not a number", String::from_utf8_lossy(trimmed)))
}

/// Field `index` of a CSV line: split on commas, or parsed as CSV when the line
/// quotes a field.
fn field(line: &[u8], index: usize) -> Option<Cow<'_, [u8]>> {
    if !line.contains(&b'"') {
        return line.split(|&b| b == b',').nth(index).map(Cow::Borrowed);
    }
    let record = csv_record(line)?;
    record.get(index).map(|f| Cow::Owned(f.to_vec()))
}

/// One line parsed as a CSV record.
fn csv_record(line: &[u8]) -> Option<csv::ByteRecord> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(line);
    let mut record = csv::ByteRecord::new();
    reader.read_byte_record(&mut record).ok()?.then_some(record)
}

/// Where the column `name` is in the header line `text`.
fn header_index(text: &[u8], name: &str, line: usize) -> io::Result<usize> {
    let invalid = |message: String| io::Error::new(io::ErrorKind::InvalidData, message);
    let record = csv_record(text).ok_or_else(|| invalid(format!("line {line}: not a CSV line")))?;
    let columns: Vec<String> = record
        .iter()
        .map(|c| String::from_utf8_lossy(trim(c)).into_owned())
        .collect();
    columns.iter().position(|c| c == name).ok_or_else(|| {
        invalid(format!(
            "line {line}: no column '{name}' in the header ({})",
            columns.join(", ")
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &str, column: Option<&str>) -> Vec<Item> {
        let mut numbers = Numbers::new(text.as_bytes(), column);
        let mut out = Vec::new();
        while let Some(item) = numbers.next_item().unwrap() {
            out.push(item);
        }
        out
    }

    #[test]
    fn one_number_per_line_skips_blanks_and_comments() {
        let items = all("1.5\n\n# note\n  -2e-1 \r\nnan\n", None);
        assert_eq!(items.len(), 3);
        assert_eq!(items[0], Ok(1.5));
        assert_eq!(items[1], Ok(-0.2));
        assert!(items[2].as_ref().unwrap().is_nan());
    }

    #[test]
    fn a_bad_line_names_its_line() {
        let items = all("1\n\nx1\n2", None);
        assert_eq!(
            items[1],
            Err(BadLine {
                line: 3,
                reason: "'x1' is not a number".into()
            })
        );
        assert_eq!(items[2], Ok(2.0));
    }

    #[test]
    fn a_column_is_read_by_its_header_name_quoted_or_not() {
        let text = "# errors\nt,\"ade\",fde\n0,1.0,2.0\n1,\"3.5\",4\n2,,5\n3\n";
        let items = all(text, Some("ade"));
        assert_eq!(items[0], Ok(1.0));
        assert_eq!(items[1], Ok(3.5));
        assert_eq!(
            items[2],
            Err(BadLine {
                line: 5,
                reason: "column 'ade': '' is not a number".into()
            })
        );
        assert_eq!(
            items[3],
            Err(BadLine {
                line: 6,
                reason: "column 'ade': fewer than 2 fields".into()
            })
        );
    }

    #[test]
    fn a_missing_column_is_an_error_naming_the_header() {
        let mut numbers = Numbers::new("a,b\n1,2\n".as_bytes(), Some("c"));
        let e = numbers.next_item().unwrap_err();
        assert_eq!(e.to_string(), "line 1: no column 'c' in the header (a, b)");
    }

    #[test]
    fn an_empty_csv_stream_has_no_header() {
        let mut numbers = Numbers::new("# nothing\n".as_bytes(), Some("ade"));
        assert!(numbers.next_item().unwrap().is_none());
        assert!(numbers.header_missing());
        assert!(!Numbers::new("".as_bytes(), None).header_missing());
    }
}
