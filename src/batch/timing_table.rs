//! The hazard-timing table of `summary.md`: per group, how long after the onset
//! the ego reached the intersection box in the run without a handover, so that a
//! reader sees whether a timely alarm could have mattered at all.

use std::collections::BTreeMap;

use stack::closed_loop::HAZARD_LEAD_S;

use super::group::{GroupKey, any_run, row_start, table_head};
use super::row::{Row, quantile};

/// The table, or nothing when no run of the batch both reached an onset and
/// entered an intersection box (straight roads, open-loop runs).
pub(super) fn timing_table(
    parameters: &[String],
    groups: &BTreeMap<GroupKey, Vec<&Row>>,
) -> String {
    if !any_run(groups, |r| r.hazard_lead_s.is_some()) {
        return String::new();
    }
    let mut md = format!(
        "\nHazard timing (the runs without a handover): the time from the onset to the ego's \
         entry into the intersection box — its median and smallest (negative: the ego entered \
         before the onset), and the runs in which it came less \
         than {HAZARD_LEAD_S} s after the onset (a 3 s scoring lag, a 2.5 s takeover and as \
         long again for the detector), where even a prompt alarm hands over too late (– on \
         groups without a box).\n\n"
    );
    let under = format!("runs under {HAZARD_LEAD_S} s");
    md.push_str(&table_head(
        parameters,
        &[
            "runs",
            "runs entering the box",
            "entry − onset median (s)",
            "smallest (s)",
            &under,
        ],
    ));
    for (key, rs) in groups {
        let mut leads: Vec<f64> = rs.iter().filter_map(|r| r.hazard_lead_s).collect();
        leads.sort_by(f64::total_cmp);
        md.push_str(&row_start(parameters, key));
        let cell = |v: Option<f64>| v.map_or_else(|| "–".to_owned(), |x| format!("{x:.1}"));
        let (median, smallest) = (cell(quantile(&leads, 0.5)), cell(leads.first().copied()));
        let short = if leads.is_empty() {
            "–".to_owned()
        } else {
            leads
                .iter()
                .filter(|&&l| l < HAZARD_LEAD_S)
                .count()
                .to_string()
        };
        md.push_str(&format!(
            "| {} | {} | {median} | {smallest} | {short} |\n",
            rs.len(),
            leads.len(),
        ));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scenario: &str, seed: u64, hazard_lead_s: Option<f64>) -> Row {
        Row {
            seed,
            hazard_lead_s,
            ..super::super::row::test_row(scenario, "cv", Some([(0, 0); 3]))
        }
    }

    fn key(s: &str) -> GroupKey {
        (Vec::new(), s.to_owned(), "cv".to_owned(), "mix".to_owned())
    }

    #[test]
    fn the_timing_table_counts_the_runs_whose_hazard_came_too_soon() {
        let (a, b, c) = (
            row("junction", 1, Some(12.0)),
            row("junction", 2, Some(3.5)),
            row("junction", 3, None),
        );
        let straight = row("straight", 1, None);
        let groups = BTreeMap::from([
            (key("junction"), vec![&a, &b, &c]),
            (key("straight"), vec![&straight]),
        ]);
        let md = timing_table(&[], &groups);
        assert!(
            md.contains("| junction | cv | mix | 3 | 2 | 12.0 | 3.5 | 1 |"),
            "{md}"
        );
        assert!(
            md.contains("| straight | cv | mix | 1 | 0 | – | – | – |"),
            "{md}"
        );
    }

    #[test]
    fn a_batch_without_an_intersection_has_no_timing_table() {
        let straight = row("straight", 1, None);
        let groups = BTreeMap::from([(key("straight"), vec![&straight])]);
        assert_eq!(timing_table(&[], &groups), "");
    }
}
