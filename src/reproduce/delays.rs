//! Delays at equal MTFA on data drawn from the fitted mixtures, the paper's way:
//! Fig. 9 (WADD of every detector at one MTFA), Fig. 10 (delay against MTFA) and
//! Fig. 6 (the robust CUSUM's minimum shift against the true one).

use detector::{
    AnyDetector, Cusum, Detector, DetectorKind, DetectorOptions, Estimate, Gmm, Kappa, Law,
    McOptions, calibrate_many, delays,
};
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::Serialize;

use crate::output::EstimateJson;

/// Monte Carlo settings of the model-based delays.
#[derive(Debug, Clone)]
pub struct DelaySettings {
    /// Trials per estimate (Fig. 9 and 10).
    pub trials: usize,
    /// Trials per estimate of Fig. 6 and of the delays on recorded streams, where
    /// detectors that fail run to the cap.
    pub aux_trials: usize,
    /// The MTFA at which Fig. 9 compares the detectors (samples).
    pub mtfa: f64,
    /// The MTFAs of Fig. 10 (samples).
    pub curve_targets: Vec<f64>,
    /// Window of the Z-score and Chi-square baselines.
    pub window: usize,
    /// Seed of every simulation.
    pub seed: u64,
}

impl DelaySettings {
    fn top(&self) -> f64 {
        self.curve_targets.iter().copied().fold(self.mtfa, f64::max)
    }

    /// Options of a calibration: paths censored at ten times the largest MTFA.
    pub fn mtfa_mc(&self, trials: usize) -> McOptions {
        McOptions {
            trials,
            seed: self.seed,
            max_len: (10.0 * self.top()) as u64,
        }
    }

    /// Options of a delay estimate: runs censored at twice the largest MTFA (a delay
    /// that long means the detector has failed; the estimate is then a lower bound
    /// and says how many runs were censored).
    pub fn delay_mc(&self, trials: usize) -> McOptions {
        McOptions {
            trials,
            seed: self.seed,
            max_len: (2.0 * self.top()) as u64,
        }
    }

    /// Every MTFA simulated: the curve's and Fig. 9's, ascending, without repeats.
    fn targets(&self) -> Vec<f64> {
        let mut t = self.curve_targets.clone();
        t.push(self.mtfa);
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }
}

/// A point of a delay-versus-MTFA curve.
#[derive(Debug, Clone, Serialize)]
pub struct CurvePoint {
    /// The MTFA asked for.
    pub target: f64,
    /// The calibrated threshold.
    pub threshold: f64,
    /// The MTFA achieved.
    pub mtfa: EstimateJson,
    /// The WADD at that threshold.
    pub wadd: EstimateJson,
}

/// One detector's curve, and Fig. 9's point on it.
#[derive(Debug, Clone, Serialize)]
pub struct DetectorCurve {
    /// Detector.
    pub detector: detector::DetectorKind,
    /// Whether it is a CUSUM variant.
    pub cusum: bool,
    /// Its points, by ascending MTFA.
    pub points: Vec<CurvePoint>,
    /// R² of WADD regressed on ln MTFA over the points: how predictably the delay
    /// grows with the false-alarm time (1: exactly logarithmic).
    pub log_fit_r2: Option<f64>,
}

impl DetectorCurve {
    /// The point calibrated to `target`.
    pub fn at(&self, target: f64) -> Option<&CurvePoint> {
        self.points.iter().find(|p| p.target == target)
    }
}

/// Fig. 9 and Fig. 10: every detector calibrated on `f` to each MTFA, its WADD under
/// `g` at each threshold.
pub fn curves(f: &Gmm, g: &Gmm, settings: &DelaySettings) -> anyhow::Result<Vec<DetectorCurve>> {
    let options = DetectorOptions {
        window: settings.window,
        ..DetectorOptions::default()
    };
    let (pre, post) = (Law::Mixture(f.clone()), Law::Mixture(g.clone()));
    let (mtfa_mc, delay_mc) = (
        settings.mtfa_mc(settings.trials),
        settings.delay_mc(settings.trials),
    );
    let targets = settings.targets();
    let mut out = Vec::new();
    for kind in DetectorKind::ALL {
        let det = AnyDetector::build(kind, f, g, &options, 0.0)?;
        let points = trade_off(&det, &pre, &post, &targets, (&mtfa_mc, &delay_mc))?;
        let log_fit_r2 = log_fit(&points);
        out.push(DetectorCurve {
            detector: kind,
            cusum: kind.is_cusum(),
            points,
            log_fit_r2,
        });
    }
    Ok(out)
}

fn trade_off<D: Detector + Clone + Send>(
    det: &D,
    pre: &Law,
    post: &Law,
    targets: &[f64],
    (mtfa_mc, delay_mc): (&McOptions, &McOptions),
) -> anyhow::Result<Vec<CurvePoint>> {
    let calibrated = calibrate_many(det, pre, targets, mtfa_mc)?;
    let thresholds: Vec<f64> = calibrated.iter().map(|c| c.threshold).collect();
    let wadd = delays(det, pre, post, &thresholds, delay_mc)?;
    Ok(calibrated
        .iter()
        .zip(wadd)
        .map(|(c, w)| CurvePoint {
            target: c.target,
            threshold: c.threshold,
            mtfa: c.mtfa.into(),
            wadd: w.into(),
        })
        .collect())
}

/// R² of the least-squares line of WADD on ln MTFA; `None` with fewer than three
/// points or no spread.
fn log_fit(points: &[CurvePoint]) -> Option<f64> {
    if points.len() < 3 {
        return None;
    }
    let xy: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.mtfa.mean.max(1.0).ln(), p.wadd.mean))
        .collect();
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let syy: f64 = xy.iter().map(|p| (p.1 - my).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0 && syy > 0.0).then(|| sxy * sxy / (sxx * syy))
}

/// The paper's Fig. 6 setting: the true post-change law is the pre-change law
/// shifted by this much.
pub const PAPER_SHIFT: f64 = 2.5;

/// The minimum shifts of Fig. 6 (in the errors' units, metres; and, restated in
/// the errors' own scale, in pre-change standard deviations).
pub const PAPER_KAPPAS: [f64; 3] = [1.0, 5.0, 10.0];

/// One robust CUSUM of Fig. 6 at Fig. 9's MTFA.
#[derive(Debug, Clone, Serialize)]
pub struct RobustRow {
    /// How κ was chosen: `1`, `5`, `10` (the paper's, in metres), or `1 sd`,
    /// `5 sd`, `10 sd` (the same in pre-change standard deviations; `1 sd` is also
    /// κ chosen from the data).
    pub kappa_label: String,
    /// κ (m).
    pub kappa_m: f64,
    /// The true post-change law: `f shifted by 2.5` (metres), `f shifted by 2.5
    /// sd` (pre-change standard deviations) or `fitted g`.
    pub truth: &'static str,
    /// Calibrated threshold.
    pub threshold: f64,
    /// MTFA achieved.
    pub mtfa: EstimateJson,
    /// WADD under the true post-change law.
    pub wadd: EstimateJson,
    /// Share of the delay runs with no alarm before the cap.
    pub censored_share: f64,
}

/// Robust CUSUMs with the paper's κ against the paper's shifted post-change law,
/// the same restated in pre-change standard deviations (κ and the shift in sd),
/// each also against the fitted `g`; plus one sample stream
/// (for the figure): `(stream, [(label, W_t / b)])` with the change at `change_at`.
pub struct RobustStudy {
    /// The rows.
    pub rows: Vec<RobustRow>,
    /// A stream from `f` then from `f` shifted by [`PAPER_SHIFT`].
    pub stream: Vec<f64>,
    /// Index of its first post-change sample.
    pub change_at: usize,
    /// Each robust CUSUM's statistic over its threshold along the stream.
    pub traces: Vec<(String, Vec<f64>)>,
}

/// Fig. 6.
pub fn robust_study(f: &Gmm, g: &Gmm, settings: &DelaySettings) -> anyhow::Result<RobustStudy> {
    let pre = Law::Mixture(f.clone());
    let shifted = f.shifted(PAPER_SHIFT)?;
    let (mtfa_mc, delay_mc) = (
        settings.mtfa_mc(settings.aux_trials),
        settings.delay_mc(settings.aux_trials),
    );
    let sd = f.variance().sqrt();
    let shifted_sd = f.shifted(PAPER_SHIFT * sd)?;
    // The paper's κ in metres against its shift in metres, and the same in units
    // of the pre-change sd (a shift of 2.5 m is many sd of metre-scale errors).
    let kappas: Vec<(String, f64, &'static str, &Gmm)> = PAPER_KAPPAS
        .iter()
        .map(|k| (format!("{k}"), *k, "f shifted by 2.5", &shifted))
        .chain(PAPER_KAPPAS.iter().map(|k| {
            (
                format!("{k} sd"),
                k * sd,
                "f shifted by 2.5 sd",
                &shifted_sd,
            )
        }))
        .collect();
    let change_at = 60;
    let stream = sample_stream(f, &shifted, change_at, 60, settings.seed);
    let (mut rows, mut traces) = (Vec::new(), Vec::new());
    for (label, kappa, shift_label, shifted_law) in kappas {
        let det = Cusum::robust(f, Kappa::Absolute(kappa), 0.0)?;
        let cal = calibrate_many(&det, &pre, &[settings.mtfa], &mtfa_mc)?;
        let threshold = cal[0].threshold;
        for (truth, post) in [
            (shift_label, Law::Mixture(shifted_law.clone())),
            ("fitted g", Law::Mixture(g.clone())),
        ] {
            let wadd = delays(&det, &pre, &post, &[threshold], &delay_mc)?[0];
            rows.push(RobustRow {
                kappa_label: label.clone(),
                kappa_m: kappa,
                truth,
                threshold,
                mtfa: cal[0].mtfa.into(),
                wadd: wadd.into(),
                censored_share: censored_share(&wadd),
            });
        }
        traces.push((
            format!("robust κ = {label}"),
            trace(&det, threshold, &stream),
        ));
    }
    Ok(RobustStudy {
        rows,
        stream,
        change_at,
        traces,
    })
}

fn censored_share(e: &Estimate) -> f64 {
    e.censored as f64 / e.trials.max(1) as f64
}

fn sample_stream(f: &Gmm, g: &Gmm, before: usize, after: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..before + after)
        .map(|i| {
            if i < before {
                f.sample(&mut rng)
            } else {
                g.sample(&mut rng)
            }
        })
        .collect()
}

/// The statistic over the threshold after each sample; it restarts after an alarm so
/// the trace shows every crossing.
fn trace(det: &Cusum, threshold: f64, stream: &[f64]) -> Vec<f64> {
    let Ok(mut d) = det.with_threshold(threshold) else {
        return Vec::new();
    };
    let scale = if threshold > 0.0 { threshold } else { 1.0 };
    stream
        .iter()
        .map(|&x| {
            let step = d.update(x);
            let v = step.statistic / scale;
            if step.alarm {
                d.reset();
            }
            v
        })
        .collect()
}
