//! `oodwatch reproduce`: the paper's tables and figures on our backends and
//! predictors, each of its qualitative claims checked against our numbers.
//!
//! Per backend × predictor: the predictor (learned ones trained on the backend's
//! in-distribution traffic), Table 6, and error pools — pre-change from the ID
//! scenario, post-change from the OOD scenario after its onset. Per metric: the
//! paper's two-component fits (Fig. 5), KL terms and Definition 1 (Tables 2–3),
//! E[log L] and its variance (Tables 8–9), WADD at equal MTFA (Fig. 9) and delay
//! against MTFA (Fig. 10) on draws from the fitted mixtures, the robust CUSUM's
//! minimum shift (Fig. 6); then, beyond the paper, the same delays on the recorded
//! streams and in closed loop, with the scoring lag and the handover (Fig. 8 comes
//! from those runs).

mod claims;
mod delays;
mod figures;
mod markdown;
mod models;
mod paper;
mod report;
mod results;

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use detector::{
    AnyDetector, BlockPool, DetectorKind, DetectorOptions, Law, calibrate, delays as wadds,
};
use indicatif::{ProgressBar, ProgressStyle};
use predict::{Metric, PredictorKind};
use scenarios::Scenario;
use sim::BackendKind;
use stack::calibration::Pools;
use stack::closed_loop::{Handover, Outcome};
use stack::prepare::{BLOCK_HORIZONS, CalibrationPools};
use stack::reproduction::{self, LoopRuns, Recordings};

pub use delays::DelaySettings;
pub use models::{Components, KlTerms};
pub use report::Report;
pub use stack::reproduction::StackSettings;

use self::results::{
    LoopDelay, LoopReport, MetricReport, PolicyOutcome, RecordedDelay, StackReport,
};
use crate::backends::AllBackends;
use crate::run_output::write_atomic;

/// What to reproduce and how thoroughly.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Backends.
    pub backends: Vec<BackendKind>,
    /// Predictors.
    pub predictors: Vec<PredictorKind>,
    /// The model file of the `onnx` predictor, when it is one of them.
    pub onnx: Option<PathBuf>,
    /// The scenario of the pre-change pool and of Table 6.
    pub id: String,
    /// The scenario the learned predictors train on (`None`: the ID scenario).
    pub train: Option<String>,
    /// The mixtures of the model-based part.
    pub components: Components,
    /// The scenario of the post-change pool and of the closed-loop runs.
    pub ood: String,
    /// Whether this is the quick variant.
    pub quick: bool,
    /// Model-based delays.
    pub delays: DelaySettings,
    /// Simulation.
    pub stack: StackSettings,
    /// Output folder.
    pub out: PathBuf,
}

/// Runs the reproduction and writes `report.md`, `report.json`, `figures/` and
/// `models/` under `settings.out`.
pub fn run(settings: &Settings) -> anyhow::Result<Report> {
    let id = stack::sources::resolve(&settings.id)?;
    let ood = stack::sources::resolve(&settings.ood)?;
    let train = match &settings.train {
        Some(t) => stack::sources::resolve(t)?,
        None => id.clone(),
    };
    for (s, flag) in [(&id, "--id-scenario"), (&train, "--train-scenario")] {
        if s.is_ood() {
            bail!(
                "{flag} `{}` has an OOD onset: in-distribution data must have none",
                s.name()
            );
        }
    }
    stack::prepare::same_sampling(&train, &id)?;
    if settings.backends.contains(&BackendKind::Replay) && ood.replay().is_none() {
        bail!(
            "the replay backend plays recorded traffic: give --ood a scenario with a [replay] \
             table (and --id-scenario one for the in-distribution errors)"
        );
    }
    if !ood.is_ood() {
        bail!(
            "`{}` has no OOD onset: the post-change pool and the closed-loop delays need one",
            ood.name()
        );
    }
    stack::prepare::same_sampling(&id, &ood)?;
    for kind in &settings.backends {
        stack::BackendFactory::make(&AllBackends, *kind)
            .with_context(|| format!("backend `{kind}`"))?;
    }
    let figures_dir = settings.out.join("figures");
    let models_dir = settings.out.join("models");
    for dir in [&settings.out, &figures_dir, &models_dir] {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let steps =
        settings.backends.len() * (1 + settings.predictors.len() * (2 + Metric::PAPER.len()));
    let bar = progress(steps as u64);
    let learned = settings.predictors.iter().any(|p| p.is_learned());
    let mut stacks = Vec::new();
    let mut failures = Vec::new();
    for &backend in &settings.backends {
        stage(&bar, format!("{backend}: recording open-loop traffic"));
        let sources = reproduction::Sources {
            train: &train,
            id: &id,
            ood: &ood,
        };
        let recordings =
            match reproduction::record(&AllBackends, backend, sources, &settings.stack, learned) {
                Ok(r) => r,
                Err(e) => {
                    let failure = format!("{backend}: recording traffic: {e:#}");
                    say(&bar, &format!("failed: {failure}"));
                    failures.push(failure);
                    bar.inc((settings.predictors.len() * (2 + Metric::PAPER.len())) as u64 + 1);
                    continue;
                }
            };
        bar.inc(1);
        for &predictor in &settings.predictors {
            stage(
                &bar,
                format!("{backend}/{predictor}: training, Table 6, pools"),
            );
            let position = bar.position();
            match one_stack(
                settings,
                backend,
                predictor,
                &id,
                &ood,
                &recordings,
                &figures_dir,
                &models_dir,
                &bar,
            ) {
                Ok(report) => {
                    say(&bar, &summary_line(&report));
                    stacks.push(report);
                }
                Err(e) => {
                    let failure = format!("{backend}/{predictor}: {e:#}");
                    say(&bar, &format!("failed: {failure}"));
                    failures.push(failure);
                    bar.set_position(position + (2 + Metric::PAPER.len()) as u64);
                }
            }
        }
    }
    bar.finish_and_clear();
    let claims = claims::check_all(&stacks, settings.delays.mtfa);
    let report = Report {
        version: env!("CARGO_PKG_VERSION"),
        quick: settings.quick,
        backends: settings.backends.clone(),
        predictors: settings.predictors.clone(),
        scenarios: (id.name().to_owned(), ood.name().to_owned()),
        train_scenario: train.name().to_owned(),
        components: settings.components,
        mtfa: settings.delays.mtfa,
        curve_targets: settings.delays.curve_targets.clone(),
        trials: settings.delays.trials,
        aux_trials: settings.delays.aux_trials,
        pool_runs: (
            count(stack::sources::run_seeds(&id, 1, settings.stack.pool_runs)),
            count(stack::sources::run_seeds(&ood, 1, settings.stack.pool_runs)),
        ),
        loop_runs: count(stack::sources::run_seeds(&ood, 1, settings.stack.loop_runs)),
        stacks,
        failures,
        claims,
    };
    let json = serde_json::to_vec_pretty(&report)?;
    write_atomic(&settings.out.join("report.json"), &json)?;
    write_atomic(
        &settings.out.join("report.md"),
        markdown::render(&report).as_bytes(),
    )?;
    Ok(report)
}

/// How many seeds `seeds` holds.
fn count(seeds: std::ops::Range<u64>) -> u64 {
    seeds.end - seeds.start
}

fn progress(steps: u64) -> ProgressBar {
    let bar = if crate::output::quiet() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(steps)
    };
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Shows what is being done: on the bar, or as a timed line on stderr when there is
/// no terminal to draw the bar on.
fn stage(bar: &ProgressBar, message: String) {
    if bar.is_hidden() && !crate::output::quiet() {
        eprintln!("[{:>6.1} s] {message}", bar.elapsed().as_secs_f64());
    }
    bar.set_message(message);
}

/// A line above the bar (or on stdout when there is no terminal).
fn say(bar: &ProgressBar, line: &str) {
    if bar.is_hidden() {
        println!("{line}");
    } else {
        bar.println(line);
    }
}

fn summary_line(r: &StackReport) -> String {
    let delays: Vec<String> = r
        .metrics
        .iter()
        .filter_map(|m| {
            let mix = m.curves.iter().find(|c| c.detector == DetectorKind::Mix)?;
            let p = mix
                .points
                .iter()
                .max_by(|a, b| a.target.total_cmp(&b.target))?;
            Some(format!("{} {:.1}", m.metric, p.wadd.mean))
        })
        .collect();
    format!(
        "{}: pools {} / {} errors; Mix WADD at the largest MTFA: {}",
        r.label(),
        r.metrics.first().map_or(0, |m| m.pool_sizes.0),
        r.metrics.first().map_or(0, |m| m.pool_sizes.1),
        delays.join(", ")
    )
}

#[allow(clippy::too_many_arguments)]
fn one_stack(
    settings: &Settings,
    backend: BackendKind,
    kind: PredictorKind,
    id: &Scenario,
    ood: &Scenario,
    recordings: &Recordings,
    figures_dir: &Path,
    models_dir: &Path,
    bar: &ProgressBar,
) -> anyhow::Result<StackReport> {
    let trained = reproduction::train(
        backend,
        kind,
        settings.onnx.as_deref(),
        id,
        recordings,
        &settings.stack,
        models_dir,
    )?;
    let predictor = trained.predictor.as_ref();
    let experiment = reproduction::experiment(&recordings.table6, id)?;
    let table6 = reproduction::table6(
        predictor,
        &recordings.table6,
        settings.stack.table6_windows,
        &experiment,
        id,
    )?;
    let pools = reproduction::pools(recordings, predictor, &experiment)?;
    bar.inc(1);
    stage(bar, format!("{backend}/{kind}: closed loop"));
    let loops = reproduction::closed_loops(
        &AllBackends,
        backend,
        predictor,
        &pools,
        ood,
        id,
        &experiment,
        &settings.stack,
    )?;
    bar.inc(1);
    let label = format!("{backend}-{kind}");
    let mut metrics = Vec::new();
    for (metric, loops) in Metric::PAPER.into_iter().zip(loops) {
        stage(
            bar,
            format!("{backend}/{kind}/{}: models and delays", metric.name()),
        );
        let m = one_metric(settings, &pools, metric, id, ood, &loops)?;
        figures::per_metric(figures_dir, &label, &m.0, &m.1, &loops)?;
        metrics.push(m.0);
        bar.inc(1);
    }
    figures::fig9(figures_dir, &label, &metrics, settings.delays.mtfa)?;
    Ok(StackReport {
        backend,
        predictor: kind,
        validation_ade_m: trained.validation_ade_m,
        table6,
        pool_sources: pools.sources.clone(),
        metrics,
    })
}

fn one_metric(
    settings: &Settings,
    pools: &CalibrationPools,
    metric: Metric,
    id: &Scenario,
    ood: &Scenario,
    loops: &LoopRuns,
) -> anyhow::Result<(MetricReport, figures::Extras)> {
    let pre_streams = Pools::streams(&pools.id.pre, metric);
    let post_streams = Pools::streams(&pools.ood.post, metric);
    let (pre, post) = (pre_streams.concat(), post_streams.concat());
    if pre.len() < 10 || post.len() < 10 {
        bail!(
            "too few {} errors to fit ({} pre-change, {} post-change): raise the pool runs",
            metric.name(),
            pre.len(),
            post.len()
        );
    }
    let f = models::fit(&pre, settings.components)?;
    let g = models::fit(&post, settings.components)?;
    let kl = models::KlTerms::of(&f, &g, &g);
    let llr = models::llr_rows(&f, &g, &kl)?;
    let curves = delays::curves(&f, &g, &settings.delays)?;
    let robust = delays::robust_study(&f, &g, &settings.delays)?;
    let block = BLOCK_HORIZONS * id.sampling().future_frames;
    let recorded = recorded_delays(&pre_streams, &post_streams, &f, &g, block, &settings.delays)?;
    let closed_loop = loop_report(loops, ood);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let report = MetricReport {
        metric: metric.name(),
        pool_sizes: (pre.len(), post.len()),
        pool_means_m: (mean(&pre), mean(&post)),
        f: models::components(&f),
        g: models::components(&g),
        kl,
        llr,
        curves,
        robust: robust.rows.clone(),
        recorded,
        closed_loop,
    };
    let extras = figures::Extras {
        pre,
        post,
        f,
        g,
        robust,
        frame_step_s: id.sampling().frame_step_s,
    };
    Ok((report, extras))
}

/// WADD at Fig. 9's MTFA with moving blocks of the recorded streams as the laws.
fn recorded_delays(
    pre_streams: &[Vec<f64>],
    post_streams: &[Vec<f64>],
    f: &detector::Gmm,
    g: &detector::Gmm,
    block: usize,
    settings: &DelaySettings,
) -> anyhow::Result<Vec<RecordedDelay>> {
    let pre = Law::Blocks(BlockPool::new(pre_streams.to_vec(), block)?);
    let post = Law::Blocks(BlockPool::new(post_streams.to_vec(), block)?);
    let (mtfa_mc, delay_mc) = (
        settings.mtfa_mc(settings.aux_trials),
        settings.delay_mc(settings.aux_trials),
    );
    let options = DetectorOptions {
        window: settings.window,
        ..DetectorOptions::default()
    };
    let mut out = Vec::new();
    for kind in DetectorKind::ALL {
        let det = AnyDetector::build(kind, f, g, &options, 0.0)?;
        let cal = calibrate(&det, &pre, settings.mtfa, &mtfa_mc)?;
        let wadd = wadds(&det, &pre, &post, &[cal.threshold], &delay_mc)?[0];
        out.push(RecordedDelay {
            detector: kind,
            threshold: cal.threshold,
            mtfa: cal.mtfa.into(),
            wadd: wadd.into(),
        });
    }
    Ok(out)
}

fn loop_report(loops: &LoopRuns, ood: &Scenario) -> LoopReport {
    let first = loops.ood.first();
    let names: Vec<DetectorKind> = first
        .map(|r| r.detectors.iter().map(|d| d.detector).collect())
        .unwrap_or_default();
    let detectors = names
        .iter()
        .enumerate()
        .map(|(i, &name)| {
            let (mut detected, mut early, mut missed, mut sum) = (0, 0, 0, 0.0);
            for run in &loops.ood {
                match run.detectors.get(i).and_then(|d| d.delay_frames) {
                    Some(d) if d >= 0 => {
                        detected += 1;
                        sum += d as f64;
                    }
                    Some(_) => early += 1,
                    None => missed += 1,
                }
            }
            LoopDelay {
                detector: name,
                detected,
                early,
                missed,
                mean_delay_frames: (detected > 0).then(|| sum / detected as f64),
                id_false_alarm: loops
                    .id
                    .detectors
                    .get(i)
                    .is_some_and(|d| d.alarm_s.is_some()),
            }
        })
        .collect();
    let open_loop = loops.ood.iter().any(|r| r.open_loop);
    // The policies the runs had (the tiered one only with a warning threshold).
    let ran = |p: Handover| {
        loops
            .ood
            .iter()
            .any(|r| r.outcomes.iter().any(|o| o.handover == p))
    };
    let outcomes = Handover::ALL
        .into_iter()
        .filter(|&p| !open_loop && ran(p))
        .map(|policy| {
            let runs = loops
                .ood
                .iter()
                .flat_map(|r| r.outcomes.iter().filter(|o| o.handover == policy));
            let (mut collisions, mut hard_brakes, mut false_handovers) = (0, 0, 0);
            let mut rear_conflicts = 0;
            for o in runs {
                collisions += o.collisions;
                hard_brakes += o.hard_brakes;
                rear_conflicts += usize::from(o.rear_conflict());
                false_handovers += usize::from(o.false_handover);
            }
            PolicyOutcome {
                policy,
                collisions,
                hard_brakes,
                rear_conflicts,
                false_handovers,
            }
        })
        .collect();
    let mix = |r: &stack::experiment::ExperimentResult| {
        r.detectors
            .iter()
            .find(|d| d.detector == DetectorKind::Mix)
            .and_then(|d| d.alarm_s)
    };
    let paired = |worse: fn(&Outcome, &Outcome) -> bool| {
        (!open_loop).then(|| {
            let mut counts = (0, 0);
            for r in &loops.ood {
                let get = |p| r.outcomes.iter().find(|o| o.handover == p);
                if let (Some(m), Some(n)) = (get(Handover::Monitor), get(Handover::Never)) {
                    counts.0 += u64::from(worse(m, n));
                    counts.1 += u64::from(worse(n, m));
                }
            }
            counts
        })
    };
    let collisions_discordant = paired(|a, b| a.collisions > 0 && b.collisions == 0);
    let hard_brakes_discordant = paired(|a, b| a.hard_brakes > b.hard_brakes);
    let rear_conflicts_discordant = paired(|a, b| a.rear_conflict() && !b.rear_conflict());
    LoopReport {
        open_loop,
        scenario: ood.name().to_owned(),
        runs: loops.ood.len(),
        scoring_lag_frames: ood.sampling().future_frames,
        frame_step_s: ood.sampling().frame_step_s,
        detectors,
        outcomes,
        collisions_discordant,
        hard_brakes_discordant,
        rear_conflicts_discordant,
        fig8_ood: (first.and_then(|r| r.onset_s), first.and_then(mix)),
        fig8_id_alarm_s: mix(&loops.id),
    }
}
