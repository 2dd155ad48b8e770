//! The Python package `oodwatch`: the `detector` crate's Gaussian mixtures,
//! quickest-change detectors, calibration and evaluation, for prediction errors
//! computed in Python (a PyTorch model's, say).
//!
//! **For:** `Gaussian`, `Mixture`, `Detector` (with `run` over a NumPy array
//! without a Python call per sample), `fit`, `evaluate`, `calibrate` and
//! `moments`, with the same numbers as the `oodwatch` command line for the same
//! seeds.
//!
//! **Not for:** traffic, predictors or the closed loop: those stay in the Rust
//! workspace and its command line. The Python layer (`python/oodwatch/`) only
//! re-exports this module and ships its type stubs.

mod analysis;
mod errors;
mod models;
mod stream_detector;

use pyo3::prelude::*;

/// The compiled part of the `oodwatch` package.
#[pymodule]
fn _oodwatch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<models::Gaussian>()?;
    m.add_class::<models::Mixture>()?;
    m.add_class::<stream_detector::Detector>()?;
    m.add_function(wrap_pyfunction!(analysis::fit, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::moments, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
