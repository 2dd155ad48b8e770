//! Speed of one detector update, of a run over a long stream, and of a full 10,000-trial MTFA + WADD evaluation.
//!
//! `cargo bench -p detector --bench detectors`

#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use detector::{
    AnyDetector, Detector, DetectorKind, DetectorOptions, Gaussian, Gmm, Law, McOptions, calibrate,
    evaluate,
};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn models() -> (Gmm, Gmm) {
    let f = Gmm::new([
        (0.6, Gaussian::new(1.0, 0.3).unwrap()),
        (0.4, Gaussian::new(2.0, 0.5).unwrap()),
    ])
    .unwrap();
    let g = f.shifted(1.0).unwrap();
    (f, g)
}

fn updates(c: &mut Criterion) {
    let (f, g) = models();
    let mut rng = Pcg64Mcg::seed_from_u64(1);
    let xs: Vec<f64> = (0..4096).map(|_| f.sample(&mut rng)).collect();
    let mut group = c.benchmark_group("update");
    group.throughput(Throughput::Elements(xs.len() as u64));
    for kind in DetectorKind::ALL {
        let mut det = AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), 1e9).unwrap();
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                for &x in &xs {
                    black_box(det.update(black_box(x)));
                }
            })
        });
    }
    group.finish();
}

/// `run_into` over one 200,000-sample stream (what the Python package's
/// `Detector.run` calls), the output buffer reused.
fn runs(c: &mut Criterion) {
    let (f, g) = models();
    let mut rng = Pcg64Mcg::seed_from_u64(2);
    let xs: Vec<f64> = (0..200_000).map(|_| f.sample(&mut rng)).collect();
    let mut out = Vec::with_capacity(xs.len());
    let mut group = c.benchmark_group("run_200k");
    group.throughput(Throughput::Elements(xs.len() as u64));
    for kind in DetectorKind::ALL {
        let mut det = AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), 1e9).unwrap();
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                out.clear();
                black_box(det.run_into(black_box(&xs), &mut out))
            })
        });
    }
    group.finish();
}

fn evaluation(c: &mut Criterion) {
    let (f, g) = models();
    let options = McOptions {
        trials: 10_000,
        ..McOptions::default()
    };
    let mut group = c.benchmark_group("evaluate_10k_trials_mtfa_1000");
    group.sample_size(10);
    for kind in [DetectorKind::Single, DetectorKind::Mix] {
        let det = AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), 0.0).unwrap();
        let b = calibrate(&det, &Law::from(f.clone()), 1000.0, &options)
            .unwrap()
            .threshold;
        let det = AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), b).unwrap();
        group.bench_function(kind.name(), |bench| {
            bench.iter(|| {
                evaluate(&det, &Law::from(f.clone()), &Law::from(g.clone()), &options).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, updates, runs, evaluation);
criterion_main!(benches);
