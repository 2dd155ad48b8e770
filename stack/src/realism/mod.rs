//! Realism: how a scenario's traffic looks to a predictor beside recorded traffic.
//!
//! A [`Profile`] holds, for one source of traffic (seeds of a scenario, or a set of
//! recordings), the open-loop prediction errors of each predictor (every metric,
//! of every agent but the ego, as the scenario's perception observes it and
//! scores it) and the observed motion ([`Kinematics`]). [`compare`] puts two
//! profiles side by side: quantiles, Kolmogorov–Smirnov statistics and
//! 1-Wasserstein distances per quantity.

mod distance;
mod kinematics;
mod recordings;

use anyhow::Context;
use predict::{Metric, Predictor};
use scenarios::Scenario;
use serde::Serialize;
use sim::BackendKind;

use crate::backends::BackendFactory;
use crate::monitor::{Monitor, MonitorConfig, Watch};
use crate::samples::record_frames;
use crate::sources::settle_s;

pub use distance::{Distance, Sorted, distance};
pub use kinematics::Kinematics;
pub use recordings::recording_scenario;

/// The quantiles reported for every quantity.
pub const QUANTILES: [f64; 3] = [0.1, 0.5, 0.9];

/// One run of a profile: a seeded scenario and the backend that runs it.
#[derive(Clone, Debug)]
pub struct ProfileRun {
    /// The scenario, with its seed.
    pub scenario: Scenario,
    /// The backend.
    pub backend: BackendKind,
}

/// A predictor to profile, with the label it is reported under.
pub struct NamedPredictor<'a> {
    /// The label (`cv`, `ridge-m1`, ...).
    pub label: String,
    /// The predictor.
    pub predictor: &'a dyn Predictor,
}

/// The errors of one predictor.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictorErrors {
    /// The label.
    pub label: String,
    /// ADE of every scored prediction.
    pub ade_m: Vec<f64>,
    /// FDE.
    pub fde_m: Vec<f64>,
    /// RMSE.
    pub rmse_m: Vec<f64>,
    /// Lateral error.
    pub lateral_m: Vec<f64>,
}

impl PredictorErrors {
    /// The errors in `metric`.
    pub fn of(&self, metric: Metric) -> &[f64] {
        match metric {
            Metric::Ade => &self.ade_m,
            Metric::Fde => &self.fde_m,
            Metric::Rmse => &self.rmse_m,
            Metric::Lateral => &self.lateral_m,
        }
    }
}

/// What one source of traffic looks like to the predictors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    /// What the traffic is (`straight-id, 20 seeds on native`).
    pub source: String,
    /// Runs (seeds or recordings) it was measured on.
    pub runs: usize,
    /// Errors per predictor, in the order given.
    pub errors: Vec<PredictorErrors>,
    /// Observed motion.
    pub kinematics: Kinematics,
}

/// Profiles `runs` with `predictors`: each run is recorded once, its observed
/// frames give the kinematics, and each predictor's monitor (watching every agent
/// but the ego, through the run's perception) gives its errors. Simulated runs
/// count from their settling time on. `progress(done, total)` is called after each
/// run.
///
/// # Errors
/// A run that fails, or a predictor whose window does not fit a run's sampling.
pub fn profile(
    backends: &dyn BackendFactory,
    source: &str,
    runs: &[ProfileRun],
    predictors: &[NamedPredictor<'_>],
    progress: &mut dyn FnMut(usize, usize),
) -> anyhow::Result<Profile> {
    let mut out = Profile {
        source: source.to_owned(),
        runs: runs.len(),
        errors: predictors
            .iter()
            .map(|p| PredictorErrors {
                label: p.label.clone(),
                ..PredictorErrors::default()
            })
            .collect(),
        kinematics: Kinematics::default(),
    };
    for (done, run) in runs.iter().enumerate() {
        let s = &run.scenario;
        let name = || format!("`{}` with seed {}", s.name(), s.seed());
        let frames = record_frames(backends.make(run.backend)?.as_mut(), s)
            .with_context(|| format!("running {}", name()))?;
        let from_s = settle_s(s);
        let observed = sim::perception::observe_run(s, &frames);
        out.kinematics
            .add(&observed, s.sampling().frame_step_s, from_s);
        for (p, errors) in predictors.iter().zip(&mut out.errors) {
            let config = MonitorConfig::scoring(Watch::All, from_s);
            let mut monitor = Monitor::new(p.predictor, config).perceiving(s);
            for f in &frames {
                let step = monitor
                    .observe(f)
                    .with_context(|| format!("predicting with {} on {}", p.label, name()))?;
                if step.time_s < from_s {
                    continue;
                }
                for score in &step.scores {
                    errors.ade_m.push(score.errors.ade_m);
                    errors.fde_m.push(score.errors.fde_m);
                    errors.rmse_m.push(score.errors.rmse_m);
                    errors.lateral_m.push(score.errors.lateral_m);
                }
            }
        }
        progress(done + 1, runs.len());
    }
    Ok(out)
}

/// One quantity of two profiles side by side.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// What is compared: `cv ade_m`, `speed_mps`, ...
    pub quantity: String,
    /// Sample sizes (scenario, recordings).
    pub n: (usize, usize),
    /// The scenario's [`QUANTILES`].
    pub scenario: Vec<f64>,
    /// The recordings' [`QUANTILES`].
    pub recordings: Vec<f64>,
    /// Ratio of the scenario's median to the recordings' (`None` when the
    /// recordings' median is zero).
    pub median_ratio: Option<f64>,
    /// Ratio of the 90 % quantiles.
    pub p90_ratio: Option<f64>,
    /// KS statistic and Wasserstein distance.
    pub distance: Distance,
}

/// Every quantity of `a` (a scenario) beside `b` (recordings): each predictor's
/// errors in every metric (predictors matched by label), then speed,
/// acceleration, jerk, gap and time headway. Quantities with no sample on
/// either side are left out.
pub fn compare(a: &Profile, b: &Profile) -> Vec<Row> {
    let mut pairs: Vec<(String, &[f64], &[f64])> = Vec::new();
    for pa in &a.errors {
        if let Some(pb) = b.errors.iter().find(|p| p.label == pa.label) {
            for m in Metric::ALL {
                pairs.push((format!("{} {}_m", pa.label, m.name()), pa.of(m), pb.of(m)));
            }
        }
    }
    let (ka, kb) = (&a.kinematics, &b.kinematics);
    pairs.extend([
        ("speed_mps".to_owned(), &ka.speed_mps[..], &kb.speed_mps[..]),
        ("accel_mps2".to_owned(), &ka.accel_mps2, &kb.accel_mps2),
        ("jerk_mps3".to_owned(), &ka.jerk_mps3, &kb.jerk_mps3),
        ("gap_m".to_owned(), &ka.gap_m, &kb.gap_m),
        ("headway_s".to_owned(), &ka.headway_s, &kb.headway_s),
    ]);
    pairs
        .into_iter()
        .filter_map(|(quantity, x, y)| row(quantity, x, y))
        .collect()
}

fn row(quantity: String, x: &[f64], y: &[f64]) -> Option<Row> {
    let (sx, sy) = (Sorted::new(x.to_vec()), Sorted::new(y.to_vec()));
    let d = distance(&sx, &sy)?;
    let qs = |s: &Sorted| -> Vec<f64> { QUANTILES.iter().filter_map(|&q| s.quantile(q)).collect() };
    let (qa, qb) = (qs(&sx), qs(&sy));
    let ratio = |i: usize| (qb[i] != 0.0).then(|| qa[i] / qb[i]);
    Some(Row {
        quantity,
        n: (sx.len(), sy.len()),
        median_ratio: ratio(1),
        p90_ratio: ratio(2),
        scenario: qa,
        recordings: qb,
        distance: d,
    })
}
