//! Where the stack gets its traffic worlds: a factory of fresh backends by kind.
//!
//! The stack never links Python: the binary passes a factory that also knows the
//! SUMO and highway-env bridges, while [`WorldBackends`] offers the backends of the
//! `sim` crate alone (native and replay).

use sim::{BackendError, BackendKind, NativeBackend, ReplayBackend, TrafficBackend};

/// Makes fresh traffic backends. Shared by the parallel runs of a batch, hence
/// `Sync`.
pub trait BackendFactory: Sync {
    /// A fresh, not yet reset backend of `kind`.
    ///
    /// # Errors
    /// The backend is not available in this build, or it failed to start.
    fn make(&self, kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError>;
}

impl<F> BackendFactory for F
where
    F: Fn(BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> + Sync,
{
    fn make(&self, kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
        self(kind)
    }
}

/// The backends of the `sim` crate: native and replay. Asked for another, it
/// says that this build has no such backend.
#[derive(Debug, Clone, Copy, Default)]
pub struct WorldBackends;

impl BackendFactory for WorldBackends {
    fn make(&self, kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
        match kind {
            BackendKind::Native => Ok(Box::new(NativeBackend::new())),
            BackendKind::Replay => Ok(Box::new(ReplayBackend::new())),
            BackendKind::Sumo | BackendKind::HighwayEnv => Err(BackendError::Unsupported {
                backend: kind.name(),
                reason: "this program was built without the Python backends".to_owned(),
            }),
        }
    }
}
