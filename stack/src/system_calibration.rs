//! System-level calibration: thresholds chosen so that the handover decision —
//! the monitor's first alarm over all the agents it watches, as it runs — comes
//! at the target rate in whole runs of in-distribution traffic.
//!
//! A per-stream calibration promises one false alarm per MTFA on one agent's
//! error stream; a monitor watching several agents hands over at the first alarm
//! of any of them, and so breaks that promise by about the number of agents it
//! watches. Here every detector runs without a threshold on many seeded runs of the
//! in-distribution reference, and each run keeps, per detector, the record of its
//! largest statistic over the watched agents (when it first reached each new
//! height). For a threshold `h`, a run's first alarm is the first frame whose
//! largest statistic fires at `h`; its listening time runs from the settling time
//! to that alarm or to the end. The false-alarm rate at `h` is alarms over
//! listening hours (the rate of a Poisson process observed with censoring), and the
//! threshold is the smallest `h` whose rate is at most the target. Held-out runs
//! then give the rate the threshold really achieves, with an exact Poisson 95 %
//! interval. A warning threshold (tiered alarms) is solved on the same runs for
//! its own, higher, rate: the statistic is not reset at a warning, so a run's
//! first warning is its first frame at the lower height.
//!
//! A detector whose statistic is bounded (Chi-square's cannot exceed `w (k − 1)`)
//! may need a threshold above its bound; it is then reported as infeasible: it
//! cannot raise an alarm at all, at the target or at any other rate.
//!
//! The runs are reckoned from the reference's duration; a reference whose runs
//! end at their onset (a derived one) is topped up with further seeds until they
//! hold the hours asked.
//!
//! A recording is one run, whatever the hours asked: calibrated on a replay, the
//! "held-out" rate is that of the same recording, and says so only by its hours.

use anyhow::Context;
use detector::{AlarmRule, AnyDetector, ChiSquare, Detector, DetectorKind, DetectorOptions};
use predict::Predictor;
use rayon::prelude::*;
use scenarios::Scenario;
use serde::Serialize;
use sim::BackendKind;

pub use crate::handover_rate::{MeasuredRate, SystemThreshold, WarningThreshold, poisson_ci95};

use crate::backends::BackendFactory;
use crate::closed_loop::closed_loop_in_distribution;
use crate::experiment::ExperimentConfig;
use crate::monitor::{DetectorSlot, Monitor, MonitorConfig, MonitorStep, Watch};
use crate::open_loop::open_loop;
use crate::record::{Event, Recorder};

/// Seconds per hour.
const HOUR_S: f64 = 3600.0;

/// Seeds of the held-out runs start this far from the calibration runs' first.
pub const VALIDATION_SEED_OFFSET: u64 = 1_000_000;

/// Bisection steps on the threshold: far below any difference that matters.
const BISECTION_STEPS: usize = 200;

/// Rounds of further runs at most when runs that end at their onset leave the
/// hours asked short (each round is sized from the runs before it, so one or two
/// suffice).
const TOP_UP_ROUNDS: usize = 8;

/// A run's record of its largest statistic for one detector.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Envelope {
    /// `(height, time)`: the times at which the largest statistic over the watched
    /// agents first reached a new height, heights increasing.
    pub records: Vec<(f64, f64)>,
    /// When the monitor starts listening (the settling time).
    pub listen_from_s: f64,
    /// The end of the run.
    pub end_s: f64,
}

impl Envelope {
    /// The time of the first alarm at threshold `h` under `rule`, if any.
    pub fn first_alarm_s(&self, rule: AlarmRule, h: f64) -> Option<f64> {
        self.records
            .iter()
            .find(|(height, _)| rule.fires(*height, h))
            .map(|(_, t)| *t)
    }
}

/// The rate of first alarms at threshold `h` over `envelopes`.
pub fn rate_at(envelopes: &[Envelope], rule: AlarmRule, h: f64) -> MeasuredRate {
    let (mut alarms, mut seconds) = (0_u64, 0.0);
    for e in envelopes {
        match e.first_alarm_s(rule, h) {
            Some(t) => {
                alarms += 1;
                seconds += (t - e.listen_from_s).max(0.0);
            }
            None => seconds += (e.end_s - e.listen_from_s).max(0.0),
        }
    }
    MeasuredRate::of(alarms, seconds / HOUR_S)
}

/// The smallest threshold whose rate over `envelopes` is at most `per_hour`
/// (found by bisection between zero and just above the largest height seen).
pub fn solve(envelopes: &[Envelope], rule: AlarmRule, per_hour: f64) -> f64 {
    let top = envelopes
        .iter()
        .filter_map(|e| e.records.last().map(|r| r.0))
        .fold(0.0_f64, f64::max);
    let ok = |h: f64| rate_at(envelopes, rule, h).per_hour <= per_hour;
    let (mut lo, mut hi) = (
        0.0_f64.min(top),
        top.abs().mul_add(1e-9, top) + f64::EPSILON,
    );
    if ok(lo) {
        return lo;
    }
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The largest value the statistic of `kind` can take, when it is bounded.
pub fn statistic_bound(kind: DetectorKind, options: &DetectorOptions) -> Option<f64> {
    match kind {
        DetectorKind::ChiSquare => {
            let bins = options
                .bins
                .unwrap_or_else(|| ChiSquare::default_bins(options.window));
            Some((options.window * bins.saturating_sub(1)) as f64)
        }
        _ => None,
    }
}

/// What the system-level calibration runs on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SystemSpec {
    /// Target false-handover rate, per hour of listening.
    pub per_hour: f64,
    /// Target rate of false warnings, per hour of listening (tiered alarms; more
    /// than `per_hour`), if a warning threshold is wanted.
    pub warning_per_hour: Option<f64>,
    /// Hours of in-distribution driving to calibrate on.
    pub hours: f64,
    /// Hours of held-out driving to validate on.
    pub validation_hours: f64,
    /// Seed of the first calibration run.
    pub first_seed: u64,
}

impl SystemSpec {
    /// The seeds of `hours` of listening on `reference` from `first`.
    fn seeds(&self, reference: &Scenario, settle_s: f64, hours: f64, first: u64) -> Vec<u64> {
        let listen_s = (reference.duration_s() - settle_s).max(reference.step_s());
        let runs = (hours * HOUR_S / listen_s).ceil().max(1.0) as u64;
        (first..first + crate::sources::distinct_runs(reference, runs)).collect()
    }

    /// The seeds that calibrate and those that validate on `reference`. A
    /// recording set holds its recordings out: every fifth (at least one) validates,
    /// the others calibrate, each recording once. Simulated references run `hours`
    /// and `validation_hours` of fresh seeds; a single recording does both (it
    /// cannot be held out).
    fn fit_and_check(&self, reference: &Scenario, settle_s: f64) -> (Vec<u64>, Vec<u64>) {
        match reference.recording_set() {
            Some(set) if set.recordings.len() >= 2 => {
                let n = set.recordings.len() as u64;
                let held_out = |seed: u64| seed.is_multiple_of(5) || (n < 5 && seed == n);
                (1..=n).partition(|&seed| !held_out(seed))
            }
            _ => (
                self.seeds(reference, settle_s, self.hours, self.first_seed),
                self.seeds(
                    reference,
                    settle_s,
                    self.validation_hours,
                    self.first_seed + VALIDATION_SEED_OFFSET,
                ),
            ),
        }
    }
}

/// Collects, per slot, the record of the largest statistic a monitor reports.
struct EnvelopeRecorder {
    largest: Vec<f64>,
    envelopes: Vec<Envelope>,
    /// Whether the run has reached an onset (a reference with a derived onset is
    /// in-distribution only before it).
    ended: bool,
}

impl Recorder for EnvelopeRecorder {
    fn event(&mut self, time_s: f64, event: &Event) {
        if *event == Event::OodOnset && !self.ended {
            self.ended = true;
            for e in &mut self.envelopes {
                e.end_s = time_s.max(e.listen_from_s);
            }
        }
    }

    fn monitor(&mut self, time_s: f64, step: &MonitorStep) {
        if self.ended {
            return;
        }
        for u in &step.updates {
            if u.statistic > self.largest[u.slot] {
                self.largest[u.slot] = u.statistic;
                self.envelopes[u.slot].records.push((u.statistic, time_s));
            }
        }
    }
}

/// Where and how the in-distribution runs of a system-level calibration are made.
#[derive(Clone, Copy)]
pub struct ReferenceRuns<'a> {
    /// Makes the traffic worlds.
    pub backends: &'a dyn BackendFactory,
    /// The in-distribution scenario.
    pub reference: &'a Scenario,
    /// The backend it runs on.
    pub backend: BackendKind,
    /// The predictor under test.
    pub predictor: &'a dyn Predictor,
    /// The loop and the planner's prediction radius.
    pub experiment: &'a ExperimentConfig,
}

/// Runs `reference` from each of `seeds` as the monitor runs in an experiment —
/// in closed loop without a handover, the ego driven by the automated driver, or
/// open loop for a recording — with `config`'s detectors (thresholds ignored) and
/// returns, per run, one envelope per slot. A run that reaches an onset (a
/// reference with a derived onset) ends its envelopes there.
///
/// # Errors
/// A run or a prediction that fails.
pub fn envelopes(
    runs: &ReferenceRuns<'_>,
    config: &MonitorConfig,
    seeds: Vec<u64>,
) -> anyhow::Result<Vec<Vec<Envelope>>> {
    let slots = config.slots.len();
    let (reference, loop_config) = (runs.reference, &runs.experiment.loop_config);
    seeds
        .into_par_iter()
        .map(|seed| {
            let seeded = reference.clone().with_seed(seed);
            let mut monitor = Monitor::new(runs.predictor, config.clone()).perceiving(&seeded);
            let mut recorder = EnvelopeRecorder {
                largest: vec![f64::NEG_INFINITY; slots],
                envelopes: vec![
                    Envelope {
                        listen_from_s: config.settle_s,
                        end_s: seeded.duration_s(),
                        ..Envelope::default()
                    };
                    slots
                ],
                ended: false,
            };
            let mut world = runs.backends.make(runs.backend)?;
            let ran = if seeded.simulated().is_some() {
                closed_loop_in_distribution(
                    world.as_mut(),
                    &seeded,
                    &mut monitor,
                    loop_config,
                    &mut recorder,
                )
            } else {
                open_loop(world.as_mut(), &seeded, &mut monitor, &mut recorder)
            };
            ran.with_context(|| format!("running `{}` with seed {seed}", reference.name()))?;
            Ok(recorder.envelopes)
        })
        .collect()
}

/// [`envelopes`] of `seeds` and, on a simulated reference, of the seeds after
/// them while the runs hold less than `hours` of listening: the seeds are
/// reckoned from the scenario's whole duration, but a run with a derived onset
/// ends at it. A recording is listened to once, whatever the hours.
///
/// # Errors
/// As [`envelopes`].
fn envelopes_of_hours(
    runs: &ReferenceRuns<'_>,
    config: &MonitorConfig,
    seeds: Vec<u64>,
    hours: f64,
) -> anyhow::Result<Vec<Vec<Envelope>>> {
    let simulated = runs.reference.simulated().is_some();
    let mut next = seeds.last().map_or(0, |s| s + 1);
    let mut all = envelopes(runs, config, seeds)?;
    for _ in 0..TOP_UP_ROUNDS {
        let listened_s: f64 = all.iter().map(|run| listening_s(run)).sum();
        let short_s = hours * HOUR_S - listened_s;
        if !simulated || short_s <= 0.0 || listened_s <= 0.0 {
            break;
        }
        let per_run_s = listened_s / all.len() as f64;
        let more = (short_s / per_run_s).ceil().max(1.0) as u64;
        all.extend(envelopes(runs, config, (next..next + more).collect())?);
        next += more;
    }
    Ok(all)
}

/// The listening time of a run: from the settling time to its end or its onset
/// (every slot's envelope spans the same).
fn listening_s(run: &[Envelope]) -> f64 {
    run.first()
        .map_or(0.0, |e| (e.end_s - e.listen_from_s).max(0.0))
}

/// Thresholds for each of `slots` (built with any threshold) such that the first
/// alarm over the agents the reference of `runs` watches comes at `spec.per_hour`
/// in its runs, validated on held-out runs.
///
/// # Errors
/// A run or a prediction that fails.
pub fn calibrate_system(
    runs: &ReferenceRuns<'_>,
    slots: Vec<DetectorSlot>,
    options: &DetectorOptions,
    spec: &SystemSpec,
) -> anyhow::Result<Vec<SystemThreshold>> {
    let reference = runs.reference;
    let config = MonitorConfig {
        predict_radius_m: runs.experiment.predict_radius_m,
        slots,
        score_frames: runs.experiment.score_frames,
        fusion: runs.experiment.fusion,
        ..MonitorConfig::scoring(
            Watch::from(reference.monitor()),
            crate::sources::settle_s(reference),
        )
    };
    let (fit_seeds, check_seeds) = spec.fit_and_check(reference, config.settle_s);
    let fit = envelopes_of_hours(runs, &config, fit_seeds, spec.hours)?;
    let check = envelopes_of_hours(runs, &config, check_seeds, spec.validation_hours)?;
    let fit_runs = fit.len();
    // Without a single scored prediction there is nothing to set a threshold on
    // (a threshold of zero would alarm at the first score of a real run).
    if fit.iter().flatten().all(|e| e.records.is_empty()) {
        anyhow::bail!(
            "no prediction of `{}` reached the detectors in {fit_runs} run(s): nothing to \
             calibrate the handover on (does its [monitor] watch anybody after the settling time?)",
            reference.name()
        );
    }
    let column = |runs: &[Vec<Envelope>], slot: usize| -> Vec<Envelope> {
        runs.iter().map(|r| r[slot].clone()).collect()
    };
    Ok(config
        .slots
        .iter()
        .enumerate()
        .map(|(slot, s)| {
            let kind = s.detector.kind();
            let rule = s.detector.alarm_rule();
            let (on_fit, on_check) = (column(&fit, slot), column(&check, slot));
            let bound = statistic_bound(kind, options);
            // Whether a threshold can fire at all, and its rates on both sets of runs.
            let measured = |h: f64| {
                (
                    bound.is_none_or(|b| rule.fires(b, h)),
                    rate_at(&on_fit, rule, h),
                    rate_at(&on_check, rule, h),
                )
            };
            let h = solve(&on_fit, rule, spec.per_hour);
            let (feasible, calibration, validation) = measured(h);
            let warning = spec.warning_per_hour.map(|per_hour| {
                let w = solve(&on_fit, rule, per_hour).min(h);
                let (feasible, calibration, validation) = measured(w);
                WarningThreshold {
                    threshold: w,
                    feasible,
                    calibration,
                    validation,
                }
            });
            SystemThreshold {
                detector: kind,
                threshold: h,
                feasible,
                calibration,
                validation,
                warning,
            }
        })
        .collect())
}

/// `slot` with its detector rebuilt at `threshold`.
///
/// # Errors
/// A threshold the detector refuses.
pub fn with_threshold(
    slot: &DetectorSlot,
    f: &detector::Gmm,
    g: &detector::Gmm,
    options: &DetectorOptions,
    threshold: f64,
) -> anyhow::Result<DetectorSlot> {
    Ok(DetectorSlot {
        metric: slot.metric,
        detector: AnyDetector::build(slot.detector.kind(), f, g, options, threshold)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(records: &[(f64, f64)]) -> Envelope {
        Envelope {
            records: records.to_vec(),
            listen_from_s: 10.0,
            end_s: 3610.0,
        }
    }

    #[test]
    fn the_rate_counts_first_alarms_over_listening_hours() {
        // Two runs of one listening hour each; one reaches 5 at 1810 s.
        let runs = [run(&[(1.0, 20.0), (5.0, 1810.0)]), run(&[(2.0, 30.0)])];
        let r = rate_at(&runs, AlarmRule::AtLeast, 5.0);
        assert_eq!(r.alarms, 1);
        assert!((r.hours - 1.5).abs() < 1e-12, "{r:?}");
        assert_eq!(rate_at(&runs, AlarmRule::Above, 5.0).alarms, 0);
        assert_eq!(rate_at(&runs, AlarmRule::AtLeast, 1.5).alarms, 2);
    }

    #[test]
    fn the_threshold_is_the_smallest_that_meets_the_target() {
        // Ten one-hour runs with peaks 1..=10: at most one alarm per ~9.x hours
        // needs a threshold just above 9.
        let runs: Vec<Envelope> = (1..=10).map(|k| run(&[(f64::from(k), 100.0)])).collect();
        let h = solve(&runs, AlarmRule::AtLeast, 0.12);
        assert!(h > 9.0 && h <= 10.0, "{h}");
        assert!(rate_at(&runs, AlarmRule::AtLeast, h).per_hour <= 0.12);
        let h = solve(&runs, AlarmRule::AtLeast, 0.0);
        assert!(h > 10.0, "no alarm at all: {h}");
    }

    #[test]
    fn poisson_intervals_match_known_values() {
        // 0 events: upper limit 3.689; 10 events: 4.795 – 18.39.
        let (lo, hi) = poisson_ci95(0, 1.0);
        assert_eq!(lo, 0.0);
        assert!((hi - 3.689).abs() < 1e-3, "{hi}");
        let (lo, hi) = poisson_ci95(10, 2.0);
        assert!((lo - 4.795 / 2.0).abs() < 1e-3, "{lo}");
        assert!((hi - 18.39 / 2.0).abs() < 1e-2, "{hi}");
    }

    #[test]
    fn a_target_beyond_a_bounded_statistic_is_infeasible() {
        // Every run reaches Chi-square's bound of 150 at once: no threshold the
        // statistic can cross gives fewer alarms, so only one above it meets the
        // target, and that one never alarms.
        let runs: Vec<Envelope> = (0..10).map(|_| run(&[(150.0, 20.0)])).collect();
        let h = solve(&runs, AlarmRule::Above, 1.0);
        assert!(h >= 150.0, "{h}");
        assert!(!AlarmRule::Above.fires(150.0, h), "infeasible: {h}");
    }

    #[test]
    fn chi_square_is_bounded() {
        let o = DetectorOptions {
            window: 30,
            bins: Some(6),
            ..DetectorOptions::default()
        };
        assert_eq!(statistic_bound(DetectorKind::ChiSquare, &o), Some(150.0));
        assert_eq!(statistic_bound(DetectorKind::Mix, &o), None);
    }
}
