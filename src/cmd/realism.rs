//! `oodwatch realism`: a scenario's traffic beside recorded traffic, as a
//! predictor sees both.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Args;
use scenarios::{ReplayFormat, Scenario};
use serde::Serialize;
use stack::config::PredictorSpec;
use stack::realism::{self, NamedPredictor, Profile, ProfileRun, QUANTILES, Row};

use crate::backends::AllBackends;
use crate::plots::{self, QqFigure};
use crate::progress::Progress;

/// Arguments of `realism`.
#[derive(Debug, Args)]
pub struct RealismArgs {
    /// The scenario to judge (a built-in name or a path).
    #[arg(value_name = "SCENARIO")]
    scenario: String,
    /// Recorded traffic to judge it against: data files (in `--format`, each
    /// replayed whole, every vehicle watched) or replay scenarios (`.toml`; a
    /// recording set gives all its recordings).
    #[arg(long, value_name = "PATH", num_args = 1.., required = true)]
    against: Vec<PathBuf>,
    /// Layout of the data files: apolloscape, ngsim or oodwatch.
    #[arg(long, value_name = "FORMAT", default_value = "apolloscape", value_parser = parse_format)]
    format: ReplayFormat,
    /// Predictors whose errors are compared: `cv`, `ridge:FILE`, `gru:FILE`.
    #[arg(long, value_name = "SPEC", default_value = "cv")]
    predictor: Vec<PredictorSpec>,
    /// Runs of the scenario (consecutive seeds from --seed).
    #[arg(long, value_name = "N", default_value_t = 20)]
    seeds: u64,
    /// Seed of the first run.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Traffic backend of the scenario (default: native, or replay for a replay).
    #[arg(long, value_name = "NAME")]
    backend: Option<sim::BackendKind>,
    /// Folder for realism.json and the figure (realism.svg, realism.png).
    #[arg(long, value_name = "DIR", default_value = "out/realism")]
    out: PathBuf,
}

fn parse_format(s: &str) -> Result<ReplayFormat, String> {
    ReplayFormat::ALL
        .into_iter()
        .find(|f| f.name() == s)
        .ok_or_else(|| {
            let names: Vec<&str> = ReplayFormat::ALL.iter().map(|f| f.name()).collect();
            format!("unknown format `{s}`, expected one of {}", names.join(", "))
        })
}

#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a str,
    recordings: &'a str,
    quantiles: [f64; 3],
    rows: &'a [Row],
}

/// Runs `realism`.
pub fn execute(args: RealismArgs) -> anyhow::Result<()> {
    if args.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    let scenario = stack::sources::resolve(&args.scenario)?;
    let backend = stack::sources::backend_for(&scenario, args.backend)?;
    let recordings = args
        .against
        .iter()
        .map(|p| recording(p, args.format, &scenario))
        .collect::<anyhow::Result<Vec<_>>>()?
        .concat();
    let models = args
        .predictor
        .iter()
        .map(|spec| stack::prepare::predictor(spec, &scenario))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let predictors: Vec<NamedPredictor<'_>> = args
        .predictor
        .iter()
        .zip(&models)
        .map(|(spec, p)| NamedPredictor {
            label: stack::batch::predictor_label(spec),
            predictor: p.as_ref(),
        })
        .collect();
    let seeds = stack::sources::distinct_runs(&scenario, args.seeds);
    let runs: Vec<ProfileRun> = (args.seed..args.seed + seeds)
        .map(|seed| ProfileRun {
            scenario: scenario.clone().with_seed(seed),
            backend,
        })
        .collect();
    fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let progress = Progress::new(3);
    let what = format!("{} ({seeds} run(s) on {backend})", scenario.name());
    progress.stage(format!("profiling {what}"));
    let mut tick = |_: usize, _: usize| {};
    let a = realism::profile(&AllBackends, &what, &runs, &predictors, &mut tick)?;
    let against = format!("{} recording(s)", recordings.len());
    progress.stage(format!("profiling {against}"));
    let b = realism::profile(&AllBackends, &against, &recordings, &predictors, &mut tick)?;
    progress.stage("comparing and drawing");
    let rows = realism::compare(&a, &b);
    let report = Report {
        scenario: &a.source,
        recordings: &b.source,
        quantiles: QUANTILES,
        rows: &rows,
    };
    let json = args.out.join("realism.json");
    fs::write(&json, serde_json::to_string_pretty(&report)? + "\n")
        .with_context(|| format!("writing {}", json.display()))?;
    let figure = QqFigure::of(&a, &b);
    let files = plots::save(&args.out, "realism", &figure)?;
    progress.finish();
    print!("{}", table(&a, &b, &rows));
    println!(
        "wrote {}, {}",
        json.display(),
        files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// The recordings to profile: a replay scenario as it is (every recording of a
/// recording set), or a data file replayed whole with the sampling of `scenario`.
fn recording(
    path: &Path,
    format: ReplayFormat,
    scenario: &Scenario,
) -> anyhow::Result<Vec<ProfileRun>> {
    let replay = if path.extension().is_some_and(|e| e == "toml") {
        let s = stack::sources::resolve(&path.display().to_string())?;
        if s.replay().is_none() {
            bail!(
                "--against {}: `{}` is simulated; give recorded traffic (a data file or a replay scenario)",
                path.display(),
                s.name()
            );
        }
        s
    } else {
        realism::recording_scenario(path, format, scenario.sampling())?
    };
    let (a, b) = (replay.sampling(), scenario.sampling());
    if (a.frame_step_s, a.history_frames, a.future_frames)
        != (b.frame_step_s, b.history_frames, b.future_frames)
    {
        bail!(
            "--against {}: samples {} s frames with L_I = {}, L_O = {}; `{}` samples {} s, {}, {}",
            path.display(),
            a.frame_step_s,
            a.history_frames,
            a.future_frames,
            scenario.name(),
            b.frame_step_s,
            b.history_frames,
            b.future_frames
        );
    }
    Ok(stack::sources::run_seeds(&replay, replay.seed(), 1)
        .map(|seed| ProfileRun {
            scenario: replay.clone().with_seed(seed),
            backend: sim::BackendKind::Replay,
        })
        .collect())
}

/// The printed comparison.
fn table(a: &Profile, b: &Profile, rows: &[Row]) -> String {
    let mut out = format!(
        "{} beside {}\n{:<16} {:>22} {:>22} {:>7} {:>7} {:>6} {:>9}\n",
        a.source,
        b.source,
        "quantity",
        "scenario p10/50/90",
        "recordings p10/50/90",
        "x p50",
        "x p90",
        "KS",
        "W1"
    );
    let q = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join("/")
    };
    let ratio = |r: Option<f64>| r.map_or_else(|| "n/a".to_owned(), |r| format!("{r:.2}"));
    for r in rows {
        out.push_str(&format!(
            "{:<16} {:>22} {:>22} {:>7} {:>7} {:>6.3} {:>9.3}\n",
            r.quantity,
            q(&r.scenario),
            q(&r.recordings),
            ratio(r.median_ratio),
            ratio(r.p90_ratio),
            r.distance.ks,
            r.distance.wasserstein
        ));
    }
    out
}
