//! The `Detector` trait: one observation in, the statistic and the alarm out.

/// How a detector compares its statistic with its threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlarmRule {
    /// Alarm when `statistic >= threshold` (CUSUM: `τ = inf{t : W_t ≥ b}`).
    AtLeast,
    /// Alarm when `statistic > threshold` (the paper's Z-score and Chi-square rules).
    Above,
}

impl AlarmRule {
    /// Whether `statistic` raises an alarm at `threshold` under this rule.
    #[inline]
    pub fn fires(self, statistic: f64, threshold: f64) -> bool {
        match self {
            Self::AtLeast => statistic >= threshold,
            Self::Above => statistic > threshold,
        }
    }
}

/// What one update returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The detector's statistic after the update (W_t for CUSUM, |z_t|, χ²_t).
    pub statistic: f64,
    /// Whether the statistic is past the threshold.
    pub alarm: bool,
}

/// A sequential change detector over a scalar stream.
///
/// The statistic never depends on the threshold, and a detector keeps updating
/// after an alarm (it does not reset itself); callers that stop at the first alarm
/// simply stop calling [`update`](Detector::update).
///
/// **Non-finite observations** (NaN, ±∞) are ignored: the statistic and any window
/// are left exactly as they were, [`skipped`](Detector::skipped) counts them, and the
/// returned [`Step`] repeats the current statistic. A missing or corrupt error
/// sample therefore never corrupts the statistic, and never raises an alarm by itself.
pub trait Detector {
    /// Feeds one observation.
    fn update(&mut self, observation: f64) -> Step;
    /// Returns to the initial state (statistic at its reset value, windows empty,
    /// skip count zero).
    fn reset(&mut self);
    /// The detector's kind: its identity.
    fn kind(&self) -> crate::DetectorKind;
    /// A short stable name: `mix`, `sinmix`, `single`, `robust`, `zscore`,
    /// `chisquare` (the kind's name).
    fn name(&self) -> &'static str {
        self.kind().name()
    }
    /// The current statistic.
    fn statistic(&self) -> f64;
    /// The alarm threshold b.
    fn threshold(&self) -> f64;
    /// How the statistic is compared with the threshold.
    fn alarm_rule(&self) -> AlarmRule;
    /// Non-finite observations ignored since the last reset.
    fn skipped(&self) -> u64;
    /// Observations needed after a reset before the statistic means anything: 0 for
    /// CUSUM, the window length for the windowed baselines (their statistic is 0 and
    /// cannot alarm until the window is full). Delay evaluations place the change
    /// right after this many pre-change samples.
    fn warm_up(&self) -> usize {
        0
    }
    /// Feeds every observation of `xs` in order, appending the statistic after
    /// each to `out`, as [`update`](Detector::update) one by one would; returns
    /// whether the last update alarmed (`false` for no observation). The CUSUMs
    /// run it with their state in registers.
    fn run_into(&mut self, xs: &[f64], out: &mut Vec<f64>) -> bool {
        out.reserve(xs.len());
        let mut alarm = false;
        for &x in xs {
            let step = self.update(x);
            alarm = step.alarm;
            out.push(step.statistic);
        }
        alarm
    }

    /// Whether the current statistic is past the threshold.
    fn alarmed(&self) -> bool {
        self.alarm_rule().fires(self.statistic(), self.threshold())
    }
}
