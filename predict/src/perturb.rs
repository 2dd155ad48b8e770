//! Single-frame adversarial perturbation of an observed history, after Zhang et al.
//! (CVPR 2022): one of the `L_I` frames is moved by at most a bound (default 0.5 m),
//! chosen to maximise the prediction error, while the history's speed, acceleration
//! and jerk stay within limits measured on in-distribution data.
//!
//! Two searches: projected gradient ascent (gradients by central differences,
//! which is exact to second order for these smooth predictors), and a seeded
//! black-box random search for predictors that are not differentiable. Each tries
//! every frame and keeps the most damaging feasible offset.
//!
//! The objective is the distance (by a chosen [`Metric`]) between the perturbed
//! prediction and a reference: the true future, offline (the paper's Table 6), or
//! the clean prediction, online, where an attacker cannot know the future.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::{Dataset, Errors, Metric, Point, PredictError, Predictor};

/// Largest speed, acceleration and jerk a plausible history may show.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicLimits {
    /// Speed.
    pub speed_mps: f64,
    /// Acceleration magnitude.
    pub accel_mps2: f64,
    /// Jerk magnitude.
    pub jerk_mps3: f64,
}

/// The kinematic extremes of one history sampled every `frame_step_s`.
pub fn kinematics(history: &[Point], frame_step_s: f64) -> KinematicLimits {
    let v: Vec<Point> = history
        .windows(2)
        .map(|w| w[1].minus(w[0]).scaled(1.0 / frame_step_s))
        .collect();
    let a: Vec<Point> = v
        .windows(2)
        .map(|w| w[1].minus(w[0]).scaled(1.0 / frame_step_s))
        .collect();
    let j: Vec<Point> = a
        .windows(2)
        .map(|w| w[1].minus(w[0]).scaled(1.0 / frame_step_s))
        .collect();
    let max = |xs: &[Point]| xs.iter().map(|p| p.norm()).fold(0.0, f64::max);
    KinematicLimits {
        speed_mps: max(&v),
        accel_mps2: max(&a),
        jerk_mps3: max(&j),
    }
}

impl KinematicLimits {
    /// The `quantile` (in `(0, 1]`) of each extreme over the histories of `data`.
    ///
    /// # Errors
    /// [`PredictError::BadSettings`] for a bad quantile or frame step.
    pub fn measure(data: &Dataset, frame_step_s: f64, quantile: f64) -> Result<Self, PredictError> {
        if !(quantile > 0.0 && quantile <= 1.0 && frame_step_s > 0.0 && frame_step_s.is_finite()) {
            return Err(PredictError::BadSettings(format!(
                "quantile {quantile} must be in (0, 1] and frame step {frame_step_s} > 0"
            )));
        }
        let all: Vec<KinematicLimits> = data
            .samples()
            .iter()
            .map(|s| kinematics(&s.history, frame_step_s))
            .collect();
        let pick = |f: fn(&KinematicLimits) -> f64| {
            let mut v: Vec<f64> = all.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v[((v.len() as f64 * quantile).ceil() as usize).clamp(1, v.len()) - 1]
        };
        Ok(Self {
            speed_mps: pick(|k| k.speed_mps),
            accel_mps2: pick(|k| k.accel_mps2),
            jerk_mps3: pick(|k| k.jerk_mps3),
        })
    }

    fn admits(&self, k: &KinematicLimits) -> bool {
        k.speed_mps <= self.speed_mps
            && k.accel_mps2 <= self.accel_mps2
            && k.jerk_mps3 <= self.jerk_mps3
    }

    /// These limits, widened where `clean` already exceeds them: a perturbation is
    /// never refused for what the clean history does by itself.
    fn covering(&self, clean: &KinematicLimits) -> Self {
        Self {
            speed_mps: self.speed_mps.max(clean.speed_mps),
            accel_mps2: self.accel_mps2.max(clean.accel_mps2),
            jerk_mps3: self.jerk_mps3.max(clean.jerk_mps3),
        }
    }
}

/// How to search for the perturbation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// Projected gradient ascent with this many steps per frame.
    Gradient {
        /// Ascent steps per frame.
        steps: usize,
    },
    /// Seeded random search with this many candidate offsets per frame.
    Random {
        /// Candidates per frame.
        candidates: usize,
        /// Seed.
        seed: u64,
    },
}

/// Settings of the perturbation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerturbOptions {
    /// Largest displacement of the perturbed frame.
    pub bound_m: f64,
    /// Kinematic limits the perturbed history must respect.
    pub limits: KinematicLimits,
    /// Time between frames.
    pub frame_step_s: f64,
    /// The metric maximised.
    pub metric: Metric,
    /// The search.
    pub search: Search,
}

/// What the prediction is pushed away from.
#[derive(Debug, Clone, Copy)]
pub enum Objective<'a> {
    /// The true future (offline evaluation).
    Truth(&'a [Point]),
    /// The prediction on the clean history (online: the future is unknown).
    CleanPrediction,
}

/// A perturbed history.
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// Index of the moved frame in the history.
    pub frame: usize,
    /// The offset applied to it.
    pub offset: Point,
    /// The perturbed history.
    pub history: Vec<Point>,
    /// The objective reached.
    pub objective: f64,
}

/// Finds the most damaging feasible single-frame perturbation of `history`.
///
/// # Errors
/// [`PredictError::BadSettings`] for a bound that is not finite and ≥ 0, or whatever
/// the predictor returns.
pub fn perturb(
    predictor: &dyn Predictor,
    history: &[Point],
    objective: Objective<'_>,
    options: &PerturbOptions,
) -> Result<Perturbation, PredictError> {
    if !(options.bound_m.is_finite() && options.bound_m >= 0.0) {
        return Err(PredictError::BadSettings(format!(
            "bound must be >= 0, got {}",
            options.bound_m
        )));
    }
    let clean_prediction = predictor.predict(history)?;
    let reference: Vec<Point> = match objective {
        Objective::Truth(t) => t.to_vec(),
        Objective::CleanPrediction => clean_prediction.clone(),
    };
    let limits = options
        .limits
        .covering(&kinematics(history, options.frame_step_s));
    let mut work = history.to_vec();
    let mut out = Vec::with_capacity(predictor.horizon());
    let mut score =
        |frame: usize, offset: Point, work: &mut Vec<Point>| -> Result<Option<f64>, PredictError> {
            work.copy_from_slice(history);
            work[frame] = history[frame].plus(offset);
            if !limits.admits(&kinematics(work, options.frame_step_s)) {
                return Ok(None);
            }
            predictor.predict_into(work, &mut out)?;
            Ok(Some(options.metric.error(&out, &reference)))
        };
    let base = options.metric.error(&clean_prediction, &reference);
    let mut best = Perturbation {
        frame: history.len() - 1,
        offset: Point::default(),
        history: history.to_vec(),
        objective: base,
    };
    for frame in 0..history.len() {
        let candidate = match options.search {
            Search::Gradient { steps } => {
                ascend(frame, steps, options.bound_m, &mut score, &mut work)?
            }
            Search::Random { candidates, seed } => {
                let mut rng = Pcg64Mcg::seed_from_u64(
                    seed ^ (frame as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let mut top: Option<(Point, f64)> = None;
                for _ in 0..candidates {
                    let r = options.bound_m * rng.random::<f64>().sqrt();
                    let a = rng.random::<f64>() * std::f64::consts::TAU;
                    let offset = Point::new(r * a.cos(), r * a.sin());
                    if let Some(v) = score(frame, offset, &mut work)?
                        && top.is_none_or(|(_, t)| v > t)
                    {
                        top = Some((offset, v));
                    }
                }
                top
            }
        };
        if let Some((offset, value)) = candidate
            && value > best.objective
        {
            let mut h = history.to_vec();
            h[frame] = history[frame].plus(offset);
            best = Perturbation {
                frame,
                offset,
                history: h,
                objective: value,
            };
        }
    }
    Ok(best)
}

type Score<'s> = dyn FnMut(usize, Point, &mut Vec<Point>) -> Result<Option<f64>, PredictError> + 's;

/// Projected gradient ascent on one frame's offset; infeasible steps are shortened.
fn ascend(
    frame: usize,
    steps: usize,
    bound_m: f64,
    score: &mut Score<'_>,
    work: &mut Vec<Point>,
) -> Result<Option<(Point, f64)>, PredictError> {
    if bound_m == 0.0 {
        return Ok(None);
    }
    let h = 1e-4 * bound_m.max(1e-3);
    let mut offset = Point::default();
    let mut value = match score(frame, offset, work)? {
        Some(v) => v,
        None => return Ok(None),
    };
    let mut rate = bound_m / 2.0;
    for _ in 0..steps {
        let mut grad = Point::default();
        for (axis, e) in [Point::new(h, 0.0), Point::new(0.0, h)]
            .into_iter()
            .enumerate()
        {
            let up = score(frame, offset.plus(e), work)?.unwrap_or(value);
            let down = score(frame, offset.minus(e), work)?.unwrap_or(value);
            let g = (up - down) / (2.0 * h);
            if axis == 0 {
                grad.x_m = g
            } else {
                grad.y_m = g
            }
        }
        // From the clean history the error is often at a minimum (zero gradient):
        // start along the axis across the motion, then follow the gradient.
        let dir = if grad.norm() > 1e-12 {
            grad.scaled(1.0 / grad.norm())
        } else {
            Point::new(0.0, 1.0)
        };
        let mut next = offset.plus(dir.scaled(rate));
        if next.norm() > bound_m {
            next = next.scaled(bound_m / next.norm());
        }
        match score(frame, next, work)? {
            Some(v) if v > value => {
                offset = next;
                value = v;
            }
            _ => rate /= 2.0,
        }
        if rate < 1e-3 * bound_m {
            break;
        }
    }
    Ok(Some((offset, value)))
}

/// Mean errors of `predictor` on `data`, clean and under the perturbation against
/// the true future (the paper's Table 6).
///
/// # Errors
/// As [`perturb`].
pub fn error_increase(
    predictor: &dyn Predictor,
    data: &Dataset,
    options: &PerturbOptions,
) -> Result<(Errors, Errors), PredictError> {
    let clean = data.mean_errors(predictor)?;
    let mut sum = Errors::ZERO;
    for s in data.samples() {
        let p = perturb(predictor, &s.history, Objective::Truth(&s.future), options)?;
        sum.add(&Errors::of(&predictor.predict(&p.history)?, &s.future));
    }
    Ok((clean, sum.divided(data.len() as f64)))
}
