//! Constant velocity, ridge and GRU predictors: accuracy on in-distribution tracks,
//! degradation on turns, model files, and error metrics.

mod common;

use common::{L_I, L_O, id_data, ood_data, track};
use predict::{
    ConstantVelocity, Dataset, Errors, Gru, GruOptions, Metric, Point, PredictError, Predictor,
    Ridge, SavedModel,
};

#[test]
fn metrics_follow_their_definitions() {
    let truth = [Point::new(0.0, 0.0), Point::new(0.0, 0.0)];
    let pred = [Point::new(3.0, 4.0), Point::new(0.0, 1.0)];
    assert_eq!(Metric::Ade.error(&pred, &truth), 3.0);
    assert_eq!(Metric::Fde.error(&pred, &truth), 1.0);
    assert!((Metric::Rmse.error(&pred, &truth) - 13.0f64.sqrt()).abs() < 1e-12);
    let all = Errors::of(&pred, &truth);
    for m in Metric::ALL {
        assert_eq!(all.get(m), m.error(&pred, &truth));
        assert_eq!(m.name().parse::<Metric>().unwrap(), m);
    }
    assert!("mse".parse::<Metric>().is_err());
}

#[test]
fn the_lateral_error_is_measured_across_the_observed_path() {
    // A path along x, bending to y at its last frame.
    let truth = [
        Point::new(0.0, 0.0),
        Point::new(10.0, 0.0),
        Point::new(20.0, 0.0),
        Point::new(20.0, 10.0),
    ];
    // Ahead by 3 m and 1 m to the side on the straight frames; on the last, whose
    // path runs along y, 2 m along it and 0.5 m across.
    let pred = [
        Point::new(3.0, 1.0),
        Point::new(13.0, -1.0),
        Point::new(23.0, 1.0),
        Point::new(19.5, 12.0),
    ];
    // The third frame's path runs from (10, 0) to (20, 10): 45°.
    let third = (3.0_f64 * 1.0 - 1.0 * 1.0).abs() / 2.0_f64.sqrt();
    let expected = (1.0 + 1.0 + third + 0.5) / 4.0;
    let lateral = Metric::Lateral.error(&pred, &truth);
    assert!(
        (lateral - expected).abs() < 1e-12,
        "{lateral} against {expected}"
    );
    assert!(lateral < Metric::Ade.error(&pred, &truth));
    // A standing car has no path to measure across: the whole distance counts.
    let still = [Point::new(5.0, 5.0); 3];
    let off = [Point::new(8.0, 9.0); 3];
    assert_eq!(Metric::Lateral.error(&off, &still), 5.0);
    // So does a window of one frame.
    assert_eq!(
        Metric::Lateral.error(&pred[..1], &truth[..1]),
        3.0_f64.hypot(1.0)
    );
    assert!(!Metric::PAPER.contains(&Metric::Lateral));
}

#[test]
fn constant_velocity_is_exact_on_uniform_motion_and_checks_its_input() {
    let cv = ConstantVelocity::new(L_I, L_O).unwrap();
    let t = track(Point::new(5.0, -3.0), 0.7, 12.0, 0.0, 0.0, L_I + L_O);
    let p = cv.predict(&t[..L_I]).unwrap();
    assert!(Metric::Ade.error(&p, &t[L_I..]) < 1e-9);
    assert!(matches!(
        cv.predict(&t[..3]),
        Err(PredictError::HistoryLength {
            expected: 6,
            got: 3
        })
    ));
    let mut bad = t[..L_I].to_vec();
    bad[2].x_m = f64::NAN;
    assert!(matches!(cv.predict(&bad), Err(PredictError::NonFinite(2))));
    assert!(ConstantVelocity::new(1, 3).is_err());
}

#[test]
fn ridge_beats_constant_velocity_in_distribution_and_degrades_on_turns() {
    let (train, val) = id_data(3000, 1).split(0.2, 7).unwrap();
    let ridge = Ridge::fit(&train, 1e-3).unwrap();
    let cv = ConstantVelocity::new(L_I, L_O).unwrap();
    let id_ridge = val.mean_errors(&ridge).unwrap();
    let id_cv = val.mean_errors(&cv).unwrap();
    assert!(
        id_ridge.ade_m < 0.5 * id_cv.ade_m,
        "ridge {id_ridge:?} vs cv {id_cv:?}"
    );
    let ood = ood_data(500, 2).mean_errors(&ridge).unwrap();
    assert!(
        ood.ade_m > 3.0 * id_ridge.ade_m,
        "ood {ood:?} vs id {id_ridge:?}"
    );
}

#[test]
fn ridge_is_invariant_to_the_direction_of_travel() {
    let ridge = Ridge::fit(&id_data(2000, 3), 1e-3).unwrap();
    let east = track(Point::new(0.0, 0.0), 0.0, 15.0, 1.0, 0.0, L_I + L_O);
    let north = track(
        Point::new(0.0, 0.0),
        std::f64::consts::FRAC_PI_2,
        15.0,
        1.0,
        0.0,
        L_I + L_O,
    );
    let e = Metric::Ade.error(&ridge.predict(&east[..L_I]).unwrap(), &east[L_I..]);
    let n = Metric::Ade.error(&ridge.predict(&north[..L_I]).unwrap(), &north[L_I..]);
    assert!((e - n).abs() < 1e-9, "{e} vs {n}");
}

#[test]
fn gru_learns_in_distribution_motion_and_its_plain_evaluation_matches_candle() {
    let (train, val) = id_data(2000, 4).split(0.2, 1).unwrap();
    let options = GruOptions {
        hidden: 16,
        epochs: 25,
        ..GruOptions::default()
    };
    let (gru, report) = Gru::fit(&train, &options).unwrap();
    assert!(report.final_loss.is_finite());
    let cv = ConstantVelocity::new(L_I, L_O).unwrap();
    let id_gru = val.mean_errors(&gru).unwrap();
    let id_cv = val.mean_errors(&cv).unwrap();
    assert!(id_gru.ade_m < id_cv.ade_m, "gru {id_gru:?} vs cv {id_cv:?}");
    let ood = ood_data(300, 5).mean_errors(&gru).unwrap();
    assert!(
        ood.ade_m > 2.0 * id_gru.ade_m,
        "ood {ood:?} vs id {id_gru:?}"
    );
    for s in val.samples().iter().take(20) {
        let plain = gru.predict(&s.history).unwrap();
        let candle = gru.predict_with_candle(&s.history).unwrap();
        for (a, b) in plain.iter().zip(&candle) {
            assert!(a.distance(*b) < 1e-3, "{a:?} vs {b:?}");
        }
    }
    // Seeded: the same options give the same model.
    let (again, _) = Gru::fit(&train, &options).unwrap();
    assert_eq!(again, gru);
}

#[test]
fn model_files_round_trip_and_refuse_other_versions() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("predict_models");
    std::fs::create_dir_all(&dir).unwrap();
    let ridge = Ridge::fit(&id_data(300, 6), 0.1).unwrap();
    let path = dir.join("ridge.json");
    SavedModel::Ridge(ridge.clone())
        .save(&path, "straight-id seed 6")
        .unwrap();
    let (loaded, note) = SavedModel::load(&path).unwrap();
    assert_eq!(loaded, SavedModel::Ridge(ridge.clone()));
    assert_eq!(note, "straight-id seed 6");
    // Into a folder that does not exist yet: it is made.
    let nested = dir.join("new-folder").join("ridge.json");
    let _ = std::fs::remove_dir_all(dir.join("new-folder"));
    SavedModel::Ridge(ridge.clone()).save(&nested, "x").unwrap();
    assert_eq!(SavedModel::load(&nested).unwrap().0, loaded);
    let one = id_data(1, 9);
    let h = &one.samples()[0].history;
    assert_eq!(
        loaded.into_predictor().predict(h).unwrap(),
        ridge.predict(h).unwrap()
    );

    let text = std::fs::read_to_string(&path).unwrap();
    let v2 = dir.join("v2.json");
    std::fs::write(&v2, text.replace("\"version\":1", "\"version\":2")).unwrap();
    let err = SavedModel::load(&v2).unwrap_err().to_string();
    assert!(err.contains("version 2 is not supported"), "{err}");
    let other = dir.join("other.json");
    std::fs::write(&other, "{\"format\":\"something\"}").unwrap();
    assert!(
        SavedModel::load(&other)
            .unwrap_err()
            .to_string()
            .contains("not an oodwatch-predictor file")
    );
    let cut = dir.join("cut.json");
    std::fs::write(&cut, text.replace("\"weights\":[", "\"weights\":[1.0,")).unwrap();
    assert!(
        SavedModel::load(&cut)
            .unwrap_err()
            .to_string()
            .contains("ridge weights hold")
    );
    assert!(
        SavedModel::load(&dir.join("missing.json"))
            .unwrap_err()
            .to_string()
            .contains("cannot read")
    );
}

#[test]
fn datasets_validate_their_samples() {
    assert!(Dataset::new(vec![], 2, 2).is_err());
    let s = predict::Sample {
        history: vec![Point::default(); 2],
        future: vec![Point::default(); 3],
    };
    assert!(Dataset::new(vec![s.clone()], 2, 2).is_err());
    let d = Dataset::new(vec![s], 2, 3).unwrap();
    assert!(d.split(0.5, 1).is_err(), "one sample cannot be split");
    let (train, val) = id_data(100, 1).split(0.25, 3).unwrap();
    assert_eq!((train.len(), val.len()), (75, 25));
}
