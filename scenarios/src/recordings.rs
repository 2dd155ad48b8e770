//! Recording sets: a replay of many files (`[replay] files = [...]`, names or
//! glob patterns), a seeded split of them by file, and the ego chosen in each by
//! a stated rule.
//!
//! This crate does not read trajectory files: what the loader must know of each
//! recording comes from a [`RecordingReader`](crate::RecordingReader).
//!
//! A run of a set replays one recording (whole, or the span of the ego its rule
//! picks): seed `s` replays recording
//! `(s − 1) mod n` of the `n` in the set's part, in file-name order, so seeds
//! `1..=n` replay each once.

use std::path::{Path, PathBuf};

use crate::check::Check;
use crate::error::Invalid;

/// How the vehicle that plays the ego is chosen in each recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EgoRule {
    /// `ego = "longest"`: the vehicle recorded in the most frames (the lowest id
    /// among equals); the recording is replayed from its first frame to its last.
    Longest,
}

/// Which part of a split a scenario replays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitPart {
    /// The files left after validation and test.
    Train,
    /// `validation` of them.
    Validation,
    /// `test` of them.
    Test,
}

impl SplitPart {
    /// Every part, in the order of the TOML names.
    pub const ALL: [SplitPart; 3] = [SplitPart::Train, SplitPart::Validation, SplitPart::Test];

    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            SplitPart::Train => "train",
            SplitPart::Validation => "validation",
            SplitPart::Test => "test",
        }
    }
}

/// `split = { part, validation, test, seed }`: files split by file, seeded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Split {
    /// The part replayed.
    pub part: SplitPart,
    /// Share of the files in the validation part.
    pub validation: f64,
    /// Share of the files in the test part.
    pub test: f64,
    /// Seed of the shuffle.
    pub seed: u64,
}

/// One recording of a set: replayed whole, or over its ego's span.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The data file.
    pub file: PathBuf,
    /// Recording time of the first frame replayed.
    pub start_s: f64,
    /// Recording time of the last frame replayed.
    pub end_s: f64,
    /// The recorded id of the ego in it, if the set has an ego rule.
    pub ego: Option<u32>,
}

impl Recording {
    /// How long it lasts.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// A replay of many recordings: those of its split part, in file-name order.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingSet {
    /// The names and patterns as written (relative to the scenario's folder).
    pub patterns: Vec<String>,
    /// Files the patterns matched, before the split.
    pub matched: usize,
    /// The split, if any.
    pub split: Option<Split>,
    /// The ego rule, if any (without one there is no ego).
    pub ego: Option<EgoRule>,
    /// Recordings of the part left out as shorter than `min_duration_s`.
    pub too_short: usize,
    /// The shortest span replayed (`replay.min_duration_s`, default 0).
    pub min_duration_s: f64,
    /// The recordings replayed, in file-name order; never empty.
    pub recordings: Vec<Recording>,
}

impl RecordingSet {
    /// The recording that seed `seed` replays: `(seed − 1) mod n` (none of an
    /// empty set, which validation never makes).
    pub fn of_seed(&self, seed: u64) -> Option<&Recording> {
        let n = self.recordings.len() as u64;
        let i = (seed % n.max(1) + n.max(1) - 1) % n.max(1);
        self.recordings.get(i as usize)
    }
}

/// The files `patterns` name, relative to `base`: each a file name or a glob
/// pattern (`*`, `?`, `[...]`), sorted and without repeats.
pub(crate) fn matched_files(patterns: &[String], base: &Path) -> Check<Vec<PathBuf>> {
    if patterns.is_empty() {
        return Err(Invalid::new(
            "replay.files",
            "must name at least one file or pattern",
        ));
    }
    let mut files = Vec::new();
    for (i, p) in patterns.iter().enumerate() {
        let field = format!("replay.files[{i}]");
        let full = base.join(p);
        let text = full.to_string_lossy();
        let paths = glob::glob(&text)
            .map_err(|e| Invalid::new(&field, format!("`{p}` is not a valid pattern: {e}")))?;
        let before = files.len();
        for path in paths {
            let path = path.map_err(|e| Invalid::new(&field, format!("reading `{p}`: {e}")))?;
            if path.is_file() {
                files.push(path);
            }
        }
        if files.len() == before {
            return Err(Invalid::new(
                field,
                format!("`{}` matches no file", full.display()),
            ));
        }
    }
    files.sort();
    files.dedup();
    Ok(files)
}

/// The files of `split.part`: all files are ordered by a hash of `split.seed` and
/// their file name (so a split does not depend on where the data lies), the first
/// `round(test × n)` are the test part, the next `round(validation × n)` the
/// validation part, the rest the training part; each part is returned in
/// file-name order.
pub(crate) fn split_files(files: Vec<PathBuf>, split: &Split) -> Vec<PathBuf> {
    let n = files.len();
    let n_test = (split.test * n as f64).round() as usize;
    let n_validation = ((split.validation * n as f64).round() as usize).min(n - n_test.min(n));
    let mut keyed: Vec<(u64, PathBuf)> = files
        .into_iter()
        .map(|f| {
            let name = f.file_name().map_or_else(
                || f.to_string_lossy().into_owned(),
                |s| s.to_string_lossy().into_owned(),
            );
            (shuffle_key(split.seed, &name), f)
        })
        .collect();
    keyed.sort();
    let range = match split.part {
        SplitPart::Test => 0..n_test.min(n),
        SplitPart::Validation => n_test.min(n)..(n_test + n_validation).min(n),
        SplitPart::Train => (n_test + n_validation).min(n)..n,
    };
    let mut part: Vec<PathBuf> = keyed.drain(range).map(|(_, f)| f).collect();
    part.sort();
    part
}

/// A 64-bit FNV-1a hash of `seed` and `name`, mixed by SplitMix64's finaliser.
fn shuffle_key(seed: u64, name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in seed.to_le_bytes().iter().chain(name.as_bytes()) {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h ^= h >> 30;
    h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^= h >> 27;
    h = h.wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^ (h >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<PathBuf> {
        (0..n)
            .map(|i| PathBuf::from(format!("d/r{i:02}.txt")))
            .collect()
    }

    fn part(p: SplitPart, seed: u64) -> Vec<PathBuf> {
        let split = Split {
            part: p,
            validation: 0.2,
            test: 0.2,
            seed,
        };
        split_files(names(53), &split)
    }

    #[test]
    fn the_parts_of_a_split_cover_the_files_once_in_the_stated_sizes() {
        let (train, validation, test) = (
            part(SplitPart::Train, 7),
            part(SplitPart::Validation, 7),
            part(SplitPart::Test, 7),
        );
        assert_eq!((train.len(), validation.len(), test.len()), (31, 11, 11));
        let mut all: Vec<PathBuf> = [train, validation, test].concat();
        all.sort();
        assert_eq!(all, names(53));
    }

    #[test]
    fn a_split_depends_on_its_seed_and_the_file_names_not_their_folder() {
        assert_eq!(part(SplitPart::Test, 7), part(SplitPart::Test, 7));
        assert_ne!(part(SplitPart::Test, 7), part(SplitPart::Test, 8));
        let moved: Vec<PathBuf> = names(53)
            .iter()
            .map(|p| Path::new("elsewhere").join(p.file_name().unwrap()))
            .collect();
        let split = Split {
            part: SplitPart::Test,
            validation: 0.2,
            test: 0.2,
            seed: 7,
        };
        let names_of = |v: Vec<PathBuf>| -> Vec<_> {
            v.into_iter()
                .map(|p| p.file_name().unwrap().to_owned())
                .collect()
        };
        assert_eq!(
            names_of(split_files(moved, &split)),
            names_of(part(SplitPart::Test, 7))
        );
    }

    #[test]
    fn seeds_walk_the_recordings_in_order_and_wrap() {
        let set = RecordingSet {
            patterns: vec!["*".to_owned()],
            matched: 3,
            split: None,
            ego: None,
            too_short: 0,
            min_duration_s: 0.0,
            recordings: (0..3)
                .map(|i| Recording {
                    file: PathBuf::from(format!("r{i}")),
                    start_s: 0.0,
                    end_s: 10.0,
                    ego: None,
                })
                .collect(),
        };
        let files: Vec<_> = [1, 2, 3, 4, 0]
            .iter()
            .map(|&s| set.of_seed(s).unwrap().file.display().to_string())
            .collect();
        assert_eq!(files, ["r0", "r1", "r2", "r0", "r2"]);
    }
}
