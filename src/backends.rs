//! The traffic backends of this program: the world's own (native, replay) and,
//! with the `python` feature, the Python bridges (SUMO, highway-env). The stack
//! receives them as a factory.

use sim::{BackendError, BackendKind, TrafficBackend};
use stack::{BackendFactory, WorldBackends};

/// Every backend this program can run.
#[derive(Debug, Clone, Copy, Default)]
pub struct AllBackends;

impl BackendFactory for AllBackends {
    fn make(&self, kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
        match kind {
            BackendKind::Native | BackendKind::Replay => WorldBackends.make(kind),
            BackendKind::Sumo | BackendKind::HighwayEnv => python(kind),
        }
    }
}

/// A Python backend, from the bridge.
#[cfg(feature = "python")]
fn python(kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
    bridge::backend(kind).map(|b| b as Box<dyn TrafficBackend>)
}

/// No Python backend: this build has no bridge.
#[cfg(not(feature = "python"))]
fn python(kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
    Err(BackendError::external(kind.name(), without_python(kind)))
}

/// Whether this build has the Python backends (the `python` feature).
pub const PYTHON: bool = cfg!(feature = "python");

/// The error of asking a build without the `python` feature for `what` (`the
/// sumo backend`, `doctor`).
pub fn missing_python(what: &str) -> String {
    format!(
        "this oodwatch was built without the `python` feature: rebuild with default \
         features to use {what}"
    )
}

/// The error of asking a build without the `python` feature for the backend `kind`.
#[cfg(not(feature = "python"))]
fn without_python(kind: BackendKind) -> String {
    missing_python(&format!("the {kind} backend"))
}

/// Fails, before any work is done, when this build cannot make backends of `kind`.
///
/// # Errors
/// A Python backend in a build without the `python` feature.
pub fn available(kind: BackendKind) -> anyhow::Result<()> {
    let python = matches!(kind, BackendKind::Sumo | BackendKind::HighwayEnv);
    if python && !PYTHON {
        anyhow::bail!("{}", missing_python(&format!("the {kind} backend")));
    }
    Ok(())
}
