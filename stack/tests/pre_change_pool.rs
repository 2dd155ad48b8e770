//! The pre-change pool of a run's calibration holds the errors of the
//! in-distribution reference watched as the scenario watches.

use detector::DetectorKind;
use predict::{ConstantVelocity, Metric};
use scenarios::Scenario;
use sim::NativeBackend;
use stack::calibration::{Pools, collect_pools};
use stack::prepare::{CALIBRATION_SEED, pool_monitor, prepare};
use stack::sources::{resolve, watched_as};
use stack::{RunConfig, RunOptions, WorldBackends};

#[test]
fn a_scenario_watching_one_target_calibrates_on_that_agent_of_its_reference() {
    let scenario = resolve("straight-perturbed").unwrap();
    let config = RunConfig::new(RunOptions {
        detectors: vec![DetectorKind::Single],
        handover: DetectorKind::Single,
        calibration_runs: 1,
        calibration_hours: 0.1,
        validation_hours: 0.05,
        trials: 100,
        ..RunOptions::default()
    })
    .unwrap();
    let prepared = prepare(&WorldBackends, &config, &scenario).unwrap();

    let cv = ConstantVelocity::new(6, 6).unwrap();
    let pre_errors = |reference: &Scenario| {
        let monitor = pool_monitor(reference, &prepared.experiment, Metric::Ade);
        let pools = collect_pools(
            &mut NativeBackend::new(),
            reference,
            [CALIBRATION_SEED],
            &cv,
            &monitor,
        )
        .unwrap();
        Pools::streams(&pools.pre, Metric::Ade).concat()
    };
    let id = resolve("straight-id").unwrap();
    let target = pre_errors(&watched_as(&id, &scenario).unwrap());
    assert!(!target.is_empty());
    assert_eq!(
        prepared.calibrated.pre_values, target,
        "the errors of agent 1 of straight-id, the agent straight-perturbed watches"
    );
    assert!(
        pre_errors(&id).len() > target.len(),
        "straight-id itself watches more agents than its agent 1"
    );
}
