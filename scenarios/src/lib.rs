//! Scenario specifications for oodwatch.
//!
//! **For:** turning a scenario file (TOML) into a validated [`Scenario`]: road layout,
//! traffic, the ego vehicle and the monitored agents, injected deviations and the
//! ground-truth onset of out-of-distribution driving; and the built-in scenario
//! library shipped as `.toml` files inside this crate ([`BUILTINS`]).
//!
//! **Not for:** simulating traffic (that is `sim` and `bridge`), running the stack
//! under test (`stack`) or detecting anything (`detector`). This crate knows nothing
//! of how a scenario is run; it does own the comparison of simulated times
//! ([`time`]), which every crate that steps a scenario shares.
//!
//! A key design decision is *parse, then validate*: serde reads the text into the
//! plain [`spec::ScenarioSpec`] (unknown fields and wrong types fail there, with the
//! parser's line), and [`Scenario::from_spec`] checks ranges and cross-references
//! (lanes that exist, agents that exist, times inside the run). The `Scenario` that
//! comes out has private fields, so no other code can build an invalid one; errors
//! from either stage name the file, the line and the field.
//!
//! A scenario's traffic is either simulated ([`Scenario::simulated`]: road,
//! traffic, ego and placed agents) or replayed from a file of recorded trajectories
//! ([`Scenario::replay`]: the `[replay]` table, with no road or agents of its own).
//! A replay of many files, a recording set ([`Scenario::recording_set`]), replays
//! one of them per seed; this crate reads no trajectory file, so what it needs of
//! each (span, ego) comes from a [`RecordingReader`] passed to
//! [`resolve_with`] (the replay backend's crate has one).
//!
//! Options for specific backends are tables like any other ([`Scenario::backends`]):
//! `[backend.native]` (no options yet), `[backend.sumo]` (`step_length_s`, which
//! must equal `scenario.step_s`, and `junction`, see [`SumoJunction`]) and
//! `[backend.highway_env]` (`env`, see [`HighwayEnvId`]). They are checked whichever
//! backend runs, so a misspelt or unknown key fails validation, not a run.
//!
//! Agent ids: the ego is [`EGO_ID`] (0); placed agents (`[[agents]]`) carry their
//! ids (from 1); background vehicles are numbered after the largest placed id. A
//! replay keeps the recording's ids, the vehicle named by `replay.ego` excepted.
//!
//! ```
//! use scenarios::{DeviationKind, Scenario, builtin};
//!
//! let deceptive = builtin("straight-deceptive")?.load()?;
//! assert_eq!(deceptive.ood_onset_s(), Some(40.0));
//! assert!(matches!(deceptive.deviations()[0].kind, DeviationKind::LateralDrift { .. }));
//!
//! let text = deceptive_text().replace("lanes = 3", "lanes = 0");
//! let err = Scenario::from_toml_str(&text, "mine.toml").unwrap_err();
//! assert!(err.to_string().starts_with("mine.toml:"));
//! assert_eq!(err.field(), Some("road.lanes"));
//! # fn deceptive_text() -> &'static str { builtin("straight-deceptive").unwrap().toml }
//! # Ok::<(), scenarios::ScenarioError>(())
//! ```

// User input reaches this library: errors are returned, never `unwrap`ped (tests exempt,
// see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

mod check;
mod drivers;
mod error;
mod library;
mod load;
mod locate;
mod perception;
mod recording_reader;
mod recordings;
mod scenario;
pub mod spec;
mod spread;
pub mod time;
mod validate;
mod validate_agents;
mod validate_backend;
mod validate_replay;

pub use drivers::{DriverModel, DriverParams, Glances, MAX_GLANCE_S, MAX_REACTION_S, ReactionLag};
pub use error::{Invalid, ScenarioError};
pub use library::{BUILTINS, Builtin, ScenarioText, builtin, resolve, resolve_with, text_of};
pub use perception::{Perception, ScoreAgainst};
pub use recording_reader::{NoReader, RecordingFacts, RecordingReader, Tracked};
pub use recordings::{EgoRule, Recording, RecordingSet, Split, SplitPart};
pub use scenario::{
    Arm, BackendOptions, Deviation, DeviationKind, EGO_ID, Ego, HighwayEnvId, HighwayEnvOptions,
    IntersectionRoad, Monitor, NativeOptions, Normal, OodOnset, PlacedAgent, Placement, Preset,
    Range, Replay, ReplayFormat, Road, Sampling, Scenario, Side, Simulated, Source, StraightRoad,
    StraightToIntersection, SumoJunction, SumoOptions, Traffic, Turn, TurnRatios,
};
pub use spread::Spread;
