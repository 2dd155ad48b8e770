//! `oodwatch demo`: the newcomer's tour on the native backend. Trains a ridge
//! predictor on in-distribution traffic, then runs the paper's three situations in
//! closed loop (a highway that reaches an intersection, a deceptive behavioural
//! deviation, an adversarial history perturbation) and prints what the detectors
//! saw and what the handover changed.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use predict::{ConstantVelocity, PredictorKind, Ridge, SavedModel};
use sim::BackendKind;
use stack::prepare::{prepare, run_one, training_data};
use stack::sources::ID_REFERENCE;
use stack::{PredictorSpec, RunConfig, RunOptions};

use super::viewer_args::ViewerArgs;
use crate::backends::AllBackends;
use crate::run_output::{FrameKeeper, write_run};
use crate::tee::Tee;
use rerun_recorder::RerunRecorder;

/// The demo's scenarios.
const SCENARIOS: [&str; 3] = [
    "highway-to-intersection",
    "straight-deceptive",
    "straight-perturbed",
];

/// Arguments of `demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/demo")]
    out: PathBuf,
    /// Traffic backend.
    #[arg(long, value_name = "NAME", default_value_t = BackendKind::Native)]
    backend: BackendKind,
    /// One Rerun recording of the three runs, each scenario under its own entity
    /// path; by default written to demo.rrd in --out.
    #[command(flatten)]
    viewer: ViewerArgs,
}

/// Runs `demo`.
pub fn execute(args: DemoArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let id = scenarios::resolve(ID_REFERENCE)?;
    let data = training_data(&AllBackends, args.backend, &id, 1, 3)?;
    let (train, validation) = data.split(0.2, 1)?;
    let ridge = Ridge::fit(&train, 1e-2)?;
    let model = args.out.join("ridge.json");
    SavedModel::Ridge(ridge.clone()).save(
        &model,
        "ridge on 3 runs of `straight-id` from seed 1 (oodwatch demo)",
    )?;
    let cv = ConstantVelocity::new(data.history_len(), data.horizon())?;
    println!(
        "trained ridge on {} windows of `{}`: validation ADE {:.3} m (constant velocity {:.3} m) -> {}",
        train.len(),
        id.name(),
        validation.mean_errors(&ridge)?.ade_m,
        validation.mean_errors(&cv)?.ade_m,
        model.display()
    );
    let config = RunConfig::new(RunOptions {
        backend: Some(args.backend),
        predictor: PredictorSpec::Model {
            kind: PredictorKind::Ridge,
            file: model,
        },
        ..RunOptions::default()
    })?;
    let destination = args
        .viewer
        .destination(Some(&args.out.join("demo.rrd")))?
        .ok_or_else(|| anyhow::anyhow!("no destination for the demo's recording"))?;
    let opened = crate::recording::open(&destination, "oodwatch demo")?;
    let mut lines = Vec::new();
    for name in SCENARIOS {
        let scenario = scenarios::resolve(name)?;
        let prepared = prepare(&AllBackends, &config, &scenario)
            .with_context(|| format!("preparing `{name}`"))?;
        let mut kept = FrameKeeper {
            per_frame: scenario.steps_per_frame(),
            ..FrameKeeper::default()
        };
        let mut rerun = RerunRecorder::new(opened.stream.clone(), name);
        let (result, backend) = run_one(
            &AllBackends,
            &prepared,
            &prepared.experiment,
            &scenario,
            &mut Tee(vec![&mut kept, &mut rerun]),
        )?;
        rerun.finish()?;
        let dir = args.out.join(name);
        write_run(
            &dir,
            &scenario,
            &result,
            &prepared,
            &kept,
            backend.as_ref(),
            true,
        )?;
        let [monitor, never, _oracle] = &result.outcomes[..] else {
            unreachable!("three policies")
        };
        let outcome = |o: &stack::closed_loop::Outcome| {
            format!("{} coll, {} hard brakes", o.collisions, o.hard_brakes)
        };
        for d in &result.detectors {
            lines.push(format!(
                "{:<24} {:<10} {:>12} {:>6}   {:<24} {}",
                name,
                d.detector,
                d.delay_s
                    .map_or_else(|| "no alarm".to_owned(), |s| format!("{s:+.1} s")),
                if d.false_alarm { "yes" } else { "no" },
                if d.detector == result.handover_detector {
                    outcome(monitor)
                } else {
                    String::new()
                },
                if d.detector == result.handover_detector {
                    outcome(never)
                } else {
                    String::new()
                },
            ));
        }
    }
    println!();
    println!(
        "{:<24} {:<10} {:>12} {:>6}   {:<24} without handover",
        "scenario", "detector", "alarm-onset", "false", "with handover (mix)"
    );
    for l in lines {
        println!("{l}");
    }
    let recorded = opened.finish()?;
    println!();
    println!(
        "outputs under {} (per scenario: result.json, stream.csv, trajectories.csv, figures)",
        args.out.display()
    );
    if let Some(file) = recorded {
        println!(
            "recording of the three runs -> {} (open it with `rerun {}`)",
            file.display(),
            file.display()
        );
    }
    Ok(())
}
