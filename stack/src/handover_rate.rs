//! False-handover rates measured on runs, and the system-level thresholds of one
//! detector, its alarm's and its warning's ([`crate::system_calibration`] finds
//! them).

use detector::DetectorKind;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// A false-alarm rate measured on runs: alarms over listening hours.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeasuredRate {
    /// Runs that raised an alarm.
    pub alarms: u64,
    /// Listening time, in hours.
    pub hours: f64,
    /// Alarms per hour.
    pub per_hour: f64,
    /// Exact (Garwood) Poisson 95 % interval of the rate, per hour.
    pub ci95_per_hour: (f64, f64),
}

impl MeasuredRate {
    /// The rate of `alarms` over `hours`, with its interval.
    pub fn of(alarms: u64, hours: f64) -> Self {
        MeasuredRate {
            alarms,
            hours,
            per_hour: if hours > 0.0 {
                alarms as f64 / hours
            } else {
                f64::NAN
            },
            ci95_per_hour: poisson_ci95(alarms, hours),
        }
    }
}

/// Exact 95 % interval of a Poisson rate from `k` events in `hours` (Garwood):
/// `[χ²(0.025; 2k) / 2, χ²(0.975; 2k + 2) / 2]` over the exposure.
pub fn poisson_ci95(k: u64, hours: f64) -> (f64, f64) {
    if hours <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let quantile = |dof: f64, p: f64| {
        ChiSquared::new(dof)
            .map(|c| c.inverse_cdf(p))
            .unwrap_or(f64::NAN)
    };
    let lower = if k == 0 {
        0.0
    } else {
        quantile(2.0 * k as f64, 0.025) / 2.0
    };
    let upper = quantile(2.0 * k as f64 + 2.0, 0.975) / 2.0;
    (lower / hours, upper / hours)
}

/// One detector's system-level threshold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SystemThreshold {
    /// The detector.
    pub detector: DetectorKind,
    /// The threshold (above the statistic's bound when infeasible).
    pub threshold: f64,
    /// Whether the detector can meet the target at all.
    pub feasible: bool,
    /// The rate on the calibration runs.
    pub calibration: MeasuredRate,
    /// The rate on held-out runs.
    pub validation: MeasuredRate,
    /// The warning threshold of tiered alarms, calibrated on the same runs to
    /// its own (higher) rate, when one is asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warning: Option<WarningThreshold>,
}

/// A warning threshold: the first time the largest statistic over the watched
/// agents reaches it comes at the warning's target rate in in-distribution
/// runs (a rate of first warnings, like that of first alarms).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WarningThreshold {
    /// The threshold (at most the alarm's).
    pub threshold: f64,
    /// Whether the statistic can reach it at all.
    pub feasible: bool,
    /// The rate of first warnings on the calibration runs.
    pub calibration: MeasuredRate,
    /// The same on held-out runs.
    pub validation: MeasuredRate,
}
