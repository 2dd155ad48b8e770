//! `oodwatch batch`: scenarios × seeds × predictors × handover detectors, in
//! parallel, each finished run written atomically, resumable, summarised.

mod atomic;
mod braking_table;
mod calibrations;
mod group;
mod outcome_figure;
mod record;
mod row;
mod runs_table;
mod shard;
mod summary;
mod sweep_figures;
mod tiered_table;
mod timing_table;

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use stack::experiment::ExperimentConfig;
use stack::prepare::{Prepared, run_one};
use stack::record::{NullRecorder, Recorder};

pub use stack::batch::{BatchSpec, predictor_label};

use crate::backends::AllBackends;
use crate::recording::recording;
use crate::result_file::{RESULT_FILE, ResultFile, to_json};
use atomic::remove_dead_temporaries;
pub use atomic::write_atomic;
use calibrations::Group;
pub use shard::{Shard, ShardSpec};

/// The Rerun recording of a run, in its folder (with `--record`).
pub const RECORDING: &str = "recording.rrd";

/// A group of runs sharing one calibration: sweep point, scenario, predictor.
type GroupId = (usize, usize, usize);

/// One run of a batch.
#[derive(Debug, Clone)]
struct RunKey {
    point: usize,
    scenario: usize,
    predictor: usize,
    handover: usize,
    seed: u64,
}

/// What a batch did.
pub struct BatchReport {
    /// Runs in the batch.
    pub batch_total: usize,
    /// The shard run, if one was.
    pub shard: Option<Shard>,
    /// Runs in this invocation's part: the whole batch, or the shard's.
    pub total: usize,
    /// Runs skipped because a previous invocation finished them.
    pub skipped: usize,
    /// Runs finished now.
    pub finished: usize,
    /// Runs that failed now, with their errors.
    pub failed: Vec<(String, String)>,
    /// Summary files written (none by a shard).
    pub files: Vec<PathBuf>,
    /// Why the summary files could not be written, if they could not (the runs'
    /// own files are kept either way).
    pub summary_error: Option<String>,
}

/// `root`, then `folder` unless it is empty (a point's folder without a sweep).
fn below(root: PathBuf, folder: String) -> PathBuf {
    if folder.is_empty() {
        root
    } else {
        root.join(folder)
    }
}

/// The folder of the calibrations of sweep point `point` below `calibrations/`:
/// its values but those a preparation does not depend on (empty without a
/// sweep).
fn calibration_folder(spec: &BatchSpec, point: usize) -> String {
    spec.points[point].folder_without(&stack::preparation_file::NOT_PREPARED)
}

/// The calibration file of the group of `point`, `scenario` and `predictor`,
/// relative to the batch folder:
/// `calibrations/[<point>/]<scenario>/<predictor>.json`.
fn calibration_file(
    spec: &BatchSpec,
    scenario_names: &[String],
    point: usize,
    scenario: usize,
    predictor: usize,
) -> PathBuf {
    below(
        PathBuf::from(calibrations::CALIBRATIONS),
        calibration_folder(spec, point),
    )
    .join(&scenario_names[scenario])
    .join(format!(
        "{}.json",
        predictor_label(&spec.predictors[predictor])
    ))
}

/// The folder of one run's files.
fn run_dir(out: &Path, spec: &BatchSpec, scenario_names: &[String], k: &RunKey) -> PathBuf {
    below(out.join("runs"), spec.points[k.point].folder())
        .join(&scenario_names[k.scenario])
        .join(predictor_label(&spec.predictors[k.predictor]))
        .join(spec.handover[k.handover].name())
        .join(format!("seed-{}", k.seed))
}

/// How a batch runs: on how many threads, resumed or not, recorded or not, whole
/// or one shard of it.
#[derive(Debug, Clone, Copy)]
pub struct BatchRun {
    /// Parallel runs.
    pub jobs: usize,
    /// Continue a batch in the folder.
    pub resume: bool,
    /// Each monitored run also leaves a Rerun recording beside its results.
    pub record: bool,
    /// Run only this part (no summary is written then).
    pub shard: Option<Shard>,
}

/// Runs the batch of `spec` into `out` as `how` says.
///
/// # Errors
/// Bad scenarios or predictors, a folder holding another batch; a failing run
/// or calibration is reported in [`BatchReport::failed`] without stopping the
/// others.
pub fn run_batch(spec: &BatchSpec, out: &Path, how: BatchRun) -> anyhow::Result<BatchReport> {
    let BatchRun {
        jobs,
        resume,
        record,
        shard,
    } = how;
    // The scenarios of each point: one set unless the sweep changes them.
    let sets = if spec.sweep.iter().any(|p| p.scenario) {
        spec.points.len()
    } else {
        1
    };
    let scenario_sets = (0..sets)
        .map(|point| spec.scenarios_at(point))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let set_of = |point: usize| &scenario_sets[if sets == 1 { 0 } else { point }];
    // Settings that do not fit a scenario are refused before anything runs.
    for point in 0..spec.points.len() {
        let config = spec.config(point, 0, 0)?;
        for s in set_of(point) {
            let pt = &spec.points[point];
            stack::prepare::check_fits(&config, s).with_context(|| {
                if pt.values.is_empty() {
                    "batch".to_owned()
                } else {
                    format!("batch, at the sweep point {}", pt.folder())
                }
            })?;
        }
    }
    let names: Vec<String> = scenario_sets[0]
        .iter()
        .map(|s| s.name().to_owned())
        .collect();
    let mut keys = Vec::new();
    for point in 0..spec.points.len() {
        for (scenario, s) in set_of(point).iter().enumerate() {
            // A replay is the same recording whatever the seed: one run, the first seed.
            let runs = stack::sources::distinct_runs(s, spec.seeds.len() as u64);
            let seeds = &spec.seeds[..usize::try_from(runs).unwrap_or(spec.seeds.len())];
            for predictor in 0..spec.predictors.len() {
                for handover in 0..spec.handover.len() {
                    for &seed in seeds {
                        keys.push(RunKey {
                            point,
                            scenario,
                            predictor,
                            handover,
                            seed,
                        });
                    }
                }
            }
        }
    }
    // Shards share their folder: each finds the others' runs there.
    if out.join("runs").exists() && !resume && shard.is_none() {
        bail!(
            "{} already holds runs: pass --resume to continue that batch, or choose another --out",
            out.display()
        );
    }
    if out.join("runs").exists() || out.join(IDENTITY_FILE).exists() {
        check_identity(out, spec)?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    remove_dead_temporaries(out);
    write_atomic(
        &out.join(IDENTITY_FILE),
        to_json(&spec.identity())?.as_bytes(),
    )?;
    let done = |k: &RunKey| run_dir(out, spec, &names, k).join(RESULT_FILE).is_file();
    let part = shard.map_or(0..keys.len(), |s| s.range(keys.len()));
    // Looking for finished runs is one file-system lookup each: in parallel, as
    // reading them back for the summary is (the order is kept).
    let todo: Vec<RunKey> = keys[part.clone()]
        .par_iter()
        .filter(|k| !done(k))
        .cloned()
        .collect();
    let skipped = part.len() - todo.len();

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()?;
    let failed = Mutex::new(Vec::new());
    let finished = pool.install(|| -> anyhow::Result<usize> {
        // One calibration per (point, scenario, predictor) that still has runs to
        // do, points that differ only in what a preparation does not depend on
        // sharing the first one's.
        let mut first_alike: std::collections::HashMap<String, usize> = Default::default();
        let calibration_point: Vec<usize> = (0..spec.points.len())
            .map(|pt| {
                *first_alike
                    .entry(calibration_folder(spec, pt))
                    .or_insert(pt)
            })
            .collect();
        let group_of = |k: &RunKey| (calibration_point[k.point], k.scenario, k.predictor);
        let mut groups: Vec<GroupId> = todo.iter().map(group_of).collect();
        groups.sort_unstable();
        groups.dedup();
        let bar = progress(groups.len() as u64, "calibrating");
        // A group that cannot be prepared (a missing or corrupt model file, a failed
        // calibration) fails its own runs; the other groups go on. Groups another
        // process is calibrating are waited for last.
        let prepare_group = |(pt, s, p): GroupId, wait: bool| {
            let path = out.join(calibration_file(spec, &names, pt, s, p));
            spec.config(pt, p, 0)
                .and_then(|config| calibrations::group(&path, &config, &set_of(pt)[s], wait))
                .with_context(|| {
                    format!(
                        "calibrating for `{}` with {}",
                        names[s],
                        predictor_label(&spec.predictors[p])
                    )
                })
                .map_err(|e| format!("{e:#}"))
        };
        let first: Vec<(GroupId, Result<Group, String>)> = groups
            .par_iter()
            .map(|&g| (g, prepare_group(g, false)))
            .collect();
        let prepared: std::collections::BTreeMap<GroupId, Result<Prepared, String>> = first
            .into_par_iter()
            .map(|(g, r)| {
                let r = match r {
                    Ok(Group::Busy) => prepare_group(g, true),
                    other => other,
                };
                bar.inc(1);
                let r = r.and_then(|group| match group {
                    Group::Ready(p) => Ok(*p),
                    Group::Busy => Err("its calibration was not finished".to_owned()),
                });
                (g, r)
            })
            .collect();
        bar.finish_and_clear();
        let bar = progress(todo.len() as u64, "running");
        let count = todo
            .par_iter()
            .map(|k| {
                let outcome = match prepared.get(&group_of(k)) {
                    Some(Ok(prep)) => run_and_write(
                        out,
                        spec,
                        &names,
                        &set_of(k.point)[k.scenario],
                        prep,
                        k,
                        record,
                    ),
                    Some(Err(why)) => Err(anyhow::anyhow!("{why}")),
                    None => Err(anyhow::anyhow!("no calibration was prepared for this run")),
                };
                bar.inc(1);
                match outcome {
                    Ok(()) => 1,
                    Err(e) => {
                        let label = run_dir(Path::new(""), spec, &names, k)
                            .display()
                            .to_string();
                        failed
                            .lock()
                            // A run that panicked poisons nothing worth losing: the list
                            // only ever gains whole entries.
                            .unwrap_or_else(PoisonError::into_inner)
                            .push((label, format!("{e:#}")));
                        0
                    }
                }
            })
            .sum();
        bar.finish_and_clear();
        Ok(count)
    })?;
    let mut failed = failed.into_inner().unwrap_or_else(PoisonError::into_inner);
    failed.sort();
    let dirs: Vec<PathBuf> = keys.iter().map(|k| run_dir(out, spec, &names, k)).collect();
    let (files, summary_error) = if shard.is_some() {
        // The other shards may still be running: the summary is the last step's.
        (Vec::new(), None)
    } else {
        let parameters: Vec<String> = spec.sweep.iter().map(|p| p.name.clone()).collect();
        let settings = spec.identity().settings_apart_from_defaults();
        match summary::write(out, settings.as_deref(), &parameters, &dirs) {
            Ok(files) => (files, None),
            Err(e) => (Vec::new(), Some(format!("{e:#}"))),
        }
    };
    Ok(BatchReport {
        batch_total: keys.len(),
        shard,
        total: part.len(),
        skipped,
        finished,
        failed,
        files,
        summary_error,
    })
}

/// The record of what a batch folder's runs share (see
/// [`stack::batch::BatchIdentity`]).
pub const IDENTITY_FILE: &str = "batch.json";

/// Refuses to resume into `out` unless its runs were made with the settings of
/// `spec` (scenarios and seeds may have been added), naming what differs.
fn check_identity(out: &Path, spec: &BatchSpec) -> anyhow::Result<()> {
    let path = out.join(IDENTITY_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
            "{} holds runs but no {IDENTITY_FILE}, so the settings they were made with \
             cannot be checked: start the batch in another --out",
            out.display()
        ),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    let recorded: stack::batch::BatchIdentity = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a batch record", path.display()))?;
    let differences = recorded.differences(&spec.identity());
    if !differences.is_empty() {
        bail!(
            "{} holds runs made with other settings ({} differ from the batch file): resuming \
             would mix them in one summary; start the batch in another --out",
            out.display(),
            differences.join(", ")
        );
    }
    Ok(())
}

fn progress(len: u64, what: &'static str) -> ProgressBar {
    let bar = if crate::output::quiet() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(len)
    };
    bar.set_style(
        ProgressStyle::with_template("{msg:>11} [{bar:40}] {pos}/{len} ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what);
    bar
}

fn run_and_write(
    out: &Path,
    spec: &BatchSpec,
    names: &[String],
    scenario: &scenarios::Scenario,
    prepared: &Prepared,
    k: &RunKey,
    record: bool,
) -> anyhow::Result<()> {
    let seeded = scenario.clone().with_seed(k.seed);
    let config = spec.config(k.point, k.predictor, k.handover)?;
    // The preparation may come from a point with another takeover time.
    let experiment = ExperimentConfig::standard(
        spec.handover[k.handover],
        config.options().loop_config(),
        prepared.experiment.perturbation_limits,
        prepared.experiment.settle_s,
    )
    .with_score_frames(prepared.experiment.score_frames)
    .with_fusion(prepared.experiment.fusion);
    let dir = run_dir(out, spec, names, k);
    let destination = record
        .then(|| crate::recording::file(dir.join(RECORDING)))
        .transpose()?;
    let ((result, _), _) = recording(destination.as_ref(), seeded.name(), |rerun| {
        let recorder: &mut dyn Recorder = match rerun {
            Some(r) => r,
            None => &mut NullRecorder,
        };
        run_one(&AllBackends, prepared, &experiment, &seeded, recorder)
    })?;
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    // An attempt killed while writing may have left its temporary files.
    remove_dead_temporaries(&dir);
    let parameters = spec.points[k.point]
        .values
        .iter()
        .map(|(name, v)| Ok((name.clone(), serde_json::to_value(v)?)))
        .collect::<anyhow::Result<_>>()?;
    let calibration = calibration_file(spec, names, k.point, k.scenario, k.predictor);
    let file = ResultFile {
        calibration: None,
        calibration_file: Some(calibration.display().to_string()),
        predictor_label: Some(predictor_label(&spec.predictors[k.predictor])),
        duration_s: Some(seeded.duration_s()),
        recording: seeded.replay().map(|r| r.file.display().to_string()),
        parameters,
        ..ResultFile::new(&result, prepared, &config)
    };
    // result.json is written last: its presence marks the run finished.
    write_atomic(
        &dir.join("stream.csv"),
        &crate::run_output::stream_csv(&result)?,
    )?;
    write_atomic(&dir.join(RESULT_FILE), to_json(&file)?.as_bytes())
}
