//! Recording a run to Rerun when a destination is given, with the viewer of the
//! pinned Python environment when one is spawned.

use std::path::PathBuf;

use anyhow::Context as _;
use rerun_recorder::{Destination, Opened, RerunRecorder};

/// The `rerun` executable of the pinned Python environment, if there is one.
fn venv_viewer() -> Option<PathBuf> {
    let venv = bridge::env::find_venv().ok()?;
    Some(venv.root.join("bin").join("rerun")).filter(|p| p.is_file())
}

/// Opens a recording named `name` to `destination`.
///
/// # Errors
/// As [`rerun_recorder::open`].
pub fn open(destination: &Destination, name: &str) -> anyhow::Result<Opened> {
    Ok(rerun_recorder::open(
        destination,
        name,
        venv_viewer().as_deref(),
    )?)
}

/// Records one run to `destination` with `record`, which gets the recorder to pass
/// on (`None` when there is no destination); returns the file written, if any.
///
/// # Errors
/// A recording that cannot be opened or written, or `record`'s own error.
pub fn recording<T>(
    destination: Option<&Destination>,
    name: &str,
    record: impl FnOnce(Option<&mut RerunRecorder>) -> anyhow::Result<T>,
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
