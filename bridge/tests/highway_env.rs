//! The highway-env backend on the built-in scenarios, 60 simulated seconds each.

mod common;

use bridge::HighwayEnvBackend;
use common::*;
use sim::TrafficBackend;

fn backend() -> HighwayEnvBackend {
    HighwayEnvBackend::new().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn straight_id_runs_continuously_on_the_road_and_shows_injected_deviations() {
    let scenario = builtin("straight-id");
    let lanes = scenario.simulated().unwrap().road.lanes();
    let mut b = backend();
    let run = run(&mut b, &scenario, 60.0, |b, t| {
        deviation_schedule(b, t, lanes)
    });
    check_frames(&run);
    check_continuity(&run);
    check_on_road(&run, 0.3);
    check_deviations(&run);
    let lane = run.frames[10].agents[0].lane;
    assert!(
        b.lane_name(lane)
            .is_some_and(|n| n.starts_with("start>end:"))
    );
    assert_eq!(b.agent_size(0).map(|s| s.length_m), Some(4.6));
}

#[test]
fn intersection_ood_turns_and_its_forecast_errors_exceed_straight_id() {
    let mut b = backend();
    let ood = run(&mut b, &builtin("intersection-ood"), 60.0, |_, _| {});
    check_frames(&ood);
    check_continuity(&ood);
    check_on_road(&ood, 0.5);
    check_turns(&ood);
    let id = run(&mut b, &builtin("straight-id"), 60.0, |_, _| {});
    let (e_id, e_ood) = (
        cv_error_m(&id, 3.0, 0.5, 40.0),
        cv_error_m(&ood, 3.0, 0.5, 40.0),
    );
    assert!(e_ood > 1.5 * e_id, "ID {e_id:.2} m, OOD {e_ood:.2} m");
}

#[test]
fn straight_to_intersection_is_refused_with_the_reason() {
    let mut b = backend();
    let err = b.reset(&builtin("highway-to-intersection")).unwrap_err();
    assert!(chain(&err).contains("straight-to-intersection"), "{err}");
}
