//! What the paper computes from the fitted mixtures alone: the KL terms and the
//! Definition 1 signs (Tables 2–3), E[log L] and its variance (Tables 8–9).

use crate::output::QuadratureJson as Value;
use detector::{
    Cusum, DetectorKind, FitOptions, Gmm, correctness, fit_gmm, kl_divergence, select_k,
};
use serde::Serialize;

/// One mixture component as reported.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ComponentJson {
    /// Weight.
    pub weight: f64,
    /// Mean (m).
    pub mean_m: f64,
    /// Standard deviation (m).
    pub sd_m: f64,
}

/// The components of a fitted mixture.
pub fn components(g: &Gmm) -> Vec<ComponentJson> {
    g.components()
        .iter()
        .map(|c| ComponentJson {
            weight: c.weight,
            mean_m: c.gaussian.mean(),
            sd_m: c.gaussian.sd(),
        })
        .collect()
}

/// How many mixture components the model-based part fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
pub enum Components {
    /// Two, the paper's (one when the pool cannot support two).
    #[value(name = "2")]
    #[serde(rename = "2")]
    Two,
    /// BIC's choice of K ≤ [`BIC_MAX_K`], as `run` and `batch` calibrate.
    #[value(name = "bic")]
    #[serde(rename = "bic")]
    Bic,
}

/// The largest K BIC chooses from (as the calibration of `run` and `batch`).
pub const BIC_MAX_K: usize = 3;

impl Components {
    /// The words for it in the report.
    pub fn describe(self) -> &'static str {
        match self {
            Components::Two => "two-component mixtures (the paper's)",
            Components::Bic => "mixtures of BIC's choice of K ≤ 3",
        }
    }
}

/// The fit of `values` with `components`.
pub fn fit(values: &[f64], components: Components) -> anyhow::Result<Gmm> {
    match components {
        Components::Two => fit_two(values),
        Components::Bic => Ok(select_k(values, BIC_MAX_K, &FitOptions::default())
            .map_err(|e| anyhow::anyhow!("fitting {} errors: {e}", values.len()))?
            .best
            .gmm),
    }
}

/// The paper's two-component fit (one component when the pool cannot support two).
pub fn fit_two(values: &[f64]) -> anyhow::Result<Gmm> {
    let options = FitOptions::default();
    match fit_gmm(values, 2, &options) {
        Ok(fit) => Ok(fit.gmm),
        Err(two) => fit_gmm(values, 1, &options)
            .map(|fit| fit.gmm)
            .map_err(|_| anyhow::anyhow!("fitting {} errors: {two}", values.len())),
    }
}

/// The KL divergences of Tables 2 and 3 (f, g the mixtures; f̂, ĝ their moment-matched
/// Gaussians).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct KlTerms {
    /// D(g ‖ f): Mix's post-change drift.
    pub g_f: Value,
    /// D(f ‖ g): minus Mix's pre-change drift.
    pub f_g: Value,
    /// D(g ‖ ĝ).
    pub g_ghat: Value,
    /// D(f ‖ ĝ).
    pub f_ghat: Value,
    /// D(f ‖ f̂).
    pub f_fhat: Value,
    /// D(g ‖ f̂).
    pub g_fhat: Value,
}

impl KlTerms {
    /// The terms for the pre-change mixture `f`, the assumed post-change mixture
    /// `g` (ĝ is its Gaussian) and the law `actual` that really follows the change
    /// (the first argument of the divergences "g ‖ ·").
    pub fn of(f: &Gmm, g: &Gmm, actual: &Gmm) -> Self {
        let f_hat = Gmm::single(f.moment_matched());
        let g_hat = Gmm::single(g.moment_matched());
        Self {
            g_f: kl_divergence(actual, f).into(),
            f_g: kl_divergence(f, g).into(),
            g_ghat: kl_divergence(actual, &g_hat).into(),
            f_ghat: kl_divergence(f, &g_hat).into(),
            f_fhat: kl_divergence(f, &f_hat).into(),
            g_fhat: kl_divergence(actual, &f_hat).into(),
        }
    }

    /// Table 7's closed forms of `(E_f[log L̂], E_g[log L̂])` for a CUSUM variant.
    pub fn table7(&self, kind: DetectorKind) -> Option<(f64, f64)> {
        match kind {
            DetectorKind::Mix => Some((-self.f_g.value, self.g_f.value)),
            DetectorKind::Sinmix => Some((-self.f_ghat.value, self.g_f.value - self.g_ghat.value)),
            DetectorKind::Single => Some((
                -self.f_ghat.value + self.f_fhat.value,
                self.g_fhat.value - self.g_ghat.value,
            )),
            _ => None,
        }
    }
}

/// One row of Tables 8 and 9, with Definition 1 and Table 7's closed forms.
#[derive(Debug, Clone, Serialize)]
pub struct LlrRow {
    /// CUSUM variant.
    pub detector: detector::DetectorKind,
    /// E_f[log L̂] (Table 8a).
    pub pre_mean: Value,
    /// Var_f[log L̂] (Table 9a).
    pub pre_variance: Value,
    /// E_g[log L̂] (Table 8b).
    pub post_mean: Value,
    /// Var_g[log L̂] (Table 9b).
    pub post_variance: Value,
    /// Definition 1: E_f < 0 < E_g.
    pub correct: bool,
    /// Table 7's closed form of E_f[log L̂] from the KL terms.
    pub table7_pre: f64,
    /// Table 7's closed form of E_g[log L̂].
    pub table7_post: f64,
}

/// Tables 8 and 9 for Mix, Sinmix and Single.
pub fn llr_rows(f: &Gmm, g: &Gmm, kl: &KlTerms) -> anyhow::Result<Vec<LlrRow>> {
    let mut rows = Vec::new();
    for kind in [
        DetectorKind::Mix,
        DetectorKind::Sinmix,
        DetectorKind::Single,
    ] {
        let cusum = match kind {
            DetectorKind::Mix => Cusum::mix(f, g, 0.0)?,
            DetectorKind::Sinmix => Cusum::sinmix(f, g, 0.0)?,
            _ => Cusum::single(f, g, 0.0)?,
        };
        let c = correctness(cusum.log_likelihood_ratio(), f, g);
        let (table7_pre, table7_post) = kl.table7(kind).unwrap_or((f64::NAN, f64::NAN));
        rows.push(LlrRow {
            detector: kind,
            pre_mean: c.pre.mean.into(),
            pre_variance: c.pre.variance.into(),
            post_mean: c.post.mean.into(),
            post_variance: c.post.variance.into(),
            correct: c.is_correct(),
            table7_pre,
            table7_post,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two well-separated clusters of errors, `n` each, spread evenly.
    fn two_clusters(n: usize) -> Vec<f64> {
        (0..n)
            .flat_map(|i| {
                let u = (i as f64 + 0.5) / n as f64 - 0.5;
                [1.0 + 0.2 * u, 6.0 + 0.4 * u]
            })
            .collect()
    }

    #[test]
    fn two_components_are_the_papers_and_bic_chooses_among_three() {
        let data = two_clusters(200);
        assert_eq!(fit(&data, Components::Two).unwrap().components().len(), 2);
        let bic = fit(&data, Components::Bic).unwrap().components().len();
        assert!((2..=BIC_MAX_K).contains(&bic), "{bic}");
    }
}
