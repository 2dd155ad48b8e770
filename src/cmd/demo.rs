//! `oodwatch demo`: the newcomer's tour on the native backend. Trains a ridge
//! predictor on in-distribution traffic, then runs the paper's three situations in
//! closed loop (a highway that reaches an intersection, a deceptive behavioural
//! deviation, an adversarial history perturbation) and prints what the detectors
//! saw, what the handover changed, and what to open next.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;
use predict::{ConstantVelocity, PredictorKind, Ridge, SavedModel};
use sim::BackendKind;
use stack::prepare::{prepare, run_one, training_data};
use stack::sources::ID_REFERENCE;
use stack::{PredictorSpec, RunConfig, RunOptions};

use super::viewer_args::ViewerArgs;
use crate::backends::AllBackends;
use crate::progress::{Progress, experiment_stages};
use crate::recording::Shared;
use crate::run_output::{FrameKeeper, write_run};
use crate::tee::Tee;

/// The demo's scenarios.
const SCENARIOS: [&str; 3] = [
    "highway-to-intersection",
    "straight-deceptive",
    "straight-perturbed",
];

/// The recording of the three runs, in `--out`.
const RECORDING: &str = "demo.rrd";

/// Arguments of `demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/demo")]
    out: PathBuf,
    /// Traffic backend.
    #[arg(long, value_name = "NAME", default_value_t = BackendKind::Native)]
    backend: BackendKind,
    /// Hours of in-distribution driving each scenario's handover thresholds are
    /// calibrated on.
    #[arg(long, value_name = "H", default_value_t = RunOptions::default().calibration_hours)]
    calibration_hours: f64,
    /// Hours of held-out driving the thresholds are checked on.
    #[arg(long, value_name = "H", default_value_t = RunOptions::default().validation_hours)]
    validation_hours: f64,
    /// One Rerun recording of the three runs, each scenario under its own entity
    /// path; by default written to demo.rrd in --out (not in a build without the
    /// `rerun` feature).
    #[command(flatten)]
    viewer: ViewerArgs,
}

/// Runs `demo`.
pub fn execute(args: DemoArgs) -> anyhow::Result<()> {
    crate::backends::available(args.backend)?;
    let destination = args.viewer.destination(Some(&args.out.join(RECORDING)))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let scenarios = SCENARIOS
        .into_iter()
        .map(stack::sources::resolve)
        .collect::<Result<Vec<_>, _>>()?;
    let stages = 1 + scenarios
        .iter()
        // The demo asks for no warning: no tiered runs.
        .map(|s| experiment_stages(s, false).len() + 2)
        .sum::<usize>();
    let progress = Progress::new(stages as u64);

    let id = stack::sources::resolve(ID_REFERENCE)?;
    progress.stage(format!("training ridge on 3 runs of {}", id.name()));
    let data = training_data(&AllBackends, args.backend, &id, 1, 3)?;
    let (train, validation) = data.split(0.2, 1)?;
    let ridge = Ridge::fit(&train, 1e-2)?;
    let model = args.out.join("ridge.json");
    SavedModel::Ridge(ridge.clone()).save(
        &model,
        "ridge on 3 runs of `straight-id` from seed 1 (oodwatch demo)",
    )?;
    let cv = ConstantVelocity::new(data.history_len(), data.horizon())?;
    progress.say(&format!(
        "trained ridge on {} windows of `{}`: validation ADE {:.3} m (constant velocity {:.3} m) -> {}",
        train.len(),
        id.name(),
        validation.mean_errors(&ridge)?.ade_m,
        validation.mean_errors(&cv)?.ade_m,
        model.display()
    ));
    let config = RunConfig::new(RunOptions {
        backend: Some(args.backend),
        predictor: PredictorSpec::Model {
            kind: PredictorKind::Ridge,
            file: model,
        },
        calibration_hours: args.calibration_hours,
        validation_hours: args.validation_hours,
        ..RunOptions::default()
    })?;
    let shared = Shared::open(destination.as_ref(), "oodwatch demo")?;
    let mut lines = Vec::new();
    for scenario in &scenarios {
        let name = scenario.name();
        progress.stage(format!("calibrating for {name}"));
        let prepared = prepare(&AllBackends, &config, scenario)
            .with_context(|| format!("preparing `{name}`"))?;
        let mut kept = FrameKeeper {
            per_frame: scenario.steps_per_frame(),
            ..FrameKeeper::default()
        };
        let backends = progress.per_backend(&AllBackends, experiment_stages(scenario, false));
        let mut clock = progress.run_clock(scenario.duration_s());
        let (result, backend) = shared.record(name, |rerun| {
            let mut tee = Tee(vec![&mut kept, &mut clock]);
            if let Some(r) = rerun {
                tee.0.push(r);
            }
            run_one(
                &backends,
                &prepared,
                &prepared.experiment,
                scenario,
                &mut tee,
            )
        })?;
        progress.stage(format!("writing the outputs of {name}"));
        write_run(
            &args.out.join(name),
            scenario,
            &result,
            &prepared,
            &kept,
            backend.as_ref(),
            true,
        )?;
        lines.extend(table_rows(name, &result));
    }
    let recorded = shared.finish()?;
    progress.finish();
    println!();
    println!(
        "{:<24} {:<10} {:>12} {:>6}   {:<24} without handover",
        "scenario", "detector", "alarm-onset", "false", "with handover (mix)"
    );
    for l in lines {
        println!("{l}");
    }
    println!("{ONE_SEED_EACH}");
    println!();
    println!(
        "outputs under {} (per scenario: result.json, stream.csv, trajectories.csv, figures)",
        args.out.display()
    );
    what_to_open(&args.out, recorded.as_deref());
    Ok(())
}

/// What the demo's outcomes can and cannot say, printed under its table.
const ONE_SEED_EACH: &str = "(one seed per scenario: the collisions and hard brakes describe these \
runs; whether the handover prevents harm takes paired runs over many seeds, see `oodwatch batch`)";

/// The table's rows of one scenario: one per detector, with the outcomes with and
/// without handover on the row of the detector that hands over.
fn table_rows(name: &str, result: &stack::experiment::ExperimentResult) -> Vec<String> {
    let outcome = |o: Option<&stack::closed_loop::Outcome>| {
        o.map_or_else(String::new, |o| {
            format!("{} coll, {} hard brakes", o.collisions, o.hard_brakes)
        })
    };
    // The outcomes are the monitored run's, then without handover, then the oracle's.
    let (monitor, never) = (result.outcomes.first(), result.outcomes.get(1));
    result
        .detectors
        .iter()
        .map(|d| {
            let hands_over = d.detector == result.handover_detector;
            format!(
                "{:<24} {:<10} {:>12} {:>6}   {:<24} {}",
                name,
                d.detector,
                d.delay_s
                    .map_or_else(|| "no alarm".to_owned(), |s| format!("{s:+.1} s")),
                if d.false_alarm { "yes" } else { "no" },
                if hands_over {
                    outcome(monitor)
                } else {
                    String::new()
                },
                if hands_over {
                    outcome(never)
                } else {
                    String::new()
                },
            )
        })
        .collect()
}

/// The demo's last lines: the recording with the command that opens it, and the
/// folders of the figures.
fn what_to_open(out: &Path, recorded: Option<&Path>) {
    println!();
    println!("what to open next:");
    match recorded {
        Some(file) => {
            let (command, pinned) = crate::recording::viewer_command(file);
            println!("  the recording of the three runs, each under its scenario's name:");
            println!("    {command}");
            if !pinned {
                println!(
                    "    (`rerun` from the PATH: install the pinned viewer with \
                     scripts/setup-python.sh)"
                );
            }
        }
        None if !crate::recording::ENABLED => println!(
            "  no recording: this oodwatch was built without the `rerun` feature (rebuild with \
             default features for {RECORDING})"
        ),
        None => println!("  the recording of the three runs: in the viewer it was streamed to"),
    }
    println!(
        "  the figures (PNG and SVG): stream.png (errors, detector statistics, alarms) and \
         trajectories.png in"
    );
    for name in SCENARIOS {
        println!("    {}", out.join(name).display());
    }
}
