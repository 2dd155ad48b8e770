//! Paired outcomes of the handover policies: the same seeds run with the
//! monitor's handover, with none and with the oracle's, so policies are compared
//! run by run. Exact McNemar tests on the discordant runs, bootstrap intervals of
//! the difference in the share of runs with a collision, and the share of the
//! oracle's benefit the monitor recovers, with its own bootstrap interval.

use rand::{Rng, SeedableRng};
use rand_distr::Binomial as BinomialDraw;
use rand_pcg::Pcg64;
use serde::Serialize;
use statrs::distribution::{Binomial, DiscreteCDF};

/// Bootstrap resamples of an interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Whether each policy's run of one seed had a collision (or whichever event is
/// compared, such as a close call): monitor, none, oracle.
pub type Paired = [bool; 3];

/// Policy `a` against policy `b` on the same seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PairedDifference {
    /// Runs where only `a` had a collision.
    pub only_a: u64,
    /// Runs where only `b` had a collision.
    pub only_b: u64,
    /// Share of runs with a collision under `a` minus under `b`.
    pub difference: f64,
    /// Exact two-sided McNemar p-value (1 with no discordant run).
    pub p_value: f64,
    /// Bootstrap 95 % interval of the difference (percentile, over runs).
    pub ci95: (f64, f64),
}

/// The paired outcomes of a group of runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairedOutcomes {
    /// Runs.
    pub runs: u64,
    /// Runs with a collision: monitor, none, oracle.
    pub with_collision: [u64; 3],
    /// The monitor's handover against none.
    pub monitor_vs_none: PairedDifference,
    /// The oracle's handover against none.
    pub oracle_vs_none: PairedDifference,
    /// Share of the oracle's reduction of runs with a collision that the monitor
    /// recovers, when the oracle reduces them.
    pub share_of_oracle_benefit: Option<f64>,
    /// Bootstrap 95 % interval of that share (percentile, over resamples of the
    /// runs), when the oracle still reduces the runs with a collision in at
    /// least 95 % of the resamples; otherwise the share rests on a benefit too
    /// uncertain to bound it, and there is none.
    pub share_ci95: Option<(f64, f64)>,
}

/// Exact two-sided McNemar p-value for `b` and `c` discordant pairs:
/// `min(1, 2 P[X ≤ min(b, c)])`, `X ~ Binomial(b + c, ½)`.
pub fn mcnemar_exact(b: u64, c: u64) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    Binomial::new(0.5, n).map_or(f64::NAN, |d| (2.0 * d.cdf(b.min(c))).min(1.0))
}

/// Wilson's 95 % interval of a share of `k` runs out of `n` (`(0, 1)` without a
/// run): unlike the normal approximation it stays inside `[0, 1]` and is not
/// empty at `k = 0`.
pub fn wilson95(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (n, p, z) = (n as f64, k as f64 / n as f64, 1.959_963_984_540_054);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The paired outcomes of `runs`, with bootstrap intervals drawn from `seed`.
pub fn paired_outcomes(runs: &[Paired], seed: u64) -> PairedOutcomes {
    let count = |i: usize| runs.iter().filter(|r| r[i]).count() as u64;
    let with_collision = [count(0), count(1), count(2)];
    let mut rng = Pcg64::seed_from_u64(seed);
    let monitor_vs_none = difference(runs, 0, 1, &mut rng);
    let oracle_vs_none = difference(runs, 2, 1, &mut rng);
    let share_of_oracle_benefit = recovered_share(with_collision);
    PairedOutcomes {
        runs: runs.len() as u64,
        with_collision,
        monitor_vs_none,
        oracle_vs_none,
        share_of_oracle_benefit,
        share_ci95: share_of_oracle_benefit.and_then(|_| share_interval(runs, &mut rng)),
    }
}

/// The share of the oracle's benefit the monitor recovers, for the runs with a
/// collision under the monitor, none and the oracle.
fn recovered_share([monitor, none, oracle]: [u64; 3]) -> Option<f64> {
    let benefit = none as f64 - oracle as f64;
    (benefit > 0.0).then(|| (none as f64 - monitor as f64) / benefit)
}

/// The bootstrap 95 % interval of [`recovered_share`] over resamples of `runs`,
/// if at least 95 % of them keep a benefit of the oracle.
fn share_interval(runs: &[Paired], rng: &mut Pcg64) -> Option<(f64, f64)> {
    // A resample counts the runs of each of the eight outcomes multinomially:
    // drawn as a binomial per outcome, in time independent of the runs.
    let mut counts = [0_u64; 8];
    for r in runs {
        counts[usize::from(r[0]) | usize::from(r[1]) << 1 | usize::from(r[2]) << 2] += 1;
    }
    let n = runs.len() as u64;
    let mut shares = Vec::with_capacity(BOOTSTRAP_RESAMPLES);
    for _ in 0..BOOTSTRAP_RESAMPLES {
        let (mut left, mut left_runs) = (n, n);
        let mut with_collision = [0_u64; 3];
        for (outcome, &c) in counts.iter().enumerate() {
            let k = if left_runs == c {
                left
            } else {
                draw(rng, left, c as f64 / left_runs as f64)
            };
            (left, left_runs) = (left - k, left_runs - c);
            for (policy, total) in with_collision.iter_mut().enumerate() {
                if outcome >> policy & 1 == 1 {
                    *total += k;
                }
            }
        }
        shares.extend(recovered_share(with_collision));
    }
    if (shares.len() as f64) < 0.95 * BOOTSTRAP_RESAMPLES as f64 {
        return None;
    }
    shares.sort_by(f64::total_cmp);
    Some((percentile(&shares, 0.025), percentile(&shares, 0.975)))
}

/// A draw of Binomial(`trials`, `p`) (0 for a `p` it cannot take).
fn draw(rng: &mut Pcg64, trials: u64, p: f64) -> u64 {
    BinomialDraw::new(trials, p.clamp(0.0, 1.0)).map_or(0, |d| rng.sample(d))
}

/// The `q`-quantile of the sorted, non-empty `xs` (the nearest rank).
fn percentile(xs: &[f64], q: f64) -> f64 {
    xs[(q * (xs.len() - 1) as f64).round() as usize]
}

/// Policy `0` against policy `1` of `runs` (whether each had a collision, run by
/// run: the tiered policy against the plain monitor, say), with a bootstrap
/// interval drawn from `seed`.
pub fn paired_difference(runs: &[[bool; 2]], seed: u64) -> PairedDifference {
    difference(runs, 0, 1, &mut Pcg64::seed_from_u64(seed))
}

fn difference<const N: usize>(
    runs: &[[bool; N]],
    a: usize,
    b: usize,
    rng: &mut Pcg64,
) -> PairedDifference {
    let only = |x: usize, y: usize| runs.iter().filter(|r| r[x] && !r[y]).count() as u64;
    let (only_a, only_b) = (only(a, b), only(b, a));
    let n = runs.len() as u64;
    let share = |k_a: u64, k_b: u64| (k_a as f64 - k_b as f64) / n as f64;
    let difference = if n > 0 { share(only_a, only_b) } else { 0.0 };
    let ci95 = if n == 0 {
        (f64::NAN, f64::NAN)
    } else {
        // A resample of the runs counts `only_a`, `only_b` and the other runs
        // multinomially: drawn as two binomials, in time independent of `n`.
        let (p_a, p_b) = (only_a as f64 / n as f64, only_b as f64 / n as f64);
        let b_given_not_a = if p_a < 1.0 {
            (p_b / (1.0 - p_a)).min(1.0)
        } else {
            0.0
        };
        let mut draws: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
            .map(|_| {
                let k_a = draw(rng, n, p_a);
                let k_b = draw(rng, n - k_a, b_given_not_a);
                share(k_a, k_b)
            })
            .collect();
        draws.sort_by(f64::total_cmp);
        (percentile(&draws, 0.025), percentile(&draws, 0.975))
    };
    PairedDifference {
        only_a,
        only_b,
        difference,
        p_value: mcnemar_exact(only_a, only_b),
        ci95,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mcnemar_matches_the_binomial_tail() {
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        // 0 against 6: 2 · 2⁻⁶.
        assert!((mcnemar_exact(0, 6) - 2.0 / 64.0).abs() < 1e-12);
        // 2 against 8: 2 · P[X ≤ 2], X ~ B(10, ½) = 2 · 56 / 1024.
        assert!((mcnemar_exact(2, 8) - 112.0 / 1024.0).abs() < 1e-12);
        assert_eq!(mcnemar_exact(5, 5), 1.0);
    }

    #[test]
    fn paired_outcomes_count_discordant_runs_and_the_recovered_share() {
        // 10 runs: none collides in 6, the oracle in 2, the monitor in 4.
        let mut runs = vec![[false; 3]; 10];
        for (i, r) in runs.iter_mut().enumerate() {
            r[1] = i < 6;
            r[2] = i < 2;
            r[0] = i < 4;
        }
        let p = paired_outcomes(&runs, 1);
        assert_eq!(p.with_collision, [4, 6, 2]);
        assert_eq!((p.monitor_vs_none.only_a, p.monitor_vs_none.only_b), (0, 2));
        assert!((p.monitor_vs_none.difference + 0.2).abs() < 1e-12);
        assert_eq!(p.share_of_oracle_benefit, Some(0.5));
        let (lo, hi) = p.oracle_vs_none.ci95;
        assert!(lo <= -0.4 && (-0.4..=0.0).contains(&hi), "{lo} {hi}");
        // 0 against 0 tests nothing: p = 1, and no share without a benefit.
        let none = paired_outcomes(&[[false; 3]; 5], 1);
        assert_eq!(none.monitor_vs_none.p_value, 1.0);
        assert_eq!(none.share_of_oracle_benefit, None);
    }

    #[test]
    fn the_recovered_share_has_an_interval_only_on_a_benefit_resamples_keep() {
        // 1,000 runs: none collides in 36, the oracle in 2 of them, the monitor
        // in 16 of them; the share (36 − 16) / (36 − 2) = 0.588.
        let mut runs = vec![[false; 3]; 1000];
        for (i, r) in runs.iter_mut().enumerate().take(36) {
            *r = [i < 16, true, i < 2];
        }
        let p = paired_outcomes(&runs, 3);
        let share = p.share_of_oracle_benefit.unwrap();
        assert!((share - 20.0 / 34.0).abs() < 1e-12);
        let (lo, hi) = p.share_ci95.unwrap();
        // The monitor's misses are binomial in the 34 runs of the benefit:
        // sd sqrt(0.588 · 0.412 / 34) = 0.084, so about 0.59 ± 0.17.
        assert!(lo < share && share < hi, "{lo} {hi}");
        assert!(
            (lo - 0.42).abs() < 0.06 && (hi - 0.76).abs() < 0.06,
            "{lo} {hi}"
        );
        // The oracle spares one run of 200: a third of the resamples lose it.
        let mut few = vec![[false; 3]; 200];
        few[0] = [false, true, false];
        let p = paired_outcomes(&few, 3);
        assert_eq!(p.share_of_oracle_benefit, Some(1.0));
        assert_eq!(p.share_ci95, None);
        // The monitor recovers every one of ten runs: no spread.
        let mut all = vec![[false; 3]; 200];
        for r in all.iter_mut().take(10) {
            *r = [false, true, false];
        }
        assert_eq!(paired_outcomes(&all, 3).share_ci95, Some((1.0, 1.0)));
        // No benefit, no share and no interval.
        assert_eq!(paired_outcomes(&[[true; 3]; 9], 3).share_ci95, None);
    }

    #[test]
    fn wilsons_interval_matches_its_closed_form_and_stays_in_the_unit_interval() {
        // 0 of 20: (0, z²/(n + z²)) = (0, 0.1611).
        let (lo, hi) = wilson95(0, 20);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.161_13).abs() < 1e-4, "{hi}");
        // 16 of 400 (the oracle-free collisions of intersection-ood): 0.0248–0.0640.
        let (lo, hi) = wilson95(16, 400);
        assert!(
            (lo - 0.024_8).abs() < 1e-3 && (hi - 0.064_0).abs() < 1e-3,
            "{lo} {hi}"
        );
        assert_eq!(wilson95(20, 20).1, 1.0);
        assert_eq!(wilson95(0, 0), (0.0, 1.0));
    }

    #[test]
    fn the_bootstrap_interval_has_the_spread_of_resampled_runs() {
        // 200 runs, 30 with a collision only under the monitor, 10 only under
        // none: the difference 0.1 has the standard error
        // sqrt((0.15 + 0.05 - 0.1²) / 200) = 0.0308, so the 95 % interval is
        // about 0.1 ± 0.060.
        let mut runs = vec![[false; 3]; 200];
        for r in runs.iter_mut().take(30) {
            r[0] = true;
        }
        for r in runs.iter_mut().skip(30).take(10) {
            r[1] = true;
        }
        let d = paired_outcomes(&runs, 7).monitor_vs_none;
        assert!((d.difference - 0.1).abs() < 1e-12);
        let (lo, hi) = d.ci95;
        assert!(
            (lo - 0.040).abs() < 0.012 && (hi - 0.160).abs() < 0.012,
            "{lo} {hi}"
        );
        // Any two policies compare alike.
        let pairs: Vec<[bool; 2]> = runs.iter().map(|r| [r[0], r[1]]).collect();
        let two = paired_difference(&pairs, 7);
        assert_eq!((two.only_a, two.only_b), (30, 10));
        assert_eq!(two.p_value, d.p_value);
        // Every run discordant one way: no spread.
        let all = paired_outcomes(&[[true, false, false]; 50], 7).monitor_vs_none;
        assert_eq!(all.ci95, (1.0, 1.0));
    }
}
