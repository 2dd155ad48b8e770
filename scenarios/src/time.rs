//! Comparing simulated times, which are sums of `f64` steps: 40 s may be reached
//! as 39.999999999 s, and must still count as 40 s.

/// Two times closer than this are the same instant.
pub const TIME_TOLERANCE_S: f64 = 1e-9;

/// A ratio of a time to a step within this of a whole number is that number.
pub const STEP_ROUNDING: f64 = 1e-9;

/// Whether time `t_s` has reached `mark_s`: at or after it, within
/// [`TIME_TOLERANCE_S`].
pub fn reached(t_s: f64, mark_s: f64) -> bool {
    t_s >= mark_s - TIME_TOLERANCE_S
}

/// Whether time `t_s` is past `mark_s` by more than [`TIME_TOLERANCE_S`].
pub fn past(t_s: f64, mark_s: f64) -> bool {
    t_s > mark_s + TIME_TOLERANCE_S
}

/// The number of whole steps of `step_s` in `duration_s`.
pub fn whole_steps(duration_s: f64, step_s: f64) -> u64 {
    (duration_s / step_s + STEP_ROUNDING).floor() as u64
}

/// The first step of `step_s` at or after `time_s` (step 0 for a time at or
/// before 0).
pub fn first_step_at(time_s: f64, step_s: f64) -> u64 {
    (time_s / step_s - STEP_ROUNDING).ceil().max(0.0) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_of_steps_reach_their_marks() {
        // Ten steps of 0.1 s add up to a little less than 1 s.
        let t: f64 = (0..10).map(|_| 0.1).sum();
        assert!(t < 1.0 && reached(t, 1.0) && !past(t, 1.0));
        assert!(!reached(0.9, 1.0) && past(1.1, 1.0));
        assert_eq!(whole_steps(t, 0.1), 10);
        assert_eq!(first_step_at(1.0, 0.1), 10);
        assert_eq!(first_step_at(1.01, 0.1), 11);
        assert_eq!(first_step_at(-1.0, 0.1), 0);
    }
}
