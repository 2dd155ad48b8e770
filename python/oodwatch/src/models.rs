//! `Gaussian` and `Mixture`: the pre- and post-change models.

use detector::Gmm;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;

/// A Gaussian law N(mean, sd²).
#[pyclass(module = "oodwatch", frozen)]
#[derive(Clone)]
pub struct Gaussian {
    pub(crate) inner: detector::Gaussian,
}

#[pymethods]
impl Gaussian {
    /// A Gaussian with this mean and standard deviation (finite, sd > 0).
    #[new]
    fn new(mean: f64, sd: f64) -> PyResult<Self> {
        detector::Gaussian::new(mean, sd)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// The mean.
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }

    /// The standard deviation.
    #[getter]
    fn sd(&self) -> f64 {
        self.inner.sd()
    }

    /// The density at `x`.
    fn pdf(&self, x: f64) -> f64 {
        self.inner.pdf(x)
    }

    fn __repr__(&self) -> String {
        format!("Gaussian({}, {})", self.inner.mean(), self.inner.sd())
    }
}

/// One row of a fit's BIC table.
#[derive(Clone)]
pub(crate) struct Candidate {
    pub(crate) k: usize,
    pub(crate) log_likelihood: f64,
    pub(crate) bic: f64,
    pub(crate) converged: bool,
}

/// A Gaussian mixture: `(weight, mean, sd)` components, weights summing to 1.
#[pyclass(module = "oodwatch", frozen)]
#[derive(Clone)]
pub struct Mixture {
    pub(crate) inner: Gmm,
    /// The BIC table of the fit that chose this mixture, if it came from `fit`.
    pub(crate) candidates: Option<Vec<Candidate>>,
}

impl Mixture {
    pub(crate) fn of(inner: Gmm) -> Self {
        Self {
            inner,
            candidates: None,
        }
    }
}

#[pymethods]
impl Mixture {
    /// A mixture of `(weight, mean, sd)` components.
    #[new]
    fn new(components: Vec<(f64, f64, f64)>) -> PyResult<Self> {
        let gaussians = components
            .into_iter()
            .map(|(w, mean, sd)| detector::Gaussian::new(mean, sd).map(|g| (w, g)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(value_error)?;
        Gmm::new(gaussians).map(Self::of).map_err(value_error)
    }

    /// A mixture in the command line's spelling: `normal:MEAN,SD` or
    /// `gmm:W,MEAN,SD;W,MEAN,SD[;...]`.
    #[staticmethod]
    fn parse(spec: &str) -> PyResult<Self> {
        detector::spec::parse_model(spec)
            .map(Self::of)
            .map_err(value_error)
    }

    /// The components, as `(weight, mean, sd)`.
    #[getter]
    fn components(&self) -> Vec<(f64, f64, f64)> {
        self.inner
            .components()
            .iter()
            .map(|c| (c.weight, c.gaussian.mean(), c.gaussian.sd()))
            .collect()
    }

    /// The number of components.
    #[getter]
    fn k(&self) -> usize {
        self.inner.k()
    }

    /// The mean.
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }

    /// The standard deviation.
    #[getter]
    fn sd(&self) -> f64 {
        self.inner.variance().sqrt()
    }

    /// The density at `x`.
    fn pdf(&self, x: f64) -> f64 {
        self.inner.pdf(x)
    }

    /// The command line's spelling of this mixture (for `--pre` and `--post`).
    #[getter]
    fn spec(&self) -> String {
        detector::spec::format_model(&self.inner)
    }

    /// The BIC table of the fit that chose this mixture (one dict per K tried:
    /// `k`, `log_likelihood`, `bic`, `converged`), or `None`.
    #[getter]
    fn bic_table<'py>(&self, py: Python<'py>) -> PyResult<Option<Vec<Bound<'py, PyDict>>>> {
        let Some(candidates) = &self.candidates else {
            return Ok(None);
        };
        candidates
            .iter()
            .map(|c| {
                let row = PyDict::new(py);
                row.set_item("k", c.k)?;
                row.set_item("log_likelihood", c.log_likelihood)?;
                row.set_item("bic", c.bic)?;
                row.set_item("converged", c.converged)?;
                Ok(row)
            })
            .collect::<PyResult<Vec<_>>>()
            .map(Some)
    }

    fn __repr__(&self) -> String {
        let parts: Vec<String> = self
            .components()
            .iter()
            .map(|(w, m, s)| format!("({w}, {m}, {s})"))
            .collect();
        format!("Mixture([{}])", parts.join(", "))
    }
}

/// The mixture `obj` stands for: a `Gaussian` (one component) or a `Mixture`.
pub(crate) fn model(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Gmm> {
    if let Ok(g) = obj.extract::<PyRef<'_, Gaussian>>() {
        return Ok(Gmm::single(g.inner));
    }
    if let Ok(m) = obj.extract::<PyRef<'_, Mixture>>() {
        return Ok(m.inner.clone());
    }
    Err(PyTypeError::new_err(format!(
        "{what} must be a Gaussian or a Mixture, not {}",
        obj.get_type().name()?
    )))
}
