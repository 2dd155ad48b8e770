//! Time (or profile) one detector's `update` on a long pre-change stream, and
//! beside it, in the same run, `run_into` over the whole stream at once.
//!
//! `cargo run --release -p detector --example update_speed -- [KIND [SAMPLES]]`
//!
//! KIND is a detector name (default `mix`); SAMPLES (default 2,000,000) are drawn
//! from a three-component pre-change mixture shaped like the constant-velocity
//! errors of `straight-id`, and the post-change mixture is shaped like those of
//! `intersection-ood` (the models `scripts/bench-compare.sh` fits). Built for
//! profilers too: `valgrind --tool=callgrind target/release/examples/update_speed mix`.

use std::hint::black_box;
use std::time::Instant;

use detector::{AnyDetector, Detector, DetectorKind, DetectorOptions, Gaussian, Gmm};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let kind: DetectorKind = args.next().as_deref().unwrap_or("mix").parse()?;
    let samples: usize = args.next().map_or(Ok(2_000_000), |s| s.parse())?;
    let f = Gmm::new([
        (0.42, Gaussian::new(0.0067, 0.0047)?),
        (0.54, Gaussian::new(0.107, 0.070)?),
        (0.04, Gaussian::new(1.35, 0.72)?),
    ])?;
    let g = Gmm::new([
        (0.10, Gaussian::new(0.025, 0.024)?),
        (0.57, Gaussian::new(1.04, 0.69)?),
        (0.33, Gaussian::new(4.88, 1.47)?),
    ])?;
    let mut rng = Pcg64Mcg::seed_from_u64(1);
    let xs: Vec<f64> = (0..samples).map(|_| f.sample(&mut rng)).collect();
    let mut det = AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), 40.0)?;
    let mut best = f64::INFINITY;
    let mut alarms = 0u64;
    for _ in 0..5 {
        det.reset();
        let started = Instant::now();
        for &x in &xs {
            alarms += u64::from(black_box(det.update(black_box(x))).alarm);
        }
        best = best.min(started.elapsed().as_secs_f64());
    }
    let mut best_run = f64::INFINITY;
    for _ in 0..5 {
        det.reset();
        let started = Instant::now();
        let mut out = Vec::with_capacity(xs.len());
        det.run_into(black_box(&xs), &mut out);
        black_box(&out);
        best_run = best_run.min(started.elapsed().as_secs_f64());
    }
    println!(
        "{kind}: {:.2} ns per update, {:.2} ns per sample in run_into ({} samples, fastest of 5 passes each, {alarms} alarms)",
        best * 1e9 / samples as f64,
        best_run * 1e9 / samples as f64,
        samples
    );
    Ok(())
}
