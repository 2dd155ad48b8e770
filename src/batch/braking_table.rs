//! The hard-braking table of `summary.md`: per group of closed-loop runs, how
//! often the ego braked hard before the onset (in the runs without a handover)
//! and after it under each policy, per hour of driving. A rate after the onset
//! above the one before it may be the traffic's as much as the OOD's; for a
//! deviation, the same seeds with the deviation made void tell them apart
//! (`docs/performance.md#hard-braking`). What a handover removes beyond that
//! is the automated driver's own braking, whatever the scene.

use std::collections::BTreeMap;

use super::group::{GroupKey, any_run, rate_cell, row_start, table_head};
use super::row::{Braking, Row};

/// The table, or nothing when no group ran closed loop.
pub(super) fn braking_table(
    parameters: &[String],
    groups: &BTreeMap<GroupKey, Vec<&Row>>,
) -> String {
    if !any_run(groups, |r| r.braking.is_some()) {
        return String::new();
    }
    let mut md = String::from(
        "\nHard braking before and after the onset, per hour of driving (the exact \
         Poisson 95 % interval, the hard brakes and the hours): before the onset in the \
         runs without a handover (every policy drives the same until a handover), and \
         after it under the monitor's handover, none and the oracle's. A rate after the \
         onset above the one before it may be the traffic's as much as the OOD's, since \
         the traffic of a run changes as it goes; for a deviation, the same seeds with the \
         deviation made void tell them apart. Beyond the OOD's, what a handover saves is \
         the automated driver's own braking, whatever the scene.\n\n",
    );
    md.push_str(&table_head(
        parameters,
        &[
            "runs",
            "before the onset, none",
            "after the onset, monitor",
            "after the onset, none",
            "after the onset, oracle",
        ],
    ));
    for (key, rs) in groups {
        let runs: Vec<(&Row, [Braking; 3])> =
            rs.iter().filter_map(|r| Some((*r, r.braking?))).collect();
        if runs.is_empty() {
            continue;
        }
        let before = total(&runs, |r, b| b[1].before(r.duration_s));
        let after = |i: usize| {
            let (n, h) = total(&runs, |r, b| b[i].after(r.duration_s));
            rate_cell(n, h)
        };
        md.push_str(&row_start(parameters, key));
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            runs.len(),
            rate_cell(before.0, before.1),
            after(0),
            after(1),
            after(2),
        ));
    }
    md
}

/// Hard brakes and hours over `runs`, as `pick` counts them in each.
fn total(
    runs: &[(&Row, [Braking; 3])],
    pick: impl Fn(&Row, &[Braking; 3]) -> (u64, f64),
) -> (u64, f64) {
    runs.iter()
        .map(|(r, b)| pick(r, b))
        .fold((0, 0.0), |(n, h), (k, x)| (n + k, h + x))
}

#[cfg(test)]
mod tests {
    use super::super::row::test_row;
    use super::*;

    #[test]
    fn the_rates_split_each_run_at_its_own_onset() {
        // Two runs of 60 s. The first reaches its onset at 30 s without a
        // handover: 3 hard brakes before it, 2 after; the monitor's run 1 after,
        // the oracle's none. The second never reaches one: 4 hard brakes, all
        // before.
        let mut a = test_row("junction", "cv", Some([(0, 0); 3]));
        let at = |hard_brakes, after_onset, onset_s| Braking {
            hard_brakes,
            after_onset,
            onset_s,
        };
        a.braking = Some([
            at(4, 1, Some(30.0)),
            at(5, 2, Some(30.0)),
            at(3, 0, Some(30.0)),
        ]);
        let mut b = test_row("junction", "cv", Some([(0, 0); 3]));
        b.braking = Some([at(4, 0, None); 3]);
        let mut groups: BTreeMap<GroupKey, Vec<&Row>> = BTreeMap::new();
        groups.insert(
            (vec![], "junction".into(), "cv".into(), "mix".into()),
            vec![&a, &b],
        );
        let md = braking_table(&[], &groups);
        let line = md.lines().last().unwrap();
        let cell = |n: u64, s: f64| rate_cell(n, s / 3600.0);
        // Before: 3 + 4 in 30 + 60 s; after: 30 s of the first run only.
        let expected = format!(
            "| junction | cv | mix | 2 | {} | {} | {} | {} |",
            cell(7, 90.0),
            cell(1, 30.0),
            cell(2, 30.0),
            cell(0, 30.0)
        );
        assert_eq!(line, expected);
        // Open loop: no table.
        let open = test_row("junction", "cv", None);
        let mut without: BTreeMap<GroupKey, Vec<&Row>> = BTreeMap::new();
        without.insert(
            (vec![], "junction".into(), "cv".into(), "mix".into()),
            vec![&open],
        );
        assert_eq!(braking_table(&[], &without), "");
    }
}
