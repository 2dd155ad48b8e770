//! Plain-text tables of run results.

use stack::experiment::ExperimentResult;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_owned(), |x| format!("{x:.digits$}"))
}

/// One line per detector: threshold, first alarm, delay, false alarm.
pub fn detector_table(r: &ExperimentResult) -> String {
    let mut out = format!(
        "{:<10} {:>9} {:>9} {:>10} {:>8}  {}\n",
        "detector", "threshold", "alarm_s", "delay_s", "frames", "false alarm"
    );
    for d in &r.detectors {
        out.push_str(&format!(
            "{:<10} {:>9.3} {:>9} {:>10} {:>8}  {}\n",
            d.detector,
            d.threshold,
            opt(d.alarm_s, 1),
            opt(d.delay_s, 1),
            d.delay_frames
                .map_or_else(|| "-".to_owned(), |f| f.to_string()),
            if d.false_alarm { "yes" } else { "no" }
        ));
    }
    out
}

/// One line per handover policy: collisions, minimum TTC, hard brakes; one line
/// saying why there are none after an open-loop run.
pub fn outcome_table(r: &ExperimentResult) -> String {
    if r.open_loop {
        return "handover   not applicable: open loop (recorded traffic cannot react to the ego)\n"
            .to_owned();
    }
    let mut out = format!(
        "{:<9} {:>10} {:>11} {:>11} {:>11} {:>9}\n",
        "handover", "collisions", "min_ttc_s", "hard_brakes", "max_decel", "human_at"
    );
    for o in &r.outcomes {
        out.push_str(&format!(
            "{:<9} {:>10} {:>11} {:>11} {:>11.1} {:>9}\n",
            o.handover.name(),
            o.collisions,
            opt(o.min_ttc_s, 2),
            o.hard_brakes,
            o.max_decel_mps2,
            opt(o.human_from_s, 1)
        ));
    }
    out
}
