//! Settings of the closed loop.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

use super::driver::Idm;
use super::junction::GAP_MARGIN_S;

/// How the automated driver drives once the monitor has warned (the tiered
/// policy): more slowly, further behind its leader and only through wider gaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Caution {
    /// Its desired speed, as a share of the usual.
    pub speed_factor: f64,
    /// Its time headway, as a multiple of the usual.
    pub headway_factor: f64,
    /// The time it keeps, at an intersection, between itself and another road
    /// user on the same spot (the usual is [`GAP_MARGIN_S`]).
    pub gap_margin_s: f64,
}

impl Default for Caution {
    /// 80 % of the desired speed, half as much headway again, twice the gap.
    fn default() -> Self {
        Self {
            speed_factor: 0.8,
            headway_factor: 1.5,
            gap_margin_s: 2.0 * GAP_MARGIN_S,
        }
    }
}

/// Settings of the closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Median length of the takeover transition: from the alarm until the human
    /// drives (the automated driver still in control).
    pub takeover_s: f64,
    /// Standard deviation of the log of the takeover time, drawn per run from a
    /// log-normal with median `takeover_s` (0: always `takeover_s`).
    pub takeover_log_sd: f64,
    /// Decelerations beyond this count as hard braking.
    pub hard_brake_mps2: f64,
    /// The automated driver's car following.
    pub automated: Idm,
    /// How late the human, once driving, sees how fast the car ahead goes.
    pub human_reaction_s: f64,
    /// The same during the first [`degraded_s`](Self::degraded_s) of manual
    /// driving: control right after a takeover is worse.
    pub degraded_reaction_s: f64,
    /// How long control stays degraded after the takeover.
    pub degraded_s: f64,
    /// Look-ahead of the corridor.
    pub corridor_length_m: f64,
    /// Lateral margin of the corridor on each side of the ego.
    pub corridor_margin_m: f64,
    /// The automated driver's caution after a warning (the tiered policy).
    pub caution: Caution,
}

/// Random stream of the takeover times, apart from the world's.
const TAKEOVER_STREAM: u64 = 0x7a6b_e0fe_72c1_4d03;

impl LoopConfig {
    /// The takeover time of the run with world seed `seed`: the same for every
    /// policy of that run, so that policies compare paired.
    pub fn takeover_for(&self, seed: u64) -> f64 {
        if self.takeover_log_sd == 0.0 {
            return self.takeover_s;
        }
        let mut rng = Pcg64::seed_from_u64(seed ^ TAKEOVER_STREAM);
        let z: f64 = StandardNormal.sample(&mut rng);
        self.takeover_s * (self.takeover_log_sd * z).exp()
    }
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            takeover_s: 2.5,
            takeover_log_sd: 0.5,
            hard_brake_mps2: 4.0,
            automated: Idm {
                accel_mps2: 1.5,
                decel_mps2: 2.0,
                headway_s: 1.2,
                min_gap_m: 2.0,
                max_brake_mps2: 8.0,
            },
            human_reaction_s: 1.0,
            degraded_reaction_s: 1.5,
            degraded_s: 5.0,
            corridor_length_m: 80.0,
            corridor_margin_m: 0.3,
            caution: Caution::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn takeover_times_are_log_normal_around_the_median_and_the_same_per_seed() {
        let c = LoopConfig::default();
        assert_eq!(c.takeover_for(7), c.takeover_for(7));
        let mut draws: Vec<f64> = (0..4000).map(|s| c.takeover_for(s)).collect();
        draws.sort_by(f64::total_cmp);
        let median = draws[2000];
        assert!((median / c.takeover_s - 1.0).abs() < 0.05, "{median}");
        let log_sd = {
            let logs: Vec<f64> = draws.iter().map(|d| (d / c.takeover_s).ln()).collect();
            (logs.iter().map(|l| l * l).sum::<f64>() / logs.len() as f64).sqrt()
        };
        assert!((log_sd - 0.5).abs() < 0.03, "{log_sd}");
        let fixed = LoopConfig {
            takeover_log_sd: 0.0,
            ..c
        };
        assert_eq!(fixed.takeover_for(3), 2.5);
    }
}
