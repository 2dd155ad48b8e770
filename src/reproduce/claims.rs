//! The paper's qualitative claims, each checked against every backend × predictor ×
//! metric, with the numbers that decide it. Some claims are guaranteed by theory
//! when the data come from the fitted models (the test suite asserts those); the
//! others are the paper's empirical findings, which our traffic may or may not bear
//! out.

use detector::DetectorKind;
use serde::Serialize;

use super::delays::DetectorCurve;
use super::models::LlrRow;
use super::results::{LoopReport, MetricReport, StackReport};

/// Monte Carlo slack of a delay comparison, in combined standard errors.
const SE_SLACK: f64 = 3.0;

/// One claim and how it fared.
#[derive(Debug, Serialize)]
pub struct Claim {
    /// Short stable id.
    pub id: &'static str,
    /// Where the paper makes it.
    pub source: &'static str,
    /// The claim.
    pub statement: &'static str,
    /// Whether theory guarantees it for data drawn from the fitted models.
    pub guaranteed: bool,
    /// Cases in which it holds, of those that could have refuted it.
    pub holds: usize,
    /// Cases checked that could have refuted it.
    pub cases: usize,
    /// Cases with too few events to refute it (they count neither way).
    pub untestable: usize,
    /// `supported`, `partly supported`, `not supported`, `not testable` (every case
    /// has too few events to refute it), or `not applicable` (no case to check,
    /// e.g. handover outcomes of open-loop runs).
    pub verdict: &'static str,
    /// Each case with its numbers.
    pub details: Vec<Case>,
}

impl Claim {
    /// `H of N`, and how many cases could not refute it (` (U untestable)`).
    pub fn holds_in(&self) -> String {
        let mut text = format!("{} of {}", self.holds, self.cases);
        if self.untestable > 0 {
            text.push_str(&format!(" ({} untestable)", self.untestable));
        }
        text
    }
}

/// One case of a claim.
#[derive(Debug, Serialize)]
pub struct Case {
    /// `backend/predictor/metric` (or `backend/predictor`).
    pub cell: String,
    /// Whether the claim holds here.
    pub holds: bool,
    /// Whether the data here could have refuted it (enough events).
    pub testable: bool,
    /// The numbers that decide it.
    pub numbers: String,
}

struct Spec {
    id: &'static str,
    source: &'static str,
    statement: &'static str,
    guaranteed: bool,
}

fn claim(spec: Spec, details: Vec<Case>) -> Claim {
    let cases = details.iter().filter(|c| c.testable).count();
    let holds = details.iter().filter(|c| c.testable && c.holds).count();
    let verdict = match holds {
        _ if details.is_empty() => "not applicable",
        _ if cases == 0 => "not testable",
        0 => "not supported",
        n if n == cases => "supported",
        _ => "partly supported",
    };
    Claim {
        id: spec.id,
        source: spec.source,
        statement: spec.statement,
        guaranteed: spec.guaranteed,
        holds,
        cases,
        untestable: details.len() - cases,
        verdict,
        details,
    }
}

/// The fewest discordant runs with which an exact McNemar (sign) test can reach
/// p < 0.05: with all 6 on one side, p = 2 · 2⁻⁶ ≈ 0.031; with 5, 0.0625.
pub const MIN_DISCORDANT: u64 = 6;

/// "The handover does no more harm than none", run by run: per metric stack,
/// `discordant` gives the runs worse with the handover and the runs worse
/// without it. It fails on a significant excess of the first (p < 0.05), and a
/// case with fewer than [`MIN_DISCORDANT`] discordant runs cannot refute it, so
/// it does not count.
fn no_more_harm(
    stacks: &[StackReport],
    what: &str,
    discordant: fn(&LoopReport) -> Option<(u64, u64)>,
) -> Vec<Case> {
    let mut out = Vec::new();
    for s in stacks {
        for m in &s.metrics {
            let Some((worse, better)) = discordant(&m.closed_loop) else {
                continue;
            };
            let p = stack::paired::mcnemar_exact(worse, better);
            let testable = worse + better >= MIN_DISCORDANT;
            let mut numbers = format!(
                "{what}: {worse} with the handover, {better} without, of {} paired runs (exact p = {p:.3})",
                m.closed_loop.runs
            );
            if !testable {
                numbers.push_str(&format!(
                    "; fewer than {MIN_DISCORDANT} discordant runs cannot refute it"
                ));
            }
            out.push(Case {
                cell: format!("{}/{}", s.label(), m.metric),
                holds: !(worse > better && p < 0.05),
                testable,
                numbers,
            });
        }
    }
    out
}

/// `(WADD mean, stderr)` of `detector` at `mtfa`.
fn wadd(m: &MetricReport, detector: DetectorKind, mtfa: f64) -> Option<(f64, f64)> {
    curve(m, detector)
        .and_then(|c| c.at(mtfa))
        .map(|p| (p.wadd.mean, p.wadd.stderr))
}

fn curve(m: &MetricReport, detector: DetectorKind) -> Option<&DetectorCurve> {
    m.curves.iter().find(|c| c.detector == detector)
}

/// Whether `a` is not slower than `b` beyond Monte Carlo error.
fn not_slower(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 <= b.0 + SE_SLACK * (a.1.hypot(b.1))
}

fn per_metric(
    stacks: &[StackReport],
    mut check: impl FnMut(&MetricReport) -> Option<(bool, String)>,
) -> Vec<Case> {
    let mut out = Vec::new();
    for s in stacks {
        for m in &s.metrics {
            if let Some((holds, numbers)) = check(m) {
                out.push(Case {
                    cell: format!("{}/{}", s.label(), m.metric),
                    holds,
                    testable: true,
                    numbers,
                });
            }
        }
    }
    out
}

fn wadds_text(m: &MetricReport, names: &[DetectorKind], mtfa: f64) -> String {
    names
        .iter()
        .filter_map(|&n| wadd(m, n, mtfa).map(|(w, se)| format!("{n} {w:.2}±{se:.2}")))
        .collect::<Vec<_>>()
        .join(", ")
}

const CUSUMS: [DetectorKind; 3] = [
    DetectorKind::Mix,
    DetectorKind::Sinmix,
    DetectorKind::Single,
];
const ALL: [DetectorKind; 6] = DetectorKind::ALL;

/// Every claim, checked on `stacks`; `mtfa` is Fig. 9's MTFA.
pub fn check_all(stacks: &[StackReport], mtfa: f64) -> Vec<Claim> {
    let mut claims = theory(stacks, mtfa);
    claims.extend(delays(stacks, mtfa));
    claims.extend(expectations(stacks));
    claims.extend(robust(stacks));
    claims.extend(simulated(stacks));
    claims
}

fn theory(stacks: &[StackReport], mtfa: f64) -> Vec<Claim> {
    let mix_fastest_cusum = per_metric(stacks, |m| {
        let mix = wadd(m, DetectorKind::Mix, mtfa)?;
        let holds = [
            DetectorKind::Sinmix,
            DetectorKind::Single,
            DetectorKind::Robust,
        ]
        .iter()
        .all(|&n| wadd(m, n, mtfa).is_none_or(|o| not_slower(mix, o)));
        Some((
            holds,
            wadds_text(
                m,
                &[
                    DetectorKind::Mix,
                    DetectorKind::Sinmix,
                    DetectorKind::Single,
                    DetectorKind::Robust,
                ],
                mtfa,
            ),
        ))
    });
    let mix_signs = per_metric(stacks, |m| {
        let r = m.llr.iter().find(|r| r.detector == DetectorKind::Mix)?;
        let tol = 1e-3 * (1.0 + r.post_mean.value.abs());
        let holds = r.pre_mean.value < 0.0
            && r.post_mean.value > 0.0
            && (r.pre_mean.value - r.table7_pre).abs() <= tol
            && (r.post_mean.value - r.table7_post).abs() <= tol;
        Some((
            holds,
            format!(
                "E_f {:.4} (−D(f‖g) {:.4}), E_g {:.4} (D(g‖f) {:.4})",
                r.pre_mean.value, r.table7_pre, r.post_mean.value, r.table7_post
            ),
        ))
    });
    let identities = per_metric(stacks, |m| {
        let mut worst: f64 = 0.0;
        for r in m.llr.iter().filter(|r| r.detector != DetectorKind::Mix) {
            let scale = 1.0 + r.pre_mean.value.abs().max(r.post_mean.value.abs());
            worst = worst
                .max((r.pre_mean.value - r.table7_pre).abs() / scale)
                .max((r.post_mean.value - r.table7_post).abs() / scale);
        }
        Some((worst <= 1e-3, format!("largest relative gap {worst:.1e}")))
    });
    let mix_post_max = per_metric(stacks, |m| {
        let get = |n: DetectorKind| {
            m.llr
                .iter()
                .find(|r| r.detector == n)
                .map(|r| r.post_mean.value)
        };
        let (mix, sinmix) = (get(DetectorKind::Mix)?, get(DetectorKind::Sinmix)?);
        Some((
            mix >= sinmix - 1e-6,
            format!("Mix {mix:.4}, Sinmix {sinmix:.4}"),
        ))
    });
    let monotone = per_metric(stacks, |m| {
        let bad: Vec<DetectorKind> = m
            .curves
            .iter()
            .filter(|c| c.points.windows(2).any(|w| w[1].wadd.mean < w[0].wadd.mean))
            .map(|c| c.detector)
            .collect();
        Some((
            bad.is_empty(),
            if bad.is_empty() {
                "all monotone".into()
            } else {
                format!(
                    "decreasing: {}",
                    bad.iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            },
        ))
    });
    vec![
        claim(
            Spec {
                id: "mix-not-slower-than-other-cusums",
                source: "Fig. 9 (Lorden optimality)",
                statement: "On data from the fitted models, CUSUM Mix (the true likelihood ratio) is never slower than Sinmix, Single or Robust at equal MTFA, beyond Monte Carlo error.",
                guaranteed: true,
            },
            mix_fastest_cusum,
        ),
        claim(
            Spec {
                id: "mix-drifts-are-the-kl-divergences",
                source: "Table 7, Table 8",
                statement: "CUSUM Mix drifts by −D(f‖g) < 0 before the change and by D(g‖f) > 0 after it.",
                guaranteed: true,
            },
            mix_signs,
        ),
        claim(
            Spec {
                id: "table7-closed-forms",
                source: "Table 7",
                statement: "The drifts of Sinmix and Single equal Table 7's KL expressions.",
                guaranteed: true,
            },
            identities,
        ),
        claim(
            Spec {
                id: "mix-post-drift-at-least-sinmix",
                source: "Table 7, Table 8b",
                statement: "CUSUM Mix's post-change drift is at least Sinmix's (they differ by D(g‖ĝ) ≥ 0).",
                guaranteed: true,
            },
            mix_post_max,
        ),
        claim(
            Spec {
                id: "delay-grows-with-mtfa",
                source: "Fig. 10",
                statement: "On the same simulated paths, every detector's delay grows (never shrinks) as the MTFA grows.",
                guaranteed: true,
            },
            monotone,
        ),
    ]
}

fn delays(stacks: &[StackReport], mtfa: f64) -> Vec<Claim> {
    let mix_fastest = per_metric(stacks, |m| {
        let mix = wadd(m, DetectorKind::Mix, mtfa)?;
        let holds = ALL[1..]
            .iter()
            .all(|&n| wadd(m, n, mtfa).is_none_or(|o| not_slower(mix, o)));
        Some((holds, wadds_text(m, &ALL, mtfa)))
    });
    let order = per_metric(stacks, |m| {
        let (a, b, c) = (
            wadd(m, DetectorKind::Mix, mtfa)?,
            wadd(m, DetectorKind::Sinmix, mtfa)?,
            wadd(m, DetectorKind::Single, mtfa)?,
        );
        Some((a.0 < b.0 && b.0 < c.0, wadds_text(m, &CUSUMS, mtfa)))
    });
    let beat_baselines = per_metric(stacks, |m| {
        let best_baseline = [DetectorKind::ZScore, DetectorKind::ChiSquare]
            .iter()
            .filter_map(|&n| wadd(m, n, mtfa))
            .map(|w| w.0)
            .fold(f64::INFINITY, f64::min);
        let worst_cusum = CUSUMS
            .iter()
            .filter_map(|&n| wadd(m, n, mtfa))
            .map(|w| w.0)
            .fold(0.0, f64::max);
        Some((worst_cusum < best_baseline, wadds_text(m, &ALL, mtfa)))
    });
    let chi_slowest = per_metric(stacks, |m| {
        let chi = wadd(m, DetectorKind::ChiSquare, mtfa)?.0;
        let others = ALL[..5]
            .iter()
            .filter_map(|&n| wadd(m, n, mtfa))
            .map(|w| w.0)
            .fold(0.0, f64::max);
        Some((chi > others, wadds_text(m, &ALL, mtfa)))
    });
    let mix_lowest_everywhere = per_metric(stacks, |m| {
        let mix = curve(m, DetectorKind::Mix)?;
        let mut losses = Vec::new();
        for p in &mix.points {
            for other in m.curves.iter().filter(|c| c.detector != DetectorKind::Mix) {
                if let Some(q) = other.at(p.target)
                    && !not_slower((p.wadd.mean, p.wadd.stderr), (q.wadd.mean, q.wadd.stderr))
                {
                    losses.push(format!("{} at {}", other.detector, p.target));
                }
            }
        }
        let text = if losses.is_empty() {
            format!("{} MTFA points, Mix lowest at each", mix.points.len())
        } else {
            format!("faster than Mix: {}", losses.join(", "))
        };
        Some((losses.is_empty(), text))
    });
    let predictable = per_metric(stacks, |m| {
        let r2 = |n: DetectorKind| curve(m, n).and_then(|c| c.log_fit_r2);
        let cusum_min = CUSUMS
            .iter()
            .filter_map(|&n| r2(n))
            .fold(f64::INFINITY, f64::min);
        let base_min = [DetectorKind::ZScore, DetectorKind::ChiSquare]
            .iter()
            .filter_map(|&n| r2(n))
            .fold(f64::INFINITY, f64::min);
        let text = ALL
            .iter()
            .filter_map(|&n| r2(n).map(|v| format!("{n} {v:.3}")))
            .collect::<Vec<_>>()
            .join(", ");
        (cusum_min.is_finite()).then(|| {
            (
                cusum_min >= 0.95 && base_min < cusum_min,
                format!("R² {text}"),
            )
        })
    });
    vec![
        claim(
            Spec {
                id: "mix-shortest-delay",
                source: "Fig. 9",
                statement: "CUSUM Mix has the shortest delay of all six detectors at equal MTFA.",
                guaranteed: false,
            },
            mix_fastest,
        ),
        claim(
            Spec {
                id: "mix-sinmix-single-order",
                source: "Fig. 9",
                statement: "Delays order as Mix < Sinmix < Single: less knowledge of the laws, slower detection.",
                guaranteed: false,
            },
            order,
        ),
        claim(
            Spec {
                id: "cusums-beat-baselines",
                source: "Fig. 9",
                statement: "Every CUSUM variant (Mix, Sinmix, Single) detects faster than Z-score and Chi-square.",
                guaranteed: false,
            },
            beat_baselines,
        ),
        claim(
            Spec {
                id: "chisquare-slowest",
                source: "Fig. 9",
                statement: "Chi-square is the slowest detector.",
                guaranteed: false,
            },
            chi_slowest,
        ),
        claim(
            Spec {
                id: "mix-lowest-at-every-mtfa",
                source: "Fig. 10",
                statement: "CUSUM Mix has the lowest delay at every MTFA of the curve.",
                guaranteed: false,
            },
            mix_lowest_everywhere,
        ),
        claim(
            Spec {
                id: "cusum-delay-scales-predictably",
                source: "Fig. 10",
                statement: "CUSUM delays grow predictably with the MTFA (linear in ln MTFA, R² ≥ 0.95), unlike those of Z-score and Chi-square.",
                guaranteed: false,
            },
            predictable,
        ),
    ]
}

/// `detector a/b, …` with `(a, b)` read off each row of Tables 8–9.
fn llr_text(m: &MetricReport, pick: impl Fn(&LlrRow) -> (f64, f64)) -> String {
    m.llr
        .iter()
        .map(|r| {
            let (a, b) = pick(r);
            format!("{} {a:.3}/{b:.3}", r.detector)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn means(r: &LlrRow) -> (f64, f64) {
    (r.pre_mean.value, r.post_mean.value)
}

fn variances(r: &LlrRow) -> (f64, f64) {
    (r.pre_variance.value, r.post_variance.value)
}

fn expectations(stacks: &[StackReport]) -> Vec<Claim> {
    let correct = per_metric(stacks, |m| {
        let text = llr_text(m, means);
        Some((m.llr.iter().all(|r| r.correct), format!("E_f/E_g: {text}")))
    });
    let mix_extreme = per_metric(stacks, |m| {
        let mix = m.llr.iter().find(|r| r.detector == DetectorKind::Mix)?;
        let holds = m
            .llr
            .iter()
            .filter(|r| r.detector != DetectorKind::Mix)
            .all(|r| {
                mix.post_mean.value >= r.post_mean.value && mix.pre_mean.value <= r.pre_mean.value
            });
        let text = llr_text(m, means);
        Some((holds, format!("E_f/E_g: {text}")))
    });
    let single_stable = per_metric(stacks, |m| {
        let single = m.llr.iter().find(|r| r.detector == DetectorKind::Single)?;
        let holds = m
            .llr
            .iter()
            .filter(|r| r.detector != DetectorKind::Single)
            .all(|r| {
                single.pre_variance.value <= r.pre_variance.value
                    && single.post_variance.value <= r.post_variance.value
            });
        let text = llr_text(m, variances);
        Some((holds, format!("Var_f/Var_g: {text}")))
    });
    let sinmix_var = per_metric(stacks, |m| {
        let get = |n: DetectorKind| {
            m.llr
                .iter()
                .find(|r| r.detector == n)
                .map(|r| r.post_variance.value)
        };
        let (mix, sinmix) = (get(DetectorKind::Mix)?, get(DetectorKind::Sinmix)?);
        Some((
            sinmix > mix,
            format!("Var_g Mix {mix:.3}, Sinmix {sinmix:.3}"),
        ))
    });
    vec![
        claim(
            Spec {
                id: "approximations-are-correct",
                source: "Tables 2, 3, 8",
                statement: "Mix, Sinmix and Single are all approximately correct (Definition 1): negative drift before the change, positive after.",
                guaranteed: false,
            },
            correct,
        ),
        claim(
            Spec {
                id: "mix-extreme-drifts",
                source: "Table 8",
                statement: "CUSUM Mix has the largest post-change and the most negative pre-change expectation of the three.",
                guaranteed: false,
            },
            mix_extreme,
        ),
        claim(
            Spec {
                id: "single-smallest-variance",
                source: "Table 9",
                statement: "CUSUM Single has the smallest variance of log L̂, before and after the change.",
                guaranteed: false,
            },
            single_stable,
        ),
        claim(
            Spec {
                id: "sinmix-post-variance-above-mix",
                source: "Table 9",
                statement: "Sinmix's post-change variance exceeds Mix's.",
                guaranteed: false,
            },
            sinmix_var,
        ),
    ]
}

fn robust(stacks: &[StackReport]) -> Vec<Claim> {
    let row = |m: &MetricReport, label: &str, truth: &str| {
        m.robust
            .iter()
            .find(|r| r.kappa_label == label && r.truth == truth)
            .map(|r| (r.wadd.mean, r.censored_share))
    };
    // κ = 1 detects (almost no censored run), κ = 5 and 10 fail (most runs
    // censored, or ten times slower), with κ and the shift in `unit`.
    let below_shift = |unit: &'static str, shifted: &'static str| {
        per_metric(stacks, move |m| {
            let k1 = row(m, &format!("1{unit}"), shifted)?;
            let k5 = row(m, &format!("5{unit}"), shifted)?;
            let k10 = row(m, &format!("10{unit}"), shifted)?;
            let detects = k1.1 < 0.05;
            let fails = |k: (f64, f64)| k.1 > 0.5 || k.0 > 10.0 * k1.0;
            Some((
                detects && fails(k5) && fails(k10),
                format!(
                    "WADD (censored share): κ=1{unit} {:.1} ({:.2}), κ=5{unit} {:.1} ({:.2}), \
                     κ=10{unit} {:.1} ({:.2})",
                    k1.0, k1.1, k5.0, k5.1, k10.0, k10.1
                ),
            ))
        })
    };
    let paper = below_shift("", "f shifted by 2.5");
    let in_sd = below_shift(" sd", "f shifted by 2.5 sd");
    let data = per_metric(stacks, |m| {
        let r = m
            .robust
            .iter()
            .find(|r| r.kappa_label == "1 sd" && r.truth == "fitted g")?;
        let holds = r.censored_share < 0.05 && r.wadd.mean < r.mtfa.mean / 10.0;
        Some((
            holds,
            format!(
                "κ = {:.3} m: WADD {:.2} at MTFA {:.0}, censored share {:.2}",
                r.kappa_m, r.wadd.mean, r.mtfa.mean, r.censored_share
            ),
        ))
    });
    vec![
        claim(
            Spec {
                id: "robust-kappa-below-shift",
                source: "Fig. 6",
                statement: "With a true shift of 2.5, the robust CUSUM with κ = 1 detects the change; with κ = 5 and κ = 10 it fails.",
                guaranteed: false,
            },
            paper,
        ),
        claim(
            Spec {
                id: "robust-kappa-below-shift-in-sd",
                source: "Fig. 6, in pre-change standard deviations",
                statement: "With κ and the true shift in units of the pre-change standard deviation (shift 2.5 sd), κ = 1 sd detects the change; κ = 5 sd and κ = 10 sd fail.",
                guaranteed: false,
            },
            in_sd,
        ),
        claim(
            Spec {
                id: "robust-kappa-from-data",
                source: "Section 4.2.3",
                statement: "κ chosen from data (one pre-change standard deviation) detects the real post-change errors.",
                guaranteed: false,
            },
            data,
        ),
    ]
}

fn simulated(stacks: &[StackReport]) -> Vec<Claim> {
    let table6: Vec<Case> = stacks
        .iter()
        .map(|s| {
            let holds = s.table6.rows.iter().all(|r| r.2 > r.1);
            let numbers = s
                .table6
                .rows
                .iter()
                .map(|r| format!("{} {:.3}→{:.3}", r.0, r.1, r.2))
                .collect::<Vec<_>>()
                .join(", ");
            Case {
                cell: s.label(),
                holds,
                testable: true,
                numbers,
            }
        })
        .collect();
    let shift = per_metric(stacks, |m| {
        let (pre, post) = m.pool_means_m;
        Some((post > pre, format!("mean pre {pre:.3} m, post {post:.3} m")))
    });
    let fig8 = per_metric(stacks, |m| {
        let l = &m.closed_loop;
        let (onset, alarm) = l.fig8_ood;
        let after = matches!((onset, alarm), (Some(o), Some(a)) if a >= o);
        let holds = after && l.fig8_id_alarm_s.is_none();
        let fmt = |v: Option<f64>| v.map_or("none".to_string(), |t| format!("{t:.1} s"));
        Some((
            holds,
            format!(
                "OOD onset {}, Mix alarm {}; ID alarm {}",
                fmt(onset),
                fmt(alarm),
                fmt(l.fig8_id_alarm_s)
            ),
        ))
    });
    let collisions = no_more_harm(stacks, "runs with a collision under one policy only", |l| {
        l.collisions_discordant
    });
    let hard_brakes = no_more_harm(stacks, "runs with more hard brakes under one policy", |l| {
        l.hard_brakes_discordant
    });
    let rear_conflicts = no_more_harm(
        stacks,
        "runs with a rear-end conflict under one policy only",
        |l| l.rear_conflicts_discordant,
    );
    vec![
        claim(
            Spec {
                id: "perturbation-raises-errors",
                source: "Table 6",
                statement: "A single-frame perturbation of the observed history (≤ 0.5 m) raises the mean prediction error under every metric.",
                guaranteed: false,
            },
            table6,
        ),
        claim(
            Spec {
                id: "ood-errors-shift-up",
                source: "Fig. 5",
                statement: "Post-change (OOD) errors are shifted to larger values than pre-change (ID) errors.",
                guaranteed: false,
            },
            shift,
        ),
        claim(
            Spec {
                id: "fig8-alarm-after-onset-none-in-id",
                source: "Fig. 8",
                statement: "CUSUM Mix alarms after the onset in an OOD run and not at all in an ID run.",
                guaranteed: false,
            },
            fig8,
        ),
        claim(
            Spec {
                id: "handover-no-more-collisions",
                source: "beyond the paper",
                statement: "Handing over on CUSUM Mix's alarm gives no more runs with a collision than never handing over (no excess at p < 0.05, exact McNemar test on the paired runs).",
                guaranteed: false,
            },
            collisions,
        ),
        claim(
            Spec {
                id: "handover-no-more-hard-brakes",
                source: "beyond the paper",
                statement: "Handing over on CUSUM Mix's alarm gives no more hard braking than never handing over (no excess of runs with more hard brakes at p < 0.05, exact sign test on the paired runs).",
                guaranteed: false,
            },
            hard_brakes,
        ),
        claim(
            Spec {
                id: "handover-no-more-rear-end-conflicts",
                source: "Fig. 4 (its hazard)",
                statement: "Handing over on CUSUM Mix's alarm gives no more runs in which a follower's time-to-collision with the ego falls below 1.5 s than never handing over (no excess at p < 0.05, exact McNemar test on the paired runs).",
                guaranteed: false,
            },
            rear_conflicts,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(holds: bool, testable: bool) -> Case {
        Case {
            cell: "native-cv/ade".to_owned(),
            holds,
            testable,
            numbers: String::new(),
        }
    }

    fn spec() -> Spec {
        Spec {
            id: "a-claim",
            source: "beyond the paper",
            statement: "A claim.",
            guaranteed: false,
        }
    }

    #[test]
    fn cases_that_cannot_refute_a_claim_count_neither_way() {
        let untested = claim(spec(), vec![case(true, false), case(true, false)]);
        assert_eq!(untested.verdict, "not testable");
        let one = claim(spec(), vec![case(true, false), case(true, true)]);
        assert_eq!(
            (one.verdict, one.holds, one.cases, one.untestable),
            ("supported", 1, 1, 1)
        );
        assert_eq!(one.holds_in(), "1 of 1 (1 untestable)");
        let mixed = claim(spec(), vec![case(false, true), case(true, true)]);
        assert_eq!(
            (mixed.verdict, mixed.holds_in().as_str()),
            ("partly supported", "1 of 2")
        );
        assert_eq!(claim(spec(), Vec::new()).verdict, "not applicable");
    }

    #[test]
    fn six_discordant_runs_are_the_fewest_that_can_refute_no_more_harm() {
        let p = |n| stack::paired::mcnemar_exact(n, 0);
        assert!(p(MIN_DISCORDANT) < 0.05);
        assert!(p(MIN_DISCORDANT - 1) >= 0.05);
    }
}
