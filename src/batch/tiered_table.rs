//! The tiered-alarms table of `summary.md`: per group of a batch run with a
//! warning threshold, the warnings (at or after the onset, and false ones per
//! hour of listening), what caution cost (time cautious, distance driven), and
//! the tiered policy's collisions and rear-end conflicts against the plain
//! monitor's, run by run.

use std::collections::BTreeMap;

use stack::paired::{Paired, paired_difference, paired_outcomes};

use super::group::{
    BOOTSTRAP_SEED, GroupKey, any_run, difference_cell, rate_cell, row_start, share_cell,
    table_head,
};
use super::row::{Row, quantile};

/// The table, or nothing when no run of the batch ran the tiered policy.
pub(super) fn tiered_table(
    parameters: &[String],
    groups: &BTreeMap<GroupKey, Vec<&Row>>,
) -> String {
    if !any_run(groups, |r| r.tiered.is_some()) {
        return String::new();
    }
    let mut md = String::from(
        "\nTiered alarms (the same seeds with the plain monitor's handover and with the tiered \
         one, cautious from the warning on): runs warned at or after the onset and the median \
         delay of that warning, false warnings per hour of listening (first warnings before \
         the onset, as calibrated), the mean time cautious per run, the distance driven \
         against the plain run's, runs with a collision under each and the tiered policy \
         against the plain one (the change in the share of runs with a collision, its \
         bootstrap 95 % interval, the exact McNemar p-value, and the discordant runs only \
         tiered / only plain), the share of the oracle's benefit each recovers (with its \
         bootstrap 95 % interval when the oracle's benefit holds in 95 % of the resamples), \
         and the runs in which the nearest follower's time-to-collision with the ego fell \
         below 1.5 s under each, compared in the same way.\n\n",
    );
    md.push_str(&table_head(
        parameters,
        &[
            "runs",
            "warned",
            "warning − onset median (s)",
            "false warnings / h of listening (95 % CI)",
            "cautious per run (s)",
            "distance, tiered vs plain",
            "runs with a collision plain / tiered",
            "tiered − plain",
            "share of the oracle's benefit plain / tiered",
            "runs with a follower's TTC below 1.5 s plain / tiered",
            "tiered − plain (follower's TTC)",
        ],
    ));
    for (key, rs) in groups {
        let runs: Vec<(&Row, _, _)> = rs
            .iter()
            .filter_map(|r| Some((*r, r.tiered?, r.outcomes?)))
            .collect();
        if runs.is_empty() {
            continue;
        }
        let n = runs.len();
        let mut delays: Vec<f64> = runs
            .iter()
            .filter(|(_, t, _)| !t.false_warning)
            .filter_map(|(_, t, _)| Some(t.warning_s? - t.onset_s?))
            .collect();
        delays.sort_by(f64::total_cmp);
        let hours: f64 = runs
            .iter()
            .filter_map(|(r, _, _)| r.warning_listening_hours())
            .sum();
        let false_warnings = runs.iter().filter(|(_, t, _)| t.false_warning).count() as u64;
        let rate = rate_cell(false_warnings, hours);
        let cautious = runs.iter().map(|(_, t, _)| t.cautious_s).sum::<f64>() / n as f64;
        let (tiered_m, plain_m) = runs.iter().fold((0.0, 0.0), |(a, b), (_, t, _)| {
            (a + t.distance_m.0, b + t.distance_m.1)
        });
        let distance = if plain_m > 0.0 {
            format!("{:+.1} %", 100.0 * (tiered_m / plain_m - 1.0))
        } else {
            "–".to_owned()
        };
        // Whether each run collided: plain monitor, none, oracle; and tiered.
        let collided: Vec<(Paired, bool)> = runs
            .iter()
            .map(|(_, t, o)| ([o[0].0 > 0, o[1].0 > 0, o[2].0 > 0], t.outcome.0 > 0))
            .collect();
        // The plain policy's paired outcomes, and the tiered one's in its place.
        let plain = paired_outcomes(
            &collided.iter().map(|(c, _)| *c).collect::<Vec<_>>(),
            BOOTSTRAP_SEED,
        );
        let tiered = paired_outcomes(
            &collided
                .iter()
                .map(|&([_, n, o], t)| [t, n, o])
                .collect::<Vec<_>>(),
            BOOTSTRAP_SEED,
        );
        let pairs: Vec<[bool; 2]> = collided.iter().map(|&(c, t)| [t, c[0]]).collect();
        let d = paired_difference(&pairs, BOOTSTRAP_SEED);
        // Rear-end conflicts: tiered against the plain monitor's run.
        let rear: Vec<[bool; 2]> = runs
            .iter()
            .filter_map(|(r, t, _)| Some([t.rear_conflict, r.rear_conflicts()?[0]]))
            .collect();
        let rear_d = paired_difference(&rear, BOOTSTRAP_SEED);
        let count = |k: usize| rear.iter().filter(|p| p[k]).count();
        md.push_str(&row_start(parameters, key));
        md.push_str(&format!(
            "| {n} | {} | {} | {rate} | {cautious:.1} | {distance} | {} / {} | {} | {} / {} \
             | {} / {} | {} |\n",
            delays.len(),
            quantile(&delays, 0.5).map_or_else(|| "–".to_owned(), |x| format!("{x:.1}")),
            plain.with_collision[0],
            tiered.with_collision[0],
            difference_cell(&d),
            share_cell(&plain),
            share_cell(&tiered),
            count(1),
            count(0),
            difference_cell(&rear_d),
        ));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::super::row::{TieredRun, test_row};
    use super::*;

    /// A run of `scenario` at `seed` whose plain monitor run collided (`plain`), and
    /// whose tiered run, warned at `warning_s`, did (`tiered`); none collides
    /// without a handover, the oracle never.
    fn row(seed: u64, plain: bool, tiered: bool, warning_s: Option<f64>) -> Row {
        let mut r = test_row(
            "junction",
            "cv",
            Some([(u64::from(plain), 0), (1, 0), (0, 0)]),
        );
        r.seed = seed;
        r.tiered = Some(TieredRun {
            outcome: (u64::from(tiered), 0),
            warning_s,
            false_warning: stack::closed_loop::before_onset(warning_s, r.onset_s),
            onset_s: r.onset_s,
            cautious_s: warning_s.map_or(0.0, |w| r.duration_s - w),
            distance_m: (900.0, 1000.0),
            rear_conflict: false,
        });
        r
    }

    #[test]
    fn the_table_compares_the_tiered_runs_with_the_plain_ones_seed_by_seed() {
        // Four runs (onset at 30 s of 60, listening from 10 s): two warned after
        // the onset, one falsely at 20 s, one never. Plain collides in three,
        // tiered in one of those.
        let mut rows = [
            row(1, true, false, Some(32.0)),
            row(2, true, false, Some(36.0)),
            row(3, true, true, Some(20.0)),
            row(4, false, false, None),
        ];
        // A follower closes in on the plain run of seed 1 and on the tiered runs
        // of seeds 1 and 3.
        rows[0].severity.as_mut().unwrap()[0].min_rear_ttc_s = Some(1.2);
        for k in [0, 2] {
            rows[k].tiered.as_mut().unwrap().rear_conflict = true;
        }
        let mut groups: BTreeMap<GroupKey, Vec<&Row>> = BTreeMap::new();
        groups.insert(
            (vec![], "junction".into(), "cv".into(), "mix".into()),
            rows.iter().collect(),
        );
        let md = tiered_table(&[], &groups);
        let line = md.lines().last().unwrap();
        // Warned: 2, delay median 2 or 6 s (nearest rank of two: the upper).
        assert!(
            line.starts_with("| junction | cv | mix | 4 | 2 | 6.0 |"),
            "{line}"
        );
        // One false warning in 10 + 20 + 20 + 20 s of listening = 70 s.
        let hours = 70.0 / 3600.0;
        assert!(
            line.contains(&format!("{:.2} (", 1.0 / hours)) && line.contains("1 in 0.02 h"),
            "{line}"
        );
        // Cautious (28 + 24 + 40 + 0) / 4 = 23 s; 10 % less distance.
        assert!(line.contains("| 23.0 | -10.0 % | 3 / 1 |"), "{line}");
        // Tiered against plain: −2 of 4 runs, discordant 0 / 2 (p = 0.5).
        assert!(line.contains("-0.500 ("), "{line}");
        assert!(line.contains("p = 0.500 (0 / 2)"), "{line}");
        // None collides in 4, the oracle in 0: plain recovers 25 %, tiered 75 %;
        // every resample keeps the oracle's benefit, so both have an interval.
        assert!(
            line.contains("| 25 % (0 to 75 %) / 75 % (25 to 100 %) |"),
            "{line}"
        );
        // Rear-end conflicts: 1 plain, 2 tiered; only tiered in one run (seed 3).
        assert!(line.contains("| 1 / 2 | +0.250 ("), "{line}");
        assert!(line.ends_with("p = 1.000 (1 / 0) |"), "{line}");
        // Without a tiered run there is no table.
        let plain = test_row("junction", "cv", Some([(0, 0); 3]));
        let mut without: BTreeMap<GroupKey, Vec<&Row>> = BTreeMap::new();
        without.insert(
            (vec![], "junction".into(), "cv".into(), "mix".into()),
            vec![&plain],
        );
        assert_eq!(tiered_table(&[], &without), "");
    }
}
