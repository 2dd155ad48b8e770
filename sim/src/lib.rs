//! The traffic world: everything that makes the traffic a predictor is watched on.
//!
//! **For:** road geometry ([`geometry`], [`network`]), vehicle models (IDM car
//! following and MOBIL lane changes in [`idm`], right of way at intersections), the
//! [`TrafficBackend`] trait and its native implementation [`NativeBackend`], the
//! [`ReplayBackend`] of recorded trajectories ([`replay`]), the
//! [`Frame`] / [`AgentState`] data every later stage consumes, what a tracker observes of it ([`perception`]), running a scenario
//! to the end ([`run()`]) and the trajectory CSV format ([`trajectories`]).
//!
//! **Not for:** the driving stack under test — predictions, the monitor, the
//! closed loop with handover and calibration live in `stack`, which builds on this
//! crate; this crate knows nothing of predictors or detectors. Nor Python (SUMO and
//! highway-env live in `bridge`, behind the same trait), nor the command line (the
//! `oodwatch` binary).
//!
//! A key design decision: the [`TrafficBackend`] trait speaks only of scenarios,
//! steps, ego commands, deviations and frames. Lanes appear in frames as opaque
//! [`LaneId`]s named by the backend, so an external simulator's lane names fit as
//! well as the native network's.
//!
//! ```
//! use sim::{NativeBackend, TrafficBackend};
//!
//! let scenario = scenarios::builtin("straight-id")?.load()?;
//! let mut world = NativeBackend::from_scenario(&scenario)?;
//! let x0 = world.frame().agent(scenarios::EGO_ID).unwrap().x_m;
//! for _ in 0..50 {
//!     world.step()?;
//! }
//! let ego = world.frame().agent(scenarios::EGO_ID).unwrap();
//! assert!((world.frame().time_s - 5.0).abs() < 1e-9);
//! assert!(ego.x_m > x0 + 100.0); // about 24 m/s for 5 s
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// User input reaches this library: errors are returned, never `unwrap`ped (tests exempt,
// see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

pub mod backend;
pub mod frame;
pub mod geometry;
pub mod idm;
pub mod junction;
mod kind;
mod native;
pub mod network;
pub mod onset;
pub mod perception;
pub mod replay;
pub mod run;
pub mod trajectories;

pub use backend::{BackendError, EgoCommand, JunctionAhead, TrafficBackend};
pub use frame::{AgentId, AgentState, Frame, LaneId, Size};
pub use kind::{BackendKind, UnknownBackend};
pub use native::{NativeBackend, NativeStats, scenario_lane_lines};
pub use perception::Tracker;
pub use replay::ReplayBackend;
pub use run::{RunError, RunSummary, run};
