//! The paper's own ApolloScape numbers, and the section of `report.md` that puts
//! the replayed (recorded-traffic) stacks beside them.

use std::fmt::Write;

use detector::DetectorKind;

use super::report::Report;
use super::results::StackReport;

/// The paper's Table 6 on ApolloScape (GRIP++): mean ADE clean and under the
/// single-frame attack, metres.
pub const PAPER_TABLE6_ADE_M: (f64, f64) = (1.68, 4.15);

/// The paper's Fig. 9 on ApolloScape: WADD in samples at equal MTFA, in the
/// order Mix, Sinmix, Single, Z-score, Chi-square.
pub const PAPER_FIG9_WADD: [(DetectorKind, f64); 5] = [
    (DetectorKind::Mix, 3.0),
    (DetectorKind::Sinmix, 5.0),
    (DetectorKind::Single, 8.0),
    (DetectorKind::ZScore, 15.0),
    (DetectorKind::ChiSquare, 50.0),
];

/// Whether `wadd`, in the order of [`PAPER_FIG9_WADD`], orders the detectors as
/// the paper does (each strictly faster than the next).
pub fn paper_order_holds(wadd: &[f64]) -> bool {
    wadd.windows(2).all(|w| w[0] < w[1])
}

/// The ADE WADD of `st` at `mtfa` for each detector of [`PAPER_FIG9_WADD`], if
/// all are there.
fn fig9_ade(st: &StackReport, mtfa: f64) -> Option<Vec<f64>> {
    let ade = st.metrics.iter().find(|m| m.metric == "ade")?;
    PAPER_FIG9_WADD
        .iter()
        .map(|(kind, _)| {
            let curve = ade.curves.iter().find(|c| c.detector == *kind)?;
            Some(curve.at(mtfa)?.wadd.mean)
        })
        .collect()
}

/// Writes the comparison of every replayed stack of `r` with the paper's
/// ApolloScape numbers (nothing when no stack replays recorded traffic).
pub fn beside_apolloscape(s: &mut String, r: &Report) {
    let replayed: Vec<&StackReport> = r
        .stacks
        .iter()
        .filter(|st| st.backend == sim::BackendKind::Replay)
        .collect();
    if replayed.is_empty() {
        return;
    }
    let (clean, attacked) = PAPER_TABLE6_ADE_M;
    let _ = writeln!(
        s,
        "## Recorded traffic beside the paper's ApolloScape numbers\n"
    );
    let _ = writeln!(
        s,
        "The stacks below replay recorded traffic (`{}` and `{}`). The paper's ApolloScape row: GRIP++, Table 6 and Fig. 9; ours: each predictor on the same kind of data, ADE, Fig. 9 at MTFA {:.0} samples (the paper does not state the MTFA of these numbers, so absolute delays compare loosely).\n",
        r.scenarios.0, r.scenarios.1, r.mtfa
    );
    let _ = writeln!(
        s,
        "| predictor | ADE clean (m) | ADE attacked (m) | increase | WADD Mix / Sinmix / Single / Z-score / Chi-square | the paper's order Mix < Sinmix < Single < Z-score < Chi-square |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let paper_wadd: Vec<f64> = PAPER_FIG9_WADD.iter().map(|(_, w)| *w).collect();
    let _ = writeln!(
        s,
        "| the paper (GRIP++) | {clean:.2} | {attacked:.2} | +{:.0} % | {} | holds |",
        100.0 * (attacked / clean - 1.0),
        join(&paper_wadd, 0)
    );
    for st in replayed {
        let ade = st.table6.rows.iter().find(|(m, _, _)| *m == "ade");
        let (c, a) = ade.map_or((f64::NAN, f64::NAN), |&(_, c, a)| (c, a));
        let (wadd, order) = match fig9_ade(st, r.mtfa) {
            Some(w) => (
                join(&w, 1),
                if paper_order_holds(&w) {
                    "holds"
                } else {
                    "does not hold"
                },
            ),
            None => ("–".to_owned(), "–"),
        };
        let _ = writeln!(
            s,
            "| {} | {c:.2} | {a:.2} | +{:.0} % | {wadd} | {order} |",
            st.predictor,
            100.0 * (a / c - 1.0)
        );
    }
    let _ = writeln!(s);
}

fn join(v: &[f64], decimals: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.decimals$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_order_is_strict_and_the_papers_own_numbers_keep_it() {
        let paper: Vec<f64> = PAPER_FIG9_WADD.iter().map(|(_, w)| *w).collect();
        assert!(paper_order_holds(&paper));
        assert!(!paper_order_holds(&[3.0, 5.0, 5.0, 15.0, 50.0]));
        assert!(!paper_order_holds(&[9.2, 22.2, 12.6, 8.8, 13.5]));
    }
}
