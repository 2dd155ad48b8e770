//! Where traffic comes from: which backend runs a scenario (a replay runs on
//! `replay`, a simulated scenario on the simulator asked for), and which scenarios
//! give the calibration its in-distribution and OOD error pools.
//!
//! The choice of backend is automatic unless `--backend` names one: a scenario with
//! a `[replay]` table runs on `replay`, any other on `native`. Naming a simulator
//! for a replay, or `replay` for a simulated scenario, is an error, never a silent
//! substitution.

use anyhow::bail;
use scenarios::{Monitor, OodOnset, Scenario};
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

/// `reference` watched as `scenario`'s `[monitor]` watches. The system-level
/// calibration sets the threshold of the handover decision as the run makes it:
/// a scenario watching one target hands over on that one agent's alarms, one
/// watching a radius on the first of several, so the reference's runs are watched
/// the same way (its agent of the same id, or every agent within the same
/// radius), not as the reference itself would watch them.
///
/// # Errors
/// A scenario watching named agents when the reference is a recording set (whose
/// recordings share no ids), or agents that a simulated reference does not place.
pub fn watched_as(reference: &Scenario, scenario: &Scenario) -> anyhow::Result<Scenario> {
    let monitor = scenario.monitor();
    let named: &[u32] = match monitor {
        Monitor::Target { agent } => std::slice::from_ref(agent),
        Monitor::Agents { agents } => agents,
        Monitor::Neighbours { .. } | Monitor::All => &[],
    };
    if reference.recording_set().is_some() && !named.is_empty() {
        bail!(
            "`{}` watches {}, but its in-distribution reference `{}` is a recording set, \
             whose recordings share no ids: the handover is calibrated on the reference \
             watched as the scenario watches, so watch a radius ([monitor] radius_m) or \
             give one recording as --id-scenario",
            scenario.name(),
            watching(monitor),
            reference.name()
        );
    }
    if let Some(simulated) = reference.simulated() {
        let placed = |id: &u32| simulated.agents.iter().any(|a| a.id == *id);
        if let Some(missing) = named.iter().find(|id| !placed(id)) {
            bail!(
                "`{}` watches agent {missing}, which its in-distribution reference `{}` does \
                 not place: the handover is calibrated on the reference watched as the \
                 scenario watches, so give an --id-scenario that places an agent {missing}, \
                 or watch a radius ([monitor] radius_m)",
                scenario.name(),
                reference.name()
            );
        }
    }
    Ok(reference.clone().with_monitor(monitor.clone()))
}

/// Whom `monitor` watches, in words: "agent 1", "agents 1, 2", "every agent
/// within 60 m", "every agent".
pub fn watching(monitor: &Monitor) -> String {
    match monitor {
        Monitor::Target { agent } => format!("agent {agent}"),
        Monitor::Agents { agents } => {
            let ids: Vec<String> = agents.iter().map(u32::to_string).collect();
            format!("agents {}", ids.join(", "))
        }
        Monitor::Neighbours { radius_m } => format!("every agent within {radius_m} m"),
        Monitor::All => "every agent".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn builtin(name: &str) -> Scenario {
        resolve(name).expect("a built-in scenario")
    }

    #[test]
    fn a_reference_is_watched_as_the_scenario_watches() {
        let (id, target) = (builtin("straight-id"), builtin("straight-perturbed"));
        assert_eq!(watching(id.monitor()), "every agent within 60 m");
        let watched = watched_as(&id, &target).expect("straight-id places agent 1");
        assert_eq!(watched.monitor(), &Monitor::Target { agent: 1 });
        assert_eq!(watching(watched.monitor()), "agent 1");
        // Everything else is the reference's.
        let back = watched.clone().with_monitor(id.monitor().clone());
        assert_eq!(format!("{back:?}"), format!("{id:?}"));
        // A scenario watching a radius gives the reference its radius.
        let radius = watched_as(&target, &id).expect("a radius needs no agent");
        assert_eq!(radius.monitor(), id.monitor());
    }

    #[test]
    fn a_target_the_reference_does_not_place_is_refused() {
        let id = builtin("straight-id");
        let target =
            builtin("straight-perturbed").with_monitor(Monitor::Agents { agents: vec![1, 7] });
        let err = watched_as(&id, &target).expect_err("straight-id places no agent 7");
        let text = err.to_string();
        assert!(text.contains("watches agent 7"), "{text}");
        assert!(text.contains("--id-scenario"), "{text}");
        assert_eq!(watching(target.monitor()), "agents 1, 7");
    }
}
