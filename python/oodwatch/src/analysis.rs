//! `fit`, `evaluate`, `calibrate` and `moments`: the command line's `fit`,
//! `evaluate`, `calibrate` and `moments`, with the same defaults and numbers.

use detector::{
    Cusum, DetectorKind, Estimate, FitOptions, Law, McOptions, Pool, Quadrature, correctness,
    kl_divergence, select_k,
};
use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::value_error;
use crate::models::{Candidate, Gaussian, Mixture, model};
use crate::stream_detector::{build, kind_of, options};

const DEFAULT_TRIALS: usize = 10_000;
const DEFAULT_SEED: u64 = 42;
const DEFAULT_MAX_LEN: u64 = 100_000;

/// The values of an array-like, as a vector.
fn values_of(values: &PyArrayLike1<'_, f64, AllowTypeChange>) -> Vec<f64> {
    values.as_array().iter().copied().collect()
}

/// The law generating data: a model, or recorded values resampled (an array-like).
fn law(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Law> {
    if obj.extract::<PyRef<'_, Gaussian>>().is_ok() || obj.extract::<PyRef<'_, Mixture>>().is_ok() {
        return model(obj, what).map(Law::Mixture);
    }
    let values: PyArrayLike1<'_, f64, AllowTypeChange> = obj.extract()?;
    Pool::new(values_of(&values))
        .map(Law::Empirical)
        .map_err(value_error)
}

fn mc(trials: usize, seed: u64, max_len: u64) -> McOptions {
    McOptions {
        trials,
        seed,
        max_len,
    }
}

fn estimate<'py>(py: Python<'py>, e: &Estimate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mean", e.mean)?;
    d.set_item("stderr", e.stderr)?;
    d.set_item("censored", e.censored)?;
    d.set_item("trials", e.trials)?;
    Ok(d)
}

fn quadrature<'py>(py: Python<'py>, q: Quadrature) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("value", q.value)?;
    d.set_item("error", q.error)?;
    Ok(d)
}

/// Fits Gaussian mixtures with K = 1..=max_k components to `values` by seeded EM
/// and returns the one with the smallest BIC (its `bic_table` lists every K).
#[pyfunction]
#[pyo3(signature = (values, max_k=4, *, restarts=None, seed=None))]
pub fn fit(
    values: PyArrayLike1<'_, f64, AllowTypeChange>,
    max_k: usize,
    restarts: Option<usize>,
    seed: Option<u64>,
) -> PyResult<Mixture> {
    let defaults = FitOptions::default();
    let options = FitOptions {
        restarts: restarts.unwrap_or(defaults.restarts),
        seed: seed.unwrap_or(defaults.seed),
        ..defaults
    };
    let data = values_of(&values);
    let selection = select_k(&data, max_k, &options).map_err(value_error)?;
    let candidates = selection
        .candidates
        .iter()
        .map(|(k, f)| Candidate {
            k: *k,
            log_likelihood: f.log_likelihood,
            bic: f.bic,
            converged: f.converged,
        })
        .collect();
    Ok(Mixture {
        inner: selection.best.gmm,
        candidates: Some(candidates),
    })
}

/// Monte Carlo mean time to false alarm and worst average detection delay of the
/// detector `kind` at `threshold`: `{"threshold", "mtfa": {...}, "wadd": {...}}`,
/// each estimate with `mean`, `stderr`, `censored`, `trials`. Data come from
/// `actual_pre` and `actual_post` (a model, or an array of values resampled;
/// default: `pre` and `post`).
#[pyfunction]
#[pyo3(signature = (kind, pre, post=None, *, threshold, trials=DEFAULT_TRIALS, seed=DEFAULT_SEED,
    max_len=DEFAULT_MAX_LEN, actual_pre=None, actual_post=None, kappa=None, window=None, bins=None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    kind: &str,
    pre: &Bound<'py, PyAny>,
    post: Option<&Bound<'py, PyAny>>,
    threshold: f64,
    trials: usize,
    seed: u64,
    max_len: u64,
    actual_pre: Option<&Bound<'py, PyAny>>,
    actual_post: Option<&Bound<'py, PyAny>>,
    kappa: Option<&Bound<'py, PyAny>>,
    window: Option<usize>,
    bins: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let det = build(kind, pre, post, threshold, kappa, window, bins)?;
    let pre_law = law(actual_pre.unwrap_or(pre), "actual_pre")?;
    let post_law = match (actual_post, post) {
        (Some(l), _) | (None, Some(l)) => law(l, "actual_post")?,
        (None, None) => {
            return Err(value_error(
                "the post-change law is needed: give post or actual_post",
            ));
        }
    };
    let options = mc(trials, seed, max_len);
    let eval = py
        .detach(|| detector::evaluate(&det, &pre_law, &post_law, &options))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("detector", kind_of(kind)?.name())?;
    d.set_item("threshold", eval.threshold)?;
    d.set_item("mtfa", estimate(py, &eval.mtfa)?)?;
    d.set_item("wadd", estimate(py, &eval.wadd)?)?;
    Ok(d)
}

/// The threshold of the detector `kind` whose Monte Carlo mean time to false
/// alarm under `actual_pre` (a model or an array of values; default `pre`) is
/// `mtfa` samples: `{"threshold", "target", "mtfa": {...}}`.
#[pyfunction]
#[pyo3(signature = (kind, pre, post=None, *, mtfa, trials=DEFAULT_TRIALS, seed=DEFAULT_SEED,
    max_len=DEFAULT_MAX_LEN, actual_pre=None, kappa=None, window=None, bins=None))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    kind: &str,
    pre: &Bound<'py, PyAny>,
    post: Option<&Bound<'py, PyAny>>,
    mtfa: f64,
    trials: usize,
    seed: u64,
    max_len: u64,
    actual_pre: Option<&Bound<'py, PyAny>>,
    kappa: Option<&Bound<'py, PyAny>>,
    window: Option<usize>,
    bins: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let det = build(kind, pre, post, 0.0, kappa, window, bins)?;
    let pre_law = law(actual_pre.unwrap_or(pre), "actual_pre")?;
    let options = mc(trials, seed, max_len);
    let cal = py
        .detach(|| detector::calibrate(&det, &pre_law, mtfa, &options))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("detector", kind_of(kind)?.name())?;
    d.set_item("target", cal.target)?;
    d.set_item("threshold", cal.threshold)?;
    d.set_item("mtfa", estimate(py, &cal.mtfa)?)?;
    Ok(d)
}

/// E[log L] and its variance before and after the change for each CUSUM variant,
/// whether it meets the paper's correctness criterion (Definition 1), and the KL
/// divergences: `{"mix": {...}, "sinmix": ..., "single": ..., "robust": ...,
/// "kl": {"g_f", "f_g"}}`. `actual_post` is the law that really follows the
/// change (default `post`).
#[pyfunction]
#[pyo3(signature = (pre, post, *, actual_post=None, kappa=None))]
pub fn moments<'py>(
    py: Python<'py>,
    pre: &Bound<'py, PyAny>,
    post: &Bound<'py, PyAny>,
    actual_post: Option<&Bound<'py, PyAny>>,
    kappa: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let f = model(pre, "pre")?;
    let g = model(post, "post")?;
    let actual = actual_post.map_or(Ok(g.clone()), |a| model(a, "actual_post"))?;
    let kappa = options(kappa, None, None)?.kappa;
    let out = PyDict::new(py);
    for kind in DetectorKind::ALL.into_iter().filter(|k| k.is_cusum()) {
        let cusum = match kind {
            DetectorKind::Mix => Cusum::mix(&f, &g, 0.0),
            DetectorKind::Sinmix => Cusum::sinmix(&f, &g, 0.0),
            DetectorKind::Single => Cusum::single(&f, &g, 0.0),
            _ => Cusum::robust(&f, kappa, 0.0),
        }
        .map_err(value_error)?;
        let c = correctness(cusum.log_likelihood_ratio(), &f, &actual);
        let row = PyDict::new(py);
        row.set_item("pre_mean", quadrature(py, c.pre.mean)?)?;
        row.set_item("pre_variance", quadrature(py, c.pre.variance)?)?;
        row.set_item("post_mean", quadrature(py, c.post.mean)?)?;
        row.set_item("post_variance", quadrature(py, c.post.variance)?)?;
        row.set_item("correct", c.is_correct())?;
        out.set_item(kind.name(), row)?;
    }
    let kl = PyDict::new(py);
    kl.set_item("g_f", quadrature(py, kl_divergence(&actual, &f))?)?;
    kl.set_item("f_g", quadrature(py, kl_divergence(&f, &g))?)?;
    out.set_item("kl", kl)?;
    Ok(out)
}
