//! The traffic backends of this program: the world's own (native, replay) and the
//! Python bridges (SUMO, highway-env). The stack receives them as a factory.

use sim::{BackendError, BackendKind, TrafficBackend};
use stack::{BackendFactory, WorldBackends};

/// Every backend this program can run.
#[derive(Debug, Clone, Copy, Default)]
pub struct AllBackends;

impl BackendFactory for AllBackends {
    fn make(&self, kind: BackendKind) -> Result<Box<dyn TrafficBackend>, BackendError> {
        match kind {
            BackendKind::Native | BackendKind::Replay => WorldBackends.make(kind),
            BackendKind::Sumo | BackendKind::HighwayEnv => {
                bridge::backend(kind).map(|b| b as Box<dyn TrafficBackend>)
            }
        }
    }
}
