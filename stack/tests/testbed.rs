//! The testbed in the library: a causal monitor, learned predictors on simulated
//! traffic, and the closed loop where a CUSUM handover prevents harm.

use detector::{DetectorKind, DetectorOptions, McOptions};
use predict::{ConstantVelocity, Dataset, GruOptions, Metric, Predictor, Ridge, Search};
use sim::{BackendError, Frame, NativeBackend, TrafficBackend};
use stack::calibration::{CalibrationSpec, Pools, calibrate_detectors, collect_pools};
use stack::closed_loop::{Handover, LoopConfig};
use stack::experiment::{ExperimentConfig, run_experiment};
use stack::monitor::{Monitor, MonitorConfig, Watch};
use stack::record::{Event, MemoryRecorder};
use stack::samples::{record_frames, tracks, windows};

fn scenario(name: &str) -> scenarios::Scenario {
    scenarios::builtin(name).unwrap().load().unwrap()
}

fn frames(name: &str, seed: u64) -> Vec<Frame> {
    record_frames(&mut NativeBackend::new(), &scenario(name).with_seed(seed)).unwrap()
}

fn data(name: &str, seeds: std::ops::Range<u64>) -> Dataset {
    data_split(name, seeds, false)
}

/// The prediction windows of `name`'s runs from `seeds` made before its onset
/// (`after`: from the onset on); all of them for a scenario without one.
fn data_split(name: &str, seeds: std::ops::Range<u64>, after: bool) -> Dataset {
    let s = scenario(name);
    let (l_i, l_o) = (s.sampling().history_frames, s.sampling().future_frames);
    let samples = seeds
        .flat_map(|seed| {
            let frames = frames(name, seed);
            let onset = sim::onset::OnsetWatch::of_frames(&s.clone().with_seed(seed), &frames);
            windows(&tracks(&frames), l_i, l_o, 2)
                .into_iter()
                .filter(move |w| onset.is_none_or(|o| (w.made_s >= o) == after))
        })
        .map(|w| w.sample)
        .collect();
    Dataset::new(samples, l_i, l_o).unwrap()
}

#[test]
fn the_monitor_never_reads_a_future_frame() {
    // Everything the monitor reports up to frame t must be the same whatever comes
    // after t: replace every later frame by nonsense and compare.
    let clean = frames("straight-id", 1);
    let cut = 60;
    let mut tampered = clean.clone();
    for f in &mut tampered[cut + 1..] {
        for a in &mut f.agents {
            a.x_m += 1000.0;
            a.y_m -= 50.0;
        }
    }
    let s = scenario("straight-id");
    let cv =
        ConstantVelocity::new(s.sampling().history_frames, s.sampling().future_frames).unwrap();
    let config = MonitorConfig {
        watch: Watch::Neighbours { radius_m: 60.0 },
        predict_radius_m: 80.0,
        slots: Vec::new(),
        handover_slot: None,
        warning_threshold: None,
        perturbations: Vec::new(),
        settle_s: 0.0,
        score_frames: None,
        fusion: stack::monitor::Fusion::Max,
    };
    let run = |fs: &[Frame]| -> Vec<stack::monitor::MonitorStep> {
        let mut m = Monitor::new(&cv, config.clone());
        fs.iter().map(|f| m.observe(f).unwrap().clone()).collect()
    };
    let (a, b) = (run(&clean), run(&tampered));
    assert_eq!(a[..=cut], b[..=cut]);
    assert_ne!(
        a[cut + 1..],
        b[cut + 1..],
        "the tampering is visible once it has happened"
    );
    // Every score is of a prediction made exactly L_O frames earlier.
    let l_o = s.sampling().future_frames as u64;
    assert!(
        a.iter()
            .flat_map(|st| st.scores.iter().map(move |sc| (st.frame, sc.made_frame)))
            .all(|(k, m)| k == m + l_o)
    );
    assert!(a.iter().any(|st| !st.scores.is_empty()));
}

#[test]
fn a_scene_detector_takes_the_sum_of_every_scored_agents_ratios() {
    use detector::{AnyDetector, Detector, Gaussian, Gmm};
    use stack::monitor::{DetectorSlot, Fusion};

    let frames = frames("straight-id", 1);
    let s = scenario("straight-id");
    let cv =
        ConstantVelocity::new(s.sampling().history_frames, s.sampling().future_frames).unwrap();
    let f = Gmm::single(Gaussian::new(0.05, 0.05).unwrap());
    let g = f.shifted(0.3).unwrap();
    let build = |kind| AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), 1e9).unwrap();
    let slots: Vec<DetectorSlot> = [DetectorKind::Single, DetectorKind::ZScore]
        .into_iter()
        .map(|kind| DetectorSlot {
            metric: Metric::Ade,
            detector: build(kind),
        })
        .collect();
    let run = |fusion| -> Vec<stack::monitor::MonitorStep> {
        let config = MonitorConfig {
            slots: slots.clone(),
            handover_slot: Some(0),
            fusion,
            ..MonitorConfig::scoring(Watch::Neighbours { radius_m: 60.0 }, 0.0)
        };
        let mut m = Monitor::new(&cv, config);
        frames
            .iter()
            .map(|f| m.observe(f).unwrap().clone())
            .collect()
    };
    let (per_agent, scene) = (run(Fusion::Max), run(Fusion::Sum));
    let (mut walk, mut zscore) = (0.0_f64, build(DetectorKind::ZScore));
    let single = build(DetectorKind::Single);
    let mut frames_with_several = 0;
    for (max, sum) in per_agent.iter().zip(&scene) {
        assert_eq!(max.scores, sum.scores, "fusion changes detection only");
        assert_eq!(max.updates.len(), 2 * max.scores.len());
        assert!(max.updates.iter().all(|u| u.agent.is_some()));
        if sum.scores.is_empty() {
            assert!(sum.updates.is_empty());
            continue;
        }
        frames_with_several += usize::from(sum.scores.len() > 1);
        let errors: Vec<f64> = sum.scores.iter().map(|s| s.errors.ade_m).collect();
        let mut ratios = vec![0.0; errors.len()];
        single.prepare_into(&errors, &mut ratios);
        walk = (walk + ratios.iter().sum::<f64>()).max(0.0);
        for &e in &errors {
            zscore.update(e);
        }
        assert_eq!(sum.updates.len(), 2, "one update per slot");
        assert!(sum.updates.iter().all(|u| u.agent.is_none()));
        let (w, z) = (sum.updates[0].statistic, sum.updates[1].statistic);
        assert!((w - walk).abs() <= 1e-9 * walk.max(1.0), "{w} vs {walk}");
        assert_eq!(z.to_bits(), zscore.statistic().to_bits());
    }
    assert!(frames_with_several > 10, "{frames_with_several}");
    // The walk left zero at some point, so the comparison was not of zeros only.
    assert!(
        scene
            .iter()
            .flat_map(|st| &st.updates)
            .any(|u| u.slot == 0 && u.statistic > 0.0)
    );
}

#[test]
fn partial_horizon_scoring_scores_the_first_frames_as_soon_as_their_truth_arrives() {
    let frames = frames("straight-id", 1);
    let s = scenario("straight-id");
    let l_o = s.sampling().future_frames;
    let cv = ConstantVelocity::new(s.sampling().history_frames, l_o).unwrap();
    let config = |score_frames| MonitorConfig {
        score_frames,
        ..MonitorConfig::scoring(Watch::Neighbours { radius_m: 60.0 }, 0.0)
    };
    let run = |score_frames| -> Vec<stack::monitor::MonitorStep> {
        let mut m = Monitor::new(&cv, config(score_frames));
        frames
            .iter()
            .map(|f| m.observe(f).unwrap().clone())
            .collect()
    };
    let (whole, first_two) = (run(None), run(Some(2)));
    assert_eq!(
        run(Some(l_o)),
        whole,
        "scoring all L_O frames is the default"
    );
    let mut checked = 0;
    let mut shorter = 0;
    for step in &first_two {
        for score in &step.scores {
            // Scored two frames after it was made, on those two frames' truth.
            assert_eq!(step.frame, score.made_frame + 2);
            let made = &first_two[score.made_frame as usize];
            let prediction = made
                .predictions
                .iter()
                .find(|p| p.agent == score.agent)
                .unwrap();
            let truth: Vec<predict::Point> = (1..=2)
                .map(|ahead| {
                    let a = frames[(score.made_frame + ahead) as usize]
                        .agent(score.agent)
                        .unwrap();
                    predict::Point {
                        x_m: a.x_m,
                        y_m: a.y_m,
                    }
                })
                .collect();
            assert_eq!(
                score.errors,
                predict::Errors::of(&prediction.predicted[..2], &truth)
            );
            // The same prediction scored on its whole horizon, L_O frames later.
            let late = whole
                .get(score.made_frame as usize + l_o)
                .and_then(|st| st.scores.iter().find(|sc| sc.agent == score.agent));
            if let Some(late) = late {
                assert_eq!(late.made_frame, score.made_frame);
                shorter += usize::from(score.errors.fde_m < late.errors.fde_m);
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} scores");
    // Constant velocity drifts: two frames ahead it is mostly closer than six.
    assert!(shorter * 2 > checked, "{shorter} of {checked}");
}

#[test]
fn learned_predictors_beat_constant_velocity_in_distribution_and_degrade_out_of_it() {
    let train = data("straight-id", 1..3);
    let id = data("straight-id", 50..53);
    // The same road before and after the junction starts to shape the traffic.
    let (approach, junction) = (
        data_split("intersection-ood", 50..56, false),
        data_split("intersection-ood", 50..56, true),
    );
    let cv = ConstantVelocity::new(train.history_len(), train.horizon()).unwrap();
    let ridge = Ridge::fit(&train, 1e-2).unwrap();
    let (gru, _) = predict::Gru::fit(
        &train,
        &GruOptions {
            hidden: 16,
            epochs: 12,
            ..GruOptions::default()
        },
    )
    .unwrap();
    let cv_id = id.mean_errors(&cv).unwrap().ade_m;
    for p in [&ridge as &dyn Predictor, &gru] {
        let on_id = id.mean_errors(p).unwrap().ade_m;
        let (on_approach, on_junction) = (
            approach.mean_errors(p).unwrap().ade_m,
            junction.mean_errors(p).unwrap().ade_m,
        );
        assert!(
            on_id < cv_id,
            "{}: {on_id} vs constant velocity {cv_id}",
            p.name()
        );
        // Worse where the junction shapes the traffic than on the straight
        // approach to it, if only by a few per cent: at these speeds the tracker's
        // noise makes most of the error.
        assert!(
            on_junction > on_approach,
            "{}: at the junction {on_junction} vs on its approach {on_approach}",
            p.name()
        );
    }
}

fn experiment_config() -> ExperimentConfig {
    ExperimentConfig {
        handover: DetectorKind::Mix,
        loop_config: LoopConfig::default(),
        predict_radius_m: 80.0,
        perturbation_limits: predict::KinematicLimits {
            speed_mps: 40.0,
            accel_mps2: 10.0,
            jerk_mps3: 30.0,
        },
        perturbation_search: Search::Gradient { steps: 4 },
        settle_s: 10.0,
        score_frames: None,
        fusion: stack::monitor::Fusion::Max,
    }
}

#[test]
fn a_handover_at_the_onset_prevents_harm_and_the_recorder_sees_the_monitored_run() {
    let (id, ood) = (scenario("straight-id"), scenario("highway-to-intersection"));
    let s = ood.sampling();
    let cv = ConstantVelocity::new(s.history_frames, s.future_frames).unwrap();
    let config = experiment_config();
    let pool_config = |sc: &scenarios::Scenario| {
        MonitorConfig::scoring(Watch::from(sc.monitor()), config.settle_s)
    };
    let mut world = NativeBackend::new();
    let pre = collect_pools(&mut world, &id, 100..102, &cv, &pool_config(&id)).unwrap();
    let post = collect_pools(&mut world, &ood, 100..102, &cv, &pool_config(&ood)).unwrap();
    let spec = CalibrationSpec {
        detectors: vec![DetectorKind::Mix],
        metric: Metric::Ade,
        mtfa_frames: 2000.0,
        mc: McOptions {
            trials: 300,
            seed: 1,
            max_len: 20_000,
        },
        options: DetectorOptions::default(),
        max_k: 3,
        block_frames: Some(30),
    };
    let calibration = calibrate_detectors(
        &Pools::streams(&pre.pre, Metric::Ade),
        &post.values(Metric::Ade).1,
        &spec,
    )
    .unwrap();
    let mut make = || Ok::<Box<dyn TrafficBackend>, BackendError>(Box::new(NativeBackend::new()));
    let harm_of = |outcomes: &[stack::closed_loop::Outcome], h: Handover| {
        let o = outcomes.iter().find(|o| o.handover == h).unwrap();
        o.collisions + o.hard_brakes
    };
    // The first seed on which the automated driver, left alone, does harm and the
    // monitor alarms: the traffic differs from seed to seed, and on most the ego
    // drives through.
    let (ood, result, recorder) = (1..=60)
        .find_map(|seed| {
            let ood = ood.clone().with_seed(seed);
            let mut recorder = MemoryRecorder::default();
            let (result, _) =
                run_experiment(&mut make, &ood, &cv, &calibration, &config, &mut recorder).unwrap();
            let alarmed = result.outcomes[0].alarm_s.is_some();
            (alarmed && harm_of(&result.outcomes, Handover::Never) > 0)
                .then_some((ood, result, recorder))
        })
        .expect("on some seed the OOD scenario hurts without a handover, and the monitor alarms");
    let harm = |h: Handover| harm_of(&result.outcomes, h);
    // Handing over at the onset prevents some of it (the monitor's alarm comes
    // later than the oracle's: how much later decides whether it helps).
    assert!(
        harm(Handover::Oracle) < harm(Handover::Never),
        "{:?}",
        result.outcomes
    );
    assert!(
        harm(Handover::Monitor) <= harm(Handover::Never),
        "{:?}",
        result.outcomes
    );
    // The recorder saw the monitored run: every step, the alarm and the handover.
    let monitor = &result.outcomes[0];
    assert_eq!(recorder.frames.len() as u64, ood.steps() + 1);
    assert_eq!(recorder.control.len(), recorder.frames.len());
    assert_eq!(
        recorder.monitor.len() as u64,
        ood.steps() / ood.steps_per_frame() + 1
    );
    let alarm = recorder
        .events
        .iter()
        .find(|(_, e)| *e == Event::Alarm)
        .map(|(t, _)| *t);
    assert_eq!(alarm, monitor.alarm_s);
    let human = recorder
        .events
        .iter()
        .find(|(_, e)| *e == Event::HumanInControl)
        .map(|(t, _)| *t);
    assert_eq!(human, monitor.human_from_s);
    assert!(
        (human.unwrap() - alarm.unwrap() - monitor.takeover_s).abs() <= 0.1 + 1e-9,
        "the takeover lasts the run's takeover time, {} s",
        monitor.takeover_s
    );
    assert_eq!(
        result.stream.len(),
        recorder
            .monitor
            .iter()
            .map(|(_, m)| m.scores.len())
            .sum::<usize>()
    );
    // It was told the set-up first: the detector at its threshold, the road, the
    // scenario's targets, the onset and the takeover window.
    let info = recorder.info.as_ref().expect("start is called");
    assert_eq!(info.slots.len(), 1);
    assert_eq!(info.slots[0].detector, detector::DetectorKind::Mix);
    assert_eq!(info.slots[0].threshold, calibration.detectors[0].threshold);
    assert_eq!(info.handover_slot, Some(0));
    assert_eq!(info.ood_onset, ood.ood_onset());
    assert_eq!(info.takeover_s, monitor.takeover_s);
    assert_eq!(info.future_frames, ood.sampling().future_frames);
    assert!(!info.road.is_empty() && info.road.iter().all(|l| l.len() >= 2));
    // Every agent the frames show is announced once, with its size.
    let mut ids: Vec<u32> = recorder.agents.iter().map(|(id, _)| *id).collect();
    let listed = ids.len();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), listed, "each agent is announced once");
    let shown: std::collections::BTreeSet<u32> = recorder
        .frames
        .iter()
        .flat_map(|f| f.agents.iter().map(|a| a.id))
        .collect();
    assert_eq!(shown.into_iter().collect::<Vec<_>>(), ids);
    assert!(
        recorder
            .agents
            .iter()
            .all(|(_, s)| s.length_m > s.width_m && s.width_m > 0.0)
    );
}

#[test]
fn post_change_pools_end_with_the_deviations_that_cause_them() {
    // straight-deceptive: the drift starts at 40 s and lasts 4 s; with L_O = 6 frames
    // of 0.5 s its errors are scored until 47 s. Later scores are ordinary driving.
    let sc = scenario("straight-deceptive");
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let config = MonitorConfig::scoring(Watch::from(sc.monitor()), 10.0);
    let pools = collect_pools(&mut NativeBackend::new(), &sc, [1], &cv, &config).unwrap();
    let post: usize = pools.post.iter().map(Vec::len).sum();
    let pre: usize = pools.pre.iter().map(Vec::len).sum();
    // Frames at 40.0, 40.5, …, 47.0 for the one watched target.
    assert_eq!(post, 15, "{post} post-change scores");
    // Before the onset: 10 s .. 39.5 s.
    assert_eq!(pre, 60, "{pre} pre-change scores");
}
