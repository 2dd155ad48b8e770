//! The experiment stack: the automated-driving stack under test, the monitor that
//! watches its predictor, and the experiments that measure both.
//!
//! **For:** the causal [`monitor`] (rolling histories, predictions, scoring only
//! when the truth has arrived, detectors on the watched streams, adversarial
//! history perturbations), the [`open_loop`] and [`closed_loop`] runs with
//! takeover and a human-driver model, the [`Recorder`](record::Recorder) trait
//! with its null and in-memory recorders, error pools and threshold
//! [`calibration`], the three-run [`experiment`], training windows
//! ([`samples`]), one validated run configuration ([`config`]) that flags and
//! batch files ([`batch`], with their [`sweep`]s) both turn into, and the pipeline
//! that turns it into a prepared, calibrated experiment ([`prepare`],
//! [`sources`], [`reproduction`]), a preparation written to a file and read
//! back ([`preparation_file`], shared by the shards of a batch); and
//! [`realism`], a scenario's traffic beside recorded traffic as a predictor sees
//! both.
//!
//! **Not for:** simulating traffic (the `sim` crate, behind its
//! `TrafficBackend` trait), statistics (`detector`), predictors themselves
//! (`predict`), Python (the binary hands the stack a [`BackendFactory`] that knows
//! the Python backends; the stack never links them), command-line parsing or
//! output files (the `oodwatch` binary).
//!
//! A key design decision: every traffic world comes from a [`BackendFactory`]
//! by [`BackendKind`](sim::BackendKind), so the same pipeline runs on the
//! native simulator in tests and on SUMO or highway-env in the binary.
//!
//! ```
//! use stack::{RunConfig, WorldBackends};
//!
//! let scenario = scenarios::builtin("straight-id")?.load()?;
//! let predictor = stack::prepare::predictor(&RunConfig::default().options().predictor, &scenario)?;
//! let frames = stack::samples::record_frames(
//!     stack::BackendFactory::make(&WorldBackends, sim::BackendKind::Native)?.as_mut(),
//!     &scenario,
//! )?;
//! assert!(frames.len() > 100);
//! assert_eq!(predictor.name(), "cv");
//! # Ok::<(), Box<dyn std::error::Error + Send + Sync>>(())
//! ```

// User input reaches this library: errors are returned, never `unwrap`ped (tests exempt,
// see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

pub mod backends;
pub mod batch;
pub mod calibration;
pub mod closed_loop;
pub mod config;
mod control;
pub mod experiment;
pub mod handover_rate;
pub mod monitor;
pub mod open_loop;
pub mod paired;
pub mod preparation_file;
pub mod prepare;
pub mod realism;
pub mod record;
pub mod reproduction;
pub mod samples;
pub mod sources;
mod stepping;
pub mod sweep;
pub mod system_cache;
pub mod system_calibration;
mod world_report;

pub use backends::{BackendFactory, WorldBackends};
pub use config::{ConfigError, PredictorSpec, RunConfig, RunOptions};
