//! Expectation-maximisation fits of Gaussian mixtures, and BIC model selection.
//!
//! Each fit starts from k-means++-style seeds (the first centre uniform, the next
//! ones drawn with probability proportional to the squared distance to the nearest
//! centre chosen so far), runs EM until the log-likelihood gains less than
//! `tolerance × (1 + |ℓ|)` or `max_iterations` is reached, and keeps the best of
//! `restarts` seeded attempts. Variances never fall below `variance_floor` times the
//! data's variance, so a component cannot collapse on one point and produce NaN.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::{FitError, Gaussian, Gmm, ModelError};

/// A component whose responsibilities sum to less than this share of the data has
/// emptied; it restarts with this weight.
const EMPTIED_WEIGHT: f64 = 1e-9;

/// Settings of an EM fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Independent seeded starts; the best log-likelihood wins.
    pub restarts: usize,
    /// EM iteration cap per start.
    pub max_iterations: usize,
    /// Relative log-likelihood gain below which EM stops.
    pub tolerance: f64,
    /// Smallest component variance, as a fraction of the data's variance.
    pub variance_floor: f64,
    /// Seed of the first start; start `r` uses `seed + r`.
    pub seed: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            restarts: 5,
            max_iterations: 500,
            tolerance: 1e-9,
            variance_floor: 1e-6,
            seed: 42,
        }
    }
}

/// The result of fitting one K.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted mixture, components sorted by mean.
    pub gmm: Gmm,
    /// Total log-likelihood of the data under `gmm`.
    pub log_likelihood: f64,
    /// Bayesian information criterion `−2ℓ + p ln n` (smaller is better).
    pub bic: f64,
    /// EM iterations of the winning start.
    pub iterations: usize,
    /// Whether the winning start met the tolerance before the cap.
    pub converged: bool,
}

/// The outcome of choosing K by BIC.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The fit with the smallest BIC.
    pub best: Fit,
    /// Every K tried, in order, with its fit.
    pub candidates: Vec<(usize, Fit)>,
}

/// Free parameters of a K-component univariate mixture: K means, K variances and
/// K − 1 weights.
pub fn parameter_count(k: usize) -> usize {
    3 * k - 1
}

/// Fits a `k`-component mixture to `data`.
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::NoSpread`], [`FitError::TooFewPoints`] (fewer
/// points than parameters) or [`FitError::BadOptions`].
pub fn fit_gmm(data: &[f64], k: usize, options: &FitOptions) -> Result<Fit, FitError> {
    let stats = check_data(data, k, options)?;
    let mut rng = Pcg64Mcg::seed_from_u64(options.seed);
    let mut best = em(data, k, &stats, options, &mut rng)?;
    for restart in 1..options.restarts {
        let mut rng = Pcg64Mcg::seed_from_u64(options.seed.wrapping_add(restart as u64));
        let fit = em(data, k, &stats, options, &mut rng)?;
        if fit.log_likelihood > best.log_likelihood {
            best = fit;
        }
    }
    Ok(best)
}

/// Fits K = 1..=`max_k` and picks the smallest BIC. K values with fewer points
/// than parameters are skipped; K = 1 is always tried.
///
/// # Errors
/// As [`fit_gmm`] for K = 1, and [`FitError::BadOptions`] when `max_k` is zero.
pub fn select_k(data: &[f64], max_k: usize, options: &FitOptions) -> Result<Selection, FitError> {
    if max_k == 0 {
        return Err(FitError::BadOptions(
            "the largest K must be at least 1".into(),
        ));
    }
    let mut best = fit_gmm(data, 1, options)?;
    let mut candidates = vec![(1, best.clone())];
    for k in 2..=max_k {
        match fit_gmm(data, k, options) {
            Ok(fit) => {
                if fit.bic.total_cmp(&best.bic).is_lt() {
                    best = fit.clone();
                }
                candidates.push((k, fit));
            }
            Err(FitError::TooFewPoints { .. }) => break,
            Err(e) => return Err(e),
        }
    }
    Ok(Selection { best, candidates })
}

struct DataStats {
    mean: f64,
    variance: f64,
}

fn check_data(data: &[f64], k: usize, options: &FitOptions) -> Result<DataStats, FitError> {
    if k == 0 {
        return Err(FitError::BadOptions("K must be at least 1".into()));
    }
    if options.restarts == 0 || options.max_iterations == 0 {
        return Err(FitError::BadOptions(
            "restarts and iterations must be at least 1".into(),
        ));
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(FitError::BadOptions(format!(
            "tolerance must be > 0, got {}",
            options.tolerance
        )));
    }
    if !(options.variance_floor.is_finite() && options.variance_floor > 0.0) {
        return Err(FitError::BadOptions(format!(
            "variance floor must be > 0, got {}",
            options.variance_floor
        )));
    }
    if let Some((index, &value)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FitError::NonFinite { index, value });
    }
    let parameters = parameter_count(k);
    if data.len() < parameters.max(2) {
        return Err(FitError::TooFewPoints {
            points: data.len(),
            k,
            parameters,
        });
    }
    let n = data.len() as f64;
    let mean = data.iter().sum::<f64>() / n;
    let variance = data.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    if variance <= 0.0 || data.iter().all(|&x| x == data[0]) {
        return Err(FitError::NoSpread(data.len()));
    }
    if !(mean.is_finite() && variance.is_finite()) {
        return Err(FitError::SpreadOverflow);
    }
    Ok(DataStats { mean, variance })
}

/// Parameters during EM, one entry per component.
struct Params {
    weight: Vec<f64>,
    mean: Vec<f64>,
    variance: Vec<f64>,
}

fn em(
    data: &[f64],
    k: usize,
    stats: &DataStats,
    options: &FitOptions,
    rng: &mut Pcg64Mcg,
) -> Result<Fit, FitError> {
    let floor = options.variance_floor * stats.variance;
    let mut p = seed_kmeans_pp(data, k, stats, floor, rng);
    let n = data.len();
    let mut resp = vec![0.0; n * k];
    let mut log_likelihood = f64::NEG_INFINITY;
    let mut iterations = 0;
    let mut converged = false;
    for _ in 0..options.max_iterations {
        iterations += 1;
        let ll = e_step(data, &p, &mut resp);
        m_step(data, &resp, stats, floor, &mut p);
        let gain = ll - log_likelihood;
        log_likelihood = ll;
        if gain.abs() <= options.tolerance * (1.0 + ll.abs()) {
            converged = true;
            break;
        }
    }
    let gmm = to_gmm(&p)?;
    // The log-likelihood of the final parameters, not of the ones before the last M-step.
    log_likelihood = data.iter().map(|&x| gmm.ln_pdf(x)).sum();
    let bic = -2.0 * log_likelihood + parameter_count(k) as f64 * (n as f64).ln();
    Ok(Fit {
        gmm,
        log_likelihood,
        bic,
        iterations,
        converged,
    })
}

fn seed_kmeans_pp(
    data: &[f64],
    k: usize,
    stats: &DataStats,
    floor: f64,
    rng: &mut Pcg64Mcg,
) -> Params {
    let mut centres = vec![data[rng.random_range(0..data.len())]];
    let mut nearest: Vec<f64> = data.iter().map(|x| (x - centres[0]).powi(2)).collect();
    while centres.len() < k {
        let total: f64 = nearest.iter().sum();
        let next = if total > 0.0 {
            let mut u = rng.random::<f64>() * total;
            let mut pick = data.len() - 1;
            for (i, d) in nearest.iter().enumerate() {
                if u < *d {
                    pick = i;
                    break;
                }
                u -= d;
            }
            data[pick]
        } else {
            data[rng.random_range(0..data.len())]
        };
        for (d, x) in nearest.iter_mut().zip(data) {
            *d = d.min((x - next).powi(2));
        }
        centres.push(next);
    }
    // Hard assignment to the nearest seed gives the starting weights and variances.
    let mut count = vec![0.0; k];
    let mut sum = vec![0.0; k];
    let mut sumsq = vec![0.0; k];
    for &x in data {
        // The nearest centre; the first of equally near ones.
        let mut j = 0;
        for a in 1..k {
            if (x - centres[a])
                .abs()
                .total_cmp(&(x - centres[j]).abs())
                .is_lt()
            {
                j = a;
            }
        }
        count[j] += 1.0;
        sum[j] += x;
        sumsq[j] += x * x;
    }
    let n = data.len() as f64;
    let mut p = Params {
        weight: vec![0.0; k],
        mean: vec![0.0; k],
        variance: vec![0.0; k],
    };
    for j in 0..k {
        if count[j] > 0.0 {
            let m = sum[j] / count[j];
            p.weight[j] = count[j] / n;
            p.mean[j] = m;
            p.variance[j] = (sumsq[j] / count[j] - m * m).max(floor);
        } else {
            p.weight[j] = 1.0 / n;
            p.mean[j] = centres[j];
            p.variance[j] = stats.variance;
        }
    }
    normalise(&mut p.weight);
    if k == 1 {
        p.mean[0] = stats.mean;
        p.variance[0] = stats.variance.max(floor);
    }
    p
}

fn e_step(data: &[f64], p: &Params, resp: &mut [f64]) -> f64 {
    let k = p.weight.len();
    let offsets: Vec<f64> = (0..k)
        .map(|j| p.weight[j].ln() - 0.5 * p.variance[j].ln() - crate::gaussian::HALF_LN_2PI)
        .collect();
    let mut ll = 0.0;
    for (i, &x) in data.iter().enumerate() {
        let row = &mut resp[i * k..(i + 1) * k];
        let mut m = f64::NEG_INFINITY;
        for j in 0..k {
            let d = x - p.mean[j];
            row[j] = offsets[j] - 0.5 * d * d / p.variance[j];
            m = m.max(row[j]);
        }
        let mut s = 0.0;
        for r in row.iter_mut() {
            *r = (*r - m).exp();
            s += *r;
        }
        for r in row.iter_mut() {
            *r /= s;
        }
        ll += m + s.ln();
    }
    ll
}

fn m_step(data: &[f64], resp: &[f64], stats: &DataStats, floor: f64, p: &mut Params) {
    let k = p.weight.len();
    let n = data.len() as f64;
    for j in 0..k {
        let mut nk = 0.0;
        let mut sum = 0.0;
        for (i, &x) in data.iter().enumerate() {
            let r = resp[i * k + j];
            nk += r;
            sum += r * x;
        }
        if nk < EMPTIED_WEIGHT * n {
            // An emptied component restarts broad, at the data mean, with a tiny weight.
            p.weight[j] = EMPTIED_WEIGHT;
            p.mean[j] = stats.mean;
            p.variance[j] = stats.variance;
            continue;
        }
        let mean = sum / nk;
        let var = data
            .iter()
            .enumerate()
            .map(|(i, &x)| resp[i * k + j] * (x - mean).powi(2))
            .sum::<f64>()
            / nk;
        p.weight[j] = nk / n;
        p.mean[j] = mean;
        p.variance[j] = var.max(floor);
    }
    normalise(&mut p.weight);
}

fn normalise(w: &mut [f64]) {
    let total: f64 = w.iter().sum();
    for x in w {
        *x /= total;
    }
}

/// The mixture of the final parameters; [`FitError::Numerical`] when the data's scale
/// drove a mean, a variance or a weight out of the representable range.
fn to_gmm(p: &Params) -> Result<Gmm, FitError> {
    let mut parts: Vec<(f64, Gaussian)> = (0..p.weight.len())
        .map(|j| Ok((p.weight[j], Gaussian::new(p.mean[j], p.variance[j].sqrt())?)))
        .collect::<Result<_, ModelError>>()
        .map_err(FitError::Numerical)?;
    parts.sort_by(|a, b| a.1.mean().total_cmp(&b.1.mean()));
    Gmm::new(parts).map_err(FitError::Numerical)
}
