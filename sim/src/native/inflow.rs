//! The arrivals waiting at the road's entries.

use std::collections::VecDeque;

use scenarios::{DriverParams, Turn};

use crate::network::LaneIndex;

/// A vehicle that has arrived at an entry and waits for room.
#[derive(Clone, Debug)]
pub(crate) struct Arrival {
    pub(super) desired_mps: f64,
    pub(super) length_m: f64,
    pub(super) width_m: f64,
    pub(super) turn: Turn,
    /// The driver's own IDM and MOBIL parameters.
    pub(super) driver: DriverParams,
}

/// The inflow stream of one group of entry lanes.
#[derive(Clone, Debug)]
pub(crate) struct Inflow {
    pub(super) lanes: Vec<LaneIndex>,
    pub(super) next_arrival_s: f64,
    pub(super) queue: VecDeque<Arrival>,
}
