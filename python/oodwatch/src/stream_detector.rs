//! `Detector`: one detector over a stream, sample by sample or an array at a time.

use detector::{AnyDetector, Detector as _, DetectorKind, DetectorOptions, Gmm, Kappa};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::value_error;
use crate::models::model;

/// A quickest-change detector at a threshold.
///
/// `kind` is one of `mix`, `sinmix`, `single`, `robust`, `zscore`, `chisquare`.
/// The statistic never depends on the threshold, and the detector keeps updating
/// after an alarm: call `reset()` to start again. Non-finite samples are ignored.
#[pyclass(module = "oodwatch")]
pub struct Detector {
    inner: AnyDetector,
    /// Whether the last update alarmed.
    last_alarm: bool,
}

/// The detector options of the keyword arguments (`None`: the library's default).
pub(crate) fn options(
    kappa: Option<&Bound<'_, PyAny>>,
    window: Option<usize>,
    bins: Option<usize>,
) -> PyResult<DetectorOptions> {
    let defaults = DetectorOptions::default();
    Ok(DetectorOptions {
        kappa: match kappa {
            None => defaults.kappa,
            Some(k) => kappa_of(k)?,
        },
        window: window.unwrap_or(defaults.window),
        bins,
    })
}

/// κ from a number (in the units of the observations) or a string `"Nsd"` (N
/// pre-change standard deviations).
fn kappa_of(k: &Bound<'_, PyAny>) -> PyResult<Kappa> {
    let (value, kappa) = if let Ok(text) = k.extract::<String>() {
        let n = text.strip_suffix("sd").ok_or_else(|| {
            PyValueError::new_err(format!(
                "kappa '{text}' must be a number or 'Nsd' (N pre-change sds)"
            ))
        })?;
        let v: f64 = n
            .trim()
            .parse()
            .map_err(|_| PyValueError::new_err(format!("kappa '{text}' is not 'Nsd'")))?;
        (v, Kappa::PreSd(v))
    } else {
        let v: f64 = k.extract()?;
        (v, Kappa::Absolute(v))
    };
    if !(value.is_finite() && value > 0.0) {
        return Err(PyValueError::new_err(format!(
            "kappa must be > 0, got {value}"
        )));
    }
    Ok(kappa)
}

/// The detector kind named `kind`.
pub(crate) fn kind_of(kind: &str) -> PyResult<DetectorKind> {
    kind.parse::<DetectorKind>().map_err(value_error)
}

/// The assumed post-change model: given, or (for the detectors that ignore it)
/// the pre-change one.
pub(crate) fn assumed_post(
    kind: DetectorKind,
    pre: &Gmm,
    post: Option<&Bound<'_, PyAny>>,
) -> PyResult<Gmm> {
    match (post, kind) {
        (Some(g), _) => model(g, "post"),
        (None, DetectorKind::Mix | DetectorKind::Sinmix | DetectorKind::Single) => Err(
            PyValueError::new_err(format!("post is required by the {kind} detector")),
        ),
        (None, _) => Ok(pre.clone()),
    }
}

/// The detector of the keyword arguments.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    kind: &str,
    pre: &Bound<'_, PyAny>,
    post: Option<&Bound<'_, PyAny>>,
    threshold: f64,
    kappa: Option<&Bound<'_, PyAny>>,
    window: Option<usize>,
    bins: Option<usize>,
) -> PyResult<AnyDetector> {
    let kind = kind_of(kind)?;
    let f = model(pre, "pre")?;
    let g = assumed_post(kind, &f, post)?;
    let options = options(kappa, window, bins)?;
    AnyDetector::build(kind, &f, &g, &options, threshold).map_err(value_error)
}

#[pymethods]
impl Detector {
    /// The detector `kind` for the pre-change model `pre` and the assumed
    /// post-change model `post` (needed by mix, sinmix and single), alarming at
    /// `threshold`. `kappa` is the robust CUSUM's minimum shift (a number, or
    /// `"Nsd"`; default `"1sd"`), `window` the baselines' window (default 30),
    /// `bins` the Chi-square bins (default window / 5, clamped to 2..=10).
    #[new]
    #[pyo3(signature = (kind, *, pre, post=None, threshold, kappa=None, window=None, bins=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: &str,
        pre: &Bound<'_, PyAny>,
        post: Option<&Bound<'_, PyAny>>,
        threshold: f64,
        kappa: Option<&Bound<'_, PyAny>>,
        window: Option<usize>,
        bins: Option<usize>,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: build(kind, pre, post, threshold, kappa, window, bins)?,
            last_alarm: false,
        })
    }

    /// Feeds one sample; returns whether the statistic is past the threshold now.
    fn update(&mut self, x: f64) -> bool {
        self.last_alarm = self.inner.update(x).alarm;
        self.last_alarm
    }

    /// Feeds every sample of `values` (anything NumPy turns into a 1-D float64
    /// array) and returns the statistic after each, as calling `update` sample by
    /// sample would, without a Python call per sample.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        values: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let values = values.as_array();
        let mut out = Vec::with_capacity(values.len());
        let inner = &mut self.inner;
        let alarm = match values.as_slice() {
            Some(slice) => py.detach(|| inner.run_into(slice, &mut out)),
            None => {
                let owned: Vec<f64> = values.iter().copied().collect();
                inner.run_into(&owned, &mut out)
            }
        };
        if !out.is_empty() {
            self.last_alarm = alarm;
        }
        Ok(PyArray1::from_vec(py, out))
    }

    /// Returns to the initial state (statistic at its reset value, windows empty).
    fn reset(&mut self) {
        self.inner.reset();
        self.last_alarm = false;
    }

    /// The current statistic (W_t for the CUSUMs, |z_t|, χ²_t).
    #[getter]
    fn statistic(&self) -> f64 {
        self.inner.statistic()
    }

    /// Whether the last update alarmed (River's name for it).
    #[getter]
    fn drift_detected(&self) -> bool {
        self.last_alarm
    }

    /// The alarm threshold.
    #[getter]
    fn threshold(&self) -> f64 {
        self.inner.threshold()
    }

    /// The detector's kind: `mix`, `sinmix`, `single`, `robust`, `zscore` or
    /// `chisquare`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.name()
    }

    /// Non-finite samples ignored since the last reset.
    #[getter]
    fn skipped(&self) -> u64 {
        self.inner.skipped()
    }

    /// Samples needed after a reset before the statistic means anything (0 for
    /// the CUSUMs, the window for the baselines).
    #[getter]
    fn warm_up(&self) -> usize {
        self.inner.warm_up()
    }

    fn __repr__(&self) -> String {
        format!(
            "Detector('{}', threshold={}, statistic={})",
            self.inner.name(),
            self.inner.threshold(),
            self.inner.statistic()
        )
    }
}
