//! The errors of this crate: a missing environment says what is missing and the
//! command that installs it; a Python exception keeps its type, message and
//! traceback text. Every message is one line; the traceback is reached through
//! [`PythonError::traceback`], also from the `sim::BackendError` a backend returns
//! (see [`PythonError::find`]).

use std::error::Error;
use std::fmt;

use pyo3::types::{PyAnyMethods, PyTracebackMethods, PyTypeMethods};
use pyo3::{PyErr, Python};

/// An error of the Python bridge.
#[derive(Clone, Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BridgeError {
    /// Something the backends need is not installed.
    #[error("missing {what}; install it with `{fix}`")]
    Missing {
        /// What is missing (the environment, a package, a SUMO tool).
        what: String,
        /// The command that installs it.
        fix: String,
    },
    /// The environment exists but cannot be used by this build.
    #[error("unusable Python environment {venv}: {reason}; recreate it with `{fix}`")]
    Unusable {
        /// The environment's folder.
        venv: String,
        /// Why.
        reason: String,
        /// The command that recreates it.
        fix: String,
    },
    /// A Python call raised.
    #[error(transparent)]
    Python(#[from] PythonError),
    /// A SUMO tool run as a program failed.
    #[error("{tool} failed ({status}): {stderr}")]
    Tool {
        /// The program.
        tool: String,
        /// Its exit status.
        status: String,
        /// The end of what it printed on stderr.
        stderr: String,
    },
    /// A backend the bridge does not run (it runs sumo and highway-env).
    #[error("`{kind}` is not a Python backend; the bridge runs sumo and highway-env")]
    NotPython {
        /// The backend asked for.
        kind: sim::BackendKind,
    },
    /// A backend was stepped or read before `reset` started its simulation.
    #[error("the {backend} simulation has not been started (reset it with a scenario first)")]
    NotStarted {
        /// The backend.
        backend: &'static str,
    },
    /// A file could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A planned vehicle is not in the simulation after the first step.
    #[error("vehicle {agent} was not inserted at its start position")]
    NotInserted {
        /// The vehicle's id.
        agent: u32,
    },
    /// The backend's simulation was closed under it: libsumo runs one simulation
    /// per process, and another SUMO backend of this thread was reset.
    #[error(
        "the simulation was closed: another SUMO backend of this thread was reset \
         (libsumo runs one simulation per process)"
    )]
    SimulationTakenOver,
}

impl BridgeError {
    /// The Python exception, when this error is one.
    pub fn python(&self) -> Option<&PythonError> {
        match self {
            BridgeError::Python(e) => Some(e),
            _ => None,
        }
    }

    /// As a backend's error ([`sim::BackendError::External`], with this error as
    /// its source).
    pub fn into_backend(self, backend: &'static str) -> sim::BackendError {
        sim::BackendError::external(backend, self)
    }
}

/// A Python exception, as text: what was being done, the exception's type and
/// message, and the formatted traceback. Its message is one line (the traceback is
/// not in it: see [`PythonError::traceback`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PythonError {
    context: String,
    exception: String,
    message: String,
    traceback: String,
}

impl PythonError {
    /// An exception of type `exception` with `str(exception)` = `message` and the
    /// formatted `traceback` (empty when there is none), raised while doing
    /// `context`.
    pub(crate) fn new(context: &str, exception: &str, message: String, traceback: String) -> Self {
        PythonError {
            context: context.to_owned(),
            exception: exception.to_owned(),
            message,
            traceback,
        }
    }

    /// Captures `err` raised while doing `context`.
    pub fn from_pyerr(py: Python<'_>, err: &PyErr, context: &str) -> PythonError {
        let exception = err
            .get_type(py)
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "<unknown exception>".to_owned());
        let message = err
            .value(py)
            .str()
            .map(|s| s.to_string())
            .unwrap_or_default();
        let traceback = err
            .traceback(py)
            .and_then(|tb| tb.format().ok())
            .unwrap_or_default();
        PythonError::new(context, &exception, message, traceback)
    }

    /// What the bridge was doing (`libsumo.simulationStep`, …).
    pub fn context(&self) -> &str {
        &self.context
    }

    /// The exception type's name (`TraCIException`, `KeyError`, …).
    pub fn exception(&self) -> &str {
        &self.exception
    }

    /// `str(exception)`, as Python gave it (possibly several lines).
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The formatted traceback (`Traceback (most recent call last): …`, several
    /// lines), when Python gave one.
    pub fn traceback(&self) -> Option<&str> {
        (!self.traceback.is_empty()).then_some(self.traceback.as_str())
    }

    /// The Python exception behind `err`: `err` itself or the first error of its
    /// [`source`](Error::source) chain that is a [`PythonError`] or a
    /// [`BridgeError::Python`]. This reaches the exception behind the
    /// `sim::BackendError` of a Python backend, and behind errors wrapping that.
    pub fn find<'a>(err: &'a (dyn Error + 'static)) -> Option<&'a PythonError> {
        let mut next = Some(err);
        while let Some(e) = next {
            if let Some(p) = e.downcast_ref::<PythonError>() {
                return Some(p);
            }
            if let Some(p) = e
                .downcast_ref::<BridgeError>()
                .and_then(BridgeError::python)
            {
                return Some(p);
            }
            next = e.source();
        }
        None
    }
}

impl fmt::Display for PythonError {
    /// `Python error in CONTEXT: TYPE: MESSAGE`, on one line (a message of several
    /// lines is joined with spaces).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Python error in {}: {}", self.context, self.exception)?;
        let mut lines = self
            .message
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty());
        if let Some(first) = lines.next() {
            write!(f, ": {first}")?;
            for line in lines {
                write!(f, " {line}")?;
            }
        }
        Ok(())
    }
}

impl Error for PythonError {}

/// Turns a `PyResult` into a bridge result, naming what was being done.
pub(crate) trait PyContext<T> {
    /// Maps the error to [`BridgeError::Python`].
    fn py_context(self, py: Python<'_>, context: &str) -> Result<T, BridgeError>;
}

impl<T> PyContext<T> for Result<T, PyErr> {
    fn py_context(self, py: Python<'_>, context: &str) -> Result<T, BridgeError> {
        self.map_err(|e| BridgeError::Python(PythonError::from_pyerr(py, &e, context)))
    }
}
