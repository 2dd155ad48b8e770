//! Stepping throughput of every backend on the same scenarios, side by side, in
//! one process: native, SUMO (libsumo) and highway-env.
//!
//! `cargo run --release -p bridge --example backend_speed [-- SECONDS [SCENARIO…]]`
//!
//! For each scenario (default `straight-id` and `intersection-ood`) and backend it
//! times `reset` and then the steps of SECONDS simulated seconds (default 60), and
//! prints vehicle-steps per second: the number of vehicles in each frame, summed
//! over the steps, divided by the wall time of the steps.

use std::time::Instant;

use sim::{NativeBackend, TrafficBackend};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(60.0), |s| s.parse())?;
    let mut names: Vec<String> = args.collect();
    if names.is_empty() {
        names = vec!["straight-id".into(), "intersection-ood".into()];
    }
    println!(
        "{:24} {:12} {:>7} {:>9} {:>9} {:>10} {:>16}",
        "scenario", "backend", "steps", "vehicles", "reset s", "steps/s", "vehicle-steps/s"
    );
    for name in &names {
        let scenario = scenarios::resolve(name)?;
        let mut backends: Vec<Box<dyn TrafficBackend>> = vec![Box::new(NativeBackend::new())];
        for &b in bridge::BACKENDS {
            backends.push(bridge::backend(b)?);
        }
        for backend in &mut backends {
            let started = Instant::now();
            if let Err(e) = backend.reset(&scenario) {
                println!("{name:24} {:12} not run: {e}", backend.name());
                continue;
            }
            let reset_s = started.elapsed().as_secs_f64();
            let steps = (seconds / scenario.step_s()).round() as u64;
            let mut vehicle_steps = 0u64;
            let started = Instant::now();
            for _ in 0..steps {
                backend.step()?;
                vehicle_steps += backend.frame().agents.len() as u64;
            }
            let wall_s = started.elapsed().as_secs_f64();
            println!(
                "{name:24} {:12} {steps:>7} {:>9.1} {reset_s:>9.2} {:>10.0} {:>16.0}",
                backend.name(),
                vehicle_steps as f64 / steps as f64,
                steps as f64 / wall_s,
                vehicle_steps as f64 / wall_s
            );
        }
    }
    Ok(())
}
