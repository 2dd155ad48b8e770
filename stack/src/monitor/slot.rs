//! A detector slot: one detector on one metric's error stream.

use detector::AnyDetector;
use predict::Metric;

/// One detector on one metric's error stream; cloned for every watched agent.
#[derive(Debug, Clone)]
pub struct DetectorSlot {
    /// The metric it watches.
    pub metric: Metric,
    /// The detector, at its calibrated threshold.
    pub detector: AnyDetector,
}
