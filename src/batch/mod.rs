//! `oodwatch batch`: scenarios × seeds × predictors × handover detectors, in
//! parallel, each finished run written atomically, resumable, summarised.

mod atomic;
mod summary;

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use stack::experiment::ExperimentConfig;
use stack::prepare::{Prepared, prepare, run_one};
use stack::record::{NullRecorder, Recorder};

pub use stack::batch::{BatchSpec, predictor_label};

use crate::backends::AllBackends;
use crate::recording::recording;
use crate::result_file::{RESULT_FILE, ResultFile, to_json};
pub use atomic::write_atomic;

/// The Rerun recording of a run, in its folder (with `--record`).
pub const RECORDING: &str = "recording.rrd";

/// One run of a batch.
#[derive(Debug, Clone)]
struct RunKey {
    scenario: usize,
    predictor: usize,
    handover: usize,
    seed: u64,
}

/// What a batch did.
pub struct BatchReport {
    /// Runs in the batch.
    pub total: usize,
    /// Runs skipped because a previous invocation finished them.
    pub skipped: usize,
    /// Runs finished now.
    pub finished: usize,
    /// Runs that failed now, with their errors.
    pub failed: Vec<(String, String)>,
    /// Summary files written.
    pub files: Vec<PathBuf>,
    /// Why the summary files could not be written, if they could not (the runs'
    /// own files are kept either way).
    pub summary_error: Option<String>,
}

/// The folder of one run's files.
fn run_dir(out: &Path, spec: &BatchSpec, scenario_names: &[String], k: &RunKey) -> PathBuf {
    out.join("runs")
        .join(&scenario_names[k.scenario])
        .join(predictor_label(&spec.predictors[k.predictor]))
        .join(spec.handover[k.handover].name())
        .join(format!("seed-{}", k.seed))
}

/// Runs the batch of `spec` into `out` on `jobs` threads; with `record`, each
/// monitored run also leaves a Rerun recording beside its results.
///
/// # Errors
/// Bad scenarios or predictors, or a calibration that fails; a failing run is
/// reported in [`BatchReport::failed`] without stopping the others.
pub fn run_batch(
    spec: &BatchSpec,
    out: &Path,
    jobs: usize,
    resume: bool,
    record: bool,
) -> anyhow::Result<BatchReport> {
    let scenarios = spec
        .scenarios
        .iter()
        .map(|s| scenarios::resolve(s).with_context(|| format!("batch scenario `{s}`")))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let names: Vec<String> = scenarios.iter().map(|s| s.name().to_owned()).collect();
    let mut keys = Vec::new();
    for (scenario, s) in scenarios.iter().enumerate() {
        // A replay is the same recording whatever the seed: one run, the first seed.
        let runs = stack::sources::distinct_runs(s, spec.seeds.len() as u64);
        let seeds = &spec.seeds[..usize::try_from(runs).unwrap_or(spec.seeds.len())];
        for predictor in 0..spec.predictors.len() {
            for handover in 0..spec.handover.len() {
                for &seed in seeds {
                    keys.push(RunKey {
                        scenario,
                        predictor,
                        handover,
                        seed,
                    });
                }
            }
        }
    }
    if out.join("runs").exists() && !resume {
        bail!(
            "{} already holds runs: pass --resume to continue that batch, or choose another --out",
            out.display()
        );
    }
    if out.join("runs").exists() {
        check_identity(out, spec)?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_atomic(
        &out.join(IDENTITY_FILE),
        to_json(&spec.identity())?.as_bytes(),
    )?;
    let done = |k: &RunKey| run_dir(out, spec, &names, k).join(RESULT_FILE).is_file();
    let todo: Vec<RunKey> = keys.iter().filter(|k| !done(k)).cloned().collect();
    let skipped = keys.len() - todo.len();

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()?;
    let failed = Mutex::new(Vec::new());
    let finished = pool.install(|| -> anyhow::Result<usize> {
        // One calibration per (scenario, predictor) that still has runs to do.
        let mut groups: Vec<(usize, usize)> =
            todo.iter().map(|k| (k.scenario, k.predictor)).collect();
        groups.sort_unstable();
        groups.dedup();
        let bar = progress(groups.len() as u64, "calibrating");
        // A group that cannot be prepared (a missing or corrupt model file, a failed
        // calibration) fails its own runs; the other groups go on.
        let prepared: Vec<((usize, usize), Result<Prepared, String>)> = groups
            .par_iter()
            .map(|&(s, p)| {
                let r = spec
                    .config(p, 0)
                    .and_then(|config| prepare(&AllBackends, &config, &scenarios[s]))
                    .with_context(|| {
                        format!(
                            "calibrating for `{}` with {}",
                            names[s],
                            predictor_label(&spec.predictors[p])
                        )
                    })
                    .map_err(|e| format!("{e:#}"));
                bar.inc(1);
                ((s, p), r)
            })
            .collect();
        bar.finish_and_clear();
        let bar = progress(todo.len() as u64, "running");
        let count = todo
            .par_iter()
            .map(|k| {
                let outcome = match prepared
                    .iter()
                    .find(|(g, _)| *g == (k.scenario, k.predictor))
                {
                    Some((_, Ok(prep))) => {
                        run_and_write(out, spec, &names, &scenarios[k.scenario], prep, k, record)
                    }
                    Some((_, Err(why))) => Err(anyhow::anyhow!("{why}")),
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
    let (files, summary_error) = match summary::write(out, spec, &names, &dirs) {
        Ok(files) => (files, None),
        Err(e) => (Vec::new(), Some(format!("{e:#}"))),
    };
    Ok(BatchReport {
        total: keys.len(),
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
    let experiment = ExperimentConfig {
        handover: spec.handover[k.handover],
        ..prepared.experiment.clone()
    };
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
    let config = spec.config(k.predictor, k.handover)?;
    let file = ResultFile {
        predictor_label: Some(predictor_label(&spec.predictors[k.predictor])),
        duration_s: Some(seeded.duration_s()),
        ..ResultFile::new(&result, prepared, &config)
    };
    // result.json is written last: its presence marks the run finished.
    write_atomic(
        &dir.join("stream.csv"),
        &crate::run_output::stream_csv(&result)?,
    )?;
    write_atomic(&dir.join(RESULT_FILE), to_json(&file)?.as_bytes())
}
