//! The batch summaries: one CSV row per finished run, and a markdown table
//! aggregated over seeds. An open-loop run (a replay) has no handover: its alarm is
//! the handover detector's first alarm, a false one if before the onset, and its
//! outcome columns are empty in the CSV and `n/a` in the table. The CSV is written
//! with the `csv` crate: a scenario or predictor name holding a comma or a quote is
//! quoted.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;
use super::group::{
    BOOTSTRAP_SEED, GroupKey, difference_cell, rate_cell, row_start, share_cell, table_head,
};
use super::record::{optional_cell, read_all};
use super::row::{Row, Severity, quantile, sorted_delays};

/// The columns of `summary.csv`.
const CSV_HEADER: [&str; 17] = [
    "scenario",
    "predictor",
    "handover_detector",
    "seed",
    "onset_s",
    "alarm_s",
    "alarm_minus_onset_s",
    "false_handover",
    "collisions_monitor",
    "hard_brakes_monitor",
    "collisions_never",
    "hard_brakes_never",
    "collisions_oracle",
    "hard_brakes_oracle",
    "collisions_tiered",
    "hard_brakes_tiered",
    "warning_s",
];

/// The paired-outcomes table of the closed-loop groups: runs with a collision per
/// policy, and the monitor's and the oracle's handover against none, run by run.
fn paired_table(parameters: &[String], groups: &BTreeMap<GroupKey, Vec<&Row>>) -> String {
    let intro = "\nPaired outcomes (the same seeds under each policy): runs with a collision, and each \
         handover against none — the change in the share of runs with a collision, its \
         bootstrap 95 % interval, the exact McNemar p-value and the discordant runs (only \
         this policy / only none); a difference resting on no discordant run tests nothing. \
         The share of the oracle's benefit the monitor recovers has its bootstrap 95 % \
         interval when the oracle's benefit holds in 95 % of the resamples.\n\n";
    paired_event_table(
        parameters,
        groups,
        intro,
        "runs with a collision monitor / none / oracle",
        |r| r.outcomes.map(|o| [o[0].0 > 0, o[1].0 > 0, o[2].0 > 0]),
    )
}

/// The same pairing for the rear-end conflict: runs in which the nearest follower's
/// time-to-collision with the ego fell below 1.5 s.
fn paired_rear_table(parameters: &[String], groups: &BTreeMap<GroupKey, Vec<&Row>>) -> String {
    let severe = stack::closed_loop::SEVERE_TTC_S;
    let intro = format!(
        "\nPaired rear-end conflicts: the runs in which the nearest follower's \
         time-to-collision with the ego fell below {severe} s, compared as the collisions \
         above.\n\n"
    );
    paired_event_table(
        parameters,
        groups,
        &intro,
        &format!("runs with a follower's TTC below {severe} s monitor / none / oracle"),
        Row::rear_conflicts,
    )
}

/// A paired table of one per-run event (`event`: whether it happened under the
/// monitor's handover, none and the oracle's; `None` for an open-loop run), with
/// `intro` before it and `count_header` over the counts.
fn paired_event_table(
    parameters: &[String],
    groups: &BTreeMap<GroupKey, Vec<&Row>>,
    intro: &str,
    count_header: &str,
    event: impl Fn(&Row) -> Option<stack::paired::Paired>,
) -> String {
    let mut md = intro.to_owned();
    md.push_str(&table_head(
        parameters,
        &[
            "runs",
            count_header,
            "monitor − none",
            "oracle − none",
            "share of the oracle's benefit recovered",
        ],
    ));
    for (key, rs) in groups {
        let runs: Vec<stack::paired::Paired> = rs.iter().filter_map(|r| event(r)).collect();
        if runs.is_empty() {
            continue;
        }
        let p = stack::paired::paired_outcomes(&runs, BOOTSTRAP_SEED);
        let [m, n, o] = p.with_collision;
        md.push_str(&row_start(parameters, key));
        md.push_str(&format!(
            "| {} | {m} / {n} / {o} | {} | {} | {} |\n",
            p.runs,
            difference_cell(&p.monitor_vs_none),
            difference_cell(&p.oracle_vs_none),
            share_cell(&p),
        ));
    }
    md
}

/// The conflict table of the closed-loop groups: per policy, the mean time per run
/// with a time-to-collision below 1.5 s and the runs whose time-to-collision fell
/// below 1.5 s, with the leader and of the nearest follower, and the runs with a
/// post-encroachment time below 1.5 s.
fn severity_table(parameters: &[String], groups: &BTreeMap<GroupKey, Vec<&Row>>) -> String {
    let severe = stack::closed_loop::SEVERE_TTC_S;
    let mut md = format!(
        "\nConflicts (the same seeds under each policy), monitor / none / oracle: the mean \
         time per run with a time-to-collision with the leader below {severe} s, the runs \
         whose time-to-collision fell below {severe} s, the same for the nearest follower \
         closing in on the ego (the rear-end conflict a hard brake creates), and the runs \
         with a post-encroachment time below {severe} s with a road user whose path crossed \
         the ego's in an intersection (– on roads without one).\n\n"
    );
    let columns = [
        format!("time below TTC {severe} s per run (s)"),
        format!("runs with TTC below {severe} s"),
        format!("time below a follower's TTC {severe} s per run (s)"),
        format!("runs with a follower's TTC below {severe} s"),
        format!("runs with PET below {severe} s"),
    ];
    let mut head = vec!["runs"];
    head.extend(columns.iter().map(String::as_str));
    md.push_str(&table_head(parameters, &head));
    for (key, rs) in groups {
        let runs: Vec<&[Severity; 3]> = rs.iter().filter_map(|r| r.severity.as_ref()).collect();
        if runs.is_empty() {
            continue;
        }
        let per_policy = |cell: &dyn Fn(usize) -> String| -> String {
            (0..3).map(cell).collect::<Vec<_>>().join(" / ")
        };
        let mean = |pick: fn(&Severity) -> f64| -> String {
            per_policy(&|i| {
                let total: f64 = runs.iter().map(|r| pick(&r[i])).sum();
                format!("{:.2}", total / runs.len() as f64)
            })
        };
        let count = |pick: fn(&Severity) -> Option<f64>| -> String {
            per_policy(&|i| {
                runs.iter()
                    .filter(|r| stack::closed_loop::below_severe(pick(&r[i])))
                    .count()
                    .to_string()
            })
        };
        let has_box = runs.iter().any(|r| r.iter().any(|s| s.min_pet_s.is_some()));
        md.push_str(&row_start(parameters, key));
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            runs.len(),
            mean(|s| s.below_severe_ttc_s),
            count(|s| s.min_ttc_s),
            mean(|s| s.below_severe_rear_ttc_s),
            count(|s| s.min_rear_ttc_s),
            if has_box {
                count(|s| s.min_pet_s)
            } else {
                "–".to_owned()
            },
        ));
    }
    md
}

/// The text of `summary.csv`: one row per run, the swept `parameters` (if any)
/// after the seed, fields quoted where they hold a comma or a quote.
fn summary_csv(parameters: &[String], rows: &[Row]) -> anyhow::Result<Vec<u8>> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    let (key, rest) = CSV_HEADER.split_at(4);
    csv.write_record(
        key.iter()
            .copied()
            .chain(parameters.iter().map(String::as_str))
            .chain(rest.iter().copied()),
    )?;
    for r in rows {
        let outcomes: Vec<String> = match r.outcomes {
            Some(o) => o
                .iter()
                .flat_map(|(c, b)| [c.to_string(), b.to_string()])
                .collect(),
            None => vec![String::new(); 6],
        };
        let tiered: [String; 3] = match r.tiered {
            Some(t) => [
                t.outcome.0.to_string(),
                t.outcome.1.to_string(),
                optional_cell(t.warning_s),
            ],
            None => Default::default(),
        };
        let (seed, onset, alarm, delay) = (
            r.seed.to_string(),
            optional_cell(r.onset_s),
            optional_cell(r.alarm_s),
            optional_cell(r.delay_s),
        );
        let key = [r.scenario.as_str(), &r.predictor, &r.handover, &seed];
        let fields = [
            onset.as_str(),
            &alarm,
            &delay,
            if r.false_handover { "true" } else { "false" },
        ];
        csv.write_record(
            key.into_iter()
                .chain(r.parameters.iter().map(String::as_str))
                .chain(fields)
                .chain(outcomes.iter().map(String::as_str))
                .chain(tiered.iter().map(String::as_str)),
        )?;
    }
    Ok(csv.into_inner().map_err(|e| e.into_error())?)
}

/// The opening paragraph of `summary.md`: the run settings the batch file set
/// apart from their defaults (`key = value`, as in `settings`; `None` when they
/// could not be compared).
fn settings_line(settings: Option<&[String]>) -> String {
    let Some(settings) = settings else {
        return "Run settings: in batch.json.\n\n".to_owned();
    };
    if settings.is_empty() {
        return "Run settings: the defaults (every setting is in batch.json).\n\n".to_owned();
    }
    let set: Vec<String> = settings.iter().map(|s| format!("`{s}`")).collect();
    format!(
        "Run settings apart from the defaults: {} (every setting is in batch.json).\n\n",
        set.join(", ")
    )
}

/// Writes `summary.csv`, `summary.md` and `runs.csv` from the finished runs
/// among `dirs`, whose swept parameters are `parameters` (empty without a sweep)
/// and whose settings apart from the defaults are `settings` (`key = value`;
/// `None` when they could not be compared).
///
/// # Errors
/// A result that cannot be read, or a file that cannot be written.
pub fn write(
    out: &Path,
    settings: Option<&[String]>,
    parameters: &[String],
    dirs: &[PathBuf],
) -> anyhow::Result<Vec<PathBuf>> {
    let records = read_all(dirs)?;
    let rows: Vec<Row> = records.iter().map(Row::of).collect();
    let csv = summary_csv(parameters, &rows)?;
    let csv_path = out.join("summary.csv");
    write_atomic(&csv_path, &csv)?;

    let mut groups: BTreeMap<GroupKey, Vec<&Row>> = BTreeMap::new();
    for r in &rows {
        groups
            .entry((
                r.parameters.clone(),
                r.scenario.clone(),
                r.predictor.clone(),
                r.handover.clone(),
            ))
            .or_default()
            .push(r);
    }
    let mut md = settings_line(settings);
    md.push_str(&table_head(
        parameters,
        &[
            "runs",
            "detected",
            "delay median (s)",
            "delay p10–p90 (s)",
            "false handovers / h of listening (95 % CI)",
            "collisions monitor / none / oracle",
            "hard brakes monitor / none / oracle",
        ],
    ));
    for (key, rs) in &groups {
        md.push_str(&row_start(parameters, key));
        let delays = sorted_delays(rs.iter().copied());
        // Exposure: in-distribution listening time, from the settling time to
        // the onset (or the end), or to a false handover, which ends listening.
        let id_hours: f64 = rs.iter().map(|r| r.listening_hours()).sum();
        let false_count = rs.iter().filter(|r| r.false_handover).count() as u64;
        // Collisions (j = 0) or hard brakes (j = 1) of each policy, summed; `n/a`
        // for open-loop runs.
        let column = |j: usize| -> String {
            let closed: Vec<[(u64, u64); 3]> = rs.iter().filter_map(|r| r.outcomes).collect();
            if closed.is_empty() {
                return "n/a".to_owned();
            }
            (0..3)
                .map(|i| {
                    let sum: u64 = closed
                        .iter()
                        .map(|o| if j == 0 { o[i].0 } else { o[i].1 })
                        .sum();
                    sum.to_string()
                })
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let fmt = |v: Option<f64>| v.map_or_else(|| "–".to_owned(), |x| format!("{x:.1}"));
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            rs.len(),
            delays.len(),
            fmt(quantile(&delays, 0.5)),
            match (quantile(&delays, 0.1), quantile(&delays, 0.9)) {
                (Some(lo), Some(hi)) => format!("{lo:.1}–{hi:.1}"),
                _ => "–".to_owned(),
            },
            rate_cell(false_count, id_hours),
            column(0),
            column(1),
        ));
    }
    md.push_str(&paired_table(parameters, &groups));
    md.push_str(&severity_table(parameters, &groups));
    md.push_str(&paired_rear_table(parameters, &groups));
    md.push_str(&super::timing_table::timing_table(parameters, &groups));
    md.push_str(&super::braking_table::braking_table(parameters, &groups));
    md.push_str(&super::tiered_table::tiered_table(parameters, &groups));
    let md_path = out.join("summary.md");
    write_atomic(&md_path, md.as_bytes())?;
    let runs_path = out.join(super::runs_table::RUNS_CSV);
    write_atomic(
        &runs_path,
        &super::runs_table::runs_csv(parameters, &records)?,
    )?;
    let mut files = vec![csv_path, md_path, runs_path];
    files.extend(super::outcome_figure::write(out, parameters, &groups)?);
    files.extend(super::sweep_figures::write(out, parameters, &rows)?);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::super::row::test_row as row;
    use super::*;

    #[test]
    fn the_conflict_table_gives_time_below_the_severe_ttc_and_counts_per_policy() {
        let conflict = |below, ttc, pet| Severity {
            below_severe_ttc_s: below,
            min_ttc_s: ttc,
            min_pet_s: pet,
            ..Severity::default()
        };
        let a = Row {
            severity: Some([
                conflict(0.4, Some(1.2), Some(2.0)),
                conflict(1.0, Some(0.8), Some(0.9)),
                conflict(0.0, Some(3.0), None),
            ]),
            ..row("junction", "cv", Some([(0, 0); 3]))
        };
        let b = Row {
            seed: 8,
            severity: Some([
                conflict(0.0, None, Some(1.4)),
                conflict(0.2, Some(1.4), None),
                conflict(0.0, None, None),
            ]),
            ..row("junction", "cv", Some([(0, 0); 3]))
        };
        let rear = |below, ttc| Severity {
            below_severe_rear_ttc_s: below,
            min_rear_ttc_s: ttc,
            ..Severity::default()
        };
        let straight = Row {
            severity: Some([rear(0.5, Some(1.0)), rear(0.0, Some(2.0)), rear(0.0, None)]),
            ..row("straight", "cv", Some([(0, 0); 3]))
        };
        let key = |s: &str| (Vec::new(), s.to_owned(), "cv".to_owned(), "mix".to_owned());
        let groups = BTreeMap::from([
            (key("junction"), vec![&a, &b]),
            (key("straight"), vec![&straight]),
        ]);
        let md = severity_table(&[], &groups);
        assert!(
            md.contains(
                "| junction | cv | mix | 2 | 0.20 / 0.60 / 0.00 | 1 / 2 / 0 | 0.00 / 0.00 / 0.00 \
                 | 0 / 0 / 0 | 1 / 1 / 0 |"
            ),
            "{md}"
        );
        assert!(
            md.contains(
                "| straight | cv | mix | 1 | 0.00 / 0.00 / 0.00 | 0 / 0 / 0 | 0.50 / 0.00 / 0.00 \
                 | 1 / 0 / 0 | – |"
            ),
            "{md}"
        );
    }

    #[test]
    fn rear_end_conflicts_are_paired_run_by_run_like_collisions() {
        let rear = |ttc: [Option<f64>; 3]| Row {
            severity: Some(ttc.map(|t| Severity {
                min_rear_ttc_s: t,
                ..Severity::default()
            })),
            ..row("junction", "cv", Some([(0, 0); 3]))
        };
        let (a, b, c) = (
            rear([Some(1.2), Some(0.9), Some(3.0)]),
            rear([None, Some(1.4), None]),
            rear([Some(2.0), Some(2.0), Some(1.0)]),
        );
        let key = (
            Vec::new(),
            "junction".to_owned(),
            "cv".to_owned(),
            "mix".to_owned(),
        );
        let groups = BTreeMap::from([(key, vec![&a, &b, &c])]);
        let md = paired_rear_table(&[], &groups);
        assert!(
            md.contains(
                "| runs | runs with a follower's TTC below 1.5 s monitor / none / oracle |"
            ),
            "{md}"
        );
        // Monitor 1, none 2, oracle 1; the monitor against none: only none in one
        // run; the oracle: one run each way.
        assert!(
            md.contains("| junction | cv | mix | 3 | 1 / 2 / 1 | -0.333"),
            "{md}"
        );
        assert!(md.contains("p = 1.000 (0 / 1)"), "{md}");
        assert!(md.contains("p = 1.000 (1 / 2)"), "{md}");
    }

    #[test]
    fn ordinary_rows_are_plain_comma_separated_values() {
        let text = summary_csv(
            &[],
            &[
                row("straight-ood", "cv", Some([(0, 1), (2, 3), (0, 0)])),
                Row {
                    onset_s: None,
                    alarm_s: None,
                    delay_s: None,
                    false_handover: true,
                    ..row("weave", "ridge-m1", None)
                },
            ],
        )
        .unwrap();
        let expected = format!(
            "{}\nstraight-ood,cv,mix,7,30,31.25,1.25,false,0,1,2,3,0,0,,,\n\
             weave,ridge-m1,mix,7,,,,true,,,,,,,,,\n",
            CSV_HEADER.join(",")
        );
        assert_eq!(String::from_utf8(text).unwrap(), expected);
    }

    #[test]
    fn names_with_commas_and_quotes_are_quoted_and_read_back() {
        let (scenario, predictor) = ("merge, wet", "ridge-\"m1\"");
        let text = summary_csv(&[], &[row(scenario, predictor, None)]).unwrap();
        let line = String::from_utf8(text.clone()).unwrap();
        assert!(
            line.contains("\n\"merge, wet\",\"ridge-\"\"m1\"\"\",mix,"),
            "{line}"
        );
        let mut reader = csv::Reader::from_reader(text.as_slice());
        assert_eq!(reader.headers().unwrap(), CSV_HEADER.as_slice());
        let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(records.len(), 1);
        assert_eq!(records[0].len(), CSV_HEADER.len());
        assert_eq!((&records[0][0], &records[0][1]), (scenario, predictor));
        assert_eq!(&records[0][6], "1.25");
    }
}
