//! Every detector against the shared invariant checker, hand-computed values, the
//! non-finite policy, and property tests on the statistic.

use detector::invariants::check_detector;
use detector::{
    AlarmRule, AnyDetector, ChiSquare, Cusum, Detector, DetectorError, DetectorKind,
    DetectorOptions, Gaussian, Gmm, Kappa, ZScore,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn f() -> Gmm {
    Gmm::new([
        (0.6, Gaussian::new(1.0, 0.3).unwrap()),
        (0.4, Gaussian::new(2.0, 0.5).unwrap()),
    ])
    .unwrap()
}

fn g() -> Gmm {
    Gmm::new([
        (0.5, Gaussian::new(2.5, 0.4).unwrap()),
        (0.5, Gaussian::new(3.5, 0.7).unwrap()),
    ])
    .unwrap()
}

fn all(threshold: f64) -> Vec<AnyDetector> {
    DetectorKind::ALL
        .into_iter()
        .map(|k| {
            AnyDetector::build(
                k,
                &f(),
                &g(),
                &DetectorOptions {
                    window: 20,
                    ..Default::default()
                },
                threshold,
            )
            .unwrap()
        })
        .collect()
}

fn stream(seed: u64) -> Vec<f64> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let (f, g) = (f(), g());
    let mut v: Vec<f64> = (0..300).map(|_| f.sample(&mut rng)).collect();
    v.extend((0..100).map(|_| g.sample(&mut rng)));
    v.extend([
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        0.0,
        50.0,
        -50.0,
    ]);
    v.extend((0..50).map(|_| f.sample(&mut rng)));
    v
}

#[test]
fn every_detector_passes_the_invariant_checker() {
    for threshold in [0.0, 3.0, 7.0, 1e6] {
        for d in all(threshold) {
            check_detector(&d, &stream(1));
            check_detector(&d, &stream(2));
        }
    }
}

#[test]
fn names_are_stable() {
    let names: Vec<&str> = all(1.0).iter().map(|d| d.name()).collect();
    assert_eq!(
        names,
        ["mix", "sinmix", "single", "robust", "zscore", "chisquare"]
    );
    for k in DetectorKind::ALL {
        assert_eq!(k.name().parse::<DetectorKind>().unwrap(), k);
    }
    assert!("cusum".parse::<DetectorKind>().is_err());
}

#[test]
fn cusum_follows_the_recursion_exactly() {
    let (f, g) = (f(), g());
    let mut d = Cusum::mix(&f, &g, 5.0).unwrap();
    let mut w: f64 = 0.0;
    for (t, &e) in stream(3)
        .iter()
        .enumerate()
        .filter(|(_, e)| e.is_finite() && e.abs() < 100.0)
    {
        w = (w + g.ln_pdf(e) - f.ln_pdf(e)).max(0.0);
        let s = d.update(e);
        assert!(
            (s.statistic - w).abs() < 1e-9 * (1.0 + w),
            "t={t}: {} vs {w}",
            s.statistic
        );
        assert_eq!(s.alarm, s.statistic >= 5.0);
    }
}

#[test]
fn variants_use_the_models_the_paper_names() {
    let (f, g) = (f(), g());
    let (fh, gh) = (f.moment_matched(), g.moment_matched());
    let e = 2.2;
    let llr = |d: &Cusum| d.log_likelihood_ratio().at(e);
    assert!((llr(&Cusum::mix(&f, &g, 1.0).unwrap()) - (g.ln_pdf(e) - f.ln_pdf(e))).abs() < 1e-12);
    assert!(
        (llr(&Cusum::sinmix(&f, &g, 1.0).unwrap()) - (gh.ln_pdf(e) - f.ln_pdf(e))).abs() < 1e-12
    );
    assert!(
        (llr(&Cusum::single(&f, &g, 1.0).unwrap()) - (gh.ln_pdf(e) - fh.ln_pdf(e))).abs() < 1e-12
    );
    let kappa = 0.8;
    let robust = Cusum::robust(&f, Kappa::Absolute(kappa), 1.0).unwrap();
    assert!((llr(&robust) - (f.ln_pdf(e - kappa) - f.ln_pdf(e))).abs() < 1e-12);
    let by_sd = Cusum::robust(&f, Kappa::PreSd(2.0), 1.0).unwrap();
    let shift = 2.0 * f.variance().sqrt();
    assert!((llr(&by_sd) - (f.ln_pdf(e - shift) - f.ln_pdf(e))).abs() < 1e-12);
}

#[test]
fn zscore_compares_each_value_with_the_preceding_window() {
    let mut z = ZScore::new(4, 2.0).unwrap();
    for x in [1.0, 2.0, 3.0, 4.0] {
        assert_eq!(
            z.update(x).statistic,
            0.0,
            "no statistic before the window is full"
        );
    }
    // Window 1,2,3,4: mean 2.5, population sd sqrt(1.25).
    let s = z.update(6.0);
    assert!((s.statistic - 3.5 / 1.25f64.sqrt()).abs() < 1e-12);
    assert!(s.alarm);
    // Window 2,3,4,6: mean 3.75, sd sqrt(2.1875).
    let s = z.update(3.75);
    assert!(s.statistic.abs() < 1e-12 && !s.alarm);
    assert_eq!(z.alarm_rule(), AlarmRule::Above);
}

#[test]
fn zscore_stays_exact_over_long_streams() {
    let mut z = ZScore::new(10, 3.0).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(9);
    let law = Gaussian::new(1e4, 0.01).unwrap();
    let xs: Vec<f64> = (0..100_000).map(|_| law.sample(&mut rng)).collect();
    for x in &xs[..xs.len() - 1] {
        z.update(*x);
    }
    let window = &xs[xs.len() - 11..xs.len() - 1];
    let mean = window.iter().sum::<f64>() / 10.0;
    let sd = (window.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 10.0).sqrt();
    let last = xs[xs.len() - 1];
    let want = ((last - mean) / sd).abs();
    let got = z.update(last).statistic;
    assert!((got - want).abs() < 1e-6 * (1.0 + want), "{got} vs {want}");
}

#[test]
fn chisquare_counts_equiprobable_bins() {
    let f = Gmm::single(Gaussian::new(0.0, 1.0).unwrap());
    let mut c = ChiSquare::new(&f, 10, Some(2), 5.0).unwrap();
    assert_eq!(c.bins(), 2);
    // Bins split at the median 0. Nine values above, one below after ten updates.
    for x in [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0] {
        assert_eq!(c.update(x).statistic, 0.0);
    }
    let s = c.update(1.0);
    // O = (1, 9), E = 5: (16 + 16) / 5.
    assert!((s.statistic - 6.4).abs() < 1e-12);
    assert!(s.alarm);
    // Window slides: the -1 leaves, O = (0, 10): (25 + 25) / 5.
    assert!((c.update(2.0).statistic - 10.0).abs() < 1e-12);
    assert_eq!(ChiSquare::default_bins(30), 6);
    assert_eq!(ChiSquare::default_bins(4), 2);
}

#[test]
fn constructors_refuse_bad_settings() {
    let f = f();
    assert!(matches!(
        Cusum::mix(&f, &g(), -1.0),
        Err(DetectorError::BadThreshold(_))
    ));
    assert!(matches!(
        Cusum::mix(&f, &g(), f64::NAN),
        Err(DetectorError::BadThreshold(_))
    ));
    assert!(matches!(
        Cusum::robust(&f, Kappa::Absolute(0.0), 1.0),
        Err(DetectorError::BadKappa(_))
    ));
    assert!(matches!(
        Cusum::robust(&f, Kappa::PreSd(-1.0), 1.0),
        Err(DetectorError::BadKappa(_))
    ));
    assert!(matches!(
        ZScore::new(1, 1.0),
        Err(DetectorError::WindowTooShort { min: 2, got: 1 })
    ));
    assert!(matches!(
        ChiSquare::new(&f, 3, Some(2), 1.0),
        Err(DetectorError::WindowTooShort { .. })
    ));
    assert!(matches!(
        ChiSquare::new(&f, 30, Some(1), 1.0),
        Err(DetectorError::WindowTooShort { .. })
    ));
}

#[test]
fn non_finite_observations_are_skipped_and_counted() {
    for mut d in all(2.0) {
        for x in stream(4).into_iter().take(200) {
            d.update(x);
        }
        let before = d.statistic();
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let s = d.update(x);
            assert_eq!(s.statistic, before, "{}", d.name());
        }
        assert_eq!(d.skipped(), 3, "{}", d.name());
        d.reset();
        assert_eq!(d.skipped(), 0);
    }
}

#[test]
fn extreme_finite_errors_saturate_instead_of_overflowing() {
    let f = Gmm::single(Gaussian::new(0.0, 1.0).unwrap());
    let g = Gmm::single(Gaussian::new(1.0, 2.0).unwrap());
    let mut d = Cusum::single(&f, &g, 10.0).unwrap();
    let s = d.update(1e200);
    assert_eq!(s.statistic, f64::MAX);
    assert!(s.alarm);
    d.update(0.0);
    assert!(d.statistic().is_finite());
}

proptest! {
    #[test]
    fn cusum_statistic_is_never_negative_nor_nan(xs in prop::collection::vec(prop::num::f64::ANY, 1..200), b in 0.0f64..50.0) {
        for d in all(b).into_iter().filter(|d| d.alarm_rule() == AlarmRule::AtLeast) {
            let mut d = d;
            for &x in &xs {
                let s = d.update(x);
                prop_assert!(s.statistic >= 0.0 && !s.statistic.is_nan());
                prop_assert_eq!(s.alarm, s.statistic >= b);
            }
        }
    }

    #[test]
    fn baselines_stay_finite_and_alarm_exactly_above_the_threshold(xs in prop::collection::vec(-1e6f64..1e6, 1..300), b in 0.0f64..20.0) {
        for d in all(b).into_iter().filter(|d| d.alarm_rule() == AlarmRule::Above) {
            let mut d = d;
            for &x in &xs {
                let s = d.update(x);
                prop_assert!(s.statistic >= 0.0 && !s.statistic.is_nan());
                prop_assert_eq!(s.alarm, s.statistic > b);
            }
        }
    }

    #[test]
    fn reset_replays_identically(xs in prop::collection::vec(-10f64..10.0, 1..100)) {
        for d in all(3.0) {
            check_detector(&d, &xs);
        }
    }
}

#[test]
fn run_into_equals_update_one_by_one_for_every_detector() {
    let f = Gmm::new([
        (0.7, Gaussian::new(0.5, 0.2).unwrap()),
        (0.3, Gaussian::new(1.5, 0.6).unwrap()),
    ])
    .unwrap();
    let g = f.shifted(1.0).unwrap();
    let mut xs: Vec<f64> = (0..3000)
        .map(|i| 0.5 + ((i * 7919) % 1000) as f64 / 400.0 * if i > 2000 { 2.0 } else { 1.0 })
        .collect();
    // Non-finite samples are skipped, an extreme one rebases the walk.
    xs[10] = f64::NAN;
    xs[20] = f64::INFINITY;
    xs[2500] = 1e6;
    for kind in DetectorKind::ALL {
        let options = DetectorOptions::default();
        let mut one = AnyDetector::build(kind, &f, &g, &options, 5.0).unwrap();
        let mut expected = Vec::new();
        let mut last = false;
        for &x in &xs {
            let step = one.update(x);
            expected.push(step.statistic);
            last = step.alarm;
        }
        let mut many = AnyDetector::build(kind, &f, &g, &options, 5.0).unwrap();
        let mut got = vec![-1.0];
        let (head, tail) = xs.split_at(1234);
        many.run_into(head, &mut got);
        let alarm = many.run_into(tail, &mut got);
        assert_eq!(&got[1..], &expected[..], "{kind}");
        assert_eq!(alarm, last, "{kind}");
        assert_eq!(many.skipped(), one.skipped(), "{kind}");
        assert!(!many.run_into(&[], &mut got), "{kind}");
    }
}

#[test]
fn prepared_updates_equal_plain_ones_for_every_detector() {
    let f = Gmm::new([
        (0.7, Gaussian::new(0.5, 0.2).unwrap()),
        (0.3, Gaussian::new(1.5, 0.6).unwrap()),
    ])
    .unwrap();
    let g = f.shifted(1.0).unwrap();
    let mut xs: Vec<f64> = (0..500)
        .map(|i| 0.5 + ((i * 7919) % 1000) as f64 / 400.0)
        .collect();
    xs[3] = f64::NAN;
    xs[4] = f64::NEG_INFINITY;
    for kind in DetectorKind::ALL {
        let options = DetectorOptions::default();
        let template = AnyDetector::build(kind, &f, &g, &options, 5.0).unwrap();
        let mut prepared = vec![0.0; xs.len()];
        template.prepare_into(&xs, &mut prepared);
        let (mut plain, mut two_halves) = (template.clone(), template.clone());
        for (&x, &p) in xs.iter().zip(&prepared) {
            let (a, b) = (plain.update(x), two_halves.update_prepared(p));
            assert_eq!(a.statistic.to_bits(), b.statistic.to_bits(), "{kind}");
            assert_eq!(a.alarm, b.alarm, "{kind}");
        }
        assert_eq!(plain.skipped(), two_halves.skipped(), "{kind}");
    }
}
