//! `report.md`: the claims first, then each table and figure of the paper as we
//! measured it.

use std::fmt::Write;

use super::report::Report;
use super::results::{MetricReport, StackReport};

/// The whole report as markdown.
pub fn render(r: &Report) -> String {
    let mut s = String::new();
    header(&mut s, r);
    if !r.failures.is_empty() {
        let _ = writeln!(s, "## Incomplete: these parts failed\n");
        for f in &r.failures {
            let _ = writeln!(s, "- {f}");
        }
        let _ = writeln!(
            s,
            "\nThe claims below are checked on the parts that completed.\n"
        );
    }
    claims(&mut s, r);
    super::paper::beside_apolloscape(&mut s, r);
    for stack in &r.stacks {
        stack_section(&mut s, r, stack);
    }
    claim_details(&mut s, r);
    s
}

fn header(s: &mut String, r: &Report) {
    let _ = writeln!(
        s,
        "# The paper's experiments, reproduced with oodwatch {}\n",
        r.version
    );
    let _ = writeln!(
        s,
        "{} run. Backends: {}. Predictors: {} (learned ones trained on `{}`). Pre-change errors: `{}`; post-change errors: `{}` after its onset ({} and {} run(s)). Model-based part on {}: {} trials per estimate (Fig. 6 and recorded streams: {}), Fig. 9 at MTFA {} samples, Fig. 10 at MTFA {}. Closed loop (open loop for recorded traffic): {} run(s) of `{}`, thresholds calibrated on blocks of the recorded ID streams to MTFA {} frames.\n",
        if r.quick { "Quick" } else { "Full" },
        names(&r.backends),
        names(&r.predictors),
        r.train_scenario,
        r.scenarios.0,
        r.scenarios.1,
        r.pool_runs.0,
        r.pool_runs.1,
        r.components.describe(),
        r.trials,
        r.aux_trials,
        r.mtfa,
        list(&r.curve_targets),
        r.loop_runs,
        r.scenarios.1,
        r.mtfa,
    );
    let _ = writeln!(
        s,
        "Delays are in samples (monitor frames) from the change; MTFA in samples. WADD on fitted models puts the change at the first sample (after a full window for Z-score and Chi-square). Figures are under `figures/` (SVG and PNG), learned models under `models/`, every number in `report.json`.\n"
    );
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.0}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn claims(s: &mut String, r: &Report) {
    let _ = writeln!(s, "## The paper's claims against our numbers\n");
    let _ = writeln!(
        s,
        "| claim | source | theory guarantees it | verdict | holds in |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for c in &r.claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | **{}** | {} |",
            c.statement,
            c.source,
            if c.guaranteed {
                "yes (on fitted-model data)"
            } else {
                "no"
            },
            c.verdict,
            c.holds_in()
        );
    }
    let _ = writeln!(
        s,
        "\nA case with too few events to refute a claim (for the handover claims, fewer \
         than {} runs that differ between the two policies) counts neither way; a claim \
         with no other case is *not testable*. The numbers behind each verdict are at \
         the end of this report.\n",
        super::claims::MIN_DISCORDANT
    );
}

fn stack_section(s: &mut String, r: &Report, st: &StackReport) {
    let _ = writeln!(s, "## {} \n", st.label());
    if let Some((ade, cv)) = st.validation_ade_m {
        let _ = writeln!(
            s,
            "Validation ADE {ade:.3} m (constant velocity {cv:.3} m).\n"
        );
    }
    let _ = writeln!(
        s,
        "**Table 6** — mean errors on {} ID windows, clean and with one history frame moved by at most {} m:\n",
        st.table6.windows, st.table6.bound_m
    );
    let _ = writeln!(
        s,
        "| metric | clean (m) | perturbed (m) | increase |\n|---|---|---|---|"
    );
    for (m, c, a) in &st.table6.rows {
        let _ = writeln!(
            s,
            "| {m} | {c:.3} | {a:.3} | {:+.1} % |",
            100.0 * (a - c) / c.max(1e-12)
        );
    }
    let _ = writeln!(s);
    for m in &st.metrics {
        metric_section(s, r, st, m);
    }
    let label = format!("{}-{}", st.backend, st.predictor);
    let _ = writeln!(s, "Fig. 9: `figures/fig9-{label}.png`.\n");
}

fn metric_section(s: &mut String, r: &Report, st: &StackReport, m: &MetricReport) {
    let label = format!("{}-{}-{}", st.backend, st.predictor, m.metric);
    let _ = writeln!(s, "### {} — {}\n", st.label(), m.metric.to_uppercase());
    let comps = |c: &[super::models::ComponentJson]| {
        c.iter()
            .map(|c| format!("{:.2}·N({:.3}, {:.3}²)", c.weight, c.mean_m, c.sd_m))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    let _ = writeln!(
        s,
        "**Fig. 5** (`figures/fig5-{label}.png`): {} pre-change errors, mean {:.3} m, f = {}; {} post-change errors, mean {:.3} m, g = {}.\n",
        m.pool_sizes.0,
        m.pool_means_m.0,
        comps(&m.f),
        m.pool_sizes.1,
        m.pool_means_m.1,
        comps(&m.g)
    );
    let k = &m.kl;
    let _ = writeln!(
        s,
        "**Tables 2–3** — D(g‖f) {:.4}, D(f‖g) {:.4}, D(g‖ĝ) {:.4}, D(f‖ĝ) {:.4}, D(f‖f̂) {:.4}, D(g‖f̂) {:.4}.\n",
        k.g_f.value, k.f_g.value, k.g_ghat.value, k.f_ghat.value, k.f_fhat.value, k.g_fhat.value
    );
    let _ = writeln!(
        s,
        "**Tables 8–9** and Definition 1:\n\n| CUSUM | E_f[log L] | Var_f | E_g[log L] | Var_g | Table 7 E_f / E_g | correct |\n|---|---|---|---|---|---|---|"
    );
    for row in &m.llr {
        let _ = writeln!(
            s,
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} / {:.4} | {} |",
            row.detector,
            row.pre_mean.value,
            row.pre_variance.value,
            row.post_mean.value,
            row.post_variance.value,
            row.table7_pre,
            row.table7_post,
            if row.correct { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(
        s,
        "\n**Fig. 9 / Fig. 10** (`figures/fig10-{label}.png`) — WADD ± s.e. at each MTFA, fitted models; R² of WADD on ln MTFA; last columns: at MTFA {:.0} on blocks of the recorded streams, and in closed loop (frames from the onset, scoring lag of {} included; detected / early / missed of {} runs; ID run alarm):\n",
        r.mtfa, m.closed_loop.scoring_lag_frames, m.closed_loop.runs
    );
    let mut head = String::from("| detector |");
    let mut rule = String::from("|---|");
    let targets = m
        .curves
        .first()
        .map(|c| c.points.iter().map(|p| p.target).collect::<Vec<_>>())
        .unwrap_or_default();
    for t in targets {
        let _ = write!(head, " MTFA {t:.0} |");
        rule.push_str("---|");
    }
    let _ = writeln!(
        s,
        "{head} R² | recorded streams | closed loop | ID alarm |\n{rule}---|---|---|---|"
    );
    for c in &m.curves {
        let mut line = format!("| {} |", c.detector);
        for p in &c.points {
            let _ = write!(line, " {:.2} ± {:.2} |", p.wadd.mean, p.wadd.stderr);
        }
        let r2 = c.log_fit_r2.map_or("–".into(), |v| format!("{v:.3}"));
        let rec = m
            .recorded
            .iter()
            .find(|d| d.detector == c.detector)
            .map_or("–".into(), |d| {
                format!("{:.2} ± {:.2}", d.wadd.mean, d.wadd.stderr)
            });
        let lp = m
            .closed_loop
            .detectors
            .iter()
            .find(|d| d.detector == c.detector);
        let closed = lp.map_or("–".into(), |d| {
            format!(
                "{} ({}/{}/{})",
                d.mean_delay_frames
                    .map_or("–".into(), |v| format!("{v:.1}")),
                d.detected,
                d.early,
                d.missed
            )
        });
        let id = lp.map_or("–", |d| if d.id_false_alarm { "yes" } else { "no" });
        let _ = writeln!(s, "{line} {r2} | {rec} | {closed} | {id} |");
    }
    let _ = writeln!(
        s,
        "\n**Fig. 6** (`figures/fig6-{label}.png`) — robust CUSUM at MTFA {:.0}:\n\n| κ | κ (m) | true post-change law | threshold | WADD | censored |\n|---|---|---|---|---|---|",
        r.mtfa
    );
    for row in &m.robust {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {} | {:.3} | {:.2} ± {:.2} | {:.0} % |",
            row.kappa_label,
            row.kappa_m,
            row.truth,
            row.threshold,
            row.wadd.mean,
            row.wadd.stderr,
            100.0 * row.censored_share
        );
    }
    let l = &m.closed_loop;
    let outcomes = if l.open_loop {
        "not applicable: the runs are open loop (recorded traffic cannot react to the ego)"
            .to_owned()
    } else {
        format!(
            "over {} runs of `{}` (collisions / hard brakes / runs with a follower's \
             time-to-collision below 1.5 s / false handovers): {}",
            l.runs,
            l.scenario,
            l.outcomes
                .iter()
                .map(|o| format!(
                    "{} {}/{}/{}/{}",
                    o.policy, o.collisions, o.hard_brakes, o.rear_conflicts, o.false_handovers
                ))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let _ = writeln!(
        s,
        "\n**Fig. 8** (`figures/fig8-ood-{label}.png`, `figures/fig8-id-{label}.png`). **Handover outcomes** {outcomes}.\n"
    );
}

fn claim_details(s: &mut String, r: &Report) {
    let _ = writeln!(s, "## Claims in detail\n");
    for c in &r.claims {
        let _ = writeln!(s, "### {} ({}): {}\n", c.statement, c.source, c.verdict);
        for d in &c.details {
            let _ = writeln!(
                s,
                "- {} — {}: {}",
                d.cell,
                match (d.testable, d.holds) {
                    (false, _) => "cannot refute it",
                    (true, true) => "holds",
                    (true, false) => "does not hold",
                },
                d.numbers
            );
        }
        let _ = writeln!(s);
    }
}

/// `a, b, c` from anything displayable.
fn names<T: std::fmt::Display>(items: &[T]) -> String {
    items
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}
