//! Where traffic comes from: which backend runs a scenario (a replay runs on
//! `replay`, a simulated scenario on the simulator asked for), and which scenarios
//! give the calibration its in-distribution and OOD error pools.
//!
//! The choice of backend is automatic unless `--backend` names one: a scenario with
//! a `[replay]` table runs on `replay`, any other on `native`. Naming a simulator
//! for a replay, or `replay` for a simulated scenario, is an error, never a silent
//! substitution.

use anyhow::bail;
use scenarios::{OodOnset, Scenario};
use sim::BackendKind;

/// The scenario whose monitored errors make the pre-change pool.
pub const ID_REFERENCE: &str = "straight-id";
/// The scenario whose post-onset errors make the post-change pool when the scenario
/// under test has no onset of its own.
pub const OOD_REFERENCE: &str = "intersection-ood";
/// Traffic placed at time 0 settles for this long before the detectors listen.
pub const SETTLE_S: f64 = 10.0;

/// The scenario named `name_or_path` (a built-in name or a TOML file), loaded
/// with the replay backend's reader so that it may be a recording set
/// (`replay.files`). Commands load every scenario through this.
///
/// # Errors
/// As [`scenarios::resolve`], and a file of a recording set that cannot be read.
pub fn resolve(name_or_path: &str) -> Result<Scenario, scenarios::ScenarioError> {
    scenarios::resolve_with(name_or_path, &sim::replay::FactsReader)
}

/// The backend that runs `scenario`, given the `--backend` asked for (if any).
///
/// # Errors
/// A replay on a simulator, or a simulated scenario on `replay`.
pub fn backend_for(
    scenario: &Scenario,
    requested: Option<BackendKind>,
) -> anyhow::Result<BackendKind> {
    use BackendKind::Replay;
    match (scenario.replay().is_some(), requested) {
        (true, None | Some(Replay)) => Ok(Replay),
        (true, Some(other)) => bail!(
            "scenario `{}` replays recorded traffic ([replay] table): it runs on the replay \
             backend, not on `{other}` (leave out --backend, or pass --backend replay)",
            scenario.name()
        ),
        (false, Some(Replay)) => bail!(
            "scenario `{}` is simulated: the replay backend plays only scenarios with a \
             [replay] table (leave out --backend for native, or name a simulator)",
            scenario.name()
        ),
        (false, None) => Ok(BackendKind::Native),
        (false, Some(simulator)) => Ok(simulator),
    }
}

/// The backend of a calibration reference: `replay` for a replay, else the
/// simulator asked for (`native` when none is, or when `replay` is).
pub fn reference_backend(reference: &Scenario, requested: Option<BackendKind>) -> BackendKind {
    match requested {
        _ if reference.replay().is_some() => BackendKind::Replay,
        Some(simulator) if simulator.is_simulator() => simulator,
        _ => BackendKind::Native,
    }
}

/// How many distinct runs `asked` seeds of `scenario` make: a replay of one file
/// is the same recording whatever the seed, so it runs once; a recording set's
/// seeds replay its recordings in turn, so it runs at most once per recording.
pub fn distinct_runs(scenario: &Scenario, asked: u64) -> u64 {
    match (scenario.recording_set(), scenario.replay()) {
        (Some(set), _) => asked.min(set.recordings.len() as u64),
        (None, Some(_)) => asked.min(1),
        (None, None) => asked,
    }
}

/// The seeds of `asked` runs of `scenario` from `first`: a recording set's every
/// recording once (seeds 1 to its size, whatever is asked: a dataset is used
/// whole), a one-file replay's one run, a simulated scenario's `asked` seeds.
pub fn run_seeds(scenario: &Scenario, first: u64, asked: u64) -> std::ops::Range<u64> {
    match scenario.recording_set() {
        Some(set) => 1..1 + set.recordings.len() as u64,
        None => first..first + distinct_runs(scenario, asked),
    }
}

/// Scores before this time do not reach the detectors: simulated traffic placed at
/// time 0 needs [`SETTLE_S`] to settle; recorded traffic is already in its rhythm.
pub fn settle_s(scenario: &Scenario) -> f64 {
    if scenario.replay().is_some() {
        0.0
    } else {
        SETTLE_S
    }
}

/// The scenarios of a calibration.
#[derive(Debug, Clone)]
pub struct References {
    /// Its errors before its onset (all of them, without one) make the pre-change
    /// pool.
    pub id: Scenario,
    /// Its errors after its onset make the post-change pool.
    pub ood: Scenario,
    /// Whether both are the scenario under test (a replay with an onset, or a
    /// scenario with a derived onset, and no reference given), whose errors are
    /// then collected once.
    pub same: bool,
}

/// The references for `scenario`: `id` and `ood` when given; otherwise
/// [`ID_REFERENCE`] (a replay with an onset, or a scenario with a derived onset:
/// the scenario itself before it, on the same road) and the scenario itself when
/// it has an onset ([`OOD_REFERENCE`] when it has none).
///
/// # Errors
/// A replay without an onset and without `id`: in-distribution errors of the same
/// recording would calibrate the detectors on the very data they then watch.
pub fn references(
    scenario: &Scenario,
    id: Option<Scenario>,
    ood: Option<Scenario>,
) -> anyhow::Result<References> {
    let onset = scenario.is_ood();
    let replay = scenario.replay().is_some();
    // A derived onset splits each run into in-distribution driving on the same
    // road and what follows: the scenario is its own reference.
    let derived = scenario.ood_onset() == Some(OodOnset::Junction);
    let own = onset && (replay || derived);
    let same = id.is_none() && ood.is_none() && own;
    let id = match id {
        Some(id) => id,
        None if own => scenario.clone(),
        None if replay => bail!(
            "replay `{}` has no OOD onset, so no part of it is known to be in-distribution \
             apart from the data under test: give an in-distribution reference with \
             --id-scenario (another span of the recording, or a simulated scenario)",
            scenario.name()
        ),
        None => resolve(ID_REFERENCE)?,
    };
    let ood = match ood {
        Some(ood) => ood,
        None if onset => scenario.clone(),
        None => resolve(OOD_REFERENCE)?,
    };
    Ok(References { id, ood, same })
}
