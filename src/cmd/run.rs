//! `oodwatch run`: one closed-loop run of a scenario — the ego plans with the
//! predictor's forecasts, the calibrated detectors watch its errors, an alarm hands
//! control to the human-driver model — compared with no handover and with an oracle
//! handover at the OOD onset.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use stack::prepare::Plan;

use super::experiment_args::StackArgs;
use super::viewer_args::ViewerArgs;
use crate::backends::AllBackends;
use crate::progress::{Progress, experiment_stages};
use crate::recording::recording;
use crate::run_output::{FrameKeeper, write_run};
use crate::tee::Tee;

/// Arguments of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A built-in scenario name (see `scenarios list`) or a path to a `.toml` file.
    scenario: String,
    /// Directory for the outputs (created if missing): trajectories.csv,
    /// stream.csv, result.json, summary.json and the figures.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Use this seed instead of the scenario's.
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Skip the PNG and SVG figures.
    #[arg(long)]
    no_plots: bool,
    /// Print a `timings:` line on stderr: seconds of the preparation (predictor,
    /// calibration) and of the three closed loops (backend start-up included), and
    /// the loops' monitor frames per second.
    #[arg(long)]
    timings: bool,
    #[command(flatten)]
    stack: StackArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
}

/// Runs `run`.
pub fn execute(args: RunArgs) -> anyhow::Result<()> {
    let mut scenario = stack::sources::resolve(&args.scenario)?;
    if let Some(seed) = args.seed {
        scenario = scenario.with_seed(seed);
    }
    let started = Instant::now();
    let config = args.stack.config()?;
    let destination = args.viewer.destination(None)?;
    // What fails fast fails before the first stage is shown: an error is then the
    // only line on stderr.
    let plan = Plan::new(&config, &scenario)
        .with_context(|| format!("preparing the monitor for `{}`", scenario.name()))?;
    crate::backends::available(plan.backend)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let tiered = config.options().warning_mtfa_hours.is_some();
    let loop_stages = experiment_stages(&scenario, tiered);
    let progress = Progress::new((Plan::STAGES + loop_stages.len() + 1) as u64);
    let prepared = plan
        .prepare(&AllBackends, &config, &scenario, &mut |s| progress.stage(s))
        .with_context(|| format!("preparing the monitor for `{}`", scenario.name()))?;
    let mut kept = FrameKeeper {
        per_frame: scenario.steps_per_frame(),
        ..FrameKeeper::default()
    };
    let prepare_s = started.elapsed().as_secs_f64();
    let loops_started = Instant::now();
    let backends = progress.per_backend(&AllBackends, loop_stages);
    let mut clock = progress.run_clock(scenario.duration_s());
    let ((result, backend), recorded) =
        recording(destination.as_ref(), scenario.name(), |rerun| {
            let mut tee = Tee(vec![&mut kept, &mut clock]);
            if let Some(r) = rerun {
                tee.0.push(r);
            }
            stack::prepare::run_one(
                &backends,
                &prepared,
                &prepared.experiment,
                &scenario,
                &mut tee,
            )
        })?;
    let loops_s = loops_started.elapsed().as_secs_f64();
    progress.stage(format!("writing the outputs to {}", args.out.display()));
    write_run(
        &args.out,
        &scenario,
        &result,
        &prepared,
        &kept,
        backend.as_ref(),
        !args.no_plots,
    )?;
    progress.finish();
    println!(
        "{} ({} backend, {} predictor, {} errors, seed {}): {} frames -> {}",
        result.scenario,
        result.backend,
        result.predictor,
        result.metric,
        result.seed,
        kept.frames.len(),
        args.out.display()
    );
    print!(
        "{}",
        crate::tables::detector_table(&result, &prepared.calibrated.calibration)
    );
    print!(
        "{}",
        crate::tables::warning_line(&result, &prepared.calibrated.calibration)
    );
    print!("{}", crate::tables::outcome_table(&result));
    if args.timings {
        // One monitored loop, open or closed, and the closed loop's two comparisons.
        let loop_frames = result.outcomes.len().max(1) * kept.frames.len();
        eprintln!(
            "timings: prepare_s={prepare_s:.3} loops_s={loops_s:.3} loop_frames={loop_frames} \
             loop_fps={:.1} total_s={:.3}",
            loop_frames as f64 / loops_s,
            started.elapsed().as_secs_f64()
        );
    }
    if let Some(file) = recorded {
        let (command, _) = crate::recording::viewer_command(&file);
        println!("recording -> {} (open it with `{command}`)", file.display());
    }
    Ok(())
}
