//! The pipeline shared by `train`, `run`, `batch`, `demo` and `reproduce`: the
//! predictor of a run configuration, training data, plausible kinematics, the
//! error pools and the calibration of detectors for a scenario, and the
//! experiment that runs with them.

use anyhow::{Context, bail};
use detector::{Detector, DetectorKind, DetectorOptions, McOptions};
use predict::{
    ConstantVelocity, Dataset, KinematicLimits, Metric, OnnxPredictor, Predictor, PredictorKind,
    SavedModel,
};
use scenarios::Scenario;
use sim::{BackendKind, Frame, TrafficBackend};

use crate::backends::BackendFactory;
use crate::calibration::{Calibration, CalibrationSpec, Pools, calibrate_detectors, collect_pools};
use crate::config::{PredictorSpec, RunConfig};
use crate::experiment::{ExperimentConfig, ExperimentResult, perturbation_plans, run_experiment};
use crate::monitor::{MonitorConfig, Watch};
use crate::record::Recorder;
use crate::samples::{record_frames, tracks, windows};
use crate::sources::{
    References, backend_for, distinct_runs, reference_backend, references, settle_s, watched_as,
    watching,
};
use crate::system_cache::{self, SystemCache};
use crate::system_calibration::{ReferenceRuns, SystemSpec, calibrate_system, with_threshold};

/// Seeds of the calibration runs start here, away from the seeds of test runs.
pub const CALIBRATION_SEED: u64 = 10_000;

/// The predictor of `spec` for `scenario`: constant velocity at the scenario's
/// `L_I`/`L_O`, a learned model loaded from its model file, or an ONNX model
/// planned for the scenario's `L_I`/`L_O`.
///
/// # Errors
/// The model file cannot be read, holds another kind of model, or predicts at
/// another `L_I`/`L_O` than the scenario samples.
pub fn predictor(spec: &PredictorSpec, scenario: &Scenario) -> anyhow::Result<Box<dyn Predictor>> {
    let s = scenario.sampling();
    let p: Box<dyn Predictor> = match spec {
        PredictorSpec::ConstantVelocity => {
            Box::new(ConstantVelocity::new(s.history_frames, s.future_frames)?)
        }
        PredictorSpec::Model {
            kind: PredictorKind::Onnx,
            file,
        } => Box::new(OnnxPredictor::load(
            file,
            s.history_frames,
            s.future_frames,
        )?),
        PredictorSpec::Model { kind, file } => {
            let (saved, _) = SavedModel::load(file)?;
            let p = saved.into_predictor();
            if p.kind() != *kind {
                bail!("{} holds a {} model, not {kind}", file.display(), p.kind());
            }
            p
        }
    };
    if (p.history_len(), p.horizon()) != (s.history_frames, s.future_frames) {
        bail!(
            "the {} model predicts {} frames from {}, scenario `{}` samples L_I = {}, L_O = {}",
            p.name(),
            p.horizon(),
            p.history_len(),
            scenario.name(),
            s.history_frames,
            s.future_frames
        );
    }
    Ok(p)
}

/// Training windows (every agent, stride one frame) from `runs` seeds of `scenario`
/// (a replay is one recording: it gives its windows once), as the scenario's
/// perception observes them.
pub fn training_data(
    backends: &dyn BackendFactory,
    backend: BackendKind,
    scenario: &Scenario,
    seed: u64,
    runs: u64,
) -> anyhow::Result<Dataset> {
    let mut recorded = Vec::new();
    for r in 0..distinct_runs(scenario, runs) {
        let seeded = scenario.clone().with_seed(seed + r);
        let frames = record_frames(backends.make(backend)?.as_mut(), &seeded)
            .with_context(|| format!("running `{}` with seed {}", scenario.name(), seed + r))?;
        recorded.push(sim::perception::observe_run(&seeded, &frames));
    }
    dataset_from_frames(scenario, &recorded)
}

/// Training windows (every agent, stride one frame) from recorded runs of
/// `scenario`.
pub fn dataset_from_frames(scenario: &Scenario, runs: &[Vec<Frame>]) -> anyhow::Result<Dataset> {
    let s = scenario.sampling();
    let samples = runs
        .iter()
        .flat_map(|frames| windows(&tracks(frames), s.history_frames, s.future_frames, 1))
        .map(|w| w.sample)
        .collect();
    Dataset::new(samples, s.history_frames, s.future_frames).with_context(|| {
        format!(
            "no complete {}-frame windows in `{}`",
            s.history_frames + s.future_frames,
            scenario.name()
        )
    })
}

/// What calibration produced.
pub struct Calibrated {
    /// Mixtures and detectors.
    pub calibration: Calibration,
    /// Scenarios the pools came from.
    pub sources: (String, String),
    /// The pre-change pool of the metric watched.
    pub pre_values: Vec<f64>,
    /// The post-change pool.
    pub post_values: Vec<f64>,
}

/// Fails unless `a` and `b` sample alike (frame step, `L_I`, `L_O`), as the
/// errors of one calibration must.
pub fn same_sampling(a: &Scenario, b: &Scenario) -> anyhow::Result<()> {
    let (sa, sb) = (a.sampling(), b.sampling());
    if (sa.frame_step_s, sa.history_frames, sa.future_frames)
        != (sb.frame_step_s, sb.history_frames, sb.future_frames)
    {
        bail!(
            "calibration needs `{}` and `{}` to sample alike (frame step, L_I, L_O), they do not",
            a.name(),
            b.name()
        );
    }
    Ok(())
}

/// Kinematic limits of plausible histories, measured on the in-distribution
/// `reference` on `backend` (one run; for a recording set, every recording of
/// it): on its windows whose future ends before its onset, if it has one.
pub fn limits_of(
    backends: &dyn BackendFactory,
    reference: &Scenario,
    backend: BackendKind,
) -> anyhow::Result<KinematicLimits> {
    let s = reference.sampling();
    let seeds = crate::sources::run_seeds(reference, CALIBRATION_SEED, 1);
    let horizon_s = s.future_frames as f64 * s.frame_step_s;
    let mut samples = Vec::new();
    for seed in seeds {
        let seeded = reference.clone().with_seed(seed);
        let frames = record_frames(backends.make(backend)?.as_mut(), &seeded)
            .with_context(|| format!("running `{}` with seed {seed}", reference.name()))?;
        let onset_s = sim::onset::OnsetWatch::of_frames(&seeded, &frames);
        let frames = sim::perception::observe_run(&seeded, &frames);
        let before_onset = |made_s: f64| onset_s.is_none_or(|onset| made_s + horizon_s < onset);
        samples.extend(
            windows(&tracks(&frames), s.history_frames, s.future_frames, 1)
                .into_iter()
                .filter(|w| before_onset(w.made_s))
                .map(|w| w.sample),
        );
    }
    let data = Dataset::new(samples, s.history_frames, s.future_frames).with_context(|| {
        format!(
            "no complete in-distribution window in `{}` to measure plausible kinematics on",
            reference.name()
        )
    })?;
    Ok(KinematicLimits::measure(&data, s.frame_step_s, 1.0)?)
}

/// Whether the settings of `config` fit `scenario`: no more frames scored than it
/// predicts (`score_frames` at most its `future_frames`), and a warning more often
/// than the handover (an MTFA in frames converts at its frame step).
///
/// # Errors
/// The setting that does not fit, by key and flag, with the scenario's value.
pub fn check_fits(config: &RunConfig, scenario: &Scenario) -> anyhow::Result<()> {
    let future_frames = scenario.sampling().future_frames;
    if let Some(w) = config.options().warning_mtfa_hours {
        crate::config::check_warning(w, config.mtfa_hours(scenario.sampling().frame_step_s))?;
    }
    if let Some(k) = config.options().score_frames.filter(|&k| k > future_frames) {
        bail!(
            "score_frames (--score-frames): scenario `{}` predicts {future_frames} frames \
             (L_O), so at most {future_frames} can be scored, got {k}",
            scenario.name()
        );
    }
    Ok(())
}

/// The monitor set-up of `scenario` for collecting errors: its watched agents, its
/// perturbations, no detectors, no planner predictions.
pub fn pool_monitor(
    scenario: &Scenario,
    experiment: &ExperimentConfig,
    metric: Metric,
) -> MonitorConfig {
    MonitorConfig {
        perturbations: perturbation_plans(scenario, experiment, metric),
        score_frames: experiment.score_frames,
        ..MonitorConfig::scoring(Watch::from(scenario.monitor()), settle_s(scenario))
    }
}

/// The error pools a calibration starts from, and the scenarios they came from.
pub struct CalibrationPools {
    /// Errors of the ID reference ([`ID_REFERENCE`](crate::sources::ID_REFERENCE)): its pre-onset side is the pre-change pool.
    pub id: Pools,
    /// Errors of the OOD source: its post-onset side is the post-change pool.
    pub ood: Pools,
    /// Names of the ID and OOD sources.
    pub sources: (String, String),
}

/// Runs the predictor open loop on the references `refs` of `scenario`, `runs`
/// seeds each (a replay once), and keeps what the monitor scores; `metric` is the
/// one the scenario's perturbations attack. Simulated references run on the
/// simulator `requested` (`native` when none).
#[allow(clippy::too_many_arguments)]
pub fn collect_from(
    backends: &dyn BackendFactory,
    refs: &References,
    scenario: &Scenario,
    requested: Option<BackendKind>,
    predictor: &dyn Predictor,
    metric: Metric,
    runs: u64,
    experiment: &ExperimentConfig,
) -> anyhow::Result<CalibrationPools> {
    let (id, ood) = (&refs.id, &refs.ood);
    same_sampling(id, scenario)?;
    same_sampling(ood, scenario)?;
    let seeds = CALIBRATION_SEED..CALIBRATION_SEED + runs;
    let collect = |reference: &Scenario| {
        let mut world = backends.make(reference_backend(reference, requested))?;
        collect_pools(
            world.as_mut(),
            reference,
            seeds.clone(),
            predictor,
            &pool_monitor(reference, experiment, metric),
        )
        .map_err(anyhow::Error::from)
    };
    let id_pools = collect(id)
        .with_context(|| format!("collecting in-distribution errors on `{}`", id.name()))?;
    let ood_pools = if refs.same {
        id_pools.clone()
    } else {
        collect(ood).with_context(|| format!("collecting OOD errors on `{}`", ood.name()))?
    };
    Ok(CalibrationPools {
        id: id_pools,
        ood: ood_pools,
        sources: (id.name().to_owned(), ood.name().to_owned()),
    })
}

/// The calibration of `detectors` on `metric` to a target MTFA of `mtfa_frames`,
/// with `trials` Monte Carlo trials and baselines over `window` errors, on blocks
/// of [`BLOCK_HORIZONS`] horizons of `scenario`'s sampling.
pub fn calibration_spec(
    detectors: Vec<DetectorKind>,
    metric: Metric,
    mtfa_frames: f64,
    trials: usize,
    window: usize,
    scenario: &Scenario,
) -> CalibrationSpec {
    CalibrationSpec {
        detectors,
        metric,
        mtfa_frames,
        mc: McOptions {
            trials,
            seed: CALIBRATION_SEED,
            max_len: (mtfa_frames * CENSOR_AT_TARGETS).max(1e4) as u64,
        },
        options: DetectorOptions {
            window,
            ..DetectorOptions::default()
        },
        max_k: 3,
        block_frames: Some(BLOCK_HORIZONS * scenario.sampling().future_frames),
    }
}

/// The calibration a run configuration asks for on `scenario` (its frame step
/// converts an MTFA in hours to frames).
pub fn run_calibration_spec(config: &RunConfig, scenario: &Scenario) -> CalibrationSpec {
    let o = config.options();
    calibration_spec(
        o.detectors.clone(),
        o.metric,
        config.mtfa_frames(scenario.sampling().frame_step_s),
        o.trials,
        o.window,
        scenario,
    )
}

/// Fits the mixtures of `pools` and calibrates the detectors of `spec` on blocks of
/// the recorded in-distribution streams.
pub fn calibrate_pools(
    pools: &CalibrationPools,
    spec: &CalibrationSpec,
) -> anyhow::Result<Calibrated> {
    let pre_streams = Pools::streams(&pools.id.pre, spec.metric);
    let pre_values = pre_streams.concat();
    let (_, post_values) = pools.ood.values(spec.metric);
    let (id_name, ood_name) = &pools.sources;
    let calibration = calibrate_detectors(&pre_streams, &post_values, spec)
        .with_context(|| format!("calibrating on errors from `{id_name}` and `{ood_name}`"))?;
    Ok(Calibrated {
        calibration,
        sources: pools.sources.clone(),
        pre_values,
        post_values,
    })
}

/// Everything a run needs that does not change between seeds.
pub struct Prepared {
    /// The predictor.
    pub predictor: Box<dyn Predictor>,
    /// The calibrated detectors and their mixtures.
    pub calibrated: Calibrated,
    /// The experiment settings.
    pub experiment: ExperimentConfig,
    /// The backend that runs the scenario.
    pub backend: BackendKind,
    /// The configuration it was prepared from.
    pub config: RunConfig,
}

/// Loads the predictor, measures the perturbation limits and calibrates the
/// detectors of `config` for `scenario`, on backends made by `backends`.
///
/// # Errors
/// Any step failing, with what it was doing.
pub fn prepare(
    backends: &dyn BackendFactory,
    config: &RunConfig,
    scenario: &Scenario,
) -> anyhow::Result<Prepared> {
    Plan::new(config, scenario)?.prepare(backends, config, scenario, &mut |_| {})
}

/// A preparation in two halves: [`Plan::new`] makes the quick checks (backend,
/// predictor, reference scenarios) so that bad input fails at once;
/// [`Plan::prepare`] does the long work (plausible kinematics, error pools,
/// calibration), announcing each of its [`Plan::STAGES`] stages.
pub struct Plan {
    spec: CalibrationSpec,
    /// The backend that runs the scenario.
    pub backend: BackendKind,
    predictor: Box<dyn Predictor>,
    /// The references, the in-distribution one watched as the scenario watches
    /// (its pre-change pool and the runs of the system-level calibration then
    /// describe the errors of the agents the run watches).
    refs: References,
}

impl Plan {
    /// The stages [`Plan::prepare`] announces.
    pub const STAGES: usize = 4;

    /// The calibration asked for, the backend of `scenario`, the predictor loaded
    /// and the reference scenarios of the error pools.
    ///
    /// # Errors
    /// A backend that cannot run the scenario, a predictor that cannot be loaded
    /// or does not fit its sampling, a reference that does not exist.
    pub fn new(config: &RunConfig, scenario: &Scenario) -> anyhow::Result<Self> {
        let o = config.options();
        check_fits(config, scenario)?;
        let spec = run_calibration_spec(config, scenario);
        let backend = backend_for(scenario, o.backend)?;
        let predictor = predictor(&o.predictor, scenario)?;
        let given = |name: &Option<String>, flag: &str| {
            name.as_deref()
                .map(|n| crate::sources::resolve(n).with_context(|| format!("{flag} `{n}`")))
                .transpose()
        };
        let mut refs = references(
            scenario,
            given(&o.id_scenario, "--id-scenario")?,
            given(&o.ood_scenario, "--ood-scenario")?,
        )?;
        refs.id = watched_as(&refs.id, scenario)?;
        Ok(Self {
            spec,
            backend,
            predictor,
            refs,
        })
    }

    /// Measures the plausible kinematics, collects the error pools and calibrates
    /// the detectors, telling `stage` what each of the three steps does as it
    /// starts.
    ///
    /// # Errors
    /// Any step failing, with what it was doing.
    pub fn prepare(
        self,
        backends: &dyn BackendFactory,
        config: &RunConfig,
        scenario: &Scenario,
        stage: &mut dyn FnMut(String),
    ) -> anyhow::Result<Prepared> {
        let Self {
            spec,
            backend,
            predictor,
            refs,
        } = self;
        let o = config.options();
        let requested = o.backend;
        stage(format!(
            "measuring plausible kinematics on {}",
            refs.id.name()
        ));
        let limits = limits_of(backends, &refs.id, reference_backend(&refs.id, requested))
            .with_context(|| format!("measuring plausible kinematics on `{}`", refs.id.name()))?;
        let experiment =
            ExperimentConfig::standard(o.handover, o.loop_config(), limits, settle_s(scenario))
                .with_score_frames(o.score_frames)
                .with_fusion(o.fusion);
        let runs = match o.calibration_runs {
            1 => "1 run".to_owned(),
            n => format!("{n} runs"),
        };
        stage(if refs.same {
            format!("collecting the error pools on {} ({runs})", refs.id.name())
        } else {
            format!(
                "collecting the error pools on {} watching {} and on {} ({runs} each)",
                refs.id.name(),
                watching(refs.id.monitor()),
                refs.ood.name()
            )
        });
        let pools = collect_from(
            backends,
            &refs,
            scenario,
            requested,
            predictor.as_ref(),
            o.metric,
            o.calibration_runs,
            &experiment,
        )?;
        stage(format!(
            "calibrating {} detectors for {}",
            spec.detectors.len(),
            scenario.name()
        ));
        let mut calibrated = calibrate_pools(&pools, &spec)?;
        let hours = o.calibration_hours;
        let basis = match refs.id.recording_set() {
            Some(set) => format!(
                "the {} recording(s) of {} (every fifth held out)",
                set.recordings.len(),
                refs.id.name()
            ),
            None => format!("{hours} h of {} driving", refs.id.name()),
        };
        let basis = format!("{basis}, watching {}", watching(refs.id.monitor()));
        stage(format!(
            "calibrating the {} at system level on {basis}",
            if o.warning_mtfa_hours.is_some() {
                "handover and the warning"
            } else {
                "handover"
            }
        ));
        let target = SystemSpec {
            per_hour: 1.0 / config.mtfa_hours(scenario.sampling().frame_step_s),
            warning_per_hour: config.warning_per_hour(),
            hours,
            validation_hours: o.validation_hours,
            first_seed: SYSTEM_SEED,
        };
        let runs = ReferenceRuns {
            backends,
            reference: &refs.id,
            backend: reference_backend(&refs.id, requested),
            predictor: predictor.as_ref(),
            experiment: &experiment,
        };
        let cache = SystemCache::from_env();
        let predictor_id = predictor_identity(&o.predictor);
        let cache = cache.as_ref().map(|c| (c, predictor_id.as_str()));
        calibrate_at_system_level(&runs, &spec, &target, &mut calibrated.calibration, cache)
            .with_context(|| format!("calibrating the handover on {basis}"))?;
        Ok(Prepared {
            predictor,
            calibrated,
            experiment,
            backend,
            config: config.clone(),
        })
    }
}

/// Seed of the first in-distribution run of a system-level calibration.
pub const SYSTEM_SEED: u64 = 10_000;

/// Replaces the thresholds of `calibration` by system-level ones: the first alarm
/// over the agents the reference of `runs` watches comes at `target.per_hour` in
/// its runs ([`crate::system_calibration`]). A replay reference is one recording:
/// it is run once, whatever the hours asked. With `cache` (a folder, and what
/// identifies the predictor) a calibration made before with the same settings is
/// read back instead ([`crate::system_cache`]).
///
/// # Errors
/// A run that fails, or a threshold a detector refuses.
pub fn calibrate_at_system_level(
    runs: &ReferenceRuns<'_>,
    spec: &CalibrationSpec,
    target: &SystemSpec,
    calibration: &mut Calibration,
    cache: Option<(&SystemCache, &str)>,
) -> anyhow::Result<()> {
    let slots: Vec<_> = calibration
        .detectors
        .iter()
        .map(|d| d.slot.clone())
        .collect();
    let key = cache.map(|(_, predictor)| {
        system_cache::key(&[
            &format!("{:?}", runs.reference.clone().with_seed(0)),
            runs.backend.name(),
            predictor,
            &format!("{slots:?}"),
            &format!("{:?}", runs.experiment),
            &format!("{:?}", spec.options),
            &format!("{target:?}"),
        ])
    });
    let kinds: Vec<_> = slots.iter().map(|s| s.detector.kind()).collect();
    let cached = cache
        .zip(key.as_deref())
        .and_then(|((c, _), k)| c.get(k))
        .filter(|found| found.iter().map(|f| f.detector).eq(kinds.iter().copied()));
    let found = match cached {
        Some(found) => found,
        None => {
            let found = calibrate_system(runs, slots, &spec.options, target)?;
            if let (Some((c, _)), Some(k)) = (cache, key.as_deref()) {
                // A cache that cannot be written costs time, not results.
                let _ = c.put(k, &found);
            }
            found
        }
    };
    let (pre, post) = (calibration.pre.clone(), calibration.post.clone());
    for (d, s) in calibration.detectors.iter_mut().zip(found) {
        d.slot = with_threshold(&d.slot, &pre, &post, &spec.options, s.threshold)?;
        d.threshold = s.threshold;
        d.system = Some(s);
    }
    Ok(())
}

/// What identifies a predictor in a cache key: its kind, and its model file's
/// bytes.
pub(crate) fn predictor_identity(spec: &PredictorSpec) -> String {
    match spec.model() {
        None => spec.kind().to_string(),
        Some(file) => format!("{}:{}", spec.kind(), system_cache::file_hash(file)),
    }
}

/// Thresholds are calibrated on blocks of this many prediction horizons of recorded
/// in-distribution errors, so that bursts (a lane change makes several large errors
/// in a row) count as they happen.
pub const BLOCK_HORIZONS: usize = 5;

/// Calibration runs with no alarm after this many target MTFAs are censored: their
/// contribution is already ten times the target, so the threshold found is exact
/// to within the Monte Carlo error in all but pathological cases, and a detector
/// that never fires on in-distribution errors costs a bounded time.
pub const CENSOR_AT_TARGETS: f64 = 10.0;

/// Runs the experiment of `scenario` with what `prepared` holds, under `experiment`
/// (usually `prepared.experiment`; a batch varies its handover detector).
pub fn run_one(
    backends: &dyn BackendFactory,
    prepared: &Prepared,
    experiment: &ExperimentConfig,
    scenario: &Scenario,
    recorder: &mut dyn Recorder,
) -> anyhow::Result<(ExperimentResult, Box<dyn TrafficBackend>)> {
    run_with(
        backends,
        prepared.backend,
        prepared.predictor.as_ref(),
        &prepared.calibrated.calibration,
        experiment,
        scenario,
        recorder,
    )
}

/// Runs the experiment of `scenario` on fresh `backend` backends with
/// `predictor` and the detectors of `calibration`.
pub fn run_with(
    backends: &dyn BackendFactory,
    backend: BackendKind,
    predictor: &dyn Predictor,
    calibration: &Calibration,
    experiment: &ExperimentConfig,
    scenario: &Scenario,
    recorder: &mut dyn Recorder,
) -> anyhow::Result<(ExperimentResult, Box<dyn TrafficBackend>)> {
    let mut make = || backends.make(backend);
    let result = run_experiment(
        &mut make,
        scenario,
        predictor,
        calibration,
        experiment,
        recorder,
    );
    result.with_context(|| format!("running `{}` (seed {})", scenario.name(), scenario.seed()))
}
