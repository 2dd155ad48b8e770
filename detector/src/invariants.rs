//! Checks that every detector and every mixture must pass, in one place, so tests
//! (here and in dependent crates) hold each implementation to the same contract.

use crate::{Detector, Gmm};

/// Tolerance of the mixture checks (weights sum, density integral).
pub const MIXTURE_TOLERANCE: f64 = 1e-6;

/// Feeds `observations` to `detector` and panics with a precise message unless:
/// the returned statistic equals [`Detector::statistic`]; the alarm is exactly the
/// detector's rule applied to the statistic and the threshold; CUSUM-style
/// statistics (named `mix`, `sinmix`, `single`, `robust`) are never negative and
/// every statistic is never NaN; a non-finite observation leaves the statistic
/// unchanged; and [`Detector::reset`] restores the initial state (replaying the
/// observations after a reset gives the same statistics).
pub fn check_detector<D: Detector + Clone>(detector: &D, observations: &[f64]) {
    let mut d = detector.clone();
    d.reset();
    let initial = (d.statistic(), d.skipped(), d.alarmed());
    let nonnegative = d.kind().is_cusum();
    let mut first = Vec::with_capacity(observations.len());
    for (i, &x) in observations.iter().enumerate() {
        let before = d.statistic();
        let step = d.update(x);
        assert!(
            !step.statistic.is_nan(),
            "{}: statistic NaN after observation {i} ({x})",
            d.name()
        );
        assert_eq!(
            step.statistic,
            d.statistic(),
            "{}: returned and stored statistic differ",
            d.name()
        );
        assert_eq!(
            step.alarm,
            d.alarm_rule().fires(step.statistic, d.threshold()),
            "{}: alarm {} with statistic {} and threshold {}",
            d.name(),
            step.alarm,
            step.statistic,
            d.threshold()
        );
        if nonnegative {
            assert!(
                step.statistic >= 0.0,
                "{}: negative statistic {}",
                d.name(),
                step.statistic
            );
        }
        if !x.is_finite() {
            assert_eq!(
                step.statistic,
                before,
                "{}: non-finite input changed the statistic",
                d.name()
            );
        }
        first.push(step.statistic);
    }
    d.reset();
    assert_eq!(
        (d.statistic(), d.skipped(), d.alarmed()),
        initial,
        "{}: reset is incomplete",
        d.name()
    );
    for (i, &x) in observations.iter().enumerate() {
        assert_eq!(
            d.update(x).statistic,
            first[i],
            "{}: replay after reset differs at {i}",
            d.name()
        );
    }
}

/// Panics unless `gmm`'s weights sum to one, its density integrates to one, its
/// log-density is finite 50 standard deviations out, and its CDF runs from 0 to 1.
pub fn check_mixture(gmm: &Gmm) {
    let total: f64 = gmm.components().iter().map(|c| c.weight).sum();
    assert!(
        (total - 1.0).abs() < MIXTURE_TOLERANCE,
        "weights sum to {total}"
    );
    let integral = crate::expectation(gmm, |_| 1.0);
    assert!(
        (integral.value - 1.0).abs() < MIXTURE_TOLERANCE,
        "density integrates to {}",
        integral.value
    );
    let sd = gmm.variance().sqrt();
    for x in [gmm.mean() - 50.0 * sd, gmm.mean() + 50.0 * sd] {
        let l = gmm.ln_pdf(x);
        assert!(l.is_finite(), "ln_pdf({x}) = {l}");
    }
    let (lo, hi) = (
        gmm.cdf(gmm.mean() - 60.0 * sd),
        gmm.cdf(gmm.mean() + 60.0 * sd),
    );
    assert!(
        lo < MIXTURE_TOLERANCE && (hi - 1.0).abs() < MIXTURE_TOLERANCE,
        "cdf tails {lo}, {hi}"
    );
}
