//! The library's errors as Python exceptions.

use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// A `ValueError` carrying the library's message.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}
