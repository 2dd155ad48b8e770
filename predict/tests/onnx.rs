//! ONNX: the learned models exported, read back by tract, predict what they
//! predict (to float32 rounding); bad files and shapes are refused by name.

mod common;

use predict::{
    Dataset, Gru, GruOptions, OnnxPredictor, Point, PredictError, Predictor, Ridge, SavedModel,
    export_onnx,
};

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("oodwatch-onnx-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Histories of the test set, plus a stationary one (the frame's fallback heading).
fn histories(data: &Dataset) -> Vec<Vec<Point>> {
    let mut h: Vec<Vec<Point>> = data
        .samples()
        .iter()
        .take(40)
        .map(|s| s.history.clone())
        .collect();
    let still = vec![Point::new(3.0, -2.0); data.history_len()];
    h.push(still);
    h
}

fn assert_same_predictions(model: SavedModel, data: &Dataset, name: &str) {
    let path = temp(name);
    export_onnx(&model, &path).unwrap();
    let native = model.into_predictor();
    let onnx = OnnxPredictor::load(&path, native.history_len(), native.horizon()).unwrap();
    assert_eq!(onnx.name(), "onnx");
    let hs = histories(data);
    let refs: Vec<&[Point]> = hs.iter().map(Vec::as_slice).collect();
    let mut batch = vec![Vec::new(); hs.len()];
    onnx.predict_batch_into(&refs, &mut batch).unwrap();
    let mut worst: f64 = 0.0;
    for (h, b) in hs.iter().zip(&batch) {
        let want = native.predict(h).unwrap();
        let one = onnx.predict(h).unwrap();
        assert_eq!(&one, b, "a batch predicts what single calls do");
        for (w, g) in want.iter().zip(b) {
            worst = worst.max(w.minus(*g).norm());
        }
    }
    assert!(worst < 2e-3, "{name}: largest difference {worst} m");
}

#[test]
fn an_exported_ridge_model_predicts_as_the_ridge_model() {
    let data = common::id_data(400, 1);
    let ridge = Ridge::fit(&data, 1e-2).unwrap();
    assert_same_predictions(
        SavedModel::Ridge(ridge),
        &common::ood_data(60, 2),
        "ridge.onnx",
    );
}

#[test]
fn an_exported_gru_model_predicts_as_the_gru_model() {
    let data = common::id_data(300, 3);
    let options = GruOptions {
        hidden: 8,
        epochs: 3,
        ..GruOptions::default()
    };
    let (gru, _) = Gru::fit(&data, &options).unwrap();
    assert_same_predictions(SavedModel::Gru(gru), &common::ood_data(60, 4), "gru.onnx");
}

#[test]
fn shapes_other_than_the_scenario_s_are_refused_naming_both() {
    let data = common::id_data(200, 5);
    let path = temp("shape.onnx");
    export_onnx(&SavedModel::Ridge(Ridge::fit(&data, 1e-2).unwrap()), &path).unwrap();
    let (l_i, l_o) = (data.history_len(), data.horizon());
    let e = OnnxPredictor::load(&path, l_i + 2, l_o)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!("input shape [batch, {l_i}, 2]"))
            && e.contains(&format!("the scenario needs [batch, {}, 2]", l_i + 2)),
        "{e}"
    );
    let e = OnnxPredictor::load(&path, l_i, l_o + 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("[batch, {}, 2] (L_O", l_o + 1)), "{e}");
}

#[test]
fn a_file_that_is_not_onnx_is_refused() {
    let path = temp("junk.onnx");
    std::fs::write(&path, b"not a model").unwrap();
    match OnnxPredictor::load(&path, 6, 6) {
        Err(PredictError::ModelFile { message, .. }) => {
            assert!(message.contains("not a readable ONNX model"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}
