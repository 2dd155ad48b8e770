//! `runs.csv`: the tidy table of a batch, one row per run and detector, every
//! column one variable, so that `pandas.read_csv` or `polars.read_csv` loads a
//! whole batch in one line.
//!
//! The run's key (scenario, predictor, handover detector, seed) and its swept
//! parameters come first, then the detector's threshold and first alarm, then the
//! run's onset and exposure and, per handover policy (monitor, never, oracle,
//! tiered), its handover and outcomes, repeated on each of the run's rows. Empty
//! cells are missing values: no alarm, no onset, or a policy the run does not
//! have (an open-loop run has none, a run without a warning no tiered one).

use stack::closed_loop::{Handover, Outcome};

use super::record::{RunRecord, cell, optional_cell};

/// The file's name in the batch folder.
pub const RUNS_CSV: &str = "runs.csv";

/// The outcome columns of each policy.
const POLICY_COLUMNS: [&str; 15] = [
    "alarm_s",
    "false_handover",
    "human_from_s",
    "collisions",
    "hard_brakes",
    "hard_brakes_after_onset",
    "min_ttc_s",
    "time_below_severe_ttc_s",
    "min_rear_ttc_s",
    "time_below_severe_rear_ttc_s",
    "min_pet_s",
    "box_entry_s",
    "warning_s",
    "cautious_s",
    "distance_m",
];

fn policy_cells(o: Option<&Outcome>) -> [String; 15] {
    match o {
        None => Default::default(),
        Some(o) => [
            optional_cell(o.alarm_s),
            o.false_handover.to_string(),
            optional_cell(o.human_from_s),
            o.collisions.to_string(),
            o.hard_brakes.to_string(),
            o.hard_brakes_after_onset.to_string(),
            optional_cell(o.min_ttc_s),
            format!("{}", o.time_below_severe_ttc_s),
            optional_cell(o.min_rear_ttc_s),
            format!("{}", o.time_below_severe_rear_ttc_s),
            optional_cell(o.min_pet_s),
            optional_cell(o.box_entry_s),
            optional_cell(o.warning_s),
            format!("{}", o.cautious_s),
            format!("{}", o.distance_m),
        ],
    }
}

/// The header of `runs.csv` with the swept `parameters`.
pub fn header(parameters: &[String]) -> Vec<String> {
    let mut h: Vec<String> = ["scenario", "predictor", "handover_detector", "seed"]
        .map(str::to_owned)
        .to_vec();
    h.extend(parameters.iter().cloned());
    h.extend(
        [
            "detector",
            "is_handover_detector",
            "threshold",
            "alarm_s",
            "delay_s",
            "false_alarm",
            "onset_s",
            "listen_from_s",
            "duration_s",
            "open_loop",
            "recording",
        ]
        .map(str::to_owned),
    );
    for p in Handover::ALL {
        h.extend(POLICY_COLUMNS.iter().map(|c| format!("{p}_{c}")));
    }
    h
}

/// The text of `runs.csv` for `records`, whose swept parameters are `parameters`.
///
/// # Errors
/// Only if the CSV writer fails, which it does not in memory.
pub fn runs_csv(parameters: &[String], records: &[RunRecord]) -> anyhow::Result<Vec<u8>> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record(header(parameters))?;
    for r in records {
        let mut run: Vec<String> = vec![
            r.scenario.clone(),
            r.predictor_label.clone(),
            r.handover_detector.name().to_owned(),
            r.seed.to_string(),
        ];
        run.extend(
            parameters
                .iter()
                .map(|p| r.parameters.get(p).map(cell).unwrap_or_default()),
        );
        let exposure = [
            optional_cell(r.onset_s),
            format!("{}", r.listen_from_s),
            format!("{}", r.duration_s),
            r.open_loop.to_string(),
            r.recording.clone().unwrap_or_default(),
        ];
        let policies: Vec<String> = Handover::ALL
            .iter()
            .flat_map(|p| policy_cells(r.outcomes.iter().find(|o| o.handover == *p)))
            .collect();
        for d in &r.detectors {
            let detector = [
                d.detector.name().to_owned(),
                (d.detector == r.handover_detector).to_string(),
                format!("{}", d.threshold),
                optional_cell(d.alarm_s),
                optional_cell(d.delay_s),
                d.false_alarm.to_string(),
            ];
            csv.write_record(
                run.iter()
                    .chain(&detector)
                    .chain(&exposure)
                    .chain(&policies),
            )?;
        }
    }
    Ok(csv.into_inner().map_err(|e| e.into_error())?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use detector::DetectorKind;
    use stack::experiment::DetectorResult;

    fn record() -> RunRecord {
        let verdict = |detector, alarm_s: Option<f64>| DetectorResult {
            detector,
            threshold: 12.5,
            alarm_s,
            delay_s: alarm_s.map(|a| a - 40.0),
            delay_frames: None,
            false_alarm: false,
        };
        let policy = |handover: Handover, collisions| Outcome {
            handover,
            collisions,
            first_collision_s: None,
            min_ttc_s: Some(2.5),
            time_below_severe_ttc_s: 0.3,
            min_rear_ttc_s: Some(4.0),
            time_below_severe_rear_ttc_s: 0.2,
            min_pet_s: None,
            box_entry_s: None,
            hard_brakes: 1,
            hard_brakes_after_onset: 1,
            max_decel_mps2: 3.0,
            alarm_s: (handover != Handover::Never).then_some(41.0),
            alarm_minus_onset_s: None,
            alarm_minus_onset_frames: None,
            human_from_s: (handover != Handover::Never).then_some(43.5),
            takeover_s: 2.5,
            onset_s: Some(40.0),
            false_handover: false,
            warning_s: (handover != Handover::Never).then_some(35.0),
            cautious_s: if handover == Handover::Tiered {
                55.0
            } else {
                0.0
            },
            distance_m: 1200.0,
            duration_s: 90.0,
        };
        RunRecord {
            scenario: "straight-deceptive".to_owned(),
            predictor_label: "cv".to_owned(),
            handover_detector: DetectorKind::Mix,
            seed: 3,
            onset_s: Some(40.0),
            duration_s: 90.0,
            listen_from_s: 10.0,
            open_loop: false,
            recording: None,
            parameters: [("takeover_s".to_owned(), serde_json::json!(2.5))].into(),
            detectors: vec![
                verdict(DetectorKind::Mix, Some(41.0)),
                verdict(DetectorKind::Single, None),
            ],
            outcomes: vec![
                policy(Handover::Monitor, 0),
                policy(Handover::Never, 1),
                policy(Handover::Oracle, 0),
                policy(Handover::Tiered, 0),
            ],
            schema_version: crate::result_file::SCHEMA_VERSION,
        }
    }

    #[test]
    fn one_row_per_run_and_detector_with_every_column_filled_as_pandas_reads_it() {
        let params = vec!["takeover_s".to_owned()];
        let text = String::from_utf8(runs_csv(&params, &[record()]).unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let header: Vec<&str> = lines[0].split(',').collect();
        assert_eq!(header.len(), 4 + 1 + 11 + 4 * POLICY_COLUMNS.len());
        assert_eq!(
            &header[..6],
            [
                "scenario",
                "predictor",
                "handover_detector",
                "seed",
                "takeover_s",
                "detector"
            ]
        );
        assert_eq!(
            lines[1],
            "straight-deceptive,cv,mix,3,2.5,mix,true,12.5,41,1,false,40,10,90,false,,\
             41,false,43.5,0,1,1,2.5,0.3,4,0.2,,,35,0,1200,\
             ,false,,1,1,1,2.5,0.3,4,0.2,,,,0,1200,\
             41,false,43.5,0,1,1,2.5,0.3,4,0.2,,,35,0,1200,\
             41,false,43.5,0,1,1,2.5,0.3,4,0.2,,,35,55,1200"
        );
        assert!(lines[2].starts_with("straight-deceptive,cv,mix,3,2.5,single,false,12.5,,,false,"));
    }

    #[test]
    fn an_open_loop_run_names_its_recording_and_leaves_the_policy_columns_empty() {
        let r = RunRecord {
            open_loop: true,
            recording: Some("data/r07.txt".to_owned()),
            outcomes: Vec::new(),
            parameters: Default::default(),
            ..record()
        };
        let text = String::from_utf8(runs_csv(&[], &[r]).unwrap()).unwrap();
        let row = text.lines().nth(1).unwrap();
        assert!(row.ends_with(&",".repeat(4 * 12 - 1)), "{row}");
        assert!(row.contains(",true,data/r07.txt,"), "{row}");
    }
}
