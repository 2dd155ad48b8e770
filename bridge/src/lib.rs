//! Traffic backends over Python, through pyo3.
//!
//! **For:** the [`SumoBackend`] (libsumo) and the [`HighwayEnvBackend`]
//! (gymnasium), both implementing `sim`'s `TrafficBackend` and chosen by kind with
//! [`backend()`]; finding the pinned Python environment (a venv made by
//! `scripts/setup-python.sh` from `python/requirements.txt`, see [`mod@env`]), starting
//! the embedded interpreter with that environment's packages, reporting what is
//! installed ([`doctor`]), and turning Python exceptions into typed Rust errors
//! ([`BridgeError`], [`PythonError`], with the traceback text). All Python
//! knowledge of the project lives here.
//!
//! Errors cross the backend seam typed: a backend's `sim::BackendError::External`
//! has a one-line message and keeps the [`BridgeError`] as its source, so the
//! Python exception and its traceback stay reachable ([`PythonError::find`]).
//!
//! **Not for:** the native simulator, prediction or detection, which are the same
//! code for every backend.
//!
//! A key design decision is which libpython runs: the one pyo3 linked at build
//! time (the interpreter `python3` on PATH, or `PYO3_PYTHON`), made explicit with an
//! rpath to its library folder (see `build.rs`), so that another installation of
//! the same Python version cannot be picked by the loader. The venv must be made
//! with that same interpreter, which `scripts/setup-python.sh` does.
//!
//! Both backends insert the same seeded traffic plan (the ego and placed agents
//! where the scenario puts them, initial traffic spread over the lanes, Poisson
//! inflow at the entries) on a road in the native simulator's coordinates, so
//! frames of all backends compare directly.
//!
//! Finding the environment needs no Python:
//!
//! ```
//! use bridge::env::{FoundBy, find_venv_from};
//!
//! let dir = std::env::temp_dir().join(format!("bridge-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! std::fs::write(dir.join("pyvenv.cfg"), "version = 3.11.7\n")?;
//! let venv = find_venv_from(Some(dir.clone()), None, None, &dir)?;
//! assert_eq!(venv.found_by, FoundBy::OodwatchVenv);
//! assert_eq!(venv.base_version().as_deref(), Some("3.11.7"));
//!
//! let missing = find_venv_from(None, None, None, &dir.join("elsewhere")).unwrap_err();
//! assert!(missing.to_string().contains("setup-python.sh"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// User input reaches this library: errors are returned, never `unwrap`ped (tests exempt,
// see `clippy.toml`).
#![warn(clippy::unwrap_used, clippy::expect_used)]

pub mod doctor;
pub mod env;
mod error;
mod highway;
mod plan;
pub mod python;
mod sumo;
mod world;

pub use error::{BridgeError, PythonError};
pub use highway::HighwayEnvBackend;
pub use sumo::SumoBackend;

use sim::{BackendError, BackendKind, TrafficBackend};

/// The backends the bridge runs.
pub const BACKENDS: &[BackendKind] = &[BackendKind::Sumo, BackendKind::HighwayEnv];

/// A fresh backend of `kind` (`sumo` or `highway-env`), checked to be installed.
///
/// # Errors
///
/// [`BackendError::External`] whose source is the [`BridgeError`]:
/// [`BridgeError::Missing`] when the environment or a package the backend needs is
/// not installed (the error names the backend), [`BridgeError::NotPython`] for a
/// backend that is not one of [`BACKENDS`].
pub fn backend(kind: BackendKind) -> Result<Box<dyn TrafficBackend + Send>, BackendError> {
    match kind {
        BackendKind::Sumo => Ok(Box::new(
            SumoBackend::new().map_err(|e| e.into_backend(sumo::NAME))?,
        )),
        BackendKind::HighwayEnv => Ok(Box::new(
            HighwayEnvBackend::new().map_err(|e| e.into_backend(highway::NAME))?,
        )),
        BackendKind::Native | BackendKind::Replay => {
            Err(BridgeError::NotPython { kind }.into_backend("bridge"))
        }
    }
}
