//! Recording runs to Rerun when a destination is given, with the viewer of the
//! pinned Python environment when one is spawned.
//!
//! Everything that depends on the `rerun` feature is here: callers get a
//! [`Destination`] from the command-line options, and their runs a
//! `&mut dyn Recorder`, never the Rerun types themselves. Built without the
//! feature, [`Destination`] has no values: asking for a recording fails when the
//! options are read, with an error naming the feature, and there is never
//! anything to record to.

use std::path::{Path, PathBuf};

#[cfg(feature = "rerun")]
pub use with_rerun::{Destination, Shared, recording};
#[cfg(not(feature = "rerun"))]
pub use without_rerun::{Destination, Shared, recording};

/// Whether this build writes Rerun recordings.
pub const ENABLED: bool = cfg!(feature = "rerun");

/// The destination the recording options ask for (`--spawn`, `--connect ADDR` or
/// `--record FILE`; at most one is given), or `default` when none is. A default
/// is dropped, never an error, when this build has no Rerun.
///
/// # Errors
/// A bad address, or any of the options when this build has no Rerun.
pub fn destination(
    record: Option<&Path>,
    spawn: bool,
    connect: Option<&str>,
    default: Option<&Path>,
) -> anyhow::Result<Option<Destination>> {
    #[cfg(feature = "rerun")]
    {
        Ok(Destination::from_args(record.or(default), spawn, connect)?)
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = default;
        if record.is_some() || spawn || connect.is_some() {
            anyhow::bail!("{}", without_rerun::MISSING);
        }
        Ok(None)
    }
}

/// The destination of a recording written to the file `path`.
///
/// # Errors
/// This build has no Rerun.
pub fn file(path: PathBuf) -> anyhow::Result<Destination> {
    #[cfg(feature = "rerun")]
    {
        Ok(Destination::File(path))
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = path;
        anyhow::bail!("{}", without_rerun::MISSING)
    }
}

/// The `rerun` executable of the pinned Python environment, if there is one.
#[cfg(all(feature = "rerun", feature = "python"))]
fn venv_viewer() -> Option<PathBuf> {
    let venv = bridge::env::find_venv().ok()?;
    Some(venv.root.join("bin").join("rerun")).filter(|p| p.is_file())
}

/// Without the Python backends there is no Python environment to look in: the
/// viewer is `rerun` on the PATH (and without Rerun there is nothing to view).
#[cfg(not(all(feature = "rerun", feature = "python")))]
fn venv_viewer() -> Option<PathBuf> {
    None
}

/// The viewer command that opens the recording `file`, as a user should type it
/// in the current folder, and whether it is the pinned viewer of the Python
/// environment (otherwise it is `rerun` from the PATH, which may be missing or of
/// another version).
pub fn viewer_command(file: &Path) -> (String, bool) {
    let pinned = venv_viewer();
    let found = pinned.is_some();
    let viewer = pinned.map_or_else(|| "rerun".to_owned(), |p| shell_word(&relative(&p)));
    (format!("{viewer} {}", shell_word(&relative(file))), found)
}

/// `path` relative to the current folder when it is under it.
fn relative(path: &Path) -> PathBuf {
    std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(cwd).ok().map(Path::to_path_buf))
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| path.to_path_buf())
}

/// `path` as one shell word: as it is when that is safe, else in single quotes.
fn shell_word(path: &Path) -> String {
    let text = path.display().to_string();
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@%".contains(c));
    if plain {
        text
    } else {
        format!("'{}'", text.replace('\'', r"'\''"))
    }
}

#[cfg(feature = "rerun")]
mod with_rerun {
    use std::path::PathBuf;

    use anyhow::Context as _;
    pub use rerun_recorder::Destination;
    use rerun_recorder::{Opened, RerunRecorder};
    use stack::record::Recorder;

    /// Opens a recording named `name` to `destination`.
    fn open(destination: &Destination, name: &str) -> anyhow::Result<Opened> {
        Ok(rerun_recorder::open(
            destination,
            name,
            super::venv_viewer().as_deref(),
        )?)
    }

    /// Records one run to `destination` with `record`, which gets the recorder to
    /// pass on (`None` when there is no destination); returns the file written, if
    /// any.
    ///
    /// # Errors
    /// A recording that cannot be opened or written, or `record`'s own error.
    pub fn recording<T>(
        destination: Option<&Destination>,
        name: &str,
        record: impl FnOnce(Option<&mut dyn Recorder>) -> anyhow::Result<T>,
    ) -> anyhow::Result<(T, Option<PathBuf>)> {
        let Some(destination) = destination else {
            return Ok((record(None)?, None));
        };
        let opened = open(destination, name)?;
        let mut recorder = RerunRecorder::new(opened.stream.clone(), "");
        let value = record(Some(&mut recorder))?;
        recorder.finish().context("writing the Rerun recording")?;
        Ok((value, opened.finish()?))
    }

    /// One recording shared by several runs, each under its own entity path.
    pub struct Shared {
        opened: Option<Opened>,
    }

    impl Shared {
        /// Opens a recording named `name` to `destination` (none: runs are not
        /// recorded).
        ///
        /// # Errors
        /// A recording that cannot be opened.
        pub fn open(destination: Option<&Destination>, name: &str) -> anyhow::Result<Self> {
            let opened = destination.map(|d| open(d, name)).transpose()?;
            Ok(Self { opened })
        }

        /// Records one run under the entity path `prefix` with `record`, which gets
        /// the recorder to pass on (`None` when nothing is recorded).
        ///
        /// # Errors
        /// `record`'s own error, or data that could not be logged.
        pub fn record<T>(
            &self,
            prefix: &str,
            record: impl FnOnce(Option<&mut dyn Recorder>) -> anyhow::Result<T>,
        ) -> anyhow::Result<T> {
            let Some(opened) = &self.opened else {
                return record(None);
            };
            let mut recorder = RerunRecorder::new(opened.stream.clone(), prefix);
            let value = record(Some(&mut recorder))?;
            recorder
                .finish()
                .with_context(|| format!("writing `{prefix}` to the Rerun recording"))?;
            Ok(value)
        }

        /// Flushes everything recorded; returns the file written, if any.
        ///
        /// # Errors
        /// A flush that fails, or a file that cannot be moved to its final path.
        pub fn finish(self) -> anyhow::Result<Option<PathBuf>> {
            match self.opened {
                Some(opened) => Ok(opened.finish()?),
                None => Ok(None),
            }
        }
    }
}

#[cfg(not(feature = "rerun"))]
mod without_rerun {
    use std::path::PathBuf;

    use stack::record::Recorder;

    /// The error of asking a build without Rerun for a recording.
    pub const MISSING: &str = "this oodwatch was built without the `rerun` feature: rebuild \
                               with default features to record runs (--record, --spawn, \
                               --connect)";

    /// Where a recording goes: nowhere in a build without Rerun (no value exists).
    #[derive(Debug, Clone, PartialEq, Eq)]
    pub enum Destination {}

    /// Runs `record` with no recorder: there is no destination to record to.
    ///
    /// # Errors
    /// `record`'s own error.
    pub fn recording<T>(
        destination: Option<&Destination>,
        _name: &str,
        record: impl FnOnce(Option<&mut dyn Recorder>) -> anyhow::Result<T>,
    ) -> anyhow::Result<(T, Option<PathBuf>)> {
        if let Some(never) = destination {
            match *never {}
        }
        Ok((record(None)?, None))
    }

    /// One recording shared by several runs: none in a build without Rerun.
    pub struct Shared;

    impl Shared {
        /// No recording (there is no destination to open).
        ///
        /// # Errors
        /// None.
        pub fn open(destination: Option<&Destination>, _name: &str) -> anyhow::Result<Self> {
            if let Some(never) = destination {
                match *never {}
            }
            Ok(Self)
        }

        /// Runs `record` with no recorder.
        ///
        /// # Errors
        /// `record`'s own error.
        pub fn record<T>(
            &self,
            _prefix: &str,
            record: impl FnOnce(Option<&mut dyn Recorder>) -> anyhow::Result<T>,
        ) -> anyhow::Result<T> {
            record(None)
        }

        /// Nothing was written.
        ///
        /// # Errors
        /// None.
        pub fn finish(self) -> anyhow::Result<Option<PathBuf>> {
            Ok(None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viewer_commands_are_copyable_shell_words() {
        assert_eq!(
            shell_word(Path::new("out/demo/demo.rrd")),
            "out/demo/demo.rrd"
        );
        assert_eq!(shell_word(Path::new("my runs/a.rrd")), "'my runs/a.rrd'");
        assert_eq!(shell_word(Path::new("it's.rrd")), r"'it'\''s.rrd'");
        let cwd = std::env::current_dir().unwrap();
        assert_eq!(relative(&cwd.join("out/x.rrd")), Path::new("out/x.rrd"));
        assert_eq!(
            relative(Path::new("/elsewhere/x.rrd")),
            Path::new("/elsewhere/x.rrd")
        );
        let (command, _) = viewer_command(&cwd.join("out/x.rrd"));
        assert!(command.ends_with("rerun out/x.rrd"), "{command}");
    }
}
