//! Plain-text tables of run results.

use stack::calibration::Calibration;
use stack::experiment::ExperimentResult;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_owned(), |x| format!("{x:.digits$}"))
}

/// One line per detector: threshold, first alarm, delay, false alarm, and the
/// false-handover rate its threshold gave on held-out in-distribution runs (with
/// the Poisson 95 % interval), from `calibration`.
pub fn detector_table(r: &ExperimentResult, calibration: &Calibration) -> String {
    let mut out = format!(
        "{:<10} {:>10} {:>9} {:>10} {:>8}  {:<11}  {}\n",
        "detector",
        "threshold",
        "alarm_s",
        "delay_s",
        "frames",
        "false alarm",
        "held-out false/h (95 % CI)"
    );
    for (d, c) in r.detectors.iter().zip(&calibration.detectors) {
        let (threshold, rate) = match &c.system {
            Some(s) if !s.feasible => ("infeasible".to_owned(), "never alarms".to_owned()),
            Some(s) => {
                let v = &s.validation;
                (
                    format!("{:.3}", d.threshold),
                    format!(
                        "{:.2} ({:.2}–{:.2}) in {:.1} h",
                        v.per_hour, v.ci95_per_hour.0, v.ci95_per_hour.1, v.hours
                    ),
                )
            }
            None => (format!("{:.3}", d.threshold), "-".to_owned()),
        };
        out.push_str(&format!(
            "{:<10} {:>10} {:>9} {:>10} {:>8}  {:<11}  {}\n",
            d.detector,
            threshold,
            opt(d.alarm_s, 1),
            opt(d.delay_s, 1),
            d.delay_frames
                .map_or_else(|| "-".to_owned(), |f| f.to_string()),
            if d.false_alarm { "yes" } else { "no" },
            rate
        ));
    }
    out
}

/// The handover detector's warning threshold (tiered alarms) and the rate of
/// false warnings it gave on held-out in-distribution runs; nothing without one.
pub fn warning_line(r: &ExperimentResult, calibration: &Calibration) -> String {
    let Some(w) = calibration
        .detectors
        .iter()
        .find(|c| c.kind == r.handover_detector)
        .and_then(|c| c.system.as_ref()?.warning.as_ref())
    else {
        return String::new();
    };
    if !w.feasible {
        return format!(
            "warning ({}): infeasible, never warns\n",
            r.handover_detector
        );
    }
    let v = &w.validation;
    format!(
        "warning ({}): threshold {:.3}, held-out false warnings/h {:.2} ({:.2}–{:.2}) in {:.1} h\n",
        r.handover_detector, w.threshold, v.per_hour, v.ci95_per_hour.0, v.ci95_per_hour.1, v.hours
    )
}

/// One line per handover policy: collisions, minimum TTC with the leader and of
/// the nearest follower, hard brakes, when the
/// human took over (and, with tiered alarms, the warning, the time cautious and
/// the distance driven); one line saying why there are none after an open-loop
/// run.
pub fn outcome_table(r: &ExperimentResult) -> String {
    if r.open_loop {
        return "handover   not applicable: open loop (recorded traffic cannot react to the ego)\n"
            .to_owned();
    }
    let tiered = r
        .outcomes
        .iter()
        .any(|o| o.handover == stack::closed_loop::Handover::Tiered);
    let mut out = format!(
        "{:<9} {:>10} {:>11} {:>11} {:>11} {:>11} {:>9}",
        "handover", "collisions", "min_ttc_s", "rear_ttc_s", "hard_brakes", "max_decel", "human_at"
    );
    if tiered {
        out.push_str(&format!(
            " {:>10} {:>10} {:>10}",
            "warned_at", "cautious_s", "distance_m"
        ));
    }
    out.push('\n');
    for o in &r.outcomes {
        out.push_str(&format!(
            "{:<9} {:>10} {:>11} {:>11} {:>11} {:>11.1} {:>9}",
            o.handover.name(),
            o.collisions,
            opt(o.min_ttc_s, 2),
            opt(o.min_rear_ttc_s, 2),
            o.hard_brakes,
            o.max_decel_mps2,
            opt(o.human_from_s, 1)
        ));
        if tiered {
            out.push_str(&format!(
                " {:>10} {:>10.1} {:>10.0}",
                opt(o.warning_s, 1),
                o.cautious_s,
                o.distance_m
            ));
        }
        out.push('\n');
    }
    out
}
