//! What loading a recording set needs of its files, and who reads it.
//!
//! This crate does not read trajectory files. What the loader must know of each
//! recording (its first and last recording time, the vehicle the ego rule picks)
//! comes from a [`RecordingReader`], which the replay backend's crate implements;
//! [`NoReader`] refuses every recording set, so loading one without a reader is a
//! clear error rather than a half-validated scenario.

use std::path::Path;

use crate::scenario::ReplayFormat;

/// What the loader needs to know of one recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordingFacts {
    /// Recording time of its first frame.
    pub start_s: f64,
    /// Recording time of its last frame.
    pub end_s: f64,
    /// The vehicle [`EgoRule::Longest`](crate::EgoRule::Longest) picks: the one recorded in the most frames
    /// (the lowest id among equals); `None` when the file holds none.
    pub longest: Option<Tracked>,
}

/// A recorded vehicle and the span it is recorded in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracked {
    /// Its recorded id.
    pub id: u32,
    /// Recording time of its first frame.
    pub first_s: f64,
    /// Recording time of its last frame.
    pub last_s: f64,
}

/// Reads [`RecordingFacts`] from trajectory files.
pub trait RecordingReader {
    /// The facts of `file` in `format`, counting only the ApolloScape
    /// `object_types` given (empty for other formats).
    ///
    /// # Errors
    /// A message naming the file and saying why it cannot be read.
    fn facts(
        &self,
        file: &Path,
        format: ReplayFormat,
        object_types: &[u8],
    ) -> Result<RecordingFacts, String>;
}

/// A reader that reads nothing: recording sets and ego rules are refused.
pub struct NoReader;

impl RecordingReader for NoReader {
    fn facts(&self, file: &Path, _: ReplayFormat, _: &[u8]) -> Result<RecordingFacts, String> {
        Err(format!(
            "{}: reading a recording needs the replay backend's reader: load this scenario \
             through oodwatch (its commands do), not with the scenarios crate alone",
            file.display()
        ))
    }
}
