//! Cost of one monitor frame with 100 monitored agents: constant-velocity
//! predictions, the three error metrics, and the six detectors (one per metric
//! slot, two slots per metric), with exact perception and through the tracker of
//! the built-in `straight-id`, each agent with its own detectors (`Fusion::Max`);
//! through the tracker with the default `Fusion::Sum` too (one detector of the
//! scene per slot); then the same with a ridge model, natively and exported to
//! ONNX (all agents of a frame in one batch through tract).
//!
//! `cargo bench -p stack --bench monitor`

#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use detector::{AnyDetector, DetectorKind, DetectorOptions, Gaussian, Gmm};
use predict::{
    ConstantVelocity, Dataset, Metric, OnnxPredictor, Point, Predictor, Ridge, Sample, SavedModel,
    export_onnx,
};
use sim::{AgentState, Frame, LaneId};
use stack::monitor::{DetectorSlot, Fusion, Monitor, MonitorConfig, Watch};

fn frames(agents: u32, count: u64) -> Vec<Frame> {
    (0..count)
        .map(|k| {
            let t = k as f64 * 0.5;
            let mut list = vec![AgentState {
                id: 0,
                x_m: 12.0 * t,
                y_m: 0.0,
                heading_rad: 0.0,
                speed_mps: 24.0,
                lane: LaneId(0),
            }];
            list.extend((1..=agents).map(|id| {
                let lane = f64::from(id % 4);
                let v = 20.0 + f64::from(id % 7);
                // A gentle weave, so that errors are not all zero.
                let y = 3.5 * lane + 0.3 * (0.4 * t + f64::from(id)).sin();
                AgentState {
                    id,
                    x_m: f64::from(id) * 3.0 + v * t,
                    y_m: y,
                    heading_rad: 0.0,
                    speed_mps: v,
                    lane: LaneId(0),
                }
            }));
            Frame {
                index: k,
                time_s: t,
                agents: list,
            }
        })
        .collect()
}

/// Every agent watched, `slots` on its errors, the first slot handing over,
/// the agents' statistics fused by `fusion`.
fn config(slots: Vec<DetectorSlot>, fusion: Fusion) -> MonitorConfig {
    MonitorConfig {
        watch: Watch::Neighbours { radius_m: 1e9 },
        predict_radius_m: 0.0,
        slots,
        handover_slot: Some(0),
        warning_threshold: None,
        perturbations: Vec::new(),
        settle_s: 0.0,
        score_frames: None,
        fusion,
    }
}

/// Times one `monitor` frame of `stream` as `name`, cycling through the frames
/// after a warm-up past the first L_I + L_O frames (so every agent predicts and
/// scores).
fn bench_frames(c: &mut Criterion, name: &str, mut monitor: Monitor<'_>, stream: &[Frame]) {
    for fr in &stream[..20] {
        monitor.observe(fr).unwrap();
    }
    let mut i = 20;
    c.bench_function(name, |b| {
        b.iter(|| {
            let fr = &stream[i];
            i = if i + 1 == stream.len() { 20 } else { i + 1 };
            black_box(monitor.observe(black_box(fr)).unwrap().updates.len())
        })
    });
}

fn monitor_frame(c: &mut Criterion) {
    let f = Gmm::new([
        (0.7, Gaussian::new(0.05, 0.03).unwrap()),
        (0.3, Gaussian::new(0.3, 0.2).unwrap()),
    ])
    .unwrap();
    let g = f.shifted(0.5).unwrap();
    let options = DetectorOptions::default();
    let slots: Vec<DetectorSlot> = DetectorKind::ALL
        .into_iter()
        .zip([
            Metric::Ade,
            Metric::Ade,
            Metric::Fde,
            Metric::Fde,
            Metric::Rmse,
            Metric::Rmse,
        ])
        .map(|(k, metric)| DetectorSlot {
            metric,
            detector: AnyDetector::build(k, &f, &g, &options, 1e9).unwrap(),
        })
        .collect();
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let stream = frames(100, 400);
    let tracked = scenarios::builtin("straight-id")
        .and_then(|b| b.load())
        .expect("built-in");
    for (name, perceiving, fusion) in [
        (
            "monitor_frame_100_agents_cv_3_metrics_6_detectors",
            None,
            Fusion::Max,
        ),
        (
            "monitor_frame_100_agents_cv_3_metrics_6_detectors_with_tracker",
            Some(&tracked),
            Fusion::Max,
        ),
        (
            "monitor_frame_100_agents_cv_3_metrics_6_detectors_with_tracker_sum",
            Some(&tracked),
            Fusion::Sum,
        ),
    ] {
        let mut monitor = Monitor::new(&cv, config(slots.clone(), fusion));
        if let Some(s) = perceiving {
            monitor = monitor.perceiving(s);
        }
        bench_frames(c, name, monitor, &stream);
    }
}

/// A ridge model fitted on the windows of `stream`.
fn ridge_of(stream: &[Frame]) -> Ridge {
    let mut samples = Vec::new();
    for id in 1..=100u32 {
        let track: Vec<Point> = stream
            .iter()
            .filter_map(|f| f.agent(id).map(|a| Point::new(a.x_m, a.y_m)))
            .collect();
        for w in track.windows(12).step_by(3) {
            samples.push(Sample {
                history: w[..6].to_vec(),
                future: w[6..].to_vec(),
            });
        }
    }
    Ridge::fit(&Dataset::new(samples, 6, 6).unwrap(), 1e-2).unwrap()
}

fn monitor_frame_learned(c: &mut Criterion) {
    let f = Gmm::single(Gaussian::new(0.05, 0.03).unwrap());
    let g = f.shifted(0.5).unwrap();
    let slots = vec![DetectorSlot {
        metric: Metric::Ade,
        detector: AnyDetector::build(DetectorKind::Mix, &f, &g, &DetectorOptions::default(), 1e9)
            .unwrap(),
    }];
    let config = config(slots, Fusion::Max);
    let stream = frames(100, 400);
    let ridge = ridge_of(&stream);
    let path = std::env::temp_dir().join(format!("oodwatch-bench-{}.onnx", std::process::id()));
    export_onnx(&SavedModel::Ridge(ridge.clone()), &path).unwrap();
    let onnx = OnnxPredictor::load(&path, 6, 6).unwrap();
    let _ = std::fs::remove_file(&path);
    let predictors: [(&str, &dyn Predictor); 2] = [
        ("monitor_frame_100_agents_ridge_native", &ridge),
        ("monitor_frame_100_agents_ridge_onnx", &onnx),
    ];
    for (name, predictor) in predictors {
        bench_frames(c, name, Monitor::new(predictor, config.clone()), &stream);
    }
}

criterion_group!(benches, monitor_frame, monitor_frame_learned);
criterion_main!(benches);
