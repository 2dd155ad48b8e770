//! Native stepping throughput in vehicle-steps per second: a 200-vehicle periodic
//! straight road with alike drivers and with the varied driver population (and its
//! tracker observing every frame), the built-in `straight-id` (varied drivers,
//! with its tracker), a busy two-lane four-way intersection, and the built-in
//! `intersection-ood`.
//!
//! Each iteration runs a fixed number of steps from a fresh world (building it is
//! not timed); the world is deterministic, so the vehicle-steps of an iteration are
//! counted once beforehand and criterion reports them as elements per second.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use scenarios::Scenario;
use sim::{NativeBackend, Tracker, TrafficBackend};

/// A 200-vehicle periodic three-lane road (199 background vehicles and the ego).
const STRAIGHT_200: &str = r#"
[scenario]
name = "bench-straight-200"
description = "200 vehicles on a periodic three-lane road"
seed = 11
duration_s = 600.0
[sampling]
preset = "apolloscape"
[road]
layout = "straight"
lanes = 3
length_m = 3000.0
periodic = true
[traffic]
vehicles = 199
desired_speed_mps = { mean = 27.0, std = 3.0 }
[ego]
lane = 1
position_m = 10.0
speed_mps = 20.0
[monitor]
radius_m = 50.0
"#;

/// The driver population and tracker of the built-in scenarios, appended to
/// [`STRAIGHT_200`].
const VARIED: &str = r#"
[traffic.driver]
time_headway_s = { min = 0.8, max = 2.2 }
max_accel_mps2 = { min = 1.0, max = 2.5 }
comfort_decel_mps2 = { min = 1.5, max = 3.0 }
politeness = { min = 0.0, max = 0.5 }
change_threshold_mps2 = { min = 0.0, max = 0.2 }
lane_change_s = { min = 3.5, max = 7.5 }
accel_noise_mps2 = 1.2
accel_noise_s = 6.0
[perception]
position_noise_m = { min = 0.05, max = 0.5 }
correlation_s = 0.3
"#;

/// A two-lane four-way intersection near its capacity.
const INTERSECTION_BUSY: &str = r#"
[scenario]
name = "bench-intersection"
description = "busy two-lane four-way intersection"
seed = 12
duration_s = 600.0
[sampling]
preset = "apolloscape"
[road]
layout = "intersection"
lanes = 2
arm_length_m = 200.0
[traffic]
vehicles = 40
inflow_vph = 350.0
desired_speed_mps = { mean = 12.0, std = 1.5 }
[ego]
arm = "south"
lane = 0
position_m = 10.0
speed_mps = 8.0
[monitor]
radius_m = 50.0
"#;

fn vehicle_steps(scenario: &Scenario, steps: u64) -> u64 {
    let mut world = NativeBackend::from_scenario(scenario).expect("reset");
    for _ in 0..steps {
        world.step().expect("step");
    }
    world.stats().vehicle_steps
}

fn bench_world(c: &mut Criterion, scenario: &Scenario, steps: u64, tracked: bool) {
    let per_iteration = vehicle_steps(scenario, steps);
    let mut group = c.benchmark_group("native");
    group.throughput(Throughput::Elements(per_iteration));
    let label = format!(
        "{}{} ({steps} steps, {:.0} vehicles on average)",
        scenario.name(),
        if tracked { " + tracker" } else { "" },
        per_iteration as f64 / steps as f64
    );
    let per_frame = scenario.steps_per_frame();
    group.bench_function(label, |b| {
        b.iter_batched(
            || {
                let world = NativeBackend::from_scenario(scenario).expect("reset");
                (world, Tracker::new(scenario))
            },
            |(mut world, mut tracker)| {
                for step in 0..steps {
                    world.step().expect("step");
                    if tracked && step % per_frame == 0 {
                        black_box(tracker.observe(world.frame()).agents.len());
                    }
                }
                black_box(world.frame().agents.len())
            },
            BatchSize::LargeInput,
        );
    });
    group.finish();
}

fn native(c: &mut Criterion) {
    let parse = |text: &str| Scenario::from_toml_str(text, "bench").expect("valid bench scenario");
    let builtin = |name: &str| {
        scenarios::builtin(name)
            .and_then(|b| b.load())
            .expect("built-in")
    };
    bench_world(c, &parse(STRAIGHT_200), 1_000, false);
    let varied = parse(&format!("{STRAIGHT_200}{VARIED}"));
    bench_world(c, &varied, 1_000, true);
    let straight_id = builtin("straight-id");
    bench_world(c, &straight_id, straight_id.steps(), true);
    bench_world(c, &parse(INTERSECTION_BUSY), 3_000, false);
    let intersection = builtin("intersection-ood");
    bench_world(c, &intersection, intersection.steps(), false);
}

criterion_group!(benches, native);
criterion_main!(benches);
